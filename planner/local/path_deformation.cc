#include "local/path_deformation.h"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <utility>

#include "local/path_deformation_internal.h"

namespace pcc {
namespace {

// Gauss-Legendre nodes and weights on [-1, 1].
void GaussLegendre(int p, std::vector<double>* x, std::vector<double>* w) {
  x->assign(p, 0.0);
  w->assign(p, 0.0);
  for (int i = 0; i < p; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (p + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= p; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = p * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    (*x)[i] = z;
    (*w)[i] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

VectorXd Winding(const Model& model, const VectorXd& q_start, const VectorXd& q_end) {
  VectorXd d = VectorXd::Zero(model.n());
  for (int i = 0; i < model.n_p(); ++i) d(i) = 2.0 * M_PI * std::round((q_end(i) - q_start(i)) / (2.0 * M_PI));
  return d;
}

}  // namespace

NodeSplineCost::NodeSplineCost(const Model& model, const VelocitySolver& solver, std::vector<double> t,
                               std::vector<SelfMotionPath> self_motions, Boundary boundary, VectorXd winding,
                               int quadrature_points, std::vector<char> fixed_nodes)
    : model_(model), solver_(solver), t_(std::move(t)), sm_(std::move(self_motions)), boundary_(boundary),
      winding_(std::move(winding)) {
  k_ = static_cast<int>(t_.size());
  if (static_cast<int>(sm_.size()) != k_ || k_ < 3) std::abort();
  for (int j = 0; j < k_; ++j) {
    const bool end = j == 0 || j == k_ - 1;
    if (boundary == Boundary::kFixedStart && end) continue;
    if (boundary == Boundary::kPeriodic && j == k_ - 1) continue;
    if (j < static_cast<int>(fixed_nodes.size()) && fixed_nodes[j]) continue;
    var_nodes_.push_back(j);
  }
  nu_ = static_cast<int>(var_nodes_.size());
  shape_ = CubicSpline(t_, MatrixXd::Zero(k_, model.n()),
                       boundary == Boundary::kPeriodic ? CubicSpline::End::kPeriodic : CubicSpline::End::kNatural);
  deformation_internal::GaussPoints(t_, quadrature_points, &gauss_t_, &gauss_w_);
  gauss_table_ = shape_.MakeTable(gauss_t_);
}

std::vector<VectorXd> NodeSplineCost::Nodes(const VectorXd& u) const {
  std::vector<VectorXd> Q(k_);
  for (int j = 0; j < k_; ++j) Q[j] = sm_[j].At(0.0);
  for (int v = 0; v < nu_; ++v) Q[NodeOfVariable(v)] = sm_[NodeOfVariable(v)].At(u(v));
  if (boundary_ == Boundary::kPeriodic) Q[k_ - 1] = Q[0] + winding_;
  return Q;
}

CubicSpline NodeSplineCost::Spline(const VectorXd& u) const {
  const std::vector<VectorXd> Q = Nodes(u);
  MatrixXd y(k_, model_.n());
  for (int j = 0; j < k_; ++j) y.row(j) = Q[j].transpose();
  return shape_.WithValues(y);
}

void NodeSplineCost::Bounds(VectorXd* lo, VectorXd* hi) const {
  lo->resize(nu_);
  hi->resize(nu_);
  for (int v = 0; v < nu_; ++v) {
    (*lo)(v) = sm_[NodeOfVariable(v)].psi_min();
    (*hi)(v) = sm_[NodeOfVariable(v)].psi_max();
  }
}

double NodeSplineObjective(const Model& model, const VelocitySolver& solver, const CubicSpline& shape,
                           const CubicSpline::Table& table, const std::vector<double>& weights, const MatrixXd& y,
                           MatrixXd* dG_dY) {
  const int n = model.n(), ng = static_cast<int>(weights.size());
  MatrixXd qg, qdg;  // q and dq/dt at every Gauss point, one row each
  shape.SampleWith(y, table, &qg, &qdg);
  const bool actuator = solver.criterion() == Criterion::kActuator;
  MatrixXd W;
  if (!actuator) solver.Weight(VectorXd::Zero(n), &W);  // constant weight
  // rows g of cg, dg: w_g dG_g/dq and w_g dG_g/dqd at Gauss point g; the spline's adjoint maps
  // them to dG/dQ_j
  MatrixXd cg, dg;
  if (dG_dY) cg = dg = MatrixXd::Zero(ng, n);
  double G = 0.0;
  VectorXd e(n), hv(n), q(n), qd(n);
  for (int g = 0; g < ng; ++g) {
    const double w = weights[g];
    q = qg.row(g).transpose();
    qd = qdg.row(g).transpose();
    if (actuator) {
      const MatrixXd Jphi = model.ActuatorJacobian(q);
      const VectorXd v = Jphi * qd;  // dphi/dt
      G += w * 0.5 * v.squaredNorm();
      if (!dG_dY) continue;
      dg.row(g) = w * (Jphi.transpose() * v).transpose();
      // c_l = v . d/dq_l (J_phi qd): the Hessian of h along qd and e_l (zero when h is linear)
      for (int l = 0; l < n && !model.kinematic_only(); ++l) {
        e.setZero();
        e(l) = 1.0;
        pcc_actuator_hessian_vec(&model.arm(), q.data(), qd.data(), e.data(), hv.data());
        cg(g, l) = w * v.dot(hv);
      }
    } else {
      const VectorXd Wqd = W * qd;
      G += w * 0.5 * qd.dot(Wqd);
      if (dG_dY) dg.row(g) = w * Wqd.transpose();
    }
  }
  if (dG_dY) shape.SampleAdjoint(table, cg, dg, dG_dY);
  return G;
}

double NodeSplineCost::Evaluate(const VectorXd& u, VectorXd* grad) const {
  const int n = model_.n();
  const std::vector<VectorXd> Q = Nodes(u);
  MatrixXd y(k_, n);
  for (int j = 0; j < k_; ++j) y.row(j) = Q[j].transpose();
  MatrixXd C;  // dG/dQ_j, row j
  const double G = NodeSplineObjective(model_, solver_, shape_, gauss_table_, gauss_w_, y, grad ? &C : nullptr);
  if (grad) {
    grad->resize(nu_);
    for (int v = 0; v < nu_; ++v) {
      const int j = NodeOfVariable(v);
      (*grad)(v) = C.row(j).dot(sm_[j].Tangent(u(v)));
    }
  }
  return G;
}

namespace deformation_internal {

void GaussPoints(const std::vector<double>& knots, int p, std::vector<double>* t, std::vector<double>* w) {
  std::vector<double> gx, gw;
  GaussLegendre(p, &gx, &gw);
  t->clear();
  w->clear();
  for (size_t i = 0; i + 1 < knots.size(); ++i) {
    const double h = knots[i + 1] - knots[i];
    for (size_t g = 0; g < gx.size(); ++g) {
      t->push_back(knots[i] + 0.5 * (gx[g] + 1.0) * h);
      w->push_back(0.5 * gw[g] * h);
    }
  }
}

namespace {

bool IsPinTime(const std::vector<PinnedNode>& pinned, double t) {
  for (const auto& p : pinned) {
    if (std::abs(p.t - t) <= 1e-12 * (1.0 + std::abs(t))) return true;
  }
  return false;
}

// Step 2 for one node that is neither pinned nor the periodic copy of the start: `current` at
// t_j clamped to the limits and projected onto x(t_j), its self-motion traced by (3.5) up to
// +-s; a node on a singular or stalling configuration moves a little along t, inside its gaps.
// A fixed end (fixed boundary) has no window: a point self-motion if nothing is traced.
bool TraceNode(const Model& model, const VelocitySolver& solver, const TaskPath& task, const DeformOptions& opt,
               const std::function<VectorXd(double)>& current, bool fixed_end, bool interior, double gap,
               double* t_j, SelfMotionPath* sm) {
  const double window = fixed_end ? 0.0 : opt.window;
  VectorXd q;
  for (double shift : {0.0, 0.3, -0.3, 0.45, -0.45}) {
    if (shift != 0.0 && !interior) break;
    const double tj = *t_j + shift * gap;
    q = current(tj).cwiseMax(model.q_min()).cwiseMin(model.q_max());
    MatrixXd W;
    solver.Weight(q, &W);
    if (!ProjectOntoTask(model, W, task.X(tj), opt.self_motion.tol, {}, &q)) continue;
    *sm = TraceSelfMotion(model, solver, task.X(tj), q, opt.self_motion, window, window);
    if (sm->psi.size() < 2 && !fixed_end) continue;
    *t_j = tj;
    if (fixed_end && sm->psi.size() < 2) *sm = PointSelfMotion(q);
    return true;
  }
  return false;
}

// Step 3: the start of the NLP, u = 0 (the nodes on the current path) except for pinned nodes,
// which keep their place from the previous round.
std::vector<double> StartParameters(const NodeSplineCost& cost, const std::vector<int>& pin_of,
                                    const std::vector<double>& pin_u) {
  VectorXd lo, hi;
  cost.Bounds(&lo, &hi);
  std::vector<double> x(cost.variables(), 0.0);
  for (int v = 0; v < cost.variables(); ++v) {
    const int p = pin_of[cost.NodeOfVariable(v)];
    x[v] = std::clamp(p >= 0 ? pin_u[p] : 0.0, lo(v), hi(v));
  }
  return x;
}

// The result: q projected onto x with the weight W. A path running along a limit keeps the
// joints on it; a joint that the projection pushes across its limit is held there too.
bool ProjectHoldingLimits(const Model& model, const MatrixXd& W, const VectorXd& x, VectorXd* q) {
  const int n = model.n();
  std::vector<int> held;
  for (int i = 0; i < n; ++i) {
    if ((*q)(i) <= model.q_min()(i) || (*q)(i) >= model.q_max()(i)) held.push_back(i);
  }
  *q = q->cwiseMax(model.q_min()).cwiseMin(model.q_max());
  const VectorXd q_free = *q;
  if (!ProjectOntoTask(model, W, x, 1e-12, held, q) && !(*q = q_free, ProjectOntoTask(model, W, x, 1e-12, {}, q))) {
    return false;
  }
  for (int pass = 0; pass < n; ++pass) {
    int out = -1;
    for (int i = 0; i < n && out < 0; ++i) {
      const double slack = 1e-9 * (1.0 + std::abs((*q)(i)));
      if ((*q)(i) < model.q_min()(i) - slack || (*q)(i) > model.q_max()(i) + slack) out = i;
    }
    if (out < 0) break;
    held.push_back(out);
    VectorXd qh = q->cwiseMax(model.q_min()).cwiseMin(model.q_max());
    if (!ProjectOntoTask(model, W, x, 1e-12, held, &qh)) break;
    *q = qh;
  }
  return true;
}

// The result: the spline's velocity made consistent with the task, qd + J^# (xdot - J qd).
void CorrectVelocity(const Model& model, const VelocitySolver& solver, const VectorXd& q, const VectorXd& xdot,
                     VectorXd* qd) {
  const MatrixXd J = model.Jacobian(q);
  const VectorXd res = xdot - J * *qd;
  MatrixXd W;
  pcc_mat_t Jc, Wc;
  ToCore(J, &Jc);
  solver.Weight(q, &W);
  ToCore(W, &Wc);
  pcc_wpinv_ws_t ws;
  pcc_rank_info_t info;
  VectorXd dqd(model.n());
  pcc_wpinv_solve(&Jc, &Wc, nullptr, res.data(), PCC_WPINV_RCOND, dqd.data(), &info, &ws);
  // at (or next to) a singular point the correction is ill-posed: keep the spline's slope
  if (info.cond < 1e6) *qd += dqd;
}

// The result: the sample of the node spline at tt, on the task.
bool ProjectSample(const Model& model, const VelocitySolver& solver, const TaskPath& task, const CubicSpline& s,
                   double tt, PathSample* out, std::string* reason) {
  VectorXd q = s.Value(tt);
  VectorXd qd = s.Derivative(tt);
  MatrixXd W;
  solver.Weight(q.cwiseMax(model.q_min()).cwiseMin(model.q_max()), &W);
  const VectorXd x = task.X(tt);
  if (!ProjectHoldingLimits(model, W, x, &q)) {
    *reason = "output sample at t = " + std::to_string(tt) + " does not project onto the task";
    return false;
  }
  CorrectVelocity(model, solver, q, task.XDot(tt), &qd);
  ModelWorkspace mws;
  *out = {tt, q, qd, model.JacobianCondition(q, &mws), model.TaskError(q, x).norm(), JointsAtLimits(model, q)};
  return true;
}

}  // namespace

NodeTimes DiscretizeTimes(double ta, double tb, int k, const std::vector<PinnedNode>& pinned) {
  const double h = (tb - ta) / (k - 1);
  std::vector<std::pair<double, int>> knots;
  for (int j = 0; j < k; ++j) {
    const double tj = j == k - 1 ? tb : ta + (tb - ta) * j / (k - 1);
    const bool end = j == 0 || j == k - 1;
    bool near_pin = end && IsPinTime(pinned, tj);
    for (const auto& p : pinned) near_pin = near_pin || (!end && std::abs(tj - p.t) < 0.35 * h);
    if (!near_pin) knots.emplace_back(tj, -1);
  }
  for (size_t p = 0; p < pinned.size(); ++p) {
    if (pinned[p].t >= ta && pinned[p].t <= tb) knots.emplace_back(pinned[p].t, static_cast<int>(p));
  }
  std::sort(knots.begin(), knots.end());
  NodeTimes nodes;
  for (const auto& kn : knots) {
    nodes.t.push_back(kn.first);
    nodes.pin_of.push_back(kn.second);
  }
  return nodes;
}

bool TraceNodeSelfMotions(const Model& model, const VelocitySolver& solver, const TaskPath& task,
                          const DeformOptions& opt, const std::function<VectorXd(double)>& current,
                          NodeTimes* nodes, NodeSelfMotions* sm, std::string* reason) {
  std::vector<double>& t = nodes->t;
  const int kk = static_cast<int>(t.size());
  sm->paths.assign(kk, SelfMotionPath());
  sm->fixed.assign(kk, 0);
  for (int j = 0; j < kk; ++j) {
    SelfMotionPath& path = sm->paths[j];
    if (opt.boundary == Boundary::kPeriodic && j == kk - 1) {
      path = sm->paths[0];  // unused: the end node is the start node shifted by the winding
      continue;
    }
    const int pin = nodes->pin_of[j];
    if (pin >= 0) {  // a prescribed self-motion, or a fixed configuration
      path = opt.pinned[pin].self_motion;
      if (path.psi.size() < 2) {
        *reason = "pinned node at t = " + std::to_string(t[j]) + " has no self-motion";
        return false;
      }
      sm->fixed[j] = path.psi_max() - path.psi_min() < 1e-8;
      continue;
    }
    const bool fixed_end = opt.boundary == Boundary::kFixedStart && (j == 0 || j == kk - 1);
    const bool interior = j > 0 && j < kk - 1;
    // the gaps to the neighbours as they stand, the previous node possibly moved already
    const double gap = interior ? std::min(t[j] - t[j - 1], t[j + 1] - t[j]) : 0.0;
    if (!TraceNode(model, solver, task, opt, current, fixed_end, interior, gap, &t[j], &path)) {
      *reason = "no self-motion could be traced near t = " + std::to_string(t[j]);
      return false;
    }
  }
  return true;
}

std::string RunNlopt(nlopt::opt& o, std::vector<double>* x) {
  double minf = 0.0;
  try {
    return "nlopt result " + std::to_string(static_cast<int>(o.optimize(*x, minf)));
  } catch (const nlopt::roundoff_limited&) {
    return "nlopt: roundoff limited";
  } catch (const std::exception& e) {
    return std::string("nlopt: ") + e.what();
  }
}

NlpResult SolveNodeNlp(const NodeSplineCost& cost, const std::vector<double>& u0, double ftol_rel,
                       int max_evaluations, const std::function<bool()>* stop) {
  VectorXd lo, hi;
  cost.Bounds(&lo, &hi);
  nlopt::opt o(nlopt::LD_LBFGS, cost.variables());
  o.set_lower_bounds(std::vector<double>(lo.data(), lo.data() + lo.size()));
  o.set_upper_bounds(std::vector<double>(hi.data(), hi.data() + hi.size()));
  NloptObjective<NodeSplineCost> data{&cost, stop};
  o.set_min_objective(NloptObjective<NodeSplineCost>::Call, &data);
  o.set_ftol_rel(ftol_rel);
  o.set_xtol_rel(1e-12);
  o.set_maxeval(max_evaluations);
  NlpResult r;
  std::vector<double> x = u0;
  r.reason = RunNlopt(o, &x);
  r.u = Eigen::Map<const VectorXd>(x.data(), static_cast<long>(x.size()));
  r.evaluations = data.evaluations;
  return r;
}

double TaskErrorIntegral(const Model& model, const TaskPath& task, const CubicSpline& s) {
  const int per = 20;
  double acc = 0.0, prev = 0.0;
  const std::vector<double>& t = s.t();
  bool first = true;
  double t_prev = 0.0;
  for (size_t i = 0; i + 1 < t.size(); ++i) {
    for (int j = (i == 0 ? 0 : 1); j <= per; ++j) {
      const double tt = t[i] + (t[i + 1] - t[i]) * j / per;
      const double e = model.TaskError(s.Value(tt), task.X(tt)).squaredNorm();
      if (!first) acc += 0.5 * (e + prev) * (tt - t_prev);
      first = false;
      prev = e;
      t_prev = tt;
    }
  }
  return acc;
}

double LimitExcess(const Model& model, const CubicSpline& s) {
  const int per = 20;
  double worst = 0.0;
  const std::vector<double>& t = s.t();
  for (size_t i = 0; i + 1 < t.size(); ++i) {
    for (int j = 0; j <= per; ++j) {
      const VectorXd q = s.Value(t[i] + (t[i + 1] - t[i]) * j / per);
      worst = std::max(worst, (model.q_min() - q).maxCoeff());
      worst = std::max(worst, (q - model.q_max()).maxCoeff());
    }
  }
  return worst;
}

bool TouchesWindow(const NodeSplineCost& cost, const std::vector<SelfMotionPath>& sm, const VectorXd& u) {
  VectorXd lo, hi;
  cost.Bounds(&lo, &hi);
  bool touches = false;
  for (int v = 0; v < cost.variables(); ++v) {
    const int j = cost.NodeOfVariable(v);
    const double span = 1e-7 * (1.0 + hi(v) - lo(v));
    if ((u(v) - lo(v) < span && sm[j].end_lo == SelfMotionEnd::kMaxLength) ||
        (hi(v) - u(v) < span && sm[j].end_hi == SelfMotionEnd::kMaxLength)) {
      touches = true;
    }
  }
  return touches;
}

NextRound NextStep(int evaluations, double task_error, bool crosses_limit, bool touches_window, int k,
                   const DeformOptions& opt) {
  if (evaluations >= opt.max_total_evaluations) return NextRound::kDone;
  if ((task_error > opt.task_error_tol || crosses_limit) && k < opt.max_nodes) return NextRound::kDoubleNodes;
  if (touches_window) return NextRound::kRetrace;
  return NextRound::kDone;
}

bool SampleResult(const Model& model, const VelocitySolver& solver, const TaskPath& task, const CubicSpline& s,
                  int per, PathResult* path, std::string* reason) {
  const std::vector<double>& t = s.t();
  for (int i = 0; i + 1 < static_cast<int>(t.size()); ++i) {
    for (int j = (i == 0 ? 0 : 1); j <= per; ++j) {
      PathSample sample;
      if (!ProjectSample(model, solver, task, s, t[i] + (t[i + 1] - t[i]) * j / per, &sample, reason)) return false;
      path->samples.push_back(std::move(sample));
    }
  }
  // the spline between nodes must respect the limits too (3.1)
  for (const auto& smp : path->samples) {
    for (int i = 0; i < model.n(); ++i) {
      const double slack = 1e-9 * (1.0 + std::abs(smp.q(i)));
      if (smp.q(i) < model.q_min()(i) - slack || smp.q(i) > model.q_max()(i) + slack) {
        std::ostringstream os;
        os << "deformed path leaves the limit of q[" << i << "] at t = " << smp.t << " (" << smp.q(i) << ")";
        *reason = os.str();
        return false;
      }
    }
  }
  path->status = PathStatus::kCompleted;
  path->t_end = 1.0;
  path->cost = ActuatorCost(model, path->samples);
  if (!std::isfinite(path->cost)) {
    *reason = "deformed path has a non-finite cost";
    return false;
  }
  for (const auto& smp : path->samples) path->max_task_error = std::max(path->max_task_error, smp.task_error);
  return true;
}

}  // namespace deformation_internal

// Steps 1-4 in rounds from the initial path, each round from the previous round's result: more
// nodes while (3.14) or the limits fail between nodes, re-traced self-motions while a node sits
// on +-s; then the result sampled densely.
DeformResult DeformPath(const Model& model, const VelocitySolver& solver, const TaskPath& task,
                        const std::vector<PathSample>& initial, const DeformOptions& opt) {
  using namespace deformation_internal;
  DeformResult r;
  int k = std::max(3, opt.nodes);
  // current path as a function of t: first the initial samples, then the optimized spline
  std::function<VectorXd(double)> current = [&](double t) { return InterpolatePath(initial, t); };
  CubicSpline best;
  const VectorXd winding = opt.boundary == Boundary::kPeriodic ? Winding(model, initial.front().q, initial.back().q)
                                                               : VectorXd(VectorXd::Zero(model.n()));
  std::vector<double> pin_u(opt.pinned.size(), 0.0);  // where each pinned node sits on its self-motion
  auto stopped = [&]() {
    if (!opt.stop || !opt.stop()) return false;
    r.stopped = true;
    r.reason = "stopped";
    return true;
  };
  for (int round = 0; round < opt.max_rounds; ++round) {
    if (stopped()) return r;
    r.rounds = round + 1;
    NodeTimes nodes = DiscretizeTimes(initial.front().t, initial.back().t, k, opt.pinned);  // step 1, (3.12)
    NodeSelfMotions sm;
    if (!TraceNodeSelfMotions(model, solver, task, opt, current, &nodes, &sm, &r.reason)) return r;  // step 2
    // step 3: the parameters u, per node or shared by the periodic ends; step 4: (3.13)
    const NodeSplineCost cost(model, solver, nodes.t, sm.paths, opt.boundary, winding, opt.quadrature_points,
                              sm.fixed);
    const int budget = std::max(1, std::min(opt.max_evaluations, opt.max_total_evaluations - r.evaluations));
    const NlpResult nlp = SolveNodeNlp(cost, StartParameters(cost, nodes.pin_of, pin_u), opt.ftol_rel, budget,
                                       &opt.stop);
    if (stopped()) return r;
    r.reason = nlp.reason;
    r.evaluations += nlp.evaluations;
    for (int v = 0; v < cost.variables(); ++v) {
      if (nodes.pin_of[cost.NodeOfVariable(v)] >= 0) pin_u[nodes.pin_of[cost.NodeOfVariable(v)]] = nlp.u(v);
    }
    best = cost.Spline(nlp.u);
    r.t = nodes.t;
    r.q_nodes = cost.Nodes(nlp.u);
    r.objective = cost.Evaluate(nlp.u, nullptr);
    r.task_error = TaskErrorIntegral(model, task, best);  // (3.14)
    r.touches_window = TouchesWindow(cost, sm.paths, nlp.u);
    current = [best](double tt) { return best.Value(tt); };
    const bool crosses_limit = LimitExcess(model, best) > 1e-10;
    const NextRound next = NextStep(r.evaluations, r.task_error, crosses_limit, r.touches_window, k, opt);
    if (next == NextRound::kDone) break;
    if (next == NextRound::kDoubleNodes) k = 2 * k - 1;
  }
  r.ok = SampleResult(model, solver, task, best, opt.samples_per_interval, &r.path, &r.reason);
  return r;
}

}  // namespace pcc
