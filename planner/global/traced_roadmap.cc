#include "global/traced_roadmap.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "global/parallel.h"
#include "global/roadmap_3r_internal.h"
#include "model/geometry.h"

namespace pcc {

bool LocateSingularPoint(const Model& model, const TaskPath& task, double t0, const VectorXd& q0, double t_lo,
                         double t_hi, SingularPoint* sp) {
  const int n = model.n(), m = model.m();
  VectorXd q = q0;
  double t = t0;
  Eigen::JacobiSVD<MatrixXd> svd0(model.Jacobian(q), Eigen::ComputeFullU);
  VectorXd u = svd0.matrixU().col(m - 1);
  sp->sigma_before = svd0.singularValues()(m - 1);
  auto residual = [&](const VectorXd& qq, double tt, const VectorXd& uu) {
    VectorXd r(m + n + 1);
    r << model.TaskError(qq, task.X(tt)), model.Jacobian(qq).transpose() * uu, 0.5 * (uu.squaredNorm() - 1.0);
    return r;
  };
  VectorXd r = residual(q, t, u);
  for (int it = 0; it < 40; ++it) {
    if (r.lpNorm<Eigen::Infinity>() < 1e-11) {
      sp->t = t;
      sp->q = q;
      sp->iterations = it;
      return t >= t_lo && t <= t_hi;
    }
    // d(J^T u)/dq by central differences: only the root is used, not the derivative
    const MatrixXd J = model.Jacobian(q);
    MatrixXd D = MatrixXd::Zero(m + n + 1, n + 1 + m);
    for (int i = 0; i < n; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(q(i)));
      VectorXd qa = q, qb = q;
      qa(i) += h;
      qb(i) -= h;
      D.block(0, i, m, 1) = J.col(i);
      D.block(m, i, n, 1) = (model.Jacobian(qa) - model.Jacobian(qb)).transpose() * u / (2.0 * h);
    }
    D.block(0, n, m, 1) = -task.XDot(t);
    D.block(m, n + 1, n, m) = J.transpose();
    D.block(m + n, n + 1, 1, m) = u.transpose();
    const VectorXd dz = -D.completeOrthogonalDecomposition().solve(r);
    // backtracking on |r|: far from the root the full step can overshoot
    double a = 1.0, r0 = r.norm();
    for (int b = 0; b < 12; ++b, a *= 0.5) {
      const VectorXd q1 = q + a * dz.head(n), u1 = u + a * dz.tail(m);
      const double t1 = t + a * dz(n);
      const VectorXd r1 = residual(q1, t1, u1);
      if (r1.allFinite() && (r1.norm() < r0 || b == 11)) {
        q = q1;
        t = t1;
        u = u1;
        r = r1;
        break;
      }
    }
    if (!r.allFinite() || t < t_lo - 0.1 || t > t_hi + 0.1) return false;
  }
  return false;
}

bool AdmissibleCompliances(const Model& model, const VectorXd& x, const VectorXd& q_in, ComplianceFamily* family) {
  const int np = model.n_p(), nc = model.n() - np, mc = model.m() - model.m_p();
  VectorXd q = q_in;
  const MatrixXd A = model.Jacobian(q).bottomRightCorner(mc, nc);
  Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullV);
  const VectorXd sv = svd.singularValues();
  int rank = 0;
  for (int i = 0; i < sv.size(); ++i) rank += sv(i) > 1e-8 * sv(0);
  const MatrixXd N = svd.matrixV().rightCols(nc - rank);
  q.tail(nc) -= A.completeOrthogonalDecomposition().solve(model.TaskError(q, x).tail(mc));
  if (model.TaskError(q, x).tail(mc).norm() > 1e-9) return false;
  const VectorXd lo = model.q_min().tail(nc), hi = model.q_max().tail(nc);
  auto inside = [&](const VectorXd& c) { return (c.array() >= lo.array() - 1e-9).all() && (c.array() <= hi.array() + 1e-9).all(); };
  VectorXd qc = q.tail(nc);
  family->dir.resize(0);
  family->z_lo = family->z_hi = 0.0;
  if (N.cols() == 1) {
    double zlo = -1e300, zhi = 1e300;
    for (int i = 0; i < nc; ++i) {
      const double v = N(i, 0);
      if (std::abs(v) < 1e-12) {
        if (qc(i) < lo(i) - 1e-9 || qc(i) > hi(i) + 1e-9) return false;
        continue;
      }
      const double a = (lo(i) - qc(i)) / v, b = (hi(i) - qc(i)) / v;
      zlo = std::max(zlo, std::min(a, b));
      zhi = std::min(zhi, std::max(a, b));
    }
    if (!(zlo <= zhi)) return false;
    family->q0 = q;
    family->dir = VectorXd::Zero(model.n());
    family->dir.tail(nc) = N.col(0);
    family->z_lo = zlo;
    family->z_hi = zhi;
    return true;
  }
  for (int it = 0; it < (N.cols() == 0 ? 1 : 1000); ++it) {
    if (inside(qc)) {
      family->q0 = q;
      family->q0.tail(nc) = qc;
      return true;
    }
    if (N.cols() == 0) break;
    const VectorXd c = qc.cwiseMax(lo).cwiseMin(hi);
    qc += N * (N.transpose() * (c - qc));  // c projected onto the solutions
  }
  return false;
}

