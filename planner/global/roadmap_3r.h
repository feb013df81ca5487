// Bifurcation-branch roadmap of a 3R-VSA arm on a particle-planar task (thesis ch. 4), built on
// the RIKC solution surface: for every t the self-motion is parameterized by the end-effector
// orientation psi (4-bar kinematics, sec. 4.2.2) with the unique compliance; twist alignments
// (4.3) cut it into open manifolds, the compliance limits into feasible intervals.
//
// Two constructions of the joint-limit nodes (bifurcations and premature terminations):
//  - sweep (default): a sweep over t of the feasible psi-intervals (boundaries found by
//    bisection); intervals of neighbouring slices that overlap are one region, and a region that
//    splits, merges, starts or ends is a roadmap node;
//  - boundary edges (sec. 4.4-4.5): the boundary-edge planner traced from the boundary
//    configurations of the feasible self-motion paths of the task start (S, forward), the task
//    end (T, backward) and the coregular values (C, both ways), its ends classified by the cases of
//    sec. 4.4.1 and located by root finding; the regions between consecutive node times are
//    matched by their order around the self-motion circle (identification numbers, sec. 4.5.2).
// Crossings between open manifolds exist only at coregular values: the roots in t of the 2R
// realization condition (4.8) of each twist-alignment case, kept where the compliance self-motion
// (4.9)-(4.13) is feasible. There the regions that reach the singular point (t_c, psi*) are
// joined, giving the four-branch bifurcations of Fig. 4.5. Every route through the resulting
// graph is one homotopy class (open self-motion manifolds: one class per edge).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "local/boundary_edge.h"
#include "model/model.h"
#include "model/task_path.h"

namespace pcc {

struct CoregularValue {
  double t = 0.0;
  double psi = 0.0;       // orientation of the singular configuration
  std::string alignment;  // a+ (t2 || t3, q_p3 = 0), a- (q_p3 = pi), b+ / b- (t1 || t3)
  double q_cc = 0.0;      // combined compliance of the aligned joints (4.7)
  double q_ck = 0.0;      // compliance of the independent joint
  double alpha = 0.0;     // t_j = alpha t_i (4.3)
  double psi_c_min = 0.0, psi_c_max = 0.0;  // feasible compliance self-motion (4.13)
  bool feasible = false;
  VectorXd q;  // traced construction: the singular configuration found (psi is its coordinate)
};

// Which construction made the joint-limit nodes.
enum class NodeSource {
  kSweep,          // splits, merges, births and deaths of the regions of a sweep over t
  kBoundaryEdges,  // ends of the boundary-edge planner started from S, T and C (sec. 4.4.2)
  kTraced,         // sweep over slices of traced self-motions, no chart (global/traced_roadmap.h)
};
const char* NodeSourceName(NodeSource s);

struct RoadmapOptions {
  NodeSource node_source = NodeSource::kSweep;
  double edge_dt = 2e-4;     // boundary edges: step of the edge planner in t
  bool elbow_up = true;
  int columns = 1600;        // uniform slices in t (more are added near coregular values)
  int psi_cells = 5760;      // psi grid of each slice before bisection
  double pinch_window = 3e-4;
  double min_slice_gap = 1e-6;  // slices are bisected in t down to this gap where regions change
  int threads = 0;
};

// What happens to the feasible regions of the solution surface at a roadmap node (ch. 4).
enum class NodeKind {
  kStart,        // t = 0
  kEnd,          // t = 1
  kSplit,        // one region becomes two (bifurcation)
  kMerge,        // two regions become one (bifurcation)
  kBirth,        // a region starts inside the task (premature termination, backward)
  kDeath,        // a region ends inside the task (premature termination, forward)
  kSingularity,  // a coregular value (sec. 4.3)
};
// "start", "end", "split", "merge", "birth", "death", "singularity": the summary's names.
const char* NodeKindName(NodeKind k);

struct RoadmapNode {
  double t = 0.0;
  double psi_lo = 0.0, psi_hi = 0.0;  // the feasible interval at this node
  NodeKind kind = NodeKind::kStart;
  // start and end nodes of the traced construction: the index of the region in its end slice
  // (the same region at t = 0 and t = 1 of a closed task has the same index); -1: compare psi
  int region = -1;
};

// Numerical outcome of a construction; the roadmap is complete only with kOk.
enum class RoadmapStatus {
  kOk,
  // boundary edges: two slices between consecutive node times hold different numbers of feasible
  // intervals: a region starts, ends, splits or merges where no traced edge ended
  kMissedNode,
  // boundary edges: the slices just before and after a node do not show the split, merge, start
  // or end the edge planner's termination case implies
  kKindMismatch,
  // traced construction: at the smallest slice gap the pieces of neighbouring slices pair one way
  // and back again (three or more unresolved pairs within 20 gaps): a region is traced
  // inconsistently there, and the node and route counts are not to be trusted
  kInconsistentSlices,
};
const char* RoadmapStatusName(RoadmapStatus s);

// Outcome of the root finding that locates a joint-limit node.
enum class NodeRefinement {
  kRefined,        // tangent point or corner located to 1e-10 in t
  kNoConvergence,  // Newton did not converge ahead of the planner's end: the planner's end kept
};
const char* NodeRefinementName(NodeRefinement r);

// One path of the boundary-edge planner (sec. 4.4.1).
struct BoundaryEdgeTrace {
  char start_set = 'S';  // S (t = 0), T (t = 1), C (coregular value), N (branch of a node found before)
  double t0 = 0.0, psi0 = 0.0;
  int joint = -1;      // index into q of the locked joint
  bool upper = false;  // locked on its upper limit
  int direction = 1;   // +1 forward, -1 backward in t
  BoundaryEnd end = BoundaryEnd::kTaskEnd;
  double t_end = 0.0, psi_end = 0.0;
  int second = -1;     // kSecondLimit: the other saturated joint
  int coregular = -1;  // ended at the singular point of this coregular value (sec. 4.3 node)
  int node = -1;       // index into Roadmap::limit_nodes of the node it ended at
};

// A unique joint-limit node of the boundary-edge construction.
struct JointLimitNode {
  double t = 0.0, psi = 0.0;  // tangent point or corner
  double t_planner = 0.0;     // where the first edge planner ending here stopped
  NodeKind kind = NodeKind::kSplit;  // split, merge (bifurcation); birth, death (premature termination), tested at the node
  int joint = -1, second = -1;  // the saturated joint(s)
  NodeRefinement refinement = NodeRefinement::kRefined;
  int traces = 0;  // edge planner paths ending here
  // of those, the ones whose own termination case (sec. 4.4.1, tested at the planner's last
  // configuration) differs from the kind tested at the located node
  int planner_other_case = 0;
};

struct RoadmapEdge {
  int from = 0, to = 0;
  std::vector<std::pair<double, double>> centreline;  // (t, psi) along the region
  int coregular = -1;  // index into Roadmap::coregular when the edge passes its singular point
  // the slice-graph vertices along it, its end nodes' included (traced construction: vertex v is
  // piece v - base[j] of slice j, base[j] the pieces of the slices before j)
  std::vector<int> vertices;
};

struct Roadmap {
  NodeSource node_source = NodeSource::kSweep;
  RoadmapStatus status = RoadmapStatus::kOk;
  std::vector<CoregularValue> coregular;
  std::vector<RoadmapNode> nodes;
  std::vector<RoadmapEdge> edges;
  std::vector<int> start_nodes, end_nodes;
  uint64_t routes = 0;         // start -> end
  uint64_t cyclic_routes = 0;  // start and end in the same self-motion interval (periodic tasks)
  bool periodic_task = false;
  int slices = 0;
  // boundary-edge construction: the traced edges and the unique nodes they found
  std::vector<BoundaryEdgeTrace> boundary_edges;
  std::vector<JointLimitNode> limit_nodes;
  // the slices themselves, for plots: t and its feasible intervals
  std::vector<std::pair<double, std::vector<std::pair<double, double>>>> surface;

