// Bifurcation-branch roadmap (thesis ch. 4) of any arm with one degree of redundancy, built from
// traced self-motions instead of a chart: each slice t holds the admissible pieces of the
// self-motion manifold (global/slice_components.h). The pieces of t = 0 and t = 1 come from a
// random search; every other slice gets the pieces of its neighbours continued onto it (samples
// projected onto x(t) and traced again), sweeping forward from t = 0 and backward from t = 1 so
// that a region that starts inside the task is found from its end, plus a random search every
// few slices for regions that neither reach. Pieces of neighbouring slices are one region where a
// projected sample of one lies on the other. Slices whose pieces do not pair one to one are
// bisected in t, which locates splits, merges, starts and ends (the joint-limit nodes).
//
// Coregular values (sec. 4.3): where the total Jacobian loses rank on the task. From every local
// minimum of the smallest singular value of J along a piece of a uniform slice, Newton on
// f(q) = x(t), J(q)^T u = 0, |u| = 1 (unknowns q, t, u) locates one, kept if it lies within one
// slice spacing of that slice. It is feasible where its joint angles hold an admissible
// compliance (the coregular self-motion) and pieces on both sides reach it; there a pair of
// slices t_c -+ eps straddles it and the regions that reach it are joined, as in the chart
// construction.
//
// With the 3R chart (global/roadmap_3r.h) both constructions give the same nodes, edges and
// routes on 3R-VSA particle tasks (tested); this one also works for arms without a chart.
#pragma once

#include <functional>
#include <vector>

#include "global/roadmap_3r.h"
#include "global/slice_components.h"
#include "model/task_file.h"

namespace pcc {

struct TracedRoadmapOptions {
  int columns = 401;            // uniform slices in t
  double min_slice_gap = 1e-7;  // slices are bisected down to this gap where regions change
  SliceSearchOptions search;    // the random search of t = 0 and t = 1
  int reseed_every = 50;        // a random search in every k-th uniform slice too (0: none)
  int reseed_seeds = 100;
  int probes = 16;              // samples of a piece continued onto a neighbouring slice
  // The node and plot coordinate of a configuration: a self-motion coordinate (the end-effector
  // orientation of a position task, the first joint angle otherwise); pieces get its range.
  std::function<double(const VectorXd&)> coordinate;
  // pieces through configurations it rejects are left out (e.g. the other elbow of a 3R arm)
  std::function<bool(const VectorXd&)> keep;
  int threads = 0;
};

// One traced slice: its time and pieces.
struct TracedSlice {
  double t = 0.0;
  std::vector<SelfMotionComponent> pieces;
};

// A singular configuration on the admissible set: f(q) = x(t), rank J(q) < m, q in the limits.
struct SingularPoint {
  double t = 0.0;
  VectorXd q;
  double sigma_before = 0.0;  // smallest singular value of J where Newton started
  int iterations = 0;
};

// Newton on f(q) = x(t), J(q)^T u = 0, |u| = 1 (unknowns q, t, u; minimum-norm steps, since the
// roots form a curve where compliances trade) from (t0, q0). False if it does not converge
// within 40 iterations or the root lies outside [t_lo, t_hi].
bool LocateSingularPoint(const Model& model, const TaskPath& task, double t0, const VectorXd& q0, double t_lo,
                         double t_hi, SingularPoint* sp);

// The admissible configurations with the joint angles of q on x, a singular configuration's
// coregular self-motion: the compliance rows are linear in the compliances, their solutions are
// q0 + z dir (dir spans the null space of the compliance block) and the limits bound z to
// [z_lo, z_hi]; dir is empty where the compliances are unique (or, with a null space of two or
// more dimensions, q0 is one admissible point of it). False if none is admissible.
struct ComplianceFamily {
  VectorXd q0, dir;
  double z_lo = 0.0, z_hi = 0.0;
};
bool AdmissibleCompliances(const Model& model, const VectorXd& x, const VectorXd& q, ComplianceFamily* family);

// The options for a task: the node coordinate is the end-effector orientation of a position task
// (the chart's psi) and the first joint angle where the task holds the orientation; a 3R arm on
// a position task keeps the task's elbow (elbow up: q_p2 <= 0, as Surface3R), so that the result
// compares with the chart construction.
TracedRoadmapOptions TracedOptionsForTask(const TaskSpec& spec);

// progress(slices done, slices planned) during the sweeps; `slices` (if given) gets every slice.
Roadmap BuildTracedRoadmap(const Model& model, const VelocitySolver& solver, const TaskPath& task,
                           const TracedRoadmapOptions& opt, const std::function<void(int, int)>& progress = nullptr,
                           std::vector<TracedSlice>* slices = nullptr);

}  // namespace pcc
