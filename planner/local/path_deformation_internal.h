// The steps of DeformPath (thesis sec. 3.6), one function each, for path_deformation.cc and its
// tests. Not part of the planner's interface.
#pragma once

#include <nlopt.hpp>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "local/path_deformation.h"

namespace pcc {
namespace deformation_internal {

// NLopt's objective for a deformation NLP (a cost with Evaluate(u, grad)): counts evaluations;
// where the cost is not finite it returns +inf with a zero gradient, so the step is cut back.
// Once `stop` (if set) returns true the NLP is ended (NLopt's forced stop).
template <class Cost>
struct NloptObjective {
  const Cost* cost;
  const std::function<bool()>* stop = nullptr;
  int evaluations = 0;
  static double Call(const std::vector<double>& x, std::vector<double>& grad, void* data) {
    auto* d = static_cast<NloptObjective*>(data);
    if (d->stop && *d->stop && (*d->stop)()) throw nlopt::forced_stop();
    ++d->evaluations;
    const VectorXd u = Eigen::Map<const VectorXd>(x.data(), static_cast<long>(x.size()));
    VectorXd g;
    const double G = d->cost->Evaluate(u, grad.empty() ? nullptr : &g);
    const bool finite = std::isfinite(G);
    for (size_t i = 0; i < grad.size(); ++i) grad[i] = finite ? g(static_cast<long>(i)) : 0.0;
    return finite ? G : HUGE_VAL;
  }
};

// o.optimize(x): how it stopped, as text. NLopt leaves its last point in x also when it throws.
std::string RunNlopt(nlopt::opt& o, std::vector<double>* x);

// Gauss-Legendre quadrature with p points on every interval between the knots: times and weights.
void GaussPoints(const std::vector<double>& knots, int p, std::vector<double>* t, std::vector<double>* w);

// Step 1, (3.12): the node times of one round.
struct NodeTimes {
  std::vector<double> t;    // increasing
  std::vector<int> pin_of;  // index into the pinned nodes, or -1
};

// k equally spaced times over [ta, tb] and the pinned nodes inside it (the bb-nodes); a pinned
// node replaces the equally spaced interior nodes closer than 0.35 spacings, and an end node at
// its own time.
NodeTimes DiscretizeTimes(double ta, double tb, int k, const std::vector<PinnedNode>& pinned);

// Step 2: the bounded self-motion of every node.
struct NodeSelfMotions {
  std::vector<SelfMotionPath> paths;  // parameter 0 at the node's configuration on `current`
  std::vector<char> fixed;            // the node cannot move (a pinned point self-motion)
};

// The self-motions through `current` at the node times, traced +-opt.window each way (the
// bound s) unless a limit or a singular point ends them first; fixed ends of a fixed boundary
// keep their configuration, a periodic end node copies the start node. A node where no
// self-motion can be traced moves by a fraction of its gaps in t (nodes->t changes). False, with
// `reason`, if a node has no self-motion.
bool TraceNodeSelfMotions(const Model& model, const VelocitySolver& solver, const TaskPath& task,
                          const DeformOptions& opt, const std::function<VectorXd(double)>& current,
                          NodeTimes* nodes, NodeSelfMotions* sm, std::string* reason);

// Steps 3-4, (3.13): the NLP over the node parameters u by bounded L-BFGS (NLopt).
struct NlpResult {
  VectorXd u;
  std::string reason;  // how NLopt stopped
  int evaluations = 0;
};

// Minimizes `cost` from u0 (inside its bounds) with at most max_evaluations evaluations, ended
// early once `stop` (if set) returns true.
NlpResult SolveNodeNlp(const NodeSplineCost& cost, const std::vector<double>& u0, double ftol_rel,
                       int max_evaluations, const std::function<bool()>* stop = nullptr);

// (3.14): the integral of |x(t) - f(q(u, t))|^2 over the spline's range, trapezoid rule on a mesh
// 20 times the node spacing.
double TaskErrorIntegral(const Model& model, const TaskPath& task, const CubicSpline& s);

// Largest excursion of the node spline beyond a joint limit, on the mesh of (3.14).
double LimitExcess(const Model& model, const CubicSpline& s);

// A variable node ended on its window bound +-s rather than on a limit or a singular point.
bool TouchesWindow(const NodeSplineCost& cost, const std::vector<SelfMotionPath>& sm, const VectorXd& u);

// What follows a round of steps 1-4.
enum class NextRound {
  kDone,         // locally optimal, or the work bound is reached
  kDoubleNodes,  // (3.14) above its threshold or the spline crosses a limit: 2k - 1 nodes
  kRetrace,      // a node on +-s: steps 1-4 again from the result
};
NextRound NextStep(int evaluations, double task_error, bool crosses_limit, bool touches_window, int k,
                   const DeformOptions& opt);

// The result: the node spline sampled `per` times per node interval, every sample projected
// onto x(t) with a velocity consistent with xdot(t), checked against the limits (3.1), and its
// cost. False, with `reason`, if a sample does not project, leaves a limit, or the cost is not
// finite.
bool SampleResult(const Model& model, const VelocitySolver& solver, const TaskPath& task, const CubicSpline& s,
                  int per, PathResult* path, std::string* reason);

}  // namespace deformation_internal
}  // namespace pcc
