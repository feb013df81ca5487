#include "local/self_motion.h"

#include <cmath>

#include "model/geometry.h"

namespace pcc {

const char* SelfMotionEndName(SelfMotionEnd e) {
  switch (e) {
    case SelfMotionEnd::kLimit: return "limit";
    case SelfMotionEnd::kSingular: return "singular";
    case SelfMotionEnd::kClosed: return "closed";
    case SelfMotionEnd::kMaxLength: return "max_length";
    case SelfMotionEnd::kStalled: return "stalled";
  }
  return "?";
}

bool ProjectOntoTask(const Model& model, const MatrixXd& W, const VectorXd& x, double tol,
                     const std::vector<int>& fixed, VectorXd* q) {
  const int n = model.n(), m = model.m();
  std::vector<int> free;
  for (int i = 0; i < n; ++i) {
    bool held = false;
    for (int f : fixed) held = held || f == i;
    if (!held) free.push_back(i);
  }
  const int nf = static_cast<int>(free.size());
  if (nf < m) return false;
  pcc_mat_t Jf, Wf;
  pcc_wpinv_ws_t ws;
  Jf.rows = m;
  Jf.cols = nf;
  Wf.rows = Wf.cols = nf;
  for (int a = 0; a < nf; ++a)
    for (int b = 0; b < nf; ++b) Wf.a[a][b] = W(free[a], free[b]);
  for (int it = 0; it < 30; ++it) {
    const VectorXd e = model.TaskError(*q, x);
    if (!e.allFinite()) return false;
    if (e.norm() < tol) return true;
    const MatrixXd J = model.Jacobian(*q);
    for (int i = 0; i < m; ++i)
      for (int a = 0; a < nf; ++a) Jf.a[i][a] = J(i, free[a]);
    const VectorXd r = -e;
    VectorXd dq(nf);
    pcc_rank_info_t info;
    if (pcc_wpinv_solve(&Jf, &Wf, nullptr, r.data(), PCC_WPINV_RCOND, dq.data(), &info, &ws) != PCC_OK) return false;
    for (int a = 0; a < nf; ++a) (*q)(free[a]) += dq(a);
  }
  return model.TaskError(*q, x).norm() < tol;
}

SelfMotionPath PointSelfMotion(const VectorXd& q) {
  SelfMotionPath p;
  p.psi = {0.0, 1e-9};  // the spline needs two knots
  p.q = {q, q};
  MatrixXd y(2, q.size());
  y.row(0) = q.transpose();
  y.row(1) = q.transpose();
  p.spline = CubicSpline(p.psi, y);
  return p;
}

bool SelfMotionTangent(const Model& model, const VelocitySolver& solver, const VectorXd& q, double cond_max,
                       VectorXd* tangent, MatrixXd* W_out) {
  const int n = model.n(), m = model.m();
  if (n - m != 1) return false;
  MatrixXd W;
  if (!solver.Weight(q, &W)) return false;
  const MatrixXd J = model.Jacobian(q);
  const Eigen::LLT<MatrixXd> llt(W);
  if (llt.info() != Eigen::Success) return false;
  // A = J L^-T; its null vector n gives the unit W-norm tangent L^-T n (3.5)
  const MatrixXd A = llt.matrixU().solve<Eigen::OnTheRight>(J);
  const Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullV);
  const VectorXd& sv = svd.singularValues();
  if (!(sv(m - 1) > 0.0) || sv(0) / sv(m - 1) > cond_max) return false;
  VectorXd t = llt.matrixU().solve(VectorXd(svd.matrixV().col(n - 1)));
  MatrixXd Jt(n, n);
  Jt.topRows(m) = J;
  Jt.row(m) = t.transpose();
  if (Jt.determinant() < 0.0) t = -t;
  *tangent = t;
  if (W_out) *W_out = W;
  return true;
}

