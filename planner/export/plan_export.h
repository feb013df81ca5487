// Plan export: the path as knots of a quintic Hermite interpolant in the path coordinate, with
// the time law in the header, written as an LCM log (docs/plan_format.md).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "local/instantaneous.h"
#include "model/spline.h"

namespace pcc {

// Largest |q(1) - q(0)| (whole turns of the joint angles removed) of a path played for more
// than one turn: the step between turns, about 1e-3 rad/s over a 1 ms tick.
constexpr double kPeriodicGap = 1e-6;

// What the knots must reproduce, everywhere on the path (checked at the plan's ticks): the
// interpolated joint path on the task (position, and compliance relative to its size), the
// interpolated task reference, and the joint path itself (its null-space part only shapes the
// cost; the runtime's correction holds the task).
struct KnotBudget {
  double position = 1e-9;     // |p(q_H(t)) - x_p(t)|, task position units (m, rad)
  double compliance = 1e-8;   // |c(q_H(t)) - x_c(t)| / |x_c(t)|
  double reference = 1e-10;    // |x_H(t) - x(t)|: position absolute, compliance relative
  double joint = 1e-4;         // |q_H(t) - q(t)|_inf, rad (normalized compliance for q_c)
  double min_step = 1.0 / 65536;  // the finest knot spacing in t before the budget is called unmet
};

// A run of consecutive ticks whose task velocity the joint rate bounds do not admit.
struct ScaledRun {
  double tau_start = 0.0, tau_end = 0.0;  // plan time, s
  double t_start = 0.0, t_end = 0.0;      // task path time in [0, 1]
  double min_scale = 1.0;
  long samples = 0;
};

// The plan against the joint rate bounds of its execution (ExecutionSpec::angle_rate and
// compliance_rate): at every checked tick, the largest fraction of the task velocity that
// velocities inside those bounds (and the joint limits over one tick) realize at q, by SNS with
// task scaling. Below 1 the plan is not realizable at its speed: the runtime would scale its
// task there.
struct RateCheck {
  bool checked = false;
  long scaled_samples = 0;
  double min_scale = 1.0;  // the smallest fraction, at plan time tau_min_scale / task time t_min_scale
  double tau_min_scale = 0.0, t_min_scale = 0.0;
  double plan_rate_max = 0.0;  // largest |q_dot_i| / bound_i of the plan's own velocity
  std::vector<ScaledRun> runs;
};

struct PlanExportOptions {
  KnotBudget budget;
  bool unroll = false;  // a periodic path played N turns: knots for every pass, not one
  bool periodic = false;  // the task's boundary is periodic: a path that closes is written as one pass
  bool sign = false;      // sign the plan with sign_seed (Ed25519, docs/security.md)
  std::array<uint8_t, 32> sign_seed{};
};

struct PlanExportInfo {
  long knot_count = 0;
  long bytes = 0;               // of the plan file
  long dt_us = 0;
  double duration_s = 0.0;      // of the whole plan: turns * execution.duration_s + ramp_s
  bool periodic = false;
  unsigned knots_crc32 = 0;
  std::string signer;           // signed plans: the signer's public key, hex
  long checked_ticks = 0;       // ticks the interpolant was checked at
  double max_task_error = 0.0;  // |f(q_H) - x| over those ticks (the interpolant on the task)
  double interp_position = 0.0, interp_compliance = 0.0, interp_reference = 0.0, interp_joint = 0.0;
  RateCheck rate;
};

// The planned path as the export sees it, at path time t in [0, 1]: a cubic spline through the
// positions of `result`'s samples (periodic when closing, so the path is C2 across the end of a
// pass; else natural), clamped to the limits and projected onto x(t) by Newton. C2, unlike a
// Hermite interpolant in (q, dq/dt) whose q'' steps at every sample where the slopes of a
// deformed path are consistent with its positions to only ~1e-5: those steps would make the
// knot interpolant's task error fall as h^2 instead of h^6.
class PlannedPath {
 public:
  PlannedPath(const Model& model, const TaskPath& task, VelocitySolver* solver, const PathResult& result,
              double task_tol, bool closed);
  // On the task to rounding; throws InputError if the projection does not converge.
  VectorXd Q(double t) const;
  // dq/dt at q = Q(t): the spline's slope q'_S on the task tangent, q' = q'_S + J#_W (x' - J q'_S)
  // (the linearization of the projection; J q' = x' wherever J has full rank). dt_task: the step
  // of the velocity bounds.
  VectorXd Slope(double t, const VectorXd& q, double dt_task) const;

 private:
  const Model& model_;
  const TaskPath& task_;
  VelocitySolver* solver_;
  double task_tol_;
  CubicSpline spline_;  // through the samples' q, values only
};

// Writes `result` (which must be completed) as knots: at adaptively chosen t, the projected
// path q (PlanConfiguration), its slope on the task tangent and a second derivative consistent
// with the task to second order, and x with its derivatives; segments are halved until the
// interpolant meets `budget` on a test grid, then it is checked, through the runtime's own plan
// store and player, at the ticks of the start ramp, one pass and the stop ramp (and there
// against the joint rate bounds of `exec`: PlanExportInfo::rate). A periodic path (it closes,
// and turns > 1 or options.periodic) is written as one pass played execution.turns times.
// Throws InputError (and writes nothing) if the path does not close for turns > 1 or the budget
// cannot be met.
PlanExportInfo WritePlan(const std::string& path, const Model& model, const TaskPath& task,
                         VelocitySolver* solver, const PathResult& result, const ExecutionSpec& exec,
                         double task_tol, int homotopy_class = -1,
                         const PlanExportOptions& options = PlanExportOptions());

}  // namespace pcc