namespace {

using roadmap_internal::Interval;
using roadmap_internal::SliceGraph;

constexpr double kPinchWindow = 3e-4;  // largest eps, as RoadmapOptions::pinch_window
constexpr double kMaxProbeMove = 4.0;   // trace steps a linking projection may move a sample
constexpr double kNearSingular = 0.05;  // rad: probes this close to a singular configuration do not link across it

// the first `count` coordinates of q inside their limits
bool Inside(const Model& model, const VectorXd& q, int count, double tol) {
  return (q.head(count).array() >= model.q_min().head(count).array() - tol).all() &&
         (q.head(count).array() <= model.q_max().head(count).array() + tol).all();
}
bool Inside(const Model& model, const VectorXd& q) { return Inside(model, q, model.n(), 1e-10); }

struct Slice {
  double t = 0.0;
  VectorXd x;
  std::vector<SelfMotionComponent> pieces;
};

// Evenly spaced samples of a piece. Not its ends where it has more than two samples: an end on a
// limit, projected onto a neighbouring slice, can come as near to the piece across a closing gap
// as to its own.
std::vector<VectorXd> Probes(const SelfMotionComponent& c, int count) {
  const auto& q = c.path.q;
  const int ns = static_cast<int>(q.size());
  const int first = ns > 2 ? 1 : 0, last = ns > 2 ? ns - 2 : ns - 1;
  const int k = std::min(count, last - first + 1);
  std::vector<VectorXd> out;
  for (int i = 0; i < k; ++i) out.push_back(q[first + (k > 1 ? (i * (last - first)) / (k - 1) : 0)]);
  return out;
}

// A tracer step that starts and ends inside the limits can pass over a gap narrower than the
// step: two regions about to merge or just split. The spline through the samples shows it: where
// the margin of a bounded coordinate has a local minimum at a sample and could dip below zero
// before the neighbouring samples, it is minimized by golden section, and a negative minimum cuts
// the piece at the two zero crossings around it (bisection).
std::vector<SelfMotionComponent> SplitAtHiddenGaps(const Model& model, const VelocitySolver& solver,
                                                   const VectorXd& x, double tol, SelfMotionComponent c) {
  const SelfMotionPath& p = c.path;
  // the spline's point at s moved onto x: the margin is judged on the curve, not between knots
  auto on_curve = [&](double s) {
    VectorXd q = p.At(s);
    MatrixXd W;
    if (solver.Weight(q, &W) && W.allFinite()) ProjectOntoTask(model, W, x, tol, {}, &q);
    return q;
  };
  const int ns = static_cast<int>(p.q.size());
  struct Cut {
    double a, b;
    int coord;
  };
  std::vector<Cut> cuts;
  for (int i = 0; i < model.n(); ++i) {
    const double lo = model.q_min()(i), hi = model.q_max()(i);
    if (!std::isfinite(lo) && !std::isfinite(hi)) continue;
    auto margin = [&](double s) {
      const double v = on_curve(s)(i);
      return std::min(std::isfinite(lo) ? v - lo : 1e300, std::isfinite(hi) ? hi - v : 1e300);
    };
    for (int k = 1; k + 1 < ns; ++k) {
      auto g = [&](int j) { return std::min(p.q[j](i) - lo, hi - p.q[j](i)); };
      const double gk = g(k);
      const double reach = std::abs(p.q[k + 1](i) - p.q[k](i)) + std::abs(p.q[k](i) - p.q[k - 1](i));
      if (!(gk <= g(k - 1) && gk <= g(k + 1) && gk < reach)) continue;
      double x0 = p.psi[k - 1], x1 = p.psi[k + 1];
      constexpr double kInvPhi = 0.6180339887498949;
      double xa = x1 - kInvPhi * (x1 - x0), xb = x0 + kInvPhi * (x1 - x0), fa = margin(xa), fb = margin(xb);
      for (int it = 0; it < 60; ++it) {
        if (fa < fb) {
          x1 = xb;
          xb = xa;
          fb = fa;
          xa = x1 - kInvPhi * (x1 - x0);
          fa = margin(xa);
        } else {
          x0 = xa;
          xa = xb;
          fa = fb;
          xb = x0 + kInvPhi * (x1 - x0);
          fb = margin(xb);
        }
      }
      const double sm = 0.5 * (xa + xb);
      if (margin(sm) >= 0.0) continue;
      auto root = [&](double in, double out) {  // margin(in) >= 0 > margin(out)
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (in + out);
          (margin(mid) >= 0.0 ? in : out) = mid;
        }
        return in;
      };
      cuts.push_back({root(p.psi[k - 1], sm), root(p.psi[k + 1], sm), i});
    }
  }
  if (cuts.empty()) return {std::move(c)};
  std::sort(cuts.begin(), cuts.end(), [](const Cut& x, const Cut& y) { return x.a < y.a; });
  // the runs between cuts; a loop's last and first runs are one arc
  struct Run {
    double from, to;
    SelfMotionEnd end_lo, end_hi;
    int limit_lo, limit_hi;
  };
  std::vector<Run> runs;
  double from = p.psi_min();
  SelfMotionEnd e_lo = p.end_lo;
  int l_lo = p.limit_lo;
  for (const Cut& k : cuts) {
    runs.push_back({from, k.a, e_lo, SelfMotionEnd::kLimit, l_lo, k.coord});
    from = k.b;
    e_lo = SelfMotionEnd::kLimit;
    l_lo = k.coord;
  }
  runs.push_back({from, p.psi_max(), e_lo, p.end_hi, l_lo, p.limit_hi});
  const bool loop = c.kind == ComponentKind::kLoop;
  std::vector<SelfMotionComponent> out;
  for (size_t r = loop ? 1 : 0; r < runs.size(); ++r) {
    std::vector<double> s;
    std::vector<VectorXd> q;
    auto take = [&](double a, double b, double shift) {
      s.push_back(a + shift);
      q.push_back(on_curve(a));
      for (int j = 0; j < ns; ++j)
        if (p.psi[j] > a + 1e-9 && p.psi[j] < b - 1e-9) {
          s.push_back(p.psi[j] + shift);
          q.push_back(p.q[j]);
        }
      if (b - a > 1e-9) {
        s.push_back(b + shift);
        q.push_back(on_curve(b));
      }
    };
    SelfMotionComponent piece;
    SelfMotionPath& path = piece.path;
    path.end_lo = runs[r].end_lo;
    path.end_hi = runs[r].end_hi;
    path.limit_lo = runs[r].limit_lo;
    path.limit_hi = runs[r].limit_hi;
    take(runs[r].from, runs[r].to, 0.0);
    if (loop && r + 1 == runs.size()) {  // on through the closing point into the first run
      const double period = p.psi_max() - p.psi_min();
      q.pop_back();
      s.pop_back();
      take(runs[0].from, runs[0].to, period);
      path.end_hi = SelfMotionEnd::kLimit;
      path.limit_hi = runs[0].limit_hi;
    }
    if (s.size() < 2) continue;
    MatrixXd y(s.size(), model.n());
    for (size_t j = 0; j < s.size(); ++j) y.row(j) = q[j].transpose();
    path.psi = s;
    path.q = q;
    path.spline = CubicSpline(s, y);
    piece.kind = ComponentKind::kArc;
    out.push_back(std::move(piece));
  }
  return out;
}