namespace {

struct Side {
  std::vector<double> psi;
  std::vector<VectorXd> q;
  SelfMotionEnd end = SelfMotionEnd::kMaxLength;
  int limit = -1;
};

constexpr int kHalvings = 5;

Side TraceOneSide(const Model& model, const VelocitySolver& solver, const VectorXd& x, const VectorXd& q0,
                  double sign, double max_len, const SelfMotionOptions& opt) {
  Side s;
  VectorXd q = q0, prev_dir;
  double psi = 0.0;
  const int n = model.n();
  // the last step is shortened to end on max_len; stop once the remainder is round-off (otherwise
  // steps of a few ulps never add up to it)
  while (max_len - psi > 1e-9 * opt.step) {
    VectorXd t;
    MatrixXd W;
    if (!SelfMotionTangent(model, solver, q, opt.cond_max, &t, &W)) {
      s.end = SelfMotionEnd::kSingular;
      return s;
    }
    if (prev_dir.size() == 0) t *= sign;
    else if (t.dot(W * prev_dir) < 0.0) t = -t;
    // the step is halved where the curve bends faster than it (Newton lands far shorter than h
    // in the W-norm near small compliances) or Newton fails; a jump is what survives the halvings
    double h = std::min(opt.step, max_len - psi), dpsi = 0.0;
    VectorXd q1, d;
    for (int halving = 0;; ++halving, h *= 0.5) {
      q1 = q + h * t;
      // A limit crossed in this step: stop on it. Judged on the corrected step where Newton
      // converges: the tangent alone leaves a limit the curve only grazes (a compliance curving
      // away from its minimum).
      VectorXd q1c = q1;
      const bool projected = ProjectOntoTask(model, W, x, opt.tol, {}, &q1c);
      const VectorXd& q_end = projected ? q1c : q1;
      int hit = -1;
      double frac = 1.0;
      for (int i = 0; i < n; ++i) {
        const double lo = model.q_min()(i), hi = model.q_max()(i);
        double f = 2.0;
        if (q_end(i) < lo) f = (lo - q(i)) / (q_end(i) - q(i));
        if (q_end(i) > hi) f = (hi - q(i)) / (q_end(i) - q(i));
        if (f < frac) {
          frac = f;
          hit = i;
        }
      }
      if (hit >= 0) {
        VectorXd qb = q + frac * (q_end - q);
        qb(hit) = std::clamp(qb(hit), model.q_min()(hit), model.q_max()(hit));
        MatrixXd Wb;
        if (ProjectOntoTask(model, W, x, opt.tol, {hit}, &qb) && solver.Weight(qb, &Wb)) {
          const VectorXd d = qb - q;
          psi += 0.5 * (std::sqrt(d.dot(W * d)) + std::sqrt(d.dot(Wb * d)));
          s.psi.push_back(psi);
          s.q.push_back(qb);
        }
        s.end = SelfMotionEnd::kLimit;
        s.limit = hit;
        return s;
      }
      if (!projected) {
        if (halving < kHalvings) continue;
        s.end = SelfMotionEnd::kStalled;
        return s;
      }
      q1 = q1c;
      d = q1 - q;
      // (3.6), with W averaged over both ends of the step: W varies fast near small compliances
      MatrixXd W1;
      if (!solver.Weight(q1, &W1)) {
        s.end = SelfMotionEnd::kStalled;
        return s;
      }
      dpsi = 0.5 * (std::sqrt(d.dot(W * d)) + std::sqrt(d.dot(W1 * d)));
      if (dpsi > 0.25 * h && dpsi <= 4.0 * h) break;
      if (halving < kHalvings) continue;
      s.end = SelfMotionEnd::kStalled;  // Newton jumped away from the tangent step
      return s;
    }
    psi += dpsi;
    prev_dir = d;
    q = q1;
    s.psi.push_back(psi);
    s.q.push_back(q);
    if (psi > 3.0 * opt.step) {
      const VectorXd back = WrapJointAngles(model.n_p(), q - q0);  // closure modulo whole turns
      if (std::sqrt(back.dot(W * back)) < 0.75 * opt.step) {
        s.end = SelfMotionEnd::kClosed;
        return s;
      }
    }
  }
  s.end = SelfMotionEnd::kMaxLength;
  return s;
}

}  // namespace

SelfMotionPath TraceSelfMotion(const Model& model, const VelocitySolver& solver, const VectorXd& x,
                               const VectorXd& q0, const SelfMotionOptions& opt, double max_lo, double max_hi) {
  const Side lo = TraceOneSide(model, solver, x, q0, -1.0, max_lo < 0 ? opt.max_length : max_lo, opt);
  const Side hi = TraceOneSide(model, solver, x, q0, +1.0, max_hi < 0 ? opt.max_length : max_hi, opt);
  SelfMotionPath p;
  for (int i = static_cast<int>(lo.psi.size()) - 1; i >= 0; --i) {
    p.psi.push_back(-lo.psi[i]);
    p.q.push_back(lo.q[i]);
  }
  p.psi.push_back(0.0);
  p.q.push_back(q0);
  for (size_t i = 0; i < hi.psi.size(); ++i) {
    p.psi.push_back(hi.psi[i]);
    p.q.push_back(hi.q[i]);
  }
  p.end_lo = lo.end;
  p.end_hi = hi.end;
  p.limit_lo = lo.limit;
  p.limit_hi = hi.limit;
  // knots must increase strictly; drop a degenerate last step at a limit
  std::vector<double> ps;
  std::vector<VectorXd> qs;
  for (size_t i = 0; i < p.psi.size(); ++i) {
    if (!ps.empty() && !(p.psi[i] > ps.back() + 1e-12)) continue;
    ps.push_back(p.psi[i]);
    qs.push_back(p.q[i]);
  }
  p.psi = ps;
  p.q = qs;
  if (p.psi.size() >= 2) {
    MatrixXd y(p.q.size(), model.n());
    for (size_t i = 0; i < p.q.size(); ++i) y.row(i) = p.q[i].transpose();
    p.spline = CubicSpline(p.psi, y);
  }
  return p;
}

}  // namespace pcc
