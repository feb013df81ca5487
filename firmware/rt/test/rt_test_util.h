// Shared set-up of the runtime tests (host: the freestanding modules with the host adapters):
// the shipped 3R arm file and a plan made by pcc-plan at test time (the ctest fixture
// rt.make_plan writes it; see ../CMakeLists.txt).
#pragma once

#include <gtest/gtest.h>

#include <vector>

#include <cmath>

extern "C" {
#include "pcc_actuator_cmd_t.h"
#include "pcc_joint_state_t.h"
#include "pcc_plan_file.h"
#include "pcc_rt_arm_file.h"
#include "pcc_runtime.h"
#include "pcc_transport_lcm.h"
}

struct RtFixture {
  std::vector<double> pool = std::vector<double>(1 << 18);
  pcc_rt_config_t cfg{};
  pcc_plan_store_t plan{};
  pcc_plan_player_t player{};

  // Loads the arm file and the plan (by default the block plan and its arm); returns false
  // (with a gtest failure) otherwise.
  bool Load(const char* arm_file = PCC_RT_ARM_CONFIG, const char* plan_file = PCC_RT_PLAN) {
    char why[256];
    if (pcc_rt_arm_file_load(arm_file, &cfg, why, sizeof why) != PCC_RT_OK) {
      ADD_FAILURE() << why;
      return false;
    }
    pcc_plan_store_init(&plan, &cfg.arm, cfg.name, cfg.tick.m_p, 1000, pool.data(), pool.size());
    if (pcc_plan_file_load(&plan, plan_file) != PCC_RT_OK) {
      ADD_FAILURE() << plan.why;
      return false;
    }
    if (pcc_plan_player_init(&player, &plan, 0) != PCC_RT_OK) {
      ADD_FAILURE() << "player refused the plan";
      return false;
    }
    return true;
  }

  // The plan at tick k (past the last: the last, at rest).
  pcc_plan_point_t At(int64_t k) {
    pcc_plan_point_t p{};
    EXPECT_EQ(pcc_plan_player_point(&player, k, &p), PCC_RT_OK);
    return p;
  }
};

// The runtime over the loopback transport, the test playing the plant.
struct LoopRuntime : RtFixture {
  pcc_transport_loop_t loop{};
  pcc_runtime_t rt{};
  int64_t seq = 0;

  bool Start() {
    if (!Load()) return false;
    pcc_sup_cfg_t sup;
    pcc_sup_cfg_default(&sup);
    return pcc_runtime_init(&rt, &player, &cfg.tick, &sup, &pcc_transport_loop_ops, &loop) ==
           PCC_RT_OK;
  }
  // msg encoded and handed to the next poll on channel
  template <typename T, typename Encode>
  void Inject(const char* channel, const T& msg, Encode encode) {
    uint8_t buf[PCC_TRANSPORT_MAX_FRAME];
    const int len = encode(buf, 0, sizeof buf, &msg);
    ASSERT_GT(len, 0);
    ASSERT_EQ(pcc_loop_inject(&loop, channel, buf, len), PCC_RT_OK);
  }
  // The state at the command (q = q_cmd), first q_p + dq0; NaN in q[1] with nan_at != 0.
  void SendState(double nan_at = 0.0, int64_t seq_override = -1, double dq0 = 0.0) {
    pcc_joint_state_t s{};
    s.seq = seq_override >= 0 ? seq_override : ++seq;
    s.n_q = rt.tick.n;
    for (int i = 0; i < rt.tick.n; ++i) s.q[i] = rt.tick.q_cmd[i];
    s.q[0] += dq0;
    if (nan_at != 0.0) s.q[1] = NAN;
    Inject(PCC_CH_JOINT_STATE, s, pcc_joint_state_t_encode);
  }
  pcc_actuator_cmd_t LastCommand() {
    pcc_actuator_cmd_t c{};
    EXPECT_GT(pcc_actuator_cmd_t_decode(loop.last_cmd.data, 0, loop.last_cmd.len, &c), 0);
    return c;
  }
  int Run(int ticks, bool with_state) {
    int state = -1;
    for (int i = 0; i < ticks; ++i) {
      if (with_state) SendState();
      state = pcc_runtime_process(&rt, 1000);
    }
    return state;
  }
};

