// The closed loop over CAN frames in process: the runtime's CAN transport and the simulator's CAN
// node on the two ends of a socketpair(AF_UNIX, SOCK_SEQPACKET) that carries struct can_frame
// bytes as a raw CAN socket does (this kernel has no CAN), ticked in lock step, playing the
// shipped block task's 10 s plan (fixture sim.make_plan).
#include "sim_can.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "../../firmware/rt/test/rt_test_util.h"
#include "model/errors.h"
#include "model/initial_config.h"
#include "model/task_file.h"

extern "C" {
#include "pcc_transport_can.h"
}

namespace pcc {
namespace {

int OpenPair(void* user, const char*, pcc_can_mode_t, pcc_can_role_t) { return *static_cast<int*>(user); }

// The block plan's runtime on one end of the socketpair, the simulator's CAN node on the other.
class SimCan : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fx.Load());
    ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, sv), 0);
    ASSERT_EQ(pcc_transport_can_init(&can, &fx.cfg.arm, PCC_CAN_CLASSIC, 1000), PCC_RT_OK);
    can.open_fn = OpenPair;
    can.open_user = &sv[0];
    ASSERT_EQ(pcc_transport_can_ops.open(&can, "pair"), PCC_RT_OK);
    opened = true;
    fx.cfg.tick.feedforward = PCC_TICK_FF_STATIC;  // as sim_lcm_test.cc: the plan starts moving
    pcc_sup_cfg_default(&sup);
    ASSERT_EQ(pcc_runtime_init(&rt, &fx.player, &fx.cfg.tick, &sup, &pcc_transport_can_ops, &can), PCC_RT_OK);
  }
  void TearDown() override {
    if (opened) pcc_transport_can_ops.close(&can);
    if (sv[1] >= 0) close(sv[1]);
  }

  RtFixture fx;
  const TaskSpec spec = LoadTaskFile(PCC_RT_TASK);
  const Model model = MakeModel(spec);
  Simulator sim{model, StartConfiguration(spec, model).q, Environment{}, PlantParams{}, SimOptions{}};
  int sv[2] = {-1, -1};
  bool opened = false;
  pcc_transport_can_t can;
  pcc_sup_cfg_t sup;
  pcc_runtime_t rt;
};

TEST_F(SimCan, RuntimeAndSimulatorPlayTheBlockPlanOverCanFrames) {
  SimCanNode node(&sim, sv[1], PCC_CAN_CLASSIC, nullptr, nullptr);
  const double lsb_p = pcc_can_field_lsb(pcc_can_field(PCC_CAN_CLASSIC, 0));
  const double lsb_c = pcc_can_field_lsb(pcc_can_field(PCC_CAN_CLASSIC, 1));
  double max_p = 0.0, max_c = 0.0, max_plan_error = 0.0;
  const int n = model.n_p();
  const int ticks = static_cast<int>((fx.player.last + 1)) + 500;
  for (int k = 0; k < ticks; ++k) {
    ASSERT_TRUE(node.Step());
    ASSERT_GE(pcc_runtime_process(&rt, 1000), 0);
    ASSERT_GE(node.Receive(), 0);
    // the command in force is this tick's, decoded from the frames
    ASSERT_EQ(sim.last_tick(), rt.tick_count - 1);
    for (int j = 0; j < n; ++j) {
      max_p = std::max(max_p, std::fabs(sim.phi_cmd()(j) - rt.tick.phi_cmd[j]));
      max_c = std::max(max_c, std::fabs(sim.phi_cmd()(n + j) - rt.tick.phi_cmd[n + j]));
    }
    if (k < 10) continue;
    const int64_t i = std::min<int64_t>(rt.plan_index - 1, fx.player.last);
    pcc_plan_point_t pt;
    pt = fx.At(i);
    max_plan_error = std::max(max_plan_error, (sim.EndEffector() - Eigen::Vector2d(pt.x[0], pt.x[1])).norm());
  }
  std::printf("over CAN: max |phi_p - cmd| %.3g, |phi_c - cmd| %.3g rad; max |p - x_plan| %.3g; frames tx %lld rx %lld\n",
              max_p, max_c, max_plan_error, static_cast<long long>(can.stats.frames_tx),
              static_cast<long long>(can.stats.frames_rx));
  EXPECT_LE(max_p, lsb_p / 2 + 1e-12);  // 6.1e-5 rad
  EXPECT_LE(max_c, lsb_c / 2 + 1e-12);  // 1.5e-5 rad
  EXPECT_EQ(rt.sup.state, PCC_SUP_RUN);
  EXPECT_EQ(rt.bad_frames, 0);
  EXPECT_EQ(rt.plan_index, fx.player.last);
  EXPECT_EQ(sim.counters().commands, ticks);
  EXPECT_EQ(sim.counters().ignored(), 0);
  EXPECT_EQ(node.counters().commands, ticks);
  EXPECT_EQ(node.counters().states_tx, ticks);
  EXPECT_EQ(node.rx_stats().hold, 0);
  EXPECT_EQ(node.rx_stats().lost, 0);
  EXPECT_EQ(can.rx.stats.hold, 0);
  EXPECT_EQ(can.rx.stats.lost, 0);
  // heartbeats: the three drives every 100 ms; they and the states are all the runtime read
  // (but the last command's answer, 3 frames still on their way)
  EXPECT_EQ(can.stats.frames_rx, node.counters().frames_tx - 3);
  EXPECT_EQ(node.counters().frames_rx, can.stats.frames_tx);
  // the bound of the LCM loop in free space (sim_lcm_test.cc, RuntimeAndPlantFollowTheBlockPlan)
  EXPECT_LT(max_plan_error, 3e-2);
}

