// Compact plans written and read back: through LCM's event log and the generated decoders (the
// format), and through the runtime's own plan store, player and tick (what the runtime plays):
// knots on the task, the interpolation budget, the time law (turns, smooth start and stop), and
// the commanded path of the runtime's tick on the task.
#include <gtest/gtest.h>
#include <lcm/eventlog.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "export/plan_export.h"
#include "global/global_3r.h"
#include "global/roadmap_3r.h"
#include "local/instantaneous.h"
#include "model/errors.h"
#include "model/initial_config.h"
#include "model/task_file.h"

extern "C" {
#include "pcc_channels.h"
#include "pcc_crc32.h"
#include "pcc_plan_file.h"
#include "pcc_plan_header_t.h"
#include "pcc_plan_knot_t.h"
#include "pcc_plan_player.h"
#include "pcc_plan_sign.h"
#include "pcc_rt_arm_file.h"
#include "pcc_tick.h"
}

namespace pcc {
namespace {

VectorXd Vec(const double* v, int n) { return Eigen::Map<const VectorXd>(v, n); }

// A plan file of this test's own: ctest runs tests side by side.
std::string TempPlanFile() {
  return ::testing::TempDir() + "/pcc_plan_" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
         std::to_string(getpid()) + ".lcm";
}

// A plan file loaded by the runtime's store and played tick by tick by its player.
struct Played {
  pcc_plan_store_t store{};
  std::vector<double> pool = std::vector<double>(1 << 22);
  std::vector<pcc_plan_point_t> points;
  PlanExportInfo info;
};

std::unique_ptr<Played> Play(const std::string& file, const Model& model, long dt_us, int64_t turns = 0) {
  auto p = std::make_unique<Played>();
  pcc_plan_store_init(&p->store, &model.arm(), model.arm_name().c_str(), model.m_p(), dt_us, p->pool.data(), p->pool.size());
  EXPECT_EQ(pcc_plan_file_load(&p->store, file.c_str()), PCC_RT_OK) << p->store.why;
  pcc_plan_player_t player;
  EXPECT_EQ(pcc_plan_player_init(&player, &p->store, turns), PCC_RT_OK);
  for (int64_t k = 0; k <= player.last; ++k) {
    pcc_plan_point_t pt;
    EXPECT_EQ(pcc_plan_player_point(&player, k, &pt), PCC_RT_OK);
    p->points.push_back(pt);
  }
  return p;
}

// The plan of `path` written with `exec` and played back.
std::unique_ptr<Played> Export(const Model& model, const TaskPath& task, VelocitySolver* solver, const PathResult& path,
                               const ExecutionSpec& exec, double task_tol, const PlanExportOptions& opt = {}) {
  const std::string file = TempPlanFile();
  const PlanExportInfo info = WritePlan(file, model, task, solver, path, exec, task_tol, -1, opt);
  auto p = Play(file, model, info.dt_us);
  p->info = info;
  std::remove(file.c_str());
  return p;
}

// The runtime's tick (the arm file's gain 200/s, actuator weights, static feedforward) over the
// played plan; the largest task position error and relative compliance error of its commanded
// q_cmd against the task x(t) itself at every tick.
void Command(const Model& model, const TaskPath& task, const char* arm_file, const std::vector<pcc_plan_point_t>& pts,
             double* position, double* compliance) {
  static pcc_rt_config_t cfg;
  char why[256];
  ASSERT_EQ(pcc_rt_arm_file_load(arm_file, &cfg, why, sizeof why), PCC_RT_OK) << why;
  cfg.tick.feedforward = PCC_TICK_FF_STATIC;
  static pcc_tick_t tk;
  ASSERT_EQ(pcc_tick_init(&tk, &cfg.tick, pts[0].q), PCC_RT_OK);
  const int m_p = model.m_p(), m_c = model.m() - m_p;
  *position = *compliance = 0.0;
  for (size_t k = 0; k + 1 < pts.size(); ++k) {
    const pcc_plan_point_t &p = pts[k], &next = pts[k + 1];
    const pcc_tick_ref_t ref = {p.q, p.q_dot, p.x, p.x_dot, next.q, nullptr, next.q_dot, next.q_ddot};
    ASSERT_EQ(pcc_tick_process(&tk, &ref, 1000), PCC_RT_OK) << "tick " << k;
    const VectorXd x = task.X(next.t);
    const VectorXd e = model.TaskError(Vec(tk.q_cmd, model.n()), x);
    *position = std::max(*position, e.head(m_p).norm());
    *compliance = std::max(*compliance, e.tail(m_c).norm() / x.tail(m_c).norm());
  }
}

// The block task of sec. 2.5 (elbow up, psi = 0) and its instantaneous path.
struct Block {
  TaskSpec spec = LoadTaskFile(PCC_SOURCE_DIR "/tasks/block_3r.yaml");
  Model model = MakeModel(spec);
  VelocitySolver solver{model, spec.criterion};
  PathResult path;
  Block(double duration_s, double rate_hz) {
    spec.execution.duration_s = duration_s;
    spec.execution.rate_hz = rate_hz;
    const InitialResult init = Analytic3R(model, spec.path->X(0.0), 0.0, true);
    path = PlanInstantaneous(model, *spec.path, &solver, init.q, spec.integrator);
  }
};

// The file as written: header, knots in order with their own CRC, the CRC over them; each knot
// on the task to the planner's tolerance, to first order (J q' = x') and to second order
// (J q'' + (dJ/dt) q' = x'').
TEST(PlanExport, KnotsRoundTripWithCrcAndTaskConsistencyToSecondOrder) {
  Block b(2.0, 500.0);
  const Model& model = b.model;
  ASSERT_EQ(b.path.status, PathStatus::kCompleted);
  const std::string file = TempPlanFile();
  // signed: its knots carry a 32-byte chain hash, so the generated decoder (which copies a
  // zero-length array from lcm_malloc(0), NULL) sees no empty array
  PlanExportOptions opt;
  opt.sign = true;
  const PlanExportInfo info = WritePlan(file, model, *b.spec.path, &b.solver, b.path, b.spec.execution, 1e-11, -1, opt);
  EXPECT_EQ(info.dt_us, 2000);
  EXPECT_FALSE(info.periodic);

  lcm_eventlog_t* log = lcm_eventlog_create(file.c_str(), "r");
  ASSERT_NE(log, nullptr);
  lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log);
  ASSERT_NE(ev, nullptr);
  EXPECT_STREQ(ev->channel, PCC_CH_PLAN_HEADER);
  pcc_plan_header_t h;
  ASSERT_GE(pcc_plan_header_t_decode(ev->data, 0, ev->datalen, &h), 0);
  lcm_eventlog_free_event(ev);
  ev = lcm_eventlog_read_next_event(log);
  ASSERT_NE(ev, nullptr);
  EXPECT_STREQ(ev->channel, PCC_CH_PLAN_SIGNATURE);
  lcm_eventlog_free_event(ev);
  EXPECT_EQ(h.format_version, PCC_PLAN_HEADER_T_FORMAT_VERSION);
  EXPECT_EQ(h.knot_count, info.knot_count);
  EXPECT_EQ(h.n_q, 6);
  EXPECT_EQ(h.m_x, 5);
  EXPECT_EQ((h.periodic), 0);
  EXPECT_EQ(h.s_end, 1.0);
  EXPECT_EQ(h.turns, 1);
  EXPECT_EQ(h.pass_s, 2.0);
  EXPECT_EQ(h.duration_s, 2.0);
  EXPECT_EQ(static_cast<uint32_t>(h.arm_crc32), pcc_arm_crc32(&model.arm()));
  EXPECT_STREQ(reinterpret_cast<const char*>(h.arm_name), "anthropomorphic-3r");
  EXPECT_EQ(h.interp_position, info.interp_position);
  uint32_t crc = 0;
  long count = 0;
  double prev_s = -1.0, max_err = 0.0, max_tangent = 0.0, max_second = 0.0;
  while ((ev = lcm_eventlog_read_next_event(log)) != nullptr) {
    EXPECT_STREQ(ev->channel, PCC_CH_PLAN_KNOT);
    crc = pcc_crc32_update(crc, ev->data, ev->datalen);
    const uint8_t* d = static_cast<const uint8_t*>(ev->data);
    const uint32_t own = (uint32_t(d[ev->datalen - 4]) << 24) | (uint32_t(d[ev->datalen - 3]) << 16) |
                         (uint32_t(d[ev->datalen - 2]) << 8) | d[ev->datalen - 1];
    EXPECT_EQ(pcc_crc32_update(0, d, ev->datalen - 4), own);
    pcc_plan_knot_t k;
    ASSERT_GE(pcc_plan_knot_t_decode(ev->data, 0, ev->datalen, &k), 0);
    EXPECT_EQ(k.index, count);
    EXPECT_GT(k.s, prev_s);
    EXPECT_EQ(static_cast<uint32_t>(k.crc32), own);
    ASSERT_EQ(k.n_v, 3 * (6 + 5));
    ASSERT_EQ(k.n_next, PCC_PLAN_NEXT_LEN);
    prev_s = k.s;
    const VectorXd q = Vec(k.v, 6), qs = Vec(k.v + 6, 6), qss = Vec(k.v + 12, 6);
    const VectorXd x = Vec(k.v + 18, 5), xs = Vec(k.v + 23, 5), xss = Vec(k.v + 28, 5);
    max_err = std::max(max_err, model.TaskError(q, x).norm());
    const MatrixXd J = model.Jacobian(q);
    max_tangent = std::max(max_tangent, (J * qs - xs).norm() / xs.norm());
    // d^2/dt^2 f(q(t)) = J q'' + (dJ/dt) q', the latter by central differences (1e-6 step:
    // truncation and rounding near 1e-8 of |x''|)
    const double eps = 1e-6;
    const VectorXd curv = (model.Jacobian(q + eps * qs) - model.Jacobian(q - eps * qs)) * qs / (2 * eps);
    max_second = std::max(max_second, (J * qss + curv - xss).norm() / std::max(xss.norm(), 1.0));
    pcc_plan_knot_t_decode_cleanup(&k);
    ++count;
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  std::remove(file.c_str());
  EXPECT_EQ(count, info.knot_count);
  EXPECT_EQ(prev_s, 1.0);
  EXPECT_EQ(crc, static_cast<uint32_t>(h.knots_crc32));
  EXPECT_LT(max_err, 1e-10);
  EXPECT_LT(max_tangent, 1e-9);
  EXPECT_LT(max_second, 1e-6);
  std::printf("block, 2 s: %ld knots, %ld bytes; knots on the task to %.3g, J q' = x' to %.3g, second order to %.3g\n",
              info.knot_count, info.bytes, max_err, max_tangent, max_second);
}

// The crank task of sec. 4.6, its instantaneous path (no end condition, so it does not close:
// q(1) != q(0)) and, planned when first asked for (a few seconds), its globally optimal path
// (boundary: periodic).
struct Crank {
  TaskSpec spec = LoadTaskFile(PCC_SOURCE_DIR "/tasks/crank_3r_gamma2.yaml");
  Model model = MakeModel(spec);
  VelocitySolver solver{model, spec.criterion, spec.diagonal_weights};
  PathResult instantaneous;
  Crank() {
    const InitialResult init = StartConfiguration(spec, model);
    instantaneous = PlanInstantaneous(model, *spec.path, &solver, init.q, spec.integrator);
  }
  const PathResult& Global() {
    if (global_.samples.empty()) {
      RoadmapOptions ro;
      ro.elbow_up = spec.initial.elbow_up;
      const Roadmap rm = BuildRoadmap3R(model, *spec.path, ro);
      const GlobalResult gr = PlanGlobal3R(model, spec, rm, GlobalOptions());
      if (!gr.routes.empty() && gr.routes.front().ok) global_ = gr.routes.front().path;
    }
    return global_;
  }
  // The plan of `path` with these turns and ramp, played back.
  std::unique_ptr<Played> Plan(const PathResult& path, int turns, double ramp_s, bool unroll = false) {
    ExecutionSpec e = spec.execution;
    e.turns = turns;
    e.ramp_s = ramp_s;
    PlanExportOptions opt;
    opt.periodic = true;
    opt.unroll = unroll;
    return Export(model, *spec.path, &solver, path, e, spec.integrator.task_tol, opt);
  }

