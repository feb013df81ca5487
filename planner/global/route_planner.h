// The bb-algorithm over the routes of a roadmap (thesis sec. 3.3), apart from how the solution
// surface is represented: every route is a homotopy class; its sub-tasks between the singular
// points it crosses are optimized with free boundary conditions and their optimal costs summed
// into a lower bound of the class (steps 3-4); classes are deformed in the order of their lower
// bounds, the first locally optimal path gives an upper bound, and classes whose lower bound
// exceeds it are not deformed (step 5); the upper bound is the best cost so far, shared between
// the workers as soon as a deformation ends, and a deformation whose class's bound it falls below
// is stopped. The best deformed class is the result, certified when every class was deformed or
// culled so. A RouteSpace gives
// each route's corridor, seeds a stretch of it, tells whether a path stays in it and pins the
// singular points it crosses: the 3R chart (global/global_3r.h) and traced self-motions
// (global/global_traced.h).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "global/roadmap_3r.h"
#include "local/path_deformation.h"
#include "model/task_file.h"

namespace pcc {

// One station of a route's corridor: a slice of the roadmap with the route's region there, or the
// singular point of a coregular value the route crosses (coregular >= 0). The 3R chart gives the
// region as its feasible psi interval [lo, hi] (unwrapped so the corridor is continuous; lo = hi =
// psi* at a singular point), the traced construction as a piece of a traced slice.
struct RouteStation {
  double t = 0.0;
  double lo = 0.0, hi = 0.0;
  int coregular = -1;
  int slice = -1, piece = -1;  // traced construction
};

// A seed over stations [first, last] of a corridor; crossed singular points come back as pinned
// nodes on their self-motions.
struct CorridorSeed {
  std::vector<PathSample> samples;
  std::vector<PinnedNode> pinned;
  double grid_cost = 0.0;
};

class RouteSpace {
 public:
  virtual ~RouteSpace() = default;
  // The stations of a route (edge indices), from t = 0 to t = 1; false with the reason if none.
  virtual bool Corridor(const std::vector<int>& route, std::vector<RouteStation>* stations, std::string* why) const = 0;
  // Equal for stretches [first, last] of two corridors that are the same sub-task.
  virtual std::vector<double> SubTaskKey(const std::vector<RouteStation>& stations, int first, int last) const = 0;
  // A seed over stations [first, last]; `periodic`: the last station holds the state of the first.
  virtual bool Seed(const VelocitySolver& solver, const std::vector<RouteStation>& stations, int first, int last,
                    bool periodic, int cells, CorridorSeed* seed, std::string* why) const = 0;
  // Does `path` stay in the corridor's regions (stations [first, last] inside its time range)?
  // `t_out` gets the first station time where it is outside.
  virtual bool Inside(const std::vector<PathSample>& path, const std::vector<RouteStation>& stations, int first,
                      int last, double* t_out) const = 0;
  // The pinned node of coregular value k for a path through configuration q there.
  virtual bool Crossing(const VelocitySolver& solver, int k, const VectorXd& q, PinnedNode* pin) const = 0;
};

// Step 5 culling: a class can hold the optimum only if its lower bound does not exceed the upper
// bound (the best cost found); `rel_tol` absorbs the discretization error of the costs (not the
// gap between them). The one test of a bound against a cost, also for bound violations.
inline bool BoundAdmits(double lower_bound, double cost, double rel_tol) {
  return lower_bound <= cost * (1.0 + rel_tol);
}
std::vector<char> PromisingClasses(const std::vector<double>& lower_bounds, double upper_bound, double rel_tol);

struct RouteOptimum {
  int route = -1;
  std::vector<int> edges;     // the route
  double lower_bound = 0.0;   // sum of the sub-task optima (steps 3-4)
  double seed_cost = 0.0;
  double cost = 0.0;
  bool promising = true;      // lower bound not above the best cost
  bool culled = false;        // not deformed for that reason (or stopped by it)
  bool ok = false;
  std::string reason;
  PathResult path;
};

// Routes held at most when GlobalOptions::max_routes is 0 (every route is a class deformed or
// bounded; past this many the result is reported as not certified instead of exhausting memory).
constexpr size_t kMaxRoutesHeld = 200000;

struct GlobalOptions {
  size_t max_routes = 0;      // > 0: at most this many routes (the result is then not certified)
  int threads = 0;
  int seed_cells = 20;        // grid states per station for the seeds
  // relative slack of the culling test: sub-task and class costs are quadratures of splines on
  // different nodes and agree to about 1e-4, so a bound is only that sharp
  double bound_tol = 1e-3;
  bool cull = true;           // false: every class is deformed (the bounds are still computed)
  // a sub-task that does not deform is bounded by the sum of the optima of this many windows
  // of it (those that deform); 1: it bounds nothing
  int bound_windows = 8;
  // > 0: the best class's optimum is deformed once more on this many spline nodes (the finest a
  // deformation refines to is deform.max_nodes), so that its cost compares with paths refined
  // that far; kept only where it stays in the class and costs less
  int polish_nodes = 0;
  DeformOptions deform;
};

struct GlobalResult {
  std::vector<RouteOptimum> routes;  // deformed ones first (best first), then culled or failed ones
  bool polished = false;             // the best one's cost is that of GlobalOptions::polish_nodes nodes
  int sub_tasks = 0;                 // distinct sub-tasks optimized for the lower bounds
  double upper_bound = 0.0;          // cost of the first deformed class (in lower-bound order)
  int promising = 0;                 // classes whose lower bound is not above the best cost
  // every class was deformed to a local optimum or has a lower bound above the best cost, and no
  // deformed class cost less than its bound
  bool certified = false;
  int classes_deformed = 0, classes_culled_by_bound = 0;
  int classes_unresolved = 0;        // lower bound <= best cost, not deformed: no corridor, failed, or past max_routes
  int bound_violations = 0;          // classes deformed (in their corridor) below their lower bound
  double best_bound_gap = 0.0;       // best cost - least bound of a class not deformed (0: certified; the best cost if a bound was violated)
};

GlobalResult PlanOverRoutes(const Model& model, const TaskSpec& spec, const Roadmap& rm, const RouteSpace& space,
                            const GlobalOptions& opt,
                            const std::function<void(const std::string&, int, int)>& progress = nullptr);

}  // namespace pcc
