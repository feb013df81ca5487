// Pieces shared by the two constructions of the 3R-VSA roadmap (roadmap_3r.cc: the sweep over t;
// roadmap_edges_3r.cc: nodes from the boundary-edge planner, thesis sec. 4.4-4.5). Not part of the
// planner's interface.
#pragma once

#include <functional>
#include <map>
#include <utility>
#include <vector>

#include "global/roadmap_3r.h"

namespace pcc {
namespace roadmap_internal {

struct Interval {
  double lo, hi;  // lo in [-pi, pi), hi > lo (may exceed pi when wrapping)
};

bool Overlap(const Interval& a, const Interval& b);

// A fine psi grid [centre - half_width, centre + half_width] added to a slice's uniform grid;
// with `peak`, also the maximum of the feasibility margin in it (golden section), so that an
// interval about to start or end is found however narrow it is.
struct Window {
  double centre, half_width;
  int cells;
  bool peak = false;
};

// The feasible psi-intervals at t: feasibility sampled on the uniform grid of `cells` points plus
// the points of `windows`, every change of feasibility between neighbouring samples bisected.
std::vector<Interval> Slice(const Surface3R& s, double t, int cells, const std::vector<Window>& windows = {});

struct Pinches;
// Slice() at each of `times` (with the fine windows of `pinches` and `extra[j]`, if any) on
// `threads` threads; progress(done, total) every 100 slices.
std::vector<std::vector<Interval>> SliceAll(const Surface3R& s, int cells, const Pinches& pinches,
                                            const std::vector<double>& times,
                                            const std::vector<std::vector<Window>>& extra, int threads,
                                            const std::function<void(int, int)>& progress);

// The coregular values whose compliance self-motion is feasible, each with the half width eps of
// the pair of slices t_c -+ eps that straddles it.
struct Pinches {
  std::vector<CoregularValue> values;
  std::vector<double> eps;
  std::vector<int> coregular_index;  // of each value in the list it was found in
  // eps of the pair straddling coregular value k of that list, or 0 if it has none
  double EpsOf(int k) const;
  // the index into `values` of the pair (ta, tb), or -1
  int PairOf(double ta, double tb) const;
  // fine windows around psi* for a slice at t close to a coregular value
  std::vector<Window> WindowsAt(double t) const;
};
Pinches FindPinches(const std::vector<CoregularValue>& coregular, double pinch_window);

// Slices ts[j] with their intervals cols[j], and the links between intervals of consecutive
// slices (vertex base[j] + a is interval a of slice j).
struct SliceGraph {
  std::vector<double> ts;
  std::vector<std::vector<Interval>> cols;
  std::vector<int> base;
  std::vector<std::vector<int>> out, in;
  std::vector<char> singular;
  std::map<std::pair<int, int>, int> through_singularity;  // link -> index into Roadmap::coregular
  // the end slices hold the same regions in the same order (traced construction): start and end
  // nodes get their index as RoadmapNode::region
  bool end_regions = false;

  void Index();  // base, out, in, singular sized for cols
  void Link(int a, int b);
  int ColumnOf(int v) const;
};

// Links the regions reaching each feasible singular point in the slice pair straddling it.
void JoinAtSingularPoints(const Surface3R& s, const Pinches& pinches, SliceGraph* g);

// Nodes (slice ends, splits, merges, births, deaths, singular points), edges, routes and the
// surface of `rm` from the graph; returns, for each vertex, its node or -1.
std::vector<int> AssembleRoadmap(const SliceGraph& g, const TaskPath& task, Roadmap* rm);

}  // namespace roadmap_internal
}  // namespace pcc