 private:
  PathResult global_;
};

Crank& SharedCrank() {
  static Crank crank;
  return crank;
}

// Three turns of the global crank path with 2 s ramps (D = 4 s): one periodic pass of knots,
// 14 s from rest to rest, periodic at full speed, on the task within the interpolation budget,
// within the joint budget of the planned path, and q_dot the time derivative of the played q.
TEST(PlanExport, ThreeTurnsOfThePeriodicCrankFromOnePassOfKnots) {
  Crank& c = SharedCrank();
  const PathResult& global = c.Global();
  ASSERT_EQ(global.status, PathStatus::kCompleted);
  ASSERT_EQ(c.spec.execution.duration_s, 4.0);
  const auto plan = c.Plan(global, 3, 2.0);
  const auto& pts = plan->points;
  const int n = c.model.n(), m = c.model.m();
  const double dt = 1e-3, T = 3 * 4.0 + 2.0;
  EXPECT_TRUE(plan->info.periodic);
  EXPECT_EQ(plan->store.periodic, 1);
  EXPECT_EQ(plan->store.turns, 3);
  EXPECT_EQ(plan->store.duration_s, T);
  // the target: a turn of the demo's crank in at most 64 KiB (was 8.4 MB for three)
  EXPECT_LE(plan->info.bytes, 64 * 1024);
  ASSERT_EQ(pts.size(), 14001u);
  EXPECT_EQ(pts.front().t, 0.0);
  EXPECT_EQ(pts.back().t, 1.0);
  EXPECT_EQ(pts.back().s, 3.0);
  // at rest at both ends, back where it started
  EXPECT_LE(Vec(pts.front().q_dot, n).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LE(Vec(pts.back().q_dot, n).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LE(Vec(pts.back().x_dot, m).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LE((Vec(pts.back().q, n) - Vec(pts.front().q, n)).lpNorm<Eigen::Infinity>(), 1e-12);

  const KnotBudget budget;
  const PlannedPath planned_path(c.model, *c.spec.path, &c.solver, global, 1e-10, true);
  double max_task = 0.0, max_joint = 0.0, max_fd = 0.0, max_period = 0.0;
  for (size_t k = 0; k < pts.size(); ++k) {
    const pcc_plan_point_t& p = pts[k];
    ASSERT_GE(p.t, 0.0);
    ASSERT_LE(p.t, 1.0);
    const VectorXd q = Vec(p.q, n);
    max_task = std::max(max_task, c.model.TaskError(q, c.spec.path->X(p.t)).head(2).norm());
    if (k % 13 == 0) {
      // against the planned path (turn j adds whole turns of the joint angles)
      VectorXd planned = planned_path.Q(p.t);
      const VectorXd d = q - planned;
      for (int i = 0; i < 3; ++i) planned(i) += 2 * M_PI * std::round(d(i) / (2 * M_PI));
      max_joint = std::max(max_joint, (q - planned).lpNorm<Eigen::Infinity>());
    }
    // q_dot against (8 (q[k+1] - q[k-1]) - (q[k+2] - q[k-2])) / (12 dt): truncation
    // dt^4 q^(5) / 30, a few 1e-9 rad/s for this polynomial
    if (k >= 2 && k + 2 < pts.size()) {
      const VectorXd fd = (8.0 * (Vec(pts[k + 1].q, n) - Vec(pts[k - 1].q, n)) - (Vec(pts[k + 2].q, n) - Vec(pts[k - 2].q, n))) /
                          (12.0 * dt);
      max_fd = std::max(max_fd, (fd - Vec(p.q_dot, n)).lpNorm<Eigen::Infinity>());
    }
    // at full speed (2 s to 12 s) the plan repeats every D = 4000 ticks (the same knots)
    if (k >= 2000 && k + 4000 <= 12000) {
      const pcc_plan_point_t& r = pts[k + 4000];
      EXPECT_NEAR(r.t, p.t, 1e-12);
      VectorXd dq = Vec(r.q, n) - q;
      for (int i = 0; i < 3; ++i) dq(i) -= 2 * M_PI * std::round(dq(i) / (2 * M_PI));
      max_period = std::max(max_period, dq.lpNorm<Eigen::Infinity>());
      max_period = std::max(max_period, (Vec(r.q_dot, n) - Vec(p.q_dot, n)).lpNorm<Eigen::Infinity>());
    }
  }
  EXPECT_LE(max_task, budget.position);
  EXPECT_LE(max_joint, budget.joint);
  EXPECT_LT(max_fd, 1e-6) << "rad/s";
  EXPECT_LT(max_period, 1e-9);
  std::printf("3 turns, 2 s ramps: %ld knots, %ld bytes (%ld ticks), interpolant on the task to %.3g m, within %.3g rad "
              "of the planned path, |q_dot - dq/dtau| %.3g rad/s, period mismatch %.3g\n",
              plan->info.knot_count, plan->info.bytes, static_cast<long>(pts.size()), max_task, max_joint, max_fd,
              max_period);
}

// What the runtime commands: its tick (gain 200/s) corrects the interpolant's task error, so the
// commanded path meets the task itself within 1e-9 m and 1e-9 relative compliance (the issue's
// bound) although the interpolant alone is held to only 1e-9 m / 1e-8.
TEST(PlanExport, TheRuntimesCommandedPathMeetsTheTaskWithin1e9) {
  Crank& c = SharedCrank();
  const auto crank = c.Plan(c.Global(), 3, 2.0);
  double pos = 0.0, comp = 0.0;
  Command(c.model, *c.spec.path, PCC_SOURCE_DIR "/arms/anthropomorphic_3r_horizontal.yaml", crank->points, &pos, &comp);
  EXPECT_LE(pos, 1e-9);
  EXPECT_LE(comp, 1e-9);
  std::printf("crank, 3 turns: commanded path on the task to %.3g m, compliance to %.3g relative (interpolant: %.3g, %.3g)\n",
              pos, comp, crank->info.interp_position, crank->info.interp_compliance);

  Block b(10.0, 1000.0);
  b.spec.execution.ramp_s = 1.0;
  const auto block = Export(b.model, *b.spec.path, &b.solver, b.path, b.spec.execution, b.spec.integrator.task_tol);
  Command(b.model, *b.spec.path, PCC_SOURCE_DIR "/arms/anthropomorphic_3r.yaml", block->points, &pos, &comp);
  EXPECT_LE(pos, 1e-9);
  EXPECT_LE(comp, 1e-9);
  std::printf("block, 1 s ramps: %ld knots, %ld bytes; commanded path on the task to %.3g m, compliance to %.3g relative\n",
              block->info.knot_count, block->info.bytes, pos, comp);
}

// Unrolled, the same path as knots for every pass: the player gives what the periodic plan
// played three times gives.
TEST(PlanExport, UnrolledPlanPlaysAsThePeriodicOne) {
  Crank& c = SharedCrank();
  const auto periodic = c.Plan(c.Global(), 3, 2.0);
  const auto unrolled = c.Plan(c.Global(), 3, 2.0, true);
  EXPECT_EQ(unrolled->store.periodic, 0);
  EXPECT_EQ(unrolled->store.s_end, 3.0);
  EXPECT_EQ(unrolled->store.knot_count, 3 * (periodic->store.knot_count - 1) + 1);
  ASSERT_EQ(unrolled->points.size(), periodic->points.size());
  double diff = 0.0;
  for (size_t k = 0; k < unrolled->points.size(); ++k) {
    const auto &a = unrolled->points[k], &b = periodic->points[k];
    diff = std::max(diff, (Vec(a.q, 6) - Vec(b.q, 6)).lpNorm<Eigen::Infinity>());
    diff = std::max(diff, (Vec(a.q_dot, 6) - Vec(b.q_dot, 6)).lpNorm<Eigen::Infinity>());
    diff = std::max(diff, (Vec(a.x, 5) - Vec(b.x, 5)).lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(diff, 1e-12);
}

// The played acceleration is continuous (quintic Hermite segments join in q, q', q''; the time
// law's speed has three vanishing derivatives at the ramp joins): its second differences change
// from one tick to the next by no more than the path's jerk (up to ~790 rad/s^3 here) times a
// tick, also across knots and ramp joins, where a step in q'' would show as a jump.
TEST(PlanExport, PlayedAccelerationIsContinuousAcrossKnotsAndRamps) {
  Crank& c = SharedCrank();
  ASSERT_EQ(c.instantaneous.status, PathStatus::kCompleted);
  const auto plan = c.Plan(c.instantaneous, 1, 1.0);
  const auto& pts = plan->points;
  ASSERT_EQ(pts.size(), 5001u);
  double d2_max = 0.0, d2_change = 0.0;
  VectorXd prev;
  for (size_t k = 1; k + 1 < pts.size(); ++k) {
    const VectorXd d2 = (Vec(pts[k + 1].q, 6) - 2 * Vec(pts[k].q, 6) + Vec(pts[k - 1].q, 6)) / 1e-6;
    d2_max = std::max(d2_max, d2.lpNorm<Eigen::Infinity>());
    if (prev.size()) d2_change = std::max(d2_change, (d2 - prev).lpNorm<Eigen::Infinity>());
    prev = d2;
    // q_ddot is the played acceleration: the second difference to dt^2 q'''' / 12
    EXPECT_LT((d2 - Vec(pts[k].q_ddot, 6)).lpNorm<Eigen::Infinity>(), 1e-3 * std::max(1.0, d2.lpNorm<Eigen::Infinity>()));
  }
  EXPECT_LT(d2_change, 0.015 * d2_max);
  std::printf("1 turn, 1 s ramps: %ld knots; second differences up to %.3g rad/s^2, largest change between ticks %.3g\n",
              plan->info.knot_count, d2_max, d2_change);
}

// On a deformed (globally optimal) path the instantaneously optimal velocity is not the path's
// derivative: they differ by null-space motion, which the played q_dot includes.
TEST(PlanExport, QDotOfADeformedPathIncludesItsNullSpaceMotion) {
  Crank& c = SharedCrank();
  const PathResult& global = c.Global();
  const auto plan = c.Plan(global, 1, 0.0);
  const double D = 4.0, dt_task = 1e-3 / D, delta = 1e-7;
  const PlannedPath planned(c.model, *c.spec.path, &c.solver, global, 1e-10, true);
  double exported = 0.0, optimal = 0.0;
  for (size_t k = 1; k + 1 < plan->points.size(); k += 10) {
    const pcc_plan_point_t& p = plan->points[k];
    const VectorXd q = Vec(p.q, 6);
    const VectorXd dq = (planned.Q(p.t + delta) - planned.Q(p.t - delta)) / (2.0 * delta * D);
    VectorXd qd_optimal;
    pcc_sns_result_t res;
    c.solver.Solve(q, c.spec.path->XDot(p.t), dt_task, nullptr, &qd_optimal, &res);
    exported = std::max(exported, (Vec(p.q_dot, 6) - dq).lpNorm<Eigen::Infinity>());
    optimal = std::max(optimal, (qd_optimal / D - dq).lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(exported, 0.1 * optimal);
  EXPECT_GT(optimal, 1e-3);
  std::printf("global crank: |q_dot - dq/dtau| up to %.3g rad/s; the instantaneously optimal velocity is off by %.3g\n",
              exported, optimal);
}

// More than one turn of a path that does not close would start every later turn with a jump.
TEST(PlanExport, RefusesTurnsOfAPathThatDoesNotClose) {
  Crank& c = SharedCrank();
  ASSERT_EQ(c.instantaneous.status, PathStatus::kCompleted);
  ExecutionSpec e = c.spec.execution;
  e.turns = 2;
  const std::string file = TempPlanFile();
  std::remove(file.c_str());
  try {
    WritePlan(file, c.model, *c.spec.path, &c.solver, c.instantaneous, e, c.spec.integrator.task_tol);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("2 turns need a path with q(1) = q(0), got |q(1) - q(0)| = 0.595"),
              std::string::npos)
        << err.what();
  }
  EXPECT_EQ(std::fopen(file.c_str(), "r"), nullptr) << "no plan file";
}

// A budget the knots cannot meet within their finest spacing: refused, nothing written.
TEST(PlanExport, RefusesABudgetTheKnotsCannotMeet) {
  Block b(2.0, 1000.0);
  PlanExportOptions opt;
  opt.budget.position = 1e-18;
  opt.budget.min_step = 1.0 / 64;
  const std::string file = TempPlanFile();
  std::remove(file.c_str());
  try {
    WritePlan(file, b.model, *b.spec.path, &b.solver, b.path, b.spec.execution, 1e-11, -1, opt);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("still miss the interpolation budget (task position error"), std::string::npos)
        << err.what();
  }
  EXPECT_EQ(std::fopen(file.c_str(), "r"), nullptr) << "no plan file";
}

// A signed plan: the same knots (values, count, interpolation) as the unsigned one, each carrying
// the hash of the next, the signature after the header; the runtime's verified reader takes it
// with the signer's public key and refuses it with another, and refuses the unsigned plan.
TEST(PlanExport, SignedPlanVerifiesWithItsKeyOnly) {
  Block b(2.0, 500.0);
  PlanExportOptions opt;
  opt.sign = true;
  for (size_t i = 0; i < opt.sign_seed.size(); ++i) opt.sign_seed[i] = static_cast<uint8_t>(3 * i + 1);
  uint8_t pk[PCC_KEY_LEN], other[PCC_KEY_LEN];
  ASSERT_EQ(pcc_plan_public_key(opt.sign_seed.data(), pk), 0);
  std::array<uint8_t, 32> seed2{};
  ASSERT_EQ(pcc_plan_public_key(seed2.data(), other), 0);

  const std::string signed_file = TempPlanFile() + ".signed", plain_file = TempPlanFile();
  const PlanExportInfo si = WritePlan(signed_file, b.model, *b.spec.path, &b.solver, b.path, b.spec.execution, 1e-11, -1, opt);
  const PlanExportInfo pi = WritePlan(plain_file, b.model, *b.spec.path, &b.solver, b.path, b.spec.execution, 1e-11);
  EXPECT_EQ(si.knot_count, pi.knot_count);
  EXPECT_EQ(si.interp_position, pi.interp_position);
  EXPECT_NE(si.knots_crc32, pi.knots_crc32);  // the knots carry their chain hash
  // + the chain hashes, + the signature event (28 bytes of event header, the channel, 8 + 128)
  EXPECT_EQ(si.bytes - pi.bytes, si.knot_count * PCC_PLAN_NEXT_LEN + 28 + 18 + 8 + 128);
  EXPECT_EQ(si.signer.size(), 64u);
  EXPECT_TRUE(pi.signer.empty());

  auto load = [&](const std::string& file, const uint8_t* key, std::string* why) {
    std::vector<double> pool(1 << 20);
    pcc_plan_store_t st;
    pcc_plan_store_init(&st, &b.model.arm(), b.model.arm_name().c_str(), b.model.m_p(), si.dt_us, pool.data(), pool.size());
    pcc_plan_verify_t v;
    EXPECT_EQ(pcc_plan_verify_init(&v, reinterpret_cast<const uint8_t(*)[PCC_KEY_LEN]>(key), 1), 0);
    const int err = pcc_plan_file_load_verified(&st, file.c_str(), &v);
    *why = st.why;
    return err;
  };
  std::string why;
  EXPECT_EQ(load(signed_file, pk, &why), PCC_RT_OK) << why;
  EXPECT_EQ(load(signed_file, other, &why), PCC_RT_ERR_AUTH);
  EXPECT_EQ(why, "plan: signed by a key that is not trusted (--trust-key)");
  EXPECT_EQ(load(plain_file, pk, &why), PCC_RT_ERR_AUTH);
  EXPECT_EQ(why, "plan: not signed (a trusted key is configured; sign with pcc-plan --sign)");
  // without a trusted key both play, the same points
  auto a = Play(signed_file, b.model, si.dt_us), c = Play(plain_file, b.model, pi.dt_us);
  ASSERT_EQ(a->points.size(), c->points.size());
  for (size_t k = 0; k < a->points.size(); k += 97) EXPECT_EQ(a->points[k].q[0], c->points[k].q[0]);
  std::remove(signed_file.c_str());
  std::remove(plain_file.c_str());
}

}  // namespace
}  // namespace pcc