// distance of the joint angles, wrapped
double KinematicDistance(const Model& model, const VectorXd& a, const VectorXd& b) {
  return WrapJointAngles(model.n_p(), (a - b).eval()).head(model.n_p()).norm();
}

class Tracer {
 public:
  Tracer(const Model& model, const VelocitySolver& solver, const TracedRoadmapOptions& opt)
      : model_(model), solver_(solver), opt_(opt) {}

  // q moved onto x (minimum W-norm Newton); false where that fails or leaves the limits.
  bool Project(const VectorXd& x, VectorXd* q, MatrixXd* W) const {
    if (!solver_.Weight(*q, W) || !W->allFinite()) return false;
    if (!ProjectOntoTask(model_, *W, x, opt_.search.trace.tol, {}, q) || !Inside(model_, *q)) return false;
    return solver_.Weight(*q, W) && W->allFinite();
  }

  // index of the piece of `s` holding q (already on x): the one with the nearest sample, if that
  // is within the tolerance; or -1 (two pieces across a narrow gap are both within it)
  int PieceOf(const Slice& s, const VectorXd& q, const MatrixXd& W) const {
    const double tol = opt_.search.same_piece * opt_.search.trace.step;
    double best = tol * tol;
    // |d|_W^2 >= lambda_min(W) |d|^2: most samples are ruled out by the plain distance
    const double lam = Eigen::SelfAdjointEigenSolver<MatrixXd>(W, Eigen::EigenvaluesOnly).eigenvalues()(0);
    const double plain = lam > 0.0 ? best / lam : 1e300;
    const int np = model_.n_p(), n = model_.n();
    int found = -1;
    VectorXd d(n);
    for (size_t p = 0; p < s.pieces.size(); ++p) {
      for (const VectorXd& a : s.pieces[p].path.q) {
        double e = 0.0;
        for (int i = n - 1; i >= 0 && e <= plain; --i) {  // compliances first: no wrap
          d(i) = q(i) - a(i);
          if (i < np) d(i) = std::remainder(d(i), 2.0 * M_PI);
          e += d(i) * d(i);
        }
        if (e > plain) continue;
        const double d2 = d.dot(W * d);
        if (d2 < best) {
          best = d2;
          found = static_cast<int>(p);
        }
      }
    }
    return found;
  }