// Authenticated CAN FD both ways with the same key: the plan plays as without; with another key
// on the plant no command is applied (each counted), no state is sent, and the runtime never
// leaves INIT; the refusals hold nothing.
TEST_F(SimCan, AuthenticatedFdPlaysAndAWrongKeyIsRefused) {
  for (const bool same : {true, false}) {
    int pv[2] = {-1, -1};
    ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, pv), 0);
    pcc_transport_can_t fd_can;
    ASSERT_EQ(pcc_transport_can_init(&fd_can, &fx.cfg.arm, PCC_CAN_FD, 1000), PCC_RT_OK);
    fd_can.open_fn = OpenPair;
    fd_can.open_user = &pv[0];
    uint8_t key[PCC_CAN_SECOC_KEY_LEN], other[PCC_CAN_SECOC_KEY_LEN];
    for (int i = 0; i < PCC_CAN_SECOC_KEY_LEN; ++i) key[i] = static_cast<uint8_t>(3 * i + 1), other[i] = static_cast<uint8_t>(3 * i + 2);
    ASSERT_EQ(pcc_transport_can_set_key(&fd_can, key), PCC_RT_OK);
    ASSERT_EQ(pcc_transport_can_ops.open(&fd_can, "pair"), PCC_RT_OK);
    Simulator fd_sim{model, StartConfiguration(spec, model).q, Environment{}, PlantParams{}, SimOptions{}};
    SimCanNode node(&fd_sim, pv[1], PCC_CAN_FD, nullptr, nullptr);
    node.SetAuthKey(same ? key : other);
    pcc_runtime_t fd_rt;
    ASSERT_EQ(pcc_runtime_init(&fd_rt, &fx.player, &fx.cfg.tick, &sup, &pcc_transport_can_ops, &fd_can), PCC_RT_OK);
    const int ticks = 1500;
    for (int k = 0; k < ticks; ++k) {
      ASSERT_TRUE(node.Step());
      pcc_runtime_process(&fd_rt, 1000);
      ASSERT_GE(node.Receive(), 0);
    }
    if (same) {
      EXPECT_EQ(fd_rt.sup.state, PCC_SUP_RUN);
      EXPECT_EQ(fd_rt.bad_frames, 0);
      EXPECT_EQ(node.counters().commands, ticks);
      EXPECT_EQ(node.counters().auth_refused, 0);
      EXPECT_EQ(fd_can.stats.auth_refused, 0);
      EXPECT_EQ(fd_can.stats.states, ticks - 1);
    } else {
      EXPECT_EQ(fd_rt.sup.state, PCC_SUP_INIT);  // no state ever verified: it never ran
      EXPECT_EQ(fd_rt.bad_frames, 0);
      EXPECT_EQ(node.counters().commands, 0);
      EXPECT_EQ(node.rx_stats().auth_mac, ticks);
      EXPECT_EQ(node.rx_stats().hold, 0);
      EXPECT_EQ(fd_can.stats.states, 0);
      EXPECT_EQ(fd_can.rx.stats.bad_crc + fd_can.rx.stats.bad_dlc, 0);
    }
    pcc_transport_can_ops.close(&fd_can);
    close(pv[1]);
  }
  // classic CAN has no room for a MAC
  SimCanNode classic(&sim, sv[1], PCC_CAN_CLASSIC, nullptr, nullptr);
  uint8_t key[PCC_CAN_SECOC_KEY_LEN] = {1};
  EXPECT_THROW(classic.SetAuthKey(key), InputError);
}

// pcc-sim --link-loss-at S:D over CAN: the plant is silent for 300 ticks in the middle of the
// plan. The runtime holds 20 (or 21) ticks after the last state, times the three drives'
// heartbeats out (250 ms), restarts the receiver's sequence when the states return and plays
// the plan to its end after 100 clean ticks.
TEST_F(SimCan, ASilenceOfThePlantHoldsThenThePlanResumes) {
  SimCanNode node(&sim, sv[1], PCC_CAN_CLASSIC, nullptr, nullptr);
  constexpr int kFrom = 1000, kFor = 300;
  int hold_at = -1, run_again_at = -1;
  const int ticks = static_cast<int>((fx.player.last + 1)) + 1000;
  for (int k = 0; k < ticks; ++k) {
    node.Mute(k >= kFrom && k < kFrom + kFor);
    ASSERT_TRUE(node.Step());
    ASSERT_GE(pcc_runtime_process(&rt, 1000), 0);
    ASSERT_GE(node.Receive(), 0);
    if (k >= kFrom && hold_at < 0 && rt.sup.state == PCC_SUP_HOLD) hold_at = k;
    if (hold_at >= 0 && run_again_at < 0 && rt.sup.state == PCC_SUP_RUN) run_again_at = k;
    ASSERT_NE(rt.sup.state, PCC_SUP_FAULT) << "tick " << k;
  }
  // the last state answered tick kFrom - 1's command; stale from tick kFrom on
  EXPECT_GE(hold_at - (kFrom - 1), 20);
  EXPECT_LE(hold_at - (kFrom - 1), 21);
  EXPECT_GE(run_again_at, kFrom + kFor + 100);
  EXPECT_LE(run_again_at, kFrom + kFor + 102);
  EXPECT_EQ(can.rx.stats.hb_timeout, 3);  // each drive's heartbeat once
  EXPECT_EQ(can.rx.stats.resync, 3);  // each drive's state frame sequence once
  EXPECT_EQ(rt.sup.state, PCC_SUP_RUN);
  EXPECT_EQ(rt.plan_index, fx.player.last);
  EXPECT_EQ(node.counters().commands, ticks);  // the plant heard every command while silent
}

}  // namespace
}  // namespace pcc
