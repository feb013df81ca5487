// The traced pieces of a slice against the 3R chart (global/roadmap_3r_internal.h): on the crank
// and block tasks at regular t, every piece is an arc between two limits, and per elbow the arcs'
// end orientations psi are the chart's feasible psi-intervals.
#include "global/slice_components.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "global/roadmap_3r.h"
#include "global/roadmap_3r_internal.h"
#include "model/geometry.h"
#include "model/task_file.h"

namespace pcc {
namespace {

double Psi(const VectorXd& q) { return WrapPi(q(0) + q(1) + q(2)); }

// Which elbow of the chart holds q (its configuration at q's psi is q), or -1.
int ElbowOf(const Surface3R& up, const Surface3R& down, double t, const VectorXd& q) {
  VectorXd c;
  for (const auto& [s, e] : {std::pair{&up, 1}, std::pair{&down, 0}}) {
    if (!s->Configuration(t, Psi(q), &c)) continue;
    VectorXd d = c - q;
    for (int i = 0; i < 3; ++i) d(i) = std::remainder(d(i), 2.0 * M_PI);
    if (d.norm() < 1e-6) return e;
  }
  return -1;
}

// psi-interval [lo, hi] of an arc traced from its low end to its high end (hi may pass pi).
std::pair<double, double> ArcInterval(const SelfMotionPath& p) {
  double lo = Psi(p.q.front()), span = 0.0, prev = lo;
  for (const VectorXd& q : p.q) {
    span += std::remainder(Psi(q) - prev, 2.0 * M_PI);
    prev = Psi(q);
  }
  return span >= 0 ? std::pair{lo, lo + span} : std::pair{WrapPi(lo + span), WrapPi(lo + span) - span};
}

TEST(SliceComponents, ArcsAreTheChartsFeasibleIntervals) {
  for (const auto& [task, times] : {std::pair{std::string("crank_3r_gamma2.yaml"), std::vector<double>{0.0, 0.1, 0.8}},
                                    std::pair{std::string("crank_3r_gamma10.yaml"), std::vector<double>{0.0, 0.4}},
                                    // just after two regions merged: a compliance grazes its limit
                                    // across the former gap (the tracer must not stop there)
                                    std::pair{std::string("block_3r.yaml"), std::vector<double>{0.72664078}}}) {
    const TaskSpec spec = LoadTaskFile(PCC_SOURCE_DIR "/tasks/" + task);
    const Model model = MakeModel(spec);
    const VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
    const Surface3R up(model, *spec.path, true), down(model, *spec.path, false);
    for (double t : times) {
      const std::string what = task + " t = " + std::to_string(t);
      const std::vector<SelfMotionComponent> pieces = SliceComponents(model, solver, spec.path->X(t));
      std::vector<std::vector<std::pair<double, double>>> arcs(2);
      for (const auto& c : pieces) {
        ASSERT_EQ(c.kind, ComponentKind::kArc) << what;
        const int e = ElbowOf(up, down, t, c.path.q[c.path.q.size() / 2]);
        ASSERT_GE(e, 0) << what;
        arcs[e].push_back(ArcInterval(c.path));
      }
      for (int e = 0; e < 2; ++e) {
        const auto chart = roadmap_internal::Slice(e ? up : down, t, 5760);
        ASSERT_EQ(arcs[e].size(), chart.size()) << what << " elbow " << e;
        std::sort(arcs[e].begin(), arcs[e].end());
        for (size_t k = 0; k < chart.size(); ++k) {
          EXPECT_NEAR(std::remainder(arcs[e][k].first - chart[k].lo, 2 * M_PI), 0.0, 1e-6) << what << " " << k;
          EXPECT_NEAR(arcs[e][k].second - arcs[e][k].first, chart[k].hi - chart[k].lo, 2e-6) << what << " " << k;
        }
      }
    }
  }
}

// 5R-VSA general task (n - m = 1, no chart): four arcs at t = 0.3; the same seed finds the same
// pieces; every traced sample is on the task and inside the limits.
TEST(SliceComponents, DeterministicAndOnTheTask) {
  const TaskSpec spec = LoadTaskFile(PCC_SOURCE_DIR "/tasks/planar_5r_general.yaml");
  const Model model = MakeModel(spec);
  const VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
  const VectorXd x = spec.path->X(0.3);
  SliceSearchOptions opt;
  opt.seeds = 100;
  opt.curve_length = 20.0;  // the pieces of this slice lie on curves shorter than that (same 4 arcs as 100)
  const auto a = SliceComponents(model, solver, x, opt), b = SliceComponents(model, solver, x, opt);
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].kind, ComponentKind::kArc);
    ASSERT_EQ(a[i].path.q.size(), b[i].path.q.size());
    EXPECT_EQ((a[i].path.q.front() - b[i].path.q.front()).norm(), 0.0);
    for (const VectorXd& q : a[i].path.q) {
      EXPECT_LT(model.TaskError(q, x).norm(), 1e-10);
      EXPECT_TRUE((q.array() >= model.q_min().array() - 1e-12).all() && (q.array() <= model.q_max().array() + 1e-12).all());
    }
  }
}

}  // namespace
}  // namespace pcc