  // The piece of `s` through q projected onto s.x, traced if it is new; -1 if q does not project.
  int AddOrFind(Slice* s, VectorXd q) const {
    MatrixXd W;
    if (!Project(s->x, &q, &W)) return -1;
    const int p = PieceOf(*s, q, W);
    if (p >= 0) return p;
    if (opt_.keep && !opt_.keep(q)) return -1;
    SelfMotionComponent c;
    c.path = TraceSelfMotion(model_, solver_, s->x, q, opt_.search.trace);
    c.kind = c.path.end_lo == SelfMotionEnd::kClosed || c.path.end_hi == SelfMotionEnd::kClosed ? ComponentKind::kLoop
             : c.path.end_lo == SelfMotionEnd::kLimit && c.path.end_hi == SelfMotionEnd::kLimit ? ComponentKind::kArc
             : c.path.end_lo == SelfMotionEnd::kSingular || c.path.end_hi == SelfMotionEnd::kSingular
                 ? ComponentKind::kSingular
                 : ComponentKind::kOpen;
    // parts already known are not added twice (a seed in a sliver between two cuts finds none)
    for (auto& part : SplitAtHiddenGaps(model_, solver_, s->x, opt_.search.trace.tol, std::move(c))) {
      const VectorXd& mid = part.path.q[part.path.q.size() / 2];
      MatrixXd Wm;
      if (solver_.Weight(mid, &Wm) && PieceOf(*s, mid, Wm) >= 0) continue;
      s->pieces.push_back(std::move(part));
    }
    return PieceOf(*s, q, W);
  }

  void ContinueOnto(const Slice& from, Slice* to) const {
    for (const auto& c : from.pieces)
      for (const VectorXd& q : Probes(c, opt_.probes)) AddOrFind(to, q);
  }

  void Search(Slice* s, int seeds) const {
    SliceSearchOptions so = opt_.search;
    so.seeds = seeds;
    for (const auto& c : SliceComponents(model_, solver_, s->x, so)) AddOrFind(s, c.path.q[c.path.q.size() / 2]);
  }

