#include "local/path_deformation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "local/path_deformation_internal.h"
#include "local/test/gradient_check.h"
#include "model/initial_config.h"
#include "model/task_file.h"

namespace pcc {
namespace {

struct Fixture {
  TaskSpec spec;
  std::unique_ptr<Model> model;
  std::unique_ptr<VelocitySolver> solver;
  PathResult inst;
  explicit Fixture(const std::string& file, double psi) : spec(LoadTaskFile(file)) {
    model = std::make_unique<Model>(spec.arm, spec.m_p, spec.arm_name);
    solver = std::make_unique<VelocitySolver>(*model, spec.criterion);
    const InitialResult init = Analytic3R(*model, spec.path->X(0.0), psi, true);
    inst = PlanInstantaneous(*model, *spec.path, solver.get(), init.q, spec.integrator);
  }
};

// dG/du of the NLP against central differences, for the gravity-compensated block arm (Hessian
// of h with gravity) and the periodic crank (periodic spline, VSA curvature).
TEST(PathDeformation, AnalyticGradientMatchesFiniteDifferences) {
  for (const auto& [file, psi, boundary] :
       {std::make_tuple(std::string(PCC_SOURCE_DIR "/tasks/block_3r.yaml"), 0.0, Boundary::kFree),
        std::make_tuple(std::string(PCC_SOURCE_DIR "/tasks/crank_3r_gamma2.yaml"), -1.74, Boundary::kPeriodic),
        std::make_tuple(std::string(PCC_SOURCE_DIR "/tasks/crank_3r_gamma2.yaml"), -1.74, Boundary::kFixedStart)}) {
    Fixture f(file, psi);
    ASSERT_EQ(f.inst.status, PathStatus::kCompleted);
    const int k = 9;
    std::vector<double> t(k);
    std::vector<SelfMotionPath> sm(k);
    SelfMotionOptions so;
    so.max_length = 0.2;
    for (int j = 0; j < k; ++j) {
      t[j] = static_cast<double>(j) / (k - 1);
      sm[j] = TraceSelfMotion(*f.model, *f.solver, f.spec.path->X(t[j]), InterpolatePath(f.inst.samples, t[j]), so);
      // InterpolatePath lands on the task only at samples; project first
      MatrixXd W;
      f.solver->Weight(sm[j].At(0.0), &W);
    }
    VectorXd wind = VectorXd::Zero(6);
    if (boundary == Boundary::kPeriodic) {
      for (int i = 0; i < 3; ++i)
        wind(i) = 2 * M_PI * std::round((f.inst.samples.back().q(i) - f.inst.samples.front().q(i)) / (2 * M_PI));
    }
    NodeSplineCost cost(*f.model, *f.solver, t, sm, boundary, wind, 5);
    VectorXd lo, hi;
    cost.Bounds(&lo, &hi);
    ExpectGradientMatchesFiniteDifferences(cost, 0.3 * (lo + hi), file);  // inside the bounds, away from 0
  }
}

// Step 1 (3.12): a pinned node replaces the equally spaced nodes near it, and an end node at its
// own time.
TEST(PathDeformationSteps, PinnedNodesReplaceNearbyNodes) {
  using deformation_internal::DiscretizeTimes;
  const auto none = DiscretizeTimes(0.0, 1.0, 5, {});
  EXPECT_EQ(none.t, (std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0}));
  EXPECT_EQ(none.pin_of, (std::vector<int>(5, -1)));
  PinnedNode p;
  p.t = 0.3;  // 0.05 from the node at 0.25: that one goes
  const auto inner = DiscretizeTimes(0.0, 1.0, 5, {p});
  EXPECT_EQ(inner.t, (std::vector<double>{0.0, 0.3, 0.5, 0.75, 1.0}));
  EXPECT_EQ(inner.pin_of, (std::vector<int>{-1, 0, -1, -1, -1}));
  p.t = 0.4;  // 0.1 from its nearest node (0.35 spacings = 0.0875): both stay
  EXPECT_EQ(DiscretizeTimes(0.0, 1.0, 5, {p}).t, (std::vector<double>{0.0, 0.25, 0.4, 0.5, 0.75, 1.0}));
  p.t = 1.0;
  const auto end = DiscretizeTimes(0.0, 1.0, 5, {p});
  EXPECT_EQ(end.t, (std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0}));
  EXPECT_EQ(end.pin_of, (std::vector<int>{-1, -1, -1, -1, 0}));
  p.t = 1.5;  // outside the range: ignored
  EXPECT_EQ(DiscretizeTimes(0.0, 1.0, 5, {p}).t, none.t);
}

