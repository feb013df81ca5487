// Global planning for 3R-VSA particle tasks over the roadmap: one seed path per route (homotopy
// class), built along the route's regions and through its singular points, deformed into a
// locally optimal path in that class; the best of all classes is the result.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "path_deformation.h"
#include "roadmap_3r.h"

namespace pcc {

struct RouteOptimum {
  int route = -1;
  std::vector<int> edges;      // the route
  double seed_cost = 0.0;
  double cost = 0.0;
  bool ok = false;
  std::string reason;
  PathResult path;
};

struct GlobalOptions {
  size_t max_routes = 2000;
  int threads = 0;
  int seed_samples_per_edge = 40;
  DeformOptions deform;
};

// Seed path of a route: (t, psi) along its edges' centrelines and singular points, mapped to
// configurations; samples cover [0, 1]. `pinned` gets the singular configurations it passes.
bool RouteSeed(const Surface3R& surface, const Roadmap& rm, const std::vector<int>& route,
               std::vector<PathSample>* samples, std::vector<std::pair<double, VectorXd>>* pinned,
               std::string* why);

std::vector<RouteOptimum> PlanGlobal3R(const Model& model, const TaskSpec& spec, const Roadmap& rm,
                                       const GlobalOptions& opt,
                                       const std::function<void(int, int)>& progress = nullptr);

}  // namespace pcc
