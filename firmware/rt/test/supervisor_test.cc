// Supervisor transitions, alone and inside the runtime over the loopback transport.
#include <cmath>
#include <cstring>

#include "rt_test_util.h"

extern "C" {
#include "pcc_actuator_cmd_t.h"
#include "pcc_joint_state_t.h"
#include "pcc_rt_status_t.h"
}

namespace {

pcc_supervisor_t MakeSupervisor() {
  pcc_sup_cfg_t cfg;
  pcc_sup_cfg_default(&cfg);
  pcc_supervisor_t s;
  EXPECT_EQ(pcc_supervisor_init(&s, &cfg), PCC_RT_OK);
  return s;
}

int Step(pcc_supervisor_t* s, int fresh, int bad = 0, int failed = 0) {
  const pcc_sup_input_t in = {fresh, bad, failed, 0};
  return pcc_supervisor_process(s, &in, 1000);
}

TEST(Supervisor, InitWaitsForAValidState) {
  pcc_supervisor_t s = MakeSupervisor();
  for (int i = 0; i < 50; ++i) EXPECT_EQ(Step(&s, 0), PCC_SUP_INIT);
  EXPECT_EQ(Step(&s, 1, 1), PCC_SUP_INIT);  // a bad frame in the same tick: not yet
  EXPECT_EQ(Step(&s, 1), PCC_SUP_RUN);
}

TEST(Supervisor, StaleStateHoldsAfterTwentyTicks) {
  pcc_supervisor_t s = MakeSupervisor();
  Step(&s, 1);
  int ticks = 0;
  while (Step(&s, 0) == PCC_SUP_RUN) ++ticks;
  EXPECT_EQ(ticks + 1, 20);
  EXPECT_EQ(s.state, PCC_SUP_HOLD);
  EXPECT_EQ(s.reason, PCC_SUP_REASON_STALE);
}

TEST(Supervisor, BadFrameOrFailedTickHolds) {
  pcc_supervisor_t s = MakeSupervisor();
  Step(&s, 1);
  EXPECT_EQ(Step(&s, 1, 1), PCC_SUP_HOLD);
  EXPECT_EQ(s.reason, PCC_SUP_REASON_BAD_FRAME);
  s = MakeSupervisor();
  Step(&s, 1);
  EXPECT_EQ(Step(&s, 1, 0, 1), PCC_SUP_HOLD);
  EXPECT_EQ(s.reason, PCC_SUP_REASON_TICK);
}

TEST(Supervisor, HoldResumesAfterCleanTicksAndFaultsWhenItLasts) {
  pcc_supervisor_t s = MakeSupervisor();
  Step(&s, 1);
  Step(&s, 1, 1);
  for (int i = 0; i < 99; ++i) ASSERT_EQ(Step(&s, 1), PCC_SUP_HOLD);
  EXPECT_EQ(Step(&s, 1), PCC_SUP_RUN);
  Step(&s, 1, 1);
  int ticks = 1;
  while (Step(&s, 0) == PCC_SUP_HOLD) ++ticks;
  EXPECT_EQ(s.state, PCC_SUP_FAULT);
  EXPECT_EQ(ticks, 1000);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(Step(&s, 1), PCC_SUP_FAULT);  // latched
}

// Two clocks: states arriving every other tick (jitter) still resume; every fourth tick do not.
TEST(Supervisor, HoldResumesThroughJitterButNotThroughGaps) {
  pcc_supervisor_t s = MakeSupervisor();
  Step(&s, 1);
  Step(&s, 1, 1);  // HOLD
  int k = 0;
  while (Step(&s, k % 2 == 0) == PCC_SUP_HOLD && k < 1000) ++k;
  EXPECT_EQ(s.state, PCC_SUP_RUN);
  EXPECT_LE(k, 101);
  Step(&s, 1, 1);  // HOLD again
  for (k = 0; k < 999; ++k) ASSERT_EQ(Step(&s, k % 4 == 0), PCC_SUP_HOLD) << k;
  EXPECT_EQ(Step(&s, 1), PCC_SUP_FAULT);
}

TEST(Supervisor, RefusesBadArguments) {
  pcc_sup_cfg_t cfg;
  pcc_sup_cfg_default(&cfg);
  cfg.stale_ticks = 0;
  pcc_supervisor_t s;
  EXPECT_EQ(pcc_supervisor_init(&s, &cfg), PCC_RT_ERR_ARG);
  EXPECT_EQ(pcc_supervisor_init(nullptr, &cfg), PCC_RT_ERR_ARG);
  s = MakeSupervisor();
  EXPECT_EQ(pcc_supervisor_process(&s, nullptr, 1000), PCC_RT_ERR_ARG);
}

TEST(Runtime, StaleStateHoldsWithinTwentyTicksAndKeepsTheLastCommand) {
  LoopRuntime r;
  ASSERT_TRUE(r.Start());
  EXPECT_EQ(r.Run(100, true), PCC_SUP_RUN);
  const pcc_actuator_cmd_t before = r.LastCommand();
  int ticks = 0, state = PCC_SUP_RUN;
  while (state == PCC_SUP_RUN && ticks < 100) {
    state = pcc_runtime_process(&r.rt, 1000);
    ++ticks;
  }
  EXPECT_EQ(state, PCC_SUP_HOLD);
  EXPECT_LE(ticks, 20);
  const pcc_actuator_cmd_t held = r.LastCommand();
  EXPECT_EQ(r.Run(50, false), PCC_SUP_HOLD);
  const pcc_actuator_cmd_t later = r.LastCommand();
  for (int i = 0; i < r.rt.tick.n; ++i) EXPECT_EQ(held.phi[i], later.phi[i]);
  EXPECT_EQ(later.state, PCC_SUP_HOLD);
  EXPECT_GT(before.tick, 0);
  pcc_rt_status_t st{};
  ASSERT_GT(pcc_rt_status_t_decode(r.loop.last_status.data, 0, r.loop.last_status.len, &st), 0);
  EXPECT_EQ(st.state, PCC_SUP_HOLD);
  EXPECT_EQ(st.reason, PCC_SUP_REASON_STALE);
  // fresh state again: RUN after resume_ticks, the plan continues where it paused
  const int64_t paused_at = r.rt.plan_index;
  EXPECT_EQ(r.Run(100, true), PCC_SUP_RUN);
  EXPECT_EQ(r.rt.plan_index, paused_at + 1);
}

TEST(Runtime, NonFiniteOutOfOrderAndMalformedFramesHold) {
  for (int kind = 0; kind < 3; ++kind) {
    LoopRuntime r;
    ASSERT_TRUE(r.Start());
    ASSERT_EQ(r.Run(10, true), PCC_SUP_RUN);
    if (kind == 0) {
      r.SendState(1.0);
    } else if (kind == 1) {
      r.SendState(0.0, 3);  // seq 3 after 10
    } else {
      const uint8_t junk[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
      ASSERT_EQ(pcc_loop_inject(&r.loop, PCC_CH_JOINT_STATE, junk, sizeof junk), PCC_RT_OK);
    }
    EXPECT_EQ(pcc_runtime_process(&r.rt, 1000), PCC_SUP_HOLD) << "kind " << kind;
    EXPECT_EQ(r.rt.sup.reason, PCC_SUP_REASON_BAD_FRAME);
    EXPECT_EQ(r.rt.bad_frames, 1);
  }
}

TEST(Runtime, PlaysThePlanToTheEndWithAnEchoPlant) {
  LoopRuntime r;
  ASSERT_TRUE(r.Start());
  r.loop.echo = 1;  // the first command (in INIT) comes back as the first state
  const int n = static_cast<int>((r.player.last + 1)) + 10;
  int state = -1;
  for (int i = 0; i < n; ++i) state = pcc_runtime_process(&r.rt, 1000);
  EXPECT_EQ(state, PCC_SUP_RUN);
  EXPECT_EQ(r.rt.plan_index, r.player.last);
  EXPECT_LT(r.rt.tick.task_error, 1e-9);
  EXPECT_EQ(r.loop.sent_cmd, n);
  EXPECT_EQ(r.loop.sent_status, n);
}

}  // namespace
