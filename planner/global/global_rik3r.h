// The bifurcation-branch algorithm (thesis sec. 3.3) for a kinematic-only 3R arm on a particle
// task with closed self-motion manifolds (sec. 3.4):
//  1. roadmap: the task is cut at its coregular crossings into sub-tasks R^S, R^C_w, R^T
//     (BuildRikRoadmap3R); each sub-task gets a chart (RikChart3R) in which its homotopy classes
//     are (entry branch, net crossings h of the singularity connection paths);
//  2. for every sub-task class, seed paths between sampled points of its entry and exit lobes;
//  3. each seed deformed with free boundary conditions on the sub-task (its ends kept a margin
//     away from the coregular values, which keeps every sub-task optimum a lower bound for the
//     part of a complete path over the shortened sub-task); the best is the sub-task optimum;
//  4. complete classes are sequences of compatible sub-task classes; the lower bound of one is
//     the sum of its sub-task optima, tightened by the optima of adjacent pairs of sub-task
//     classes (each pair deformed over both sub-tasks, free at its outer ends): what joining two
//     sub-tasks at their coregular value costs is added for a set of crossings no two of which
//     share a sub-task (the parts of a path over disjoint windows are admissible there, and the
//     cost is an integral over time); its seed keeps the optima of every other sub-task and joins
//     them by chart lines through the lobes they share;
//  5. the class with the cheapest joined seed (dynamic programming) is deformed first and gives
//     the upper bound; the classes whose lower bound is not above it are deformed in the order
//     of their bounds on all cores, the best cost shared as soon as a deformation ends: a class
//     whose bound exceeds it is culled before it starts or stopped where it is. The result is
//     certified when every class was deformed or culled so.
// Deformed paths are checked for the class they actually lie in.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "global/roadmap_rik3r.h"
#include "local/path_deformation.h"

namespace pcc {

struct RikGlobalOptions {
  double end_margin = 0.0;   // sub-tasks end this far from the coregular values (0: on them)
  int max_deformed = 0;      // > 0: complete classes deformed at most (opt-out: not certified then)
  int max_candidates = 1000000;  // classes below the first upper bound kept for step 5
  double bound_tol = 1e-6;   // a class is culled when its lower bound exceeds the upper bound by more (relative)
  bool pair_bounds = true;   // tighten the bounds by the optima of adjacent sub-task pairs
  // a pair optimum enters the bound as (1 - pair_slack) of its cost: the pair and the sub-task
  // optima are quadratures over different nodes, and a bound must not exceed what it bounds
  double pair_slack = 1e-4;
  bool cull = true;          // false: every class is deformed (small tasks, to check the culling)
  int threads = 0;           // 0: all cores
  DeformOptions sub_deform;  // step 3 (boundary forced free)
  DeformOptions deform;      // step 5 (the task's boundary condition; free for these tasks)
};

// One homotopy class of one sub-task: the branch it enters (S: the branch it leaves) and h.
struct RikSubClass {
  int subtask = 0;
  int sigma = 1;   // +1: branch of elbow up (q_p2 < 0), -1: elbow down
  int h = 0;
  int seeds = 0, converged = 0;
  bool found = false;
  double cost = 0.0;  // sub-task homotopy optimum (over the shortened sub-task)
  PathResult path;    // in the task's time
};

// Two adjacent sub-task classes (indices into RikGlobalResult::subclasses) deformed together.
struct RikPairClass {
  int first = -1, second = -1;
  int seeds = 0;
  bool found = false;
  double cost = 0.0;  // over both (shortened) sub-tasks
};

struct RikClassPath {
  std::vector<int> h;  // per sub-task (S, T: 0)
  int sigma0 = 1;      // branch the first sub-task leaves by
  std::string label;   // e.g. "a|+1|0|-2|...|."
  double lower_bound = 0.0;
  bool ok = false;
  bool stopped = false;  // the best cost fell below the lower bound while it was deformed
  std::string reason;
  double seed_cost = 0.0, cost = 0.0;
  std::string found_label;  // class of the deformed path (differs if it left its class)
  int nodes = 0, rounds = 0, evaluations = 0;  // of the deformation
  double wall_time_s = 0.0;
  PathResult path;
};

struct RikGlobalResult {
  RikRoadmap roadmap;
  std::vector<RikSubClass> subclasses;
  std::vector<RikPairClass> pairs;
  uint64_t homotopy_classes = 0;   // by enumeration of compatible sub-task classes
  uint64_t promising_classes = 0;  // lower bound <= best cost found
  uint64_t bound_candidates = 0;   // lower bound <= the first upper bound
  // every class was deformed to a local optimum or has a lower bound above the best cost, and no
  // deformed class cost less than its bound
  bool certified = false;
  uint64_t classes_deformed = 0;   // to a local optimum
  uint64_t classes_failed = 0;     // deformations that failed
  uint64_t classes_stopped = 0;    // stopped by the bound while deformed (culled)
  uint64_t classes_culled_by_bound = 0;  // lower bound above the best cost, not deformed to an optimum
  uint64_t classes_unresolved = 0;       // lower bound <= best cost, not deformed (limit) or failed
  uint64_t bound_violations = 0;   // classes deformed in their own class below their bound
  // best cost - least bound of a class not deformed (0: certified; the best cost itself when a
  // bound was violated, since then no bound is trusted)
  double best_bound_gap = 0.0;
  double subtask_wall_s = 0.0, pair_wall_s = 0.0, class_wall_s = 0.0;
  std::vector<RikClassPath> deformed;  // every class deformed (not stopped), in order of lower bound
  int best = -1;                       // index into deformed
};

// Homotopy class of a path over sub-task k (chart coordinates at the sub-task's own ends, which
// are coregular values unless they are the task's ends). False if the path winds a full cycle.
bool RikPathClass(const Model& model, const TaskPath& task, const RikRoadmap& rm, int k,
                  const std::vector<PathSample>& samples, int* sigma, int* h);

// Class of a complete path, as in RikClassPath::label.
std::string RikClassLabel(const Model& model, const TaskPath& task, const RikRoadmap& rm,
                          const std::vector<PathSample>& samples);

// Number of complete homotopy classes: sequences of sub-task classes whose branches agree at
// every coregular value (the count (3.4) gives in closed form).
uint64_t RikClassCount(const Model& model, const TaskPath& task, const RikRoadmap& rm);

RikGlobalResult PlanGlobalRik3R(const Model& model, const TaskSpec& spec, const RikGlobalOptions& opt,
                                const std::function<void(const std::string&, int, int)>& progress = nullptr);

}  // namespace pcc
