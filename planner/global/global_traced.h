// Global planning for any arm with one degree of redundancy over the roadmap from traced
// self-motions (global/traced_roadmap.h): the bb-algorithm of global/route_planner.h with
// corridors of traced pieces, seeds over samples of the pieces and crossed singular points pinned
// to their compliance families.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "global/route_planner.h"
#include "global/traced_roadmap.h"

namespace pcc {

// The routes of `rm` (built by BuildTracedRoadmap, which gave `slices`) as homotopy classes.
GlobalResult PlanGlobalTraced(const Model& model, const TaskSpec& spec, const Roadmap& rm,
                              const std::vector<TracedSlice>& slices, const GlobalOptions& opt,
                              const std::function<void(const std::string&, int, int)>& progress = nullptr);

// The index into `routes` of the class whose corridor holds `path` (a path from t = 0 to 1), or -1.
int TracedClassOf(const Model& model, const TaskSpec& spec, const Roadmap& rm, const std::vector<TracedSlice>& slices,
                  const std::vector<std::vector<int>>& routes, const std::vector<PathSample>& path);

}  // namespace pcc
