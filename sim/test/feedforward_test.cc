// The runtime's feedforward against the plant, in lock step over memq:// (one simulator period,
// then one runtime tick): plans made by pcc-plan at test time with a smooth start and stop
// (fixture sim.make_ramped_plans, `--ramp 1`). The dynamic feedforward (pcc_tick.h) makes the
// elastic arm follow the plan; the static one leaves the motion's torques to the springs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "sim_lcm.h"
#include "model/task_file.h"

extern "C" {
#include "pcc_plan_file.h"
#include "pcc_plan_player.h"
#include "pcc_rt_arm_file.h"
#include "pcc_runtime.h"
#include "pcc_transport_lcm.h"
}

namespace pcc {
namespace {

struct LoopSetup {
  std::string task, arm, plan, env;  // file names under tasks/, arms/, the fixtures, sim/env/
  pcc_tick_ff_t feedforward = PCC_TICK_FF_DYNAMIC;
  int min_compliance = 0;
  std::vector<double> offset;        // task offset of the position, from the first tick
  int hold_ticks = 500;              // after the plan's last sample
};

struct LoopResult {
  double max_plan_error = 0.0;  // max |p - x_plan| over the played samples (p: simulated end effector)
  double end_error = 0.0;       // |p - x_plan(end)| after the hold
  double max_rt_task_error = 0.0;  // the runtime's own |f(q_cmd) - x_ref - dx|, from tick 200 on
  Eigen::Vector2d force_end = Eigen::Vector2d::Zero();
  int rt_state = -1;
  SimCounters counters;
};

// Plays setup.plan; per period calls `each(sim, x_plan)` if given.
LoopResult PlayLoop(const LoopSetup& setup,
               const std::function<void(const Simulator&, const pcc_plan_point_t&)>& each = nullptr) {
  LoopResult out;
  std::vector<double> pool(1 << 20);
  pcc_rt_config_t cfg{};
  char why[256];
  const std::string arm = std::string(PCC_SOURCE_DIR "/arms/") + setup.arm;
  EXPECT_EQ(pcc_rt_arm_file_load(arm.c_str(), &cfg, why, sizeof why), PCC_RT_OK) << why;
  cfg.tick.feedforward = setup.feedforward;
  cfg.tick.min_compliance = setup.min_compliance;
  pcc_plan_store_t plan{};
  pcc_plan_store_init(&plan, &cfg.arm, cfg.name, cfg.tick.m_p, 1000, pool.data(), pool.size());
  const std::string plan_path = std::string(PCC_SIM_FIXTURES "/") + setup.plan;
  EXPECT_EQ(pcc_plan_file_load(&plan, plan_path.c_str()), PCC_RT_OK) << plan.why;
  pcc_plan_player_t player;
  if (pcc_plan_player_init(&player, &plan, 0) != PCC_RT_OK) return out;
  const TaskSpec spec = LoadTaskFile(std::string(PCC_SOURCE_DIR "/tasks/") + setup.task);
  const Model model = MakeModel(spec);
  pcc_plan_point_t pt;
  pcc_plan_player_point(&player, 0, &pt);
  const Environment env =
      setup.env.empty() ? Environment{} : LoadEnvironmentFile(std::string(PCC_SOURCE_DIR "/sim/env/") + setup.env);
  Simulator sim(model, Eigen::Map<const Eigen::VectorXd>(pt.q, model.n()), env, PlantParams{}, SimOptions{});
  pcc_transport_lcm_t lcm{};
  EXPECT_EQ(pcc_transport_lcm_ops.open(&lcm, "memq://"), PCC_RT_OK);
  pcc_sup_cfg_t sup;
  pcc_sup_cfg_default(&sup);
  pcc_runtime_t rt;
  EXPECT_EQ(pcc_runtime_init(&rt, &player, &cfg.tick, &sup, &pcc_transport_lcm_ops, &lcm), PCC_RT_OK);
  for (size_t i = 0; i < setup.offset.size(); ++i) rt.offset[i] = setup.offset[i];
  rt.have_offset = !setup.offset.empty();
  {
    SimLcmNode node(&sim, lcm.lcm, nullptr);
    const int64_t ticks = player.last + 1 + setup.hold_ticks;
    for (int64_t k = 0; k < ticks; ++k) {
      EXPECT_TRUE(node.Step());
      EXPECT_GE(pcc_runtime_process(&rt, 1000), 0);
      EXPECT_GE(node.Receive(), 0);
      // the command of tick k-1 is for the plan's tick k, where the plant now is
      pcc_plan_player_point(&player, std::min<int64_t>(k, player.last), &pt);
      const Eigen::Vector2d x_plan(pt.x[0], pt.x[1]);
      if (k <= player.last) out.max_plan_error = std::max(out.max_plan_error, (sim.EndEffector() - x_plan).norm());
      if (k >= 200) out.max_rt_task_error = std::max(out.max_rt_task_error, rt.tick.task_error);
      if (each) each(sim, pt);
    }
    out.end_error = (sim.EndEffector() - Eigen::Vector2d(pt.x[0], pt.x[1])).norm();
    out.force_end = sim.ContactForce();
    out.counters = sim.counters();
    out.rt_state = rt.sup.state;
  }
  pcc_transport_lcm_ops.close(&lcm);
  std::printf("%s, %s, feedforward %d%s: max |p - x_plan| %.2e, at the end %.2e, runtime task error %.2e, "
              "force at the end [%.4g, %.4g]\n",
              setup.plan.c_str(), setup.env.empty() ? "free space" : setup.env.c_str(), setup.feedforward,
              setup.min_compliance ? ", VSAs at minimum compliance" : "", out.max_plan_error, out.end_error,
              out.max_rt_task_error, out.force_end.x(), out.force_end.y());
  return out;
}

LoopSetup Setup(const char* task, const char* arm, const char* plan, const char* env) {
  LoopSetup s;
  s.task = task, s.arm = arm, s.plan = plan, s.env = env;
  return s;
}
LoopSetup Crank() { return Setup("crank_3r_gamma2.yaml", "anthropomorphic_3r_horizontal.yaml", "crank_ramped.lcm", "crank_free.yaml"); }
LoopSetup Block() { return Setup("block_3r.yaml", "anthropomorphic_3r.yaml", "block_ramped.lcm", ""); }

// One crank turn held on the crank's circle: the dynamic feedforward follows the plan to the
// plant's integration error (measured 1.5e-6 L); with the static one the arm lags by centimetres.
TEST(Feedforward, DynamicFollowsTheCrankPlan) {
  const LoopResult d = PlayLoop(Crank());
  EXPECT_EQ(d.rt_state, PCC_SUP_RUN);
  EXPECT_EQ(d.counters.ignored(), 0);
  EXPECT_LT(d.max_plan_error, 1e-5);
  LoopSetup s = Crank();
  s.feedforward = PCC_TICK_FF_STATIC;
  const LoopResult st = PlayLoop(s);
  EXPECT_GT(st.max_plan_error, 1e-2);
}

// Vertical plane: gravity compensation holds the arm at the planned equilibrium; without it the
// arm sags.
TEST(Feedforward, GravityCompensationHoldsThePlannedEquilibrium) {
  LoopSetup s = Block();
  s.hold_ticks = 2000;
  const LoopResult d = PlayLoop(s);
  EXPECT_LT(d.max_plan_error, 1e-3);
  EXPECT_LT(d.end_error, 1e-4);
  s.feedforward = PCC_TICK_FF_NONE;
  const LoopResult none = PlayLoop(s);
  EXPECT_GT(none.end_error, 1e-2);
}

// The crank 5 mm further out than planned, and the runtime told so: its own task error stays at
// the SNS correction's level, the arm runs on the moved circle, on the planned elbow branch.
TEST(Feedforward, TracksAMovedCrankCentre) {
  double max_radial = 0.0, max_dq = 0.0;
  bool same_branch = true;
  LoopSetup s = Crank();
  s.env = "crank_offset.yaml";
  s.offset = {0.005, 0.0};
  int k = 0;
  const LoopResult r = PlayLoop(s, [&](const Simulator& sim, const pcc_plan_point_t& pt) {
    if (k++ < 200) return;
    const Eigen::Vector2d p = sim.EndEffector();
    max_radial = std::max(max_radial, std::abs((p - Eigen::Vector2d(0.505, 0.0)).norm() - 0.2));
    for (int i = 0; i < 3; ++i) max_dq = std::max(max_dq, std::abs(sim.state().q(i) - pt.q[i]));
    same_branch = same_branch && (sim.state().q(1) > 0) == (pt.q[1] > 0);
  });
  std::printf("moved crank: max distance from its circle %.2e, max |q - q_plan| %.3f rad\n", max_radial, max_dq);
  EXPECT_LT(r.max_rt_task_error, 1e-6);
  EXPECT_LT(max_radial, 1e-4);
  EXPECT_TRUE(same_branch);
  EXPECT_LT(max_dq, 0.1);
}

// Passive compliance: the block task's end pushed 5 mm into a stiff wall. The contact force is
// the commanded error over the end effector's compliance along x (plus the wall's own):
// planned C_x vs every VSA at its minimum compliance.
TEST(Feedforward, WallForceFollowsThePlannedCompliance) {
  LoopSetup s = Block();
  s.env = "block_end_wall.yaml";
  s.offset = {0.005, 0.0};
  s.hold_ticks = 2000;
  Eigen::VectorXd q_end;
  const LoopResult planned = PlayLoop(s, [&](const Simulator&, const pcc_plan_point_t& pt) {
    q_end = Eigen::Map<const Eigen::VectorXd>(pt.q, 6);
  });
  ASSERT_EQ(q_end.size(), 6);
  s.min_compliance = 1;
  const LoopResult stiff = PlayLoop(s);
  // C_x,11 = (J C_q J^T)_11 (2.15) at the end: planned (the task's 0.1) and with q_c = q_c,min
  const TaskSpec spec = LoadTaskFile(PCC_SOURCE_DIR "/tasks/block_3r.yaml");
  const Model model = MakeModel(spec);
  const Eigen::MatrixXd J = model.Jacobian(q_end).topLeftCorner(2, 3);
  double c11 = 0.0, c11_min = 0.0;
  for (int i = 0; i < 3; ++i) {
    c11 += J(0, i) * J(0, i) * q_end(3 + i);
    c11_min += J(0, i) * J(0, i) * model.arm().vsa[i].qc_min;
  }
  const double wall = 1.0 / 100000.0;  // the wall's own compliance, sim/env/block_end_wall.yaml
  const double f_planned = -planned.force_end.x(), f_stiff = -stiff.force_end.x();
  std::printf("wall: force %.4g (planned C11 %.4g), %.4g (minimum C11 %.3g): ratio %.0f, compliance ratio %.0f\n",
              f_planned, c11, f_stiff, c11_min, f_stiff / f_planned, (c11 + wall) / (c11_min + wall));
  EXPECT_NEAR(c11, 0.1, 1e-6);
  // measured: 2.1 % below and 0.8 % above the linear spring estimate d / (C11 + 1 / k_wall)
  EXPECT_NEAR(f_planned, 0.005 / (c11 + wall), 0.05 * 0.005 / (c11 + wall));
  EXPECT_NEAR(f_stiff, 0.005 / (c11_min + wall), 0.05 * 0.005 / (c11_min + wall));
}

}  // namespace
}  // namespace pcc
