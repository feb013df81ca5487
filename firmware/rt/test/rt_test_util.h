// Shared set-up of the runtime tests (host: the freestanding modules with the host adapters):
// the shipped 3R arm file and a plan made by pcc-plan at test time (the ctest fixture
// rt.make_plan writes it; see ../CMakeLists.txt).
#pragma once

#include <gtest/gtest.h>

#include <vector>

extern "C" {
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