  // links a -> b: a probe of a projected onto b's slice lies on b (either direction); probes
  // within `radius` (joint angles) of `avoid` are left out
  std::vector<std::pair<int, int>> Links(const Slice& a, const Slice& b, const VectorXd* avoid = nullptr,
                                         double radius = 0.0) const {
    std::vector<std::pair<int, int>> out;
    auto add = [&](int i, int j) {
      if (std::find(out.begin(), out.end(), std::pair{i, j}) == out.end()) out.emplace_back(i, j);
    };
    for (int dir = 0; dir < 2; ++dir) {
      const Slice &from = dir ? b : a, &to = dir ? a : b;
      for (size_t i = 0; i < from.pieces.size(); ++i) {
        for (const VectorXd& q0 : Probes(from.pieces[i], opt_.probes)) {
          if (avoid && KinematicDistance(model_, q0, *avoid) < radius) continue;
          MatrixXd W;
          VectorXd q = q0;
          if (!Project(to.x, &q, &W)) continue;
          // Newton far from the sample (close to a singular configuration) may land on another piece
          const VectorXd d = WrapJointAngles(model_.n_p(), q - q0);
          if (d.dot(W * d) > std::pow(kMaxProbeMove * opt_.search.trace.step, 2)) continue;
          const int j = PieceOf(to, q, W);
          if (j >= 0) dir ? add(j, static_cast<int>(i)) : add(static_cast<int>(i), j);
        }
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  const Model& model() const { return model_; }

 private:
  const Model& model_;
  const VelocitySolver& solver_;
  const TracedRoadmapOptions& opt_;
};

bool OneToOne(const std::vector<std::pair<int, int>>& links, size_t na, size_t nb) {
  if (na != nb || links.size() != na) return false;
  std::vector<int> ca(na, 0), cb(nb, 0);
  for (const auto& [a, b] : links) {
    ++ca[a];
    ++cb[b];
  }
  return std::all_of(ca.begin(), ca.end(), [](int c) { return c == 1; }) &&
         std::all_of(cb.begin(), cb.end(), [](int c) { return c == 1; });
}

double MinSingularValue(const Model& model, const VectorXd& q) {
  return Eigen::JacobiSVD<MatrixXd>(model.Jacobian(q)).singularValues()(model.m() - 1);
}

double PieceDistance(const Model& model, const SelfMotionComponent& c, const VectorXd& q) {
  double d = 1e300;
  for (const VectorXd& p : c.path.q) d = std::min(d, KinematicDistance(model, p, q));
  return d;
}

Interval CoordinateRange(const std::function<double(const VectorXd&)>& coord, const SelfMotionComponent& c) {
  double prev = coord(c.path.q.front()), u = prev, lo = u, hi = u;
  for (const VectorXd& q : c.path.q) {
    const double v = coord(q);
    u += std::remainder(v - prev, 2.0 * M_PI);
    prev = v;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  const double shift = WrapPi(lo) - lo;
  return {lo + shift, hi + shift};
}

}  // namespace

TracedRoadmapOptions TracedOptionsForTask(const TaskSpec& spec) {
  TracedRoadmapOptions to;
  const int np = spec.arm.n_joints;
  if (spec.m_p == 2) to.coordinate = [np](const VectorXd& q) { return WrapPi(q.head(np).sum()); };
  if (np == 3 && spec.m_p == 2) {
    const bool up = spec.initial.elbow_up;
    to.keep = [up](const VectorXd& q) { return up ? std::sin(q(1)) <= 0.0 : std::sin(q(1)) >= 0.0; };
  }
  return to;
}

Roadmap BuildTracedRoadmap(const Model& model, const VelocitySolver& solver, const TaskPath& task,
                           const TracedRoadmapOptions& opt, const std::function<void(int, int)>& progress,
                           std::vector<TracedSlice>* slices_out) {
  Roadmap rm;
  rm.node_source = NodeSource::kTraced;
  const int threads = ThreadCount(opt.threads);
  std::vector<VelocitySolver> solvers(std::max(2, threads), solver);
  std::vector<Tracer> tracers;
  for (const VelocitySolver& s : solvers) tracers.emplace_back(model, s, opt);
  const int nu = std::max(3, opt.columns);
  auto make = [&](double t) {
    Slice s;
    s.t = t;
    s.x = task.X(t);
    return s;
  };
  const bool periodic = (task.X(0.0) - task.X(1.0)).norm() < 1e-9;
  int done = 0, planned = 2 * nu;
  auto report = [&](int k) {
    done += k;
    if (progress) progress(std::min(done, planned), planned);
  };

  // 1. uniform slices: random searches (t = 0, t = 1, every reseed_every-th), then the sweeps
  std::vector<Slice> fwd(nu), bwd(nu);
  for (int j = 0; j < nu; ++j) fwd[j] = bwd[j] = make(static_cast<double>(j) / (nu - 1));
  std::vector<int> searched;
  for (int j = 0; j < nu; ++j)
    if (j == 0 || j == nu - 1 || (opt.reseed_every > 0 && j % opt.reseed_every == 0)) searched.push_back(j);
  ParallelFor(static_cast<int>(searched.size()), threads, [&](int i, int w) {
    const int j = searched[i];
    if (j == nu - 1 && periodic) return;
    tracers[w].Search(&fwd[j], j == 0 || j == nu - 1 ? opt.search.seeds : opt.reseed_seeds);
  });
  if (periodic) fwd[nu - 1].pieces = fwd[0].pieces;
  for (int j : searched) bwd[j].pieces = fwd[j].pieces;
  std::thread back([&]() {
    for (int j = nu - 2; j >= 0; --j) tracers[1].ContinueOnto(bwd[j + 1], &bwd[j]);
  });
  for (int j = 1; j < nu; ++j) {
    tracers[0].ContinueOnto(fwd[j - 1], &fwd[j]);
    if (j % 20 == 0) report(20);
  }
  back.join();
  report(nu);
  std::vector<Slice> sl(nu);
  for (int j = 0; j < nu; ++j) {
    sl[j] = std::move(fwd[j]);
    if (periodic && (j == 0 || j == nu - 1)) continue;  // the same pieces in the same order at both ends
    for (const auto& c : bwd[j].pieces) tracers[0].AddOrFind(&sl[j], c.path.q[c.path.q.size() / 2]);
  }

  // 2. coregular values: Newton from every local minimum of the smallest singular value of J
  // along every piece of the uniform slices; the root must lie within one slice spacing
  std::vector<std::vector<std::pair<int, VectorXd>>> per_slice(nu);  // slice, start configuration
  ParallelFor(nu, threads, [&](int j, int) {
    for (const auto& c : sl[j].pieces) {
      std::vector<double> sg;
      for (const VectorXd& q : c.path.q) sg.push_back(MinSingularValue(model, q));
      for (size_t i = 0; i < sg.size(); ++i)
        if ((i == 0 || sg[i] < sg[i - 1]) && (i + 1 == sg.size() || sg[i] <= sg[i + 1])) {
          per_slice[j].emplace_back(j, c.path.q[i]);
        }
    }
  });
  std::vector<std::pair<int, VectorXd>> cand;  // in slice order: the same result on any thread count
  for (auto& v : per_slice) cand.insert(cand.end(), v.begin(), v.end());
  std::vector<SingularPoint> found(cand.size());
  std::vector<char> ok(cand.size(), 0);
  const double dt_u = 1.0 / (nu - 1);
  ParallelFor(static_cast<int>(cand.size()), threads, [&](int i, int) {
    const double t0 = sl[cand[i].first].t;
    SingularPoint sp;
    if (!LocateSingularPoint(model, task, t0, cand[i].second, std::max(0.0, t0 - dt_u), std::min(1.0, t0 + dt_u), &sp)) {
      return;
    }
    sp.q = WrapJointAngles(model.n_p(), sp.q);
    // joint angles inside their limits; the compliances may be outside theirs (on a 3R-VSA arm
    // the aligned joint has zero compliance there): what counts is which pieces reach it
    if (!Inside(model, sp.q.head(model.n_p()).eval(), model.n_p(), 1e-9) || (opt.keep && !opt.keep(sp.q))) return;
    found[i] = sp;
    ok[i] = 1;
  });
  std::vector<SingularPoint> sing;
  for (size_t i = 0; i < cand.size(); ++i) {
    if (!ok[i]) continue;
    bool dup = false;
    for (const auto& s : sing) dup = dup || (std::abs(s.t - found[i].t) < 1e-8 && KinematicDistance(model, s.q, found[i].q) < 1e-5);
    if (!dup) sing.push_back(found[i]);
  }
  std::stable_sort(sing.begin(), sing.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  const std::function<double(const VectorXd&)> coord =
      opt.coordinate ? opt.coordinate : [](const VectorXd& q) { return WrapPi(q(0)); };

  // 3. the pairs t_c -+ eps, continued from the nearest uniform slices. A piece reaches the
  // singular configuration when its gap to it (joint angles) closes in proportion to |t - t_c|,
  // the tip of a wedge (a piece passing a saddle closes it like sqrt|t - t_c|, which also
  // counts where the singular configuration is admissible). The value is feasible when pieces
  // on both sides reach it; eps (as in the chart construction) depends on its feasible neighbours.
  auto pinch_eps = [&](const std::vector<char>& use) {
    std::vector<double> eps(sing.size(), 0.0);
    for (size_t a = 0; a < sing.size(); ++a) {
      double gap = 1.0;
      for (size_t b = 0; b < sing.size(); ++b)
        if (b != a && use[b]) gap = std::min(gap, std::abs(sing[b].t - sing[a].t));
      eps[a] = std::min(kPinchWindow, 0.4 * gap);
    }
    return eps;
  };
  struct Pair {
    Slice side[2];
    std::vector<char> reach[2];
  };
  auto make_pair = [&](size_t p, double eps, int w) {
    Pair pr;
    const SingularPoint& c = sing[p];
    const bool admissible = Inside(model, c.q, model.n(), 1e-9);
    for (int k = 0; k < 2; ++k) {
      const double sg = k ? 1.0 : -1.0;
      Slice& s = pr.side[k];
      s = make(std::clamp(c.t + sg * eps, 0.0, 1.0));
      for (const Slice& u : sl)
        if (std::abs(u.t - s.t) < 1.5 * dt_u) tracers[w].ContinueOnto(u, &s);
      Slice near = make(std::clamp(c.t + sg * eps / 16.0, 0.0, 1.0));
      tracers[w].ContinueOnto(s, &near);
      const auto links = tracers[w].Links(s, near);
      for (size_t a = 0; a < s.pieces.size(); ++a) {
        const double d1 = PieceDistance(model, s.pieces[a], c.q);
        double d2 = 1e300;
        for (const auto& [i, b] : links)
          if (i == static_cast<int>(a)) d2 = std::min(d2, PieceDistance(model, near.pieces[b], c.q));
        pr.reach[k].push_back(d2 < d1 / 8.0 || (admissible && d2 < 0.4 * d1));
      }
    }
    return pr;
  };
  auto any = [](const std::vector<char>& v) { return std::any_of(v.begin(), v.end(), [](char c) { return c != 0; }); };
  // The singular joint angles must hold an admissible configuration on x(t_c): on a 3R-VSA arm
  // the compliances of the aligned joints trade there (the coregular self-motion, sec. 4.3), at a
  // plain saddle the singular configuration is the only one.
  std::vector<char> admissible(sing.size(), 0);
  for (size_t p = 0; p < sing.size(); ++p) {
    VectorXd q = sing[p].q;
    if (model.kinematic_only()) {
      admissible[p] = Inside(model, q);
      continue;
    }
    ComplianceFamily family;
    admissible[p] = AdmissibleCompliances(model, task.X(sing[p].t), q, &family);
  }
  std::vector<char> feasible = admissible;
  std::vector<Pair> pairs(sing.size());
  std::vector<double> eps_used;
  for (int round = 0; round < 4; ++round) {
    eps_used = pinch_eps(feasible);
    ParallelFor(static_cast<int>(sing.size()), threads, [&](int p, int w) { pairs[p] = make_pair(p, eps_used[p], w); });
    std::vector<char> now(sing.size());
    for (size_t p = 0; p < sing.size(); ++p) now[p] = admissible[p] && any(pairs[p].reach[0]) && any(pairs[p].reach[1]);
    if (now == feasible) break;
    feasible = now;
  }
  if (pinch_eps(feasible) != eps_used) {  // not settled: the pairs at the eps of the final set
    eps_used = pinch_eps(feasible);
    ParallelFor(static_cast<int>(sing.size()), threads, [&](int p, int w) { pairs[p] = make_pair(p, eps_used[p], w); });
  }
  std::vector<CoregularValue> values;
  for (size_t p = 0; p < sing.size(); ++p) {
    CoregularValue c;
    c.t = sing[p].t;
    c.psi = coord(sing[p].q);
    c.feasible = feasible[p];
    c.q = sing[p].q;
    values.push_back(c);
  }
  rm.coregular = values;
  const roadmap_internal::Pinches pinches = roadmap_internal::FindPinches(values, kPinchWindow);
  std::vector<Slice> all;
  for (int j = 0; j < nu; ++j) {
    bool inside = false;
    for (size_t p = 0; p < pinches.values.size(); ++p)
      inside = inside || std::abs(sl[j].t - pinches.values[p].t) < pinches.eps[p] * 0.999;
    if (!inside) all.push_back(std::move(sl[j]));
  }
  // reaching pieces, by slice time and piece index
  std::vector<std::pair<double, std::vector<char>>> reaching;
  for (size_t p = 0; p < sing.size(); ++p) {
    if (!feasible[p]) continue;
    for (int k = 0; k < 2; ++k) {
      reaching.emplace_back(pairs[p].side[k].t, pairs[p].reach[k]);
      all.push_back(std::move(pairs[p].side[k]));
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const Slice& a, const Slice& b) { return a.t < b.t; });

  // 4. bisection wherever neighbouring slices do not pair one to one
  std::vector<std::vector<std::pair<int, int>>> lk(all.size() - 1);
  ParallelFor(static_cast<int>(lk.size()), threads, [&](int j, int w) { lk[j] = tracers[w].Links(all[j], all[j + 1]); });
  for (int pass = 0; pass < 64; ++pass) {
    std::vector<size_t> gaps;
    for (size_t j = 0; j + 1 < all.size(); ++j) {
      if (all[j + 1].t - all[j].t < 2.0 * opt.min_slice_gap || pinches.PairOf(all[j].t, all[j + 1].t) >= 0) continue;
      if (!OneToOne(lk[j], all[j].pieces.size(), all[j + 1].pieces.size())) gaps.push_back(j);
    }
    if (gaps.empty()) break;
    planned += static_cast<int>(gaps.size());
    std::vector<Slice> mid(gaps.size());
    std::vector<std::vector<std::pair<int, int>>> left(gaps.size()), right(gaps.size());
    ParallelFor(static_cast<int>(gaps.size()), threads, [&](int i, int w) {
      const size_t j = gaps[i];
      mid[i] = make(0.5 * (all[j].t + all[j + 1].t));
      tracers[w].ContinueOnto(all[j], &mid[i]);
      tracers[w].ContinueOnto(all[j + 1], &mid[i]);
      left[i] = tracers[w].Links(all[j], mid[i]);
      right[i] = tracers[w].Links(mid[i], all[j + 1]);
    });
    report(static_cast<int>(gaps.size()));
    std::vector<Slice> all2;
    std::vector<std::vector<std::pair<int, int>>> lk2;
    for (size_t j = 0, i = 0; j < all.size(); ++j) {
      all2.push_back(std::move(all[j]));
      if (j + 1 == all.size()) break;
      if (i < gaps.size() && gaps[i] == j) {
        all2.push_back(std::move(mid[i]));
        lk2.push_back(std::move(left[i]));
        lk2.push_back(std::move(right[i]));
        ++i;
      } else {
        lk2.push_back(std::move(lk[j]));
      }
    }
    all.swap(all2);
    lk.swap(lk2);
  }

  {
    std::vector<double> unresolved;
    for (size_t j = 0; j + 1 < all.size(); ++j)
      if (pinches.PairOf(all[j].t, all[j + 1].t) < 0 && !OneToOne(lk[j], all[j].pieces.size(), all[j + 1].pieces.size()))
        unresolved.push_back(all[j].t);
    for (size_t k = 0; k + 2 < unresolved.size(); ++k)
      if (unresolved[k + 2] - unresolved[k] < 20.0 * opt.min_slice_gap) rm.status = RoadmapStatus::kInconsistentSlices;
  }

  // 5. the graph: links, the singular points joining the regions that reach them, nodes and routes
  SliceGraph g;
  for (const Slice& s : all) {
    g.ts.push_back(s.t);
    std::vector<Interval> col;
    for (const auto& c : s.pieces) col.push_back(CoordinateRange(coord, c));
    g.cols.push_back(std::move(col));
  }
  g.Index();
  g.end_regions = true;
  // Across a singular pair only probes away from the singular configuration link: near it
  // Newton lands on the regions beyond it, which meet there, not by continuation.
  for (size_t j = 0; j + 1 < all.size(); ++j) {
    const int p = pinches.PairOf(all[j].t, all[j + 1].t);
    if (p >= 0) lk[j] = tracers[0].Links(all[j], all[j + 1], &sing[pinches.coregular_index[p]].q, kNearSingular);
  }
  for (size_t j = 0; j < lk.size(); ++j)
    for (const auto& [a, b] : lk[j]) g.Link(g.base[j] + a, g.base[j + 1] + b);
  auto reach_of = [&](double t) -> const std::vector<char>& {
    for (const auto& r : reaching)
      if (r.first == t) return r.second;
    std::abort();  // every pinch slice was recorded
  };
  for (size_t j = 0; j + 1 < all.size(); ++j) {
    const int p = pinches.PairOf(all[j].t, all[j + 1].t);
    if (p < 0) continue;
    const std::vector<char>&ra = reach_of(all[j].t), &rb = reach_of(all[j + 1].t);
    for (size_t a = 0; a < ra.size(); ++a)
      for (size_t b = 0; b < rb.size(); ++b) {
        if (!ra[a] || !rb[b]) continue;
        const int va = g.base[j] + static_cast<int>(a), vb = g.base[j + 1] + static_cast<int>(b);
        g.singular[va] = g.singular[vb] = 1;
        const bool linked = std::find(g.out[va].begin(), g.out[va].end(), vb) != g.out[va].end();
        if (!linked) g.through_singularity[{va, vb}] = pinches.coregular_index[p];
        g.Link(va, vb);
      }
  }
  roadmap_internal::AssembleRoadmap(g, task, &rm);
  if (slices_out) {
    slices_out->clear();
    for (Slice& s : all) slices_out->push_back({s.t, std::move(s.pieces)});
  }
  return rm;
}

}  // namespace pcc
