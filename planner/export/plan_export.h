// Plan export: the path resampled at the runtime tick, written as an LCM log (docs/plan_format.md).
#pragma once

#include <string>
#include <vector>

#include "local/instantaneous.h"

namespace pcc {

// Largest |q(1) - q(0)| (whole turns of the joint angles removed) of a path played for more
// than one turn: the step between turns, about 1e-3 rad/s over a 1 ms tick.
constexpr double kPeriodicGap = 1e-6;

// A run of consecutive samples whose task velocity the joint rate bounds do not admit.
struct ScaledRun {
  double tau_start = 0.0, tau_end = 0.0;  // plan time, s
  double t_start = 0.0, t_end = 0.0;      // task path time in [0, 1]
  double min_scale = 1.0;
  long samples = 0;
};

// The plan against the joint rate bounds of its execution (ExecutionSpec::angle_rate and
// compliance_rate): at every sample, the largest fraction of the task velocity that velocities
// inside those bounds (and the joint limits over one tick) realize at q, by SNS with task scaling.
// Below 1 the plan is not realizable at its speed: the runtime would scale its task there.
struct RateCheck {
  bool checked = false;
  long scaled_samples = 0;
  double min_scale = 1.0;  // the smallest fraction, at plan time tau_min_scale / task time t_min_scale
  double tau_min_scale = 0.0, t_min_scale = 0.0;
  double plan_rate_max = 0.0;  // largest |q_dot_i| / bound_i of the plan's own velocity
  std::vector<ScaledRun> runs;
};

struct PlanExportInfo {
  long sample_count = 0;
  long dt_us = 0;
  double duration_s = 0.0;      // of the whole plan: turns * execution.duration_s + ramp_s
  unsigned samples_crc32 = 0;
  double max_task_error = 0.0;  // over the resampled plan
  RateCheck rate;
};

// The exported joint path at path time t in [0, 1] (turn j adds j whole turns w, see WritePlan):
// `result` interpolated by cubic Hermite in (q, dq/dt), clamped to the limits, projected onto
// x(t) by Newton to task_tol. Throws InputError if the projection does not converge.
VectorXd PlanConfiguration(const Model& model, const TaskPath& task, VelocitySolver* solver,
                           const PathResult& result, double t, double task_tol);

// Resamples `result` (which must be completed) at execution.rate_hz along the time law of
// time_law.h (execution.turns passes of t = 0 -> 1, smooth start and stop over ramp_s): cubic
// Hermite interpolation in (q, dq/dt), then a Newton projection onto x(t) at every sample; the
// sample's dq/dt is the time derivative of that projected path (docs/plan_format.md). With finite
// joint rate bounds in `exec` every sample is checked against them (PlanExportInfo::rate).
PlanExportInfo WritePlan(const std::string& path, const Model& model, const TaskPath& task,
                         VelocitySolver* solver, const PathResult& result, const ExecutionSpec& exec,
                         double task_tol, int homotopy_class = -1);

}  // namespace pcc
