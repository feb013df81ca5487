// Plan export: the path resampled at the runtime tick, written as an LCM log (docs/plan_format.md).
#pragma once

#include <string>

#include "instantaneous.h"

namespace pcc {

struct PlanExportInfo {
  long sample_count = 0;
  long dt_us = 0;
  unsigned samples_crc32 = 0;
  double max_task_error = 0.0;  // over the resampled plan
};

// Resamples `result` (which must be completed) at execution.rate_hz over execution.duration_s:
// cubic Hermite interpolation in (q, dq/dt), then a Newton projection onto x(t) at every sample.
PlanExportInfo WritePlan(const std::string& path, const Model& model, const TaskPath& task,
                         VelocitySolver* solver, const PathResult& result, const ExecutionSpec& exec,
                         double task_tol, int homotopy_class = -1);

}  // namespace pcc