// After a round: the work bound first, then more nodes for (3.14) or a limit, then a re-trace
// from the bound +-s.
TEST(PathDeformationSteps, NextRoundOrder) {
  using deformation_internal::NextRound;
  using deformation_internal::NextStep;
  DeformOptions opt;
  const double ok = 0.1 * opt.task_error_tol, bad = 10.0 * opt.task_error_tol;
  EXPECT_EQ(NextStep(0, ok, false, false, 33, opt), NextRound::kDone);
  EXPECT_EQ(NextStep(0, bad, false, true, 33, opt), NextRound::kDoubleNodes);
  EXPECT_EQ(NextStep(0, ok, true, false, 33, opt), NextRound::kDoubleNodes);
  EXPECT_EQ(NextStep(0, ok, false, true, 33, opt), NextRound::kRetrace);
  EXPECT_EQ(NextStep(0, bad, false, true, opt.max_nodes, opt), NextRound::kRetrace);
  EXPECT_EQ(NextStep(0, bad, false, false, opt.max_nodes, opt), NextRound::kDone);
  EXPECT_EQ(NextStep(opt.max_total_evaluations, bad, true, true, 33, opt), NextRound::kDone);
}

// Steps 2-4 and the result on the block task: the nodes lie on the task, the NLP does not raise
// G from the initial path, and the sampled result realizes the task.
TEST(PathDeformationSteps, OneRoundOnTheBlockTask) {
  namespace di = deformation_internal;
  Fixture f(PCC_SOURCE_DIR "/tasks/block_3r.yaml", 0.0);
  ASSERT_EQ(f.inst.status, PathStatus::kCompleted);
  DeformOptions opt;
  di::NodeTimes nodes = di::DiscretizeTimes(0.0, 1.0, 17, {});
  di::NodeSelfMotions sm;
  std::string reason;
  const auto current = [&](double t) { return InterpolatePath(f.inst.samples, t); };
  ASSERT_TRUE(di::TraceNodeSelfMotions(*f.model, *f.solver, *f.spec.path, opt, current, &nodes, &sm, &reason))
      << reason;
  ASSERT_EQ(sm.paths.size(), nodes.t.size());
  for (size_t j = 0; j < nodes.t.size(); ++j) {
    ASSERT_GE(sm.paths[j].psi.size(), 2u) << j;
    // traced up to the bound s, the last step of the tracer at most past it
    EXPECT_LE(sm.paths[j].psi_max(), opt.window + opt.self_motion.step);
    EXPECT_GE(sm.paths[j].psi_min(), -opt.window - opt.self_motion.step);
    EXPECT_LT(f.model->TaskError(sm.paths[j].At(0.0), f.spec.path->X(nodes.t[j])).norm(), 1e-9) << j;
  }
  const NodeSplineCost cost(*f.model, *f.solver, nodes.t, sm.paths, Boundary::kFree,
                            VectorXd::Zero(f.model->n()), opt.quadrature_points, sm.fixed);
  ASSERT_EQ(cost.variables(), static_cast<int>(nodes.t.size()));
  const std::vector<double> u0(cost.variables(), 0.0);
  const di::NlpResult nlp = di::SolveNodeNlp(cost, u0, opt.ftol_rel, 500);
  EXPECT_GT(nlp.evaluations, 0);
  EXPECT_LE(nlp.evaluations, 500);
  const double g0 = cost.Evaluate(VectorXd::Zero(cost.variables()), nullptr);
  EXPECT_LT(cost.Evaluate(nlp.u, nullptr), g0);
  VectorXd lo, hi;
  cost.Bounds(&lo, &hi);
  for (int v = 0; v < cost.variables(); ++v) {
    EXPECT_GE(nlp.u(v), lo(v));
    EXPECT_LE(nlp.u(v), hi(v));
  }
  const CubicSpline s = cost.Spline(nlp.u);
  const double err = di::TaskErrorIntegral(*f.model, *f.spec.path, s);
  EXPECT_GE(err, 0.0);
  EXPECT_LT(err, 1e-4);
  PathResult path;
  ASSERT_TRUE(di::SampleResult(*f.model, *f.solver, *f.spec.path, s, opt.samples_per_interval, &path, &reason))
      << reason;
  EXPECT_EQ(path.status, PathStatus::kCompleted);
  EXPECT_EQ(path.samples.size(), static_cast<size_t>(16 * opt.samples_per_interval + 1));
  EXPECT_LT(path.max_task_error, 1e-9);
  EXPECT_TRUE(std::isfinite(path.cost));
}

// DeformOptions::stop ends a deformation inside its NLP: asked at every evaluation, it stops
// this one after 40, not ok and marked stopped; without it the same deformation completes.
TEST(PathDeformation, StopEndsTheDeformationAtOnce) {
  Fixture f(PCC_SOURCE_DIR "/tasks/block_3r.yaml", 0.0);
  ASSERT_EQ(f.inst.status, PathStatus::kCompleted);
  DeformOptions opt;
  int asked = 0;
  opt.stop = [&asked]() { return ++asked > 40; };
  const DeformResult stopped = DeformPath(*f.model, *f.solver, *f.spec.path, f.inst.samples, opt);
  EXPECT_FALSE(stopped.ok);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_EQ(stopped.reason, "stopped");
  EXPECT_LE(stopped.evaluations, 40);
  opt.stop = nullptr;
  const DeformResult done = DeformPath(*f.model, *f.solver, *f.spec.path, f.inst.samples, opt);
  EXPECT_TRUE(done.ok) << done.reason;
  EXPECT_FALSE(done.stopped);
  EXPECT_GT(done.evaluations, 40);
}

}  // namespace
}  // namespace pcc
