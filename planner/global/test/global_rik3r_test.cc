#include "global/global_rik3r.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "global/multistart.h"
#include "global/rik_chart_3r.h"
#include "model/initial_config.h"
#include "model/task_file.h"

namespace pcc {
namespace {

std::string Task(const char* name) { return std::string(PCC_SOURCE_DIR "/tasks/") + name; }

RikGlobalResult PlanTask(const char* name, RikGlobalOptions opt) {
  const TaskSpec spec = LoadTaskFile(Task(name));
  const Model model = MakeModel(spec);
  opt.threads = 2;
  return PlanGlobalRik3R(model, spec, opt);
}

// Enumerating compatible sub-task classes gives the closed form (3.4), e.g. 4,556,250 for the
// 12-crossing task of sec. 3.7.3.
TEST(GlobalRik3R, ClassCountAgreesWithTheClosedForm) {
  const std::pair<const char*, uint64_t> cases[] = {
      {"rik_3r_task1.yaml", 2}, {"rik_3r_task2.yaml", 6}, {"rik_3r_task3.yaml", 10}, {"rik_3r_12crossings.yaml", 4556250}};
  for (const auto& [file, expected] : cases) {
    const TaskSpec spec = LoadTaskFile(Task(file));
    const Model model = MakeModel(spec);
    const RikRoadmap rm = BuildRikRoadmap3R(model, *spec.path);
    EXPECT_EQ(rm.homotopy_classes, expected) << file;
    EXPECT_EQ(RikClassCount(model, *spec.path, rm), expected) << file;
  }
}

// A straight line in a chart from lobe j to lobe j + h crosses the singularity connection paths
// h times: RikPathClass reads back the branch and h it was drawn with.
TEST(GlobalRik3R, PathClassOfChartLines) {
  const TaskSpec spec = LoadTaskFile(Task("rik_3r_12crossings.yaml"));
  const Model model = MakeModel(spec);
  const RikRoadmap rm = BuildRikRoadmap3R(model, *spec.path);
  int checked = 0;
  for (size_t k = 0; k < rm.subtasks.size(); ++k) {
    const RikSubTask& st = rm.subtasks[k];
    if (st.kind != SubTaskKind::kCoregular) continue;
    const RikChart3R chart(model, *spec.path, 0.5 * (st.t0 + st.t1));
    const int hmax = chart.kind() == RikChartKind::kRings ? 1 : 2;
    for (int sigma : {1, -1})
      for (int h = -hmax; h <= hmax; ++h) {
        const int j0 = chart.kind() == RikChartKind::kRings ? 0 : (sigma > 0 ? 0 : 1);
        const double u0 = chart.LobePoint(j0, 0.3, chart.PinchU(st.t0));
        const double u1 = chart.LobePoint(j0 + h, 0.6, chart.PinchU(st.t1));
        std::vector<PathSample> s;
        for (int i = 0; i <= 40; ++i) {
          const double f = i / 40.0, t = st.t0 + f * (st.t1 - st.t0);
          PathSample p;
          p.t = t;
          ASSERT_TRUE(chart.Configuration(t, u0 + f * (u1 - u0), sigma, &p.q));
          s.push_back(p);
        }
        int sigma_read = 0, h_read = 0;
        ASSERT_TRUE(RikPathClass(model, *spec.path, rm, static_cast<int>(k), s, &sigma_read, &h_read));
        EXPECT_EQ(sigma_read, sigma) << "sub-task " << k;
        EXPECT_EQ(h_read, h) << "sub-task " << k;
        ++checked;
      }
  }
  EXPECT_EQ(checked, 6 * 6 + 5 * 10);  // six R^C2 and five R^C1 sub-tasks
}

// Task 1 (one coregular crossing, 2 classes): every deformed class costs
// at least its lower bound, the culling left no class unexamined that could beat the result,
// and the result is no worse than a 16-start multistart.
TEST(GlobalRik3R, BoundsHoldAndTheResultBeatsMultistart) {
  const TaskSpec spec = LoadTaskFile(Task("rik_3r_task1.yaml"));
  const Model model = MakeModel(spec);
  RikGlobalOptions opt;
  opt.threads = 2;
  const RikGlobalResult g = PlanGlobalRik3R(model, spec, opt);
  EXPECT_EQ(g.homotopy_classes, 2u);
  ASSERT_GE(g.best, 0);
  for (const RikClassPath& c : g.deformed) {
    if (c.ok) {
      EXPECT_LE(c.lower_bound, c.cost * (1.0 + 1e-9)) << c.label;
    }
  }
  EXPECT_TRUE(g.certified);
  EXPECT_EQ(g.best_bound_gap, 0.0);
  EXPECT_EQ(g.classes_deformed + g.classes_culled_by_bound, g.homotopy_classes);
  EXPECT_GE(g.promising_classes, 1u);
  EXPECT_LE(g.promising_classes, g.homotopy_classes);
  const RikClassPath& best = g.deformed[g.best];
  EXPECT_EQ(best.found_label, best.label);
  EXPECT_LT(best.path.max_task_error, 1e-9);

  VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
  const InitialResult init = Analytic3R(model, spec.path->X(0.0), spec.initial.psi, spec.initial.elbow_up);
  MultistartOptions mo;
  mo.starts = 16;
  mo.threads = 2;
  const MultistartResult ms = RunMultistart(model, spec, StartConfigurations(model, solver, spec, 16, init.q), mo);
  ASSERT_FALSE(ms.optima.empty());
  EXPECT_LE(best.cost, ms.optima.front().cost * (1.0 + 1e-6));
}

// The culling against an exhaustive run: on task 2 (6 classes, pair bounds at its two crossings)
// every class is deformed once without culling; the certified run deforms fewer and finds the
// same best, and no class deformed in the exhaustive run (and staying in its class) costs less
// than its bound. (Task 3, one sub-task of 10 classes, culls 8: cli.global_kinematic.)
TEST(GlobalRik3R, CertifiedResultEqualsTheExhaustiveBest) {
  for (const char* file : {"rik_3r_task2.yaml"}) {
    RikGlobalOptions opt;
    const RikGlobalResult certified = PlanTask(file, opt);
    opt.cull = false;
    const RikGlobalResult all = PlanTask(file, opt);
    ASSERT_GE(certified.best, 0);
    ASSERT_GE(all.best, 0);
    EXPECT_TRUE(certified.certified) << file;
    EXPECT_EQ(certified.best_bound_gap, 0.0) << file;
    EXPECT_EQ(all.deformed.size(), all.homotopy_classes) << file;
    EXPECT_LT(certified.classes_deformed, all.classes_deformed) << file;  // the bounds culled some
    EXPECT_EQ(certified.classes_deformed + certified.classes_culled_by_bound, certified.homotopy_classes) << file;
    EXPECT_NEAR(certified.deformed[certified.best].cost, all.deformed[all.best].cost,
                1e-9 * all.deformed[all.best].cost) << file;
    const double best = certified.deformed[certified.best].cost;
    for (const RikClassPath& c : all.deformed) {
      ASSERT_TRUE(c.ok) << file << " " << c.label << ": " << c.reason;
      if (c.found_label == c.label) {
        EXPECT_LE(c.lower_bound, c.cost * (1.0 + 1e-9)) << file << " " << c.label;
      }
      // a class the certified run culled could not have beaten its best
      const bool culled = std::none_of(certified.deformed.begin(), certified.deformed.end(),
                                       [&](const RikClassPath& d) { return d.label == c.label; });
      if (culled) {
        EXPECT_GE(c.cost, best * (1.0 - 1e-9)) << file << " " << c.label;
      }
    }
  }
}

// Pair bounds: each is at least the sum of its two sub-task optima (its own seeds start from
// them), and on task 2 they raise some class bound above the sum of sub-task optima alone.
TEST(GlobalRik3R, PairBoundsAreAtLeastTheirSubTaskOptima) {
  RikGlobalOptions opt;
  const RikGlobalResult g = PlanTask("rik_3r_task2.yaml", opt);
  int found = 0;
  for (const RikPairClass& p : g.pairs) {
    if (!p.found) continue;
    ++found;
    const RikSubClass &a = g.subclasses[p.first], &b = g.subclasses[p.second];
    ASSERT_TRUE(a.found && b.found);
    EXPECT_EQ(a.subtask + 1, b.subtask);
    EXPECT_GE(p.cost, (a.cost + b.cost) * (1.0 - 1e-6));
  }
  EXPECT_GE(found, 1);
  opt.pair_bounds = false;
  const RikGlobalResult plain = PlanTask("rik_3r_task2.yaml", opt);
  EXPECT_TRUE(plain.certified);
  EXPECT_NEAR(plain.deformed[plain.best].cost, g.deformed[g.best].cost, 1e-9);
  double raised = 0.0;
  for (const RikClassPath& c : g.deformed)
    for (const RikClassPath& d : plain.deformed)
      if (c.label == d.label) raised = std::max(raised, c.lower_bound - d.lower_bound);
  EXPECT_GT(raised, 1e-3);
  // pair optima counted at twice their cost make bounds that the deformed classes undercut: the
  // run sees it and is not certified
  opt.pair_bounds = true;
  opt.pair_slack = -1.0;
  const RikGlobalResult inflated = PlanTask("rik_3r_task2.yaml", opt);
  EXPECT_GE(inflated.bound_violations, 1u);
  EXPECT_FALSE(inflated.certified);
  ASSERT_GE(inflated.best, 0);
  EXPECT_EQ(inflated.best_bound_gap, inflated.deformed[inflated.best].cost);
}

}  // namespace
}  // namespace pcc