  std::string Dot(const std::string& name) const;
  // Are start node `s` and end node `e` the same region of a closed task (a cyclic route)?
  bool SameRegion(int s, int e) const;
  // Routes of a closed task (x(0) = x(1)) with the period cut at t_cut in (0, 1) instead of at
  // t = 0 (sec. 4.3 lets a periodic task start anywhere): the regions at t_cut are the edges
  // across it; a route runs from one of them forward to t = 1, on through the region of t = 0
  // it continues as (the end and start nodes whose intervals overlap) and up to an edge across
  // t_cut again; cyclic where it comes back to the edge it left. The cyclic count does not depend
  // on the cut, the total may. False if a node lies within 1e-9 of t_cut or the task is open.
  bool RoutesCutAt(double t_cut, uint64_t* routes_cut, uint64_t* cyclic_cut) const;
  // Every route as a list of edge indices (cyclic ones only if `cyclic`), at most `limit` (0: all).
  std::vector<std::vector<int>> Routes(bool cyclic, size_t limit) const;
};

// Feasibility of (t, psi) on the surface, and the configuration there.
class Surface3R {
 public:
  Surface3R(const Model& model, const TaskPath& task, bool elbow_up);
  bool Feasible(double t, double psi) const;  // Margin(t, psi) >= 0
  // Smallest distance of the configuration at (t, psi) to a limit: log(q_ci / q_ci,min) and
  // log(q_ci,max / q_ci) of each compliance, rad for finite joint-angle limits; negative outside,
  // -inf where unreachable, aligned or a compliance is not positive.
  double Margin(double t, double psi) const;
  // q at (t, psi); false where unreachable or aligned.
  bool Configuration(double t, double psi, VectorXd* q) const;
  const Model& model() const { return model_; }
  const TaskPath& task() const { return task_; }
  bool elbow_up() const { return elbow_up_; }

 private:
  bool Compliance(const VectorXd& x, double psi, double* qc, double* p) const;
  const Model& model_;
  const TaskPath& task_;
  bool elbow_up_;
};

// Roots of (4.8) over t in [0, 1] for the four alignment cases, with their feasibility.
std::vector<CoregularValue> FindCoregularValues(const Surface3R& surface);

// The roadmap by the construction opt.node_source.
Roadmap BuildRoadmap3R(const Model& model, const TaskPath& task, const RoadmapOptions& opt,
                       const std::function<void(int, int)>& progress = nullptr);

// The boundary-edge construction (roadmap_edges_3r.cc).
Roadmap BuildBoundaryEdgeRoadmap3R(const Model& model, const TaskPath& task, const RoadmapOptions& opt,
                                   const std::function<void(int, int)>& progress = nullptr);

}  // namespace pcc
