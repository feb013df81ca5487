// Path deformation (thesis sec. 3.6): a joint path is discretized into nodes, every node may only
// move along its own self-motion (so the task holds at the nodes by construction), and the node
// positions u_i on those self-motions are optimized with NLopt, bounded and gradient based:
//   min G(q(u, t)) = integral of 1/2 qdot^T W(q) qdot dt   s.t.  u_min <= u <= u_max   (3.13)
// with q(u, t) the cubic spline through the nodes. Free, fixed and periodic boundary conditions;
// nodes are added while the task error (3.14) between nodes is above its threshold, and the
// self-motions are traced again around the result while a bound of +-s is touched.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "local/instantaneous.h"
#include "local/self_motion.h"
#include "model/spline.h"
#include "model/task_file.h"

namespace pcc {

struct PinnedNode {
  double t = 0.0;
  SelfMotionPath self_motion;  // parameter 0 is the initial position of the node
};

struct DeformOptions {
  Boundary boundary = Boundary::kFree;
  int nodes = 33;                 // initial number of nodes (including both ends)
  int max_nodes = 129;
  double window = 0.6;            // s: self-motion arc length traced each way from a node
  double task_error_tol = 1e-9;   // threshold on (3.14)
  int max_rounds = 8;             // re-trace / refine rounds
  int max_evaluations = 3000;     // per NLP solve
  int max_total_evaluations = 8000;  // over all rounds: a deterministic work bound
  double ftol_rel = 1e-13;
  int quadrature_points = 5;      // Gauss-Legendre points per spline interval
  int samples_per_interval = 16;  // output density
  SelfMotionOptions self_motion;
  // nodes with a prescribed self-motion at a given time, e.g. the coregular self-motion (4.11)-
  // (4.13) of a singular point the homotopy class crosses: the node may move only along it (a
  // point self-motion fixes it). A pin at an end of the time range replaces that end node.
  std::vector<PinnedNode> pinned;
  // Obstacles the links keep their clearance from (DeformPathNullSpace and the seeds of
  // RunMultistart; DeformPath does not use it). Not owned; null: free space.
  const Environment* environment = nullptr;
  // Asked before every round and NLP evaluation: true ends the deformation at once (not ok,
  // `stopped`), e.g. when a better path elsewhere has made this one pointless.
  std::function<bool()> stop;
};

struct DeformResult {
  bool ok = false;
  std::string reason;             // why not ok, or how the last NLP stopped
  std::vector<double> t;          // node times
  std::vector<VectorXd> q_nodes;  // optimized node configurations
  double objective = 0.0;         // G of the node spline (quadrature)
  double task_error = 0.0;        // (3.14) of the node spline
  bool touches_window = false;    // a node ended on +-s (not on a limit)
  bool stopped = false;           // ended by DeformOptions::stop
  int rounds = 0;
  int evaluations = 0;
  PathResult path;                // dense samples projected onto the task; cost by trapezoid
};

// Deforms `initial` into a locally optimal path over the time range it covers (the whole task
// [0, 1], or a sub-task). For periodic boundary conditions the end node is the start node
// shifted by the whole windings of the initial path's joint angles.
DeformResult DeformPath(const Model& model, const VelocitySolver& solver, const TaskPath& task,
                        const std::vector<PathSample>& initial, const DeformOptions& opt);

// (3.13) of the spline `shape` with knot values y (one row per knot), by the quadrature `table`
// (the spline's local form at the quadrature points) with `weights`; with the criterion's W:
// 1/2 |dphi/dt|^2 for the actuator criterion, 1/2 qd^T W qd otherwise. If dG_dY is not null,
// dG/dy (one row per knot) by the spline's adjoint.
double NodeSplineObjective(const Model& model, const VelocitySolver& solver, const CubicSpline& shape,
                           const CubicSpline::Table& table, const std::vector<double>& weights, const MatrixXd& y,
                           MatrixXd* dG_dY);

// The NLP of one round, exposed for gradient tests: nodes on fixed self-motion paths.
class NodeSplineCost {
 public:
  NodeSplineCost(const Model& model, const VelocitySolver& solver, std::vector<double> t,
                 std::vector<SelfMotionPath> self_motions, Boundary boundary, VectorXd winding,
                 int quadrature_points, std::vector<char> fixed_nodes = {});
  int variables() const { return nu_; }
  int NodeOfVariable(int v) const { return var_nodes_[v]; }
  // Node configurations for parameters u.
  std::vector<VectorXd> Nodes(const VectorXd& u) const;
  CubicSpline Spline(const VectorXd& u) const;
  // G(u) and, if grad is not null, dG/du.
  double Evaluate(const VectorXd& u, VectorXd* grad) const;
  void Bounds(VectorXd* lo, VectorXd* hi) const;

 private:
  const Model& model_;
  const VelocitySolver& solver_;
  std::vector<double> t_;
  std::vector<SelfMotionPath> sm_;
  Boundary boundary_;
  VectorXd winding_;
  int k_, nu_;
  std::vector<int> var_nodes_;
  std::vector<double> gauss_t_, gauss_w_;
  CubicSpline shape_;                  // knots and end conditions, factorized once
  CubicSpline::Table gauss_table_;     // the spline's local form at the Gauss points
};

}  // namespace pcc
