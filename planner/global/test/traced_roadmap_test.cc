// The roadmap from traced self-motions against the 3R chart's sweep (global/roadmap_3r.h): on
// 3R-VSA particle tasks both give the same coregular values, nodes (kind, time within 1e-6),
// edges and routes. And the singular-point Newton on its own.
#include "global/traced_roadmap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "model/task_file.h"

namespace pcc {
namespace {

std::vector<std::tuple<double, std::string>> Nodes(const Roadmap& rm) {
  std::vector<std::tuple<double, std::string>> out;
  for (const auto& n : rm.nodes) out.emplace_back(n.t, NodeKindName(n.kind));
  std::sort(out.begin(), out.end());
  return out;
}

class TracedAgainstChart : public ::testing::TestWithParam<std::string> {};

TEST_P(TracedAgainstChart, SameRoadmap) {
  const TaskSpec spec = LoadTaskFile(PCC_SOURCE_DIR "/tasks/" + GetParam());
  const Model model = MakeModel(spec);
  const VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
  RoadmapOptions ro;
  ro.elbow_up = spec.initial.elbow_up;
  ro.min_slice_gap = 1e-7;  // as the traced construction: both locate their nodes to 1e-7
  const Roadmap chart = BuildRoadmap3R(model, *spec.path, ro);
  const Roadmap traced = BuildTracedRoadmap(model, solver, *spec.path, TracedOptionsForTask(spec));
  EXPECT_EQ(traced.node_source, NodeSource::kTraced);
  EXPECT_EQ(traced.status, RoadmapStatus::kOk);
  EXPECT_EQ(traced.routes, chart.routes);
  EXPECT_EQ(traced.cyclic_routes, chart.cyclic_routes);
  EXPECT_EQ(traced.edges.size(), chart.edges.size());
  std::vector<double> tc, tt;
  for (const auto& c : chart.coregular)
    if (c.feasible) tc.push_back(c.t);
  for (const auto& c : traced.coregular)
    if (c.feasible) tt.push_back(c.t);
  ASSERT_EQ(tt.size(), tc.size());
  for (size_t k = 0; k < tc.size(); ++k) EXPECT_NEAR(tt[k], tc[k], 1e-8) << "coregular value " << k;
  const auto a = Nodes(traced), b = Nodes(chart);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(std::get<1>(a[k]), std::get<1>(b[k])) << "node " << k << " at t = " << std::get<0>(b[k]);
    EXPECT_NEAR(std::get<0>(a[k]), std::get<0>(b[k]), 1e-6) << "node " << k << " " << std::get<1>(b[k]);
  }
}

// crank_3r_wrist15: an arm with other link lengths than the thesis's; block_3r: joint-limit
// merges besides the singular points; gamma = 10: 16 coregular values, four within 0.007 in t
INSTANTIATE_TEST_SUITE_P(Tasks, TracedAgainstChart,
                         ::testing::Values("crank_3r_gamma2.yaml", "crank_3r_wrist15.yaml", "block_3r.yaml",
                                           "crank_3r_gamma10.yaml"));

// From a configuration of a traced piece near the a- coregular value of crank_3r_gamma2, Newton
// lands on the chart's root of (4.8) with J rank deficient there.
TEST(LocateSingularPoint, FindsTheChartsCoregularValue) {
  const TaskSpec spec = LoadTaskFile(PCC_SOURCE_DIR "/tasks/crank_3r_gamma2.yaml");
  const Model model = MakeModel(spec);
  const VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
  const Surface3R up(model, *spec.path, true);
  double t_chart = -1.0;
  for (const auto& c : FindCoregularValues(up))
    if (c.feasible && c.alignment == "a-" && t_chart < 0.0) t_chart = c.t;
  ASSERT_GT(t_chart, 0.0);
  const double t0 = t_chart + 0.0005;  // the next slice of a 2000-slice sweep
  VectorXd q0;
  double best = 1e300;
  for (const auto& piece : SliceComponents(model, solver, spec.path->X(t0))) {
    if (std::sin(piece.path.q[0](1)) > 0.0) continue;  // elbow up, as the chart
    for (const VectorXd& q : piece.path.q) {
      const double s = Eigen::JacobiSVD<MatrixXd>(model.Jacobian(q)).singularValues()(model.m() - 1);
      if (s < best) {
        best = s;
        q0 = q;
      }
    }
  }
  SingularPoint sp;
  ASSERT_TRUE(LocateSingularPoint(model, *spec.path, t0, q0, t0 - 0.005, t0 + 0.005, &sp));
  EXPECT_NEAR(sp.t, t_chart, 1e-9);
  EXPECT_LT(model.TaskError(sp.q, spec.path->X(sp.t)).norm(), 1e-10);
  const VectorXd sv = Eigen::JacobiSVD<MatrixXd>(model.Jacobian(sp.q)).singularValues();
  EXPECT_LT(sv(model.m() - 1), 1e-9 * sv(0));
  EXPECT_GT(sp.sigma_before, 1e3 * sv(model.m() - 1));
}

// A closed task keeps region ids at both ends: cyclic routes are counted by them, not by psi.
TEST(TracedRoadmap, EndRegionsOfAClosedTask) {
  const TaskSpec spec = LoadTaskFile(PCC_SOURCE_DIR "/tasks/crank_3r_gamma2.yaml");
  const Model model = MakeModel(spec);
  const VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
  TracedRoadmapOptions opt = TracedOptionsForTask(spec);
  opt.columns = 201;
  const Roadmap rm = BuildTracedRoadmap(model, solver, *spec.path, opt);
  ASSERT_TRUE(rm.periodic_task);
  ASSERT_EQ(rm.start_nodes.size(), rm.end_nodes.size());
  std::vector<int> s, e;
  for (int v : rm.start_nodes) s.push_back(rm.nodes[v].region);
  for (int v : rm.end_nodes) e.push_back(rm.nodes[v].region);
  std::sort(s.begin(), s.end());
  std::sort(e.begin(), e.end());
  EXPECT_EQ(s, e);
  EXPECT_GE(s.front(), 0);
  EXPECT_EQ(rm.routes, 9u);
  EXPECT_EQ(rm.cyclic_routes, 5u);
}

}  // namespace
}  // namespace pcc
