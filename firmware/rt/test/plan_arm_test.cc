// The plan header's arm block: written from an arm, read back bit for bit, and every field of it
// named when it differs from the runtime's arm.
#include "pcc_plan_arm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "rt_test_util.h"

namespace {

struct Case {
  std::function<void(pcc_arm_t*)> change;
  std::string why;
};

// A header whose arm is arm under name.
pcc_plan_header_t MadeFor(const pcc_arm_t& arm, const char* name) {
  pcc_plan_header_t h{};
  pcc_plan_header_set_arm(&h, &arm, name);
  return h;
}

std::string Check(const pcc_plan_header_t& h, const pcc_arm_t& arm, const char* name, int* err) {
  char why[96];
  why[0] = '\0';
  *err = pcc_plan_header_check_arm(&h, &arm, name, why, sizeof why);
  return why;
}

TEST(PlanArm, TheBlockReadsBackAsTheArm) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  pcc_plan_header_t h = MadeFor(fx.cfg.arm, fx.cfg.name);
  pcc_arm_t back;
  ASSERT_EQ(pcc_plan_header_arm(&h, &back), PCC_RT_OK);
  EXPECT_EQ(pcc_arm_crc32(&back), pcc_arm_crc32(&fx.cfg.arm));
  EXPECT_STREQ(reinterpret_cast<const char*>(h.arm_name), fx.cfg.name);
  int err = 1;
  EXPECT_EQ(Check(h, fx.cfg.arm, fx.cfg.name, &err), "");
  EXPECT_EQ(err, PCC_RT_OK);
  for (int i = fx.cfg.arm.n_joints; i < PCC_MAX_JOINTS; ++i) {
    EXPECT_EQ(h.arm_link_length[i], 0.0);
    EXPECT_EQ(h.arm_qc_max[i], 0.0);
  }
  // a name of 40 characters is cut to the 31 the header holds
  const std::string long_name(40, 'x');
  pcc_plan_header_set_arm(&h, &fx.cfg.arm, long_name.c_str());
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(h.arm_name)), long_name.substr(0, 31));
  EXPECT_EQ(Check(h, fx.cfg.arm, long_name.c_str(), &err), "");
  EXPECT_EQ(Check(h, fx.cfg.arm, long_name.substr(0, 30).c_str(), &err), "the same parameters, another name");
}

TEST(PlanArm, EveryFieldThatDiffersIsNamed) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  const pcc_arm_t mine = fx.cfg.arm;  // the block arm: gravity [0, -1], joint limits +-inf
  const std::vector<Case> cases = {
      {[](pcc_arm_t* a) { a->link_length[1] = 0.44; }, "link 2 length: plan 0.44, arm file 0.43"},
      {[](pcc_arm_t* a) { a->link_length[0] = std::nextafter(0.46, 1.0); },
       "link 1 length: plan 0.46000000000000008, arm file 0.46000000000000002"},
      {[](pcc_arm_t* a) { a->link_weight[2] = 0.2; }, "link 3 weight: plan 0.2, arm file 0.11"},
      {[](pcc_arm_t* a) { a->com_fraction[0] = 0.25; }, "link 1 com: plan 0.25, arm file 0.5"},
      {[](pcc_arm_t* a) { a->qp_min[1] = -3.0; }, "joint 2 limit min: plan -3, arm file -inf"},
      {[](pcc_arm_t* a) { a->qp_max[2] = 2.5; }, "joint 3 limit max: plan 2.5, arm file inf"},
      {[](pcc_arm_t* a) { a->vsa[1].kind = PCC_VSA_LINEAR; },
       "joint 2 VSA profile: plan linear, arm file exponential"},
      {[](pcc_arm_t* a) { a->vsa[0].phi_min = 0.1; }, "joint 1 VSA phi min: plan 0.1, arm file 0"},
      {[](pcc_arm_t* a) { a->vsa[2].phi_max = 1.5; }, "joint 3 VSA phi max: plan 1.5, arm file 1.5708"},
      {[](pcc_arm_t* a) { a->vsa[1].qc_min = 0.002; }, "joint 2 VSA compliance min: plan 0.002, arm file 0.001"},
      {[](pcc_arm_t* a) { a->vsa[0].qc_max = 20.0; }, "joint 1 VSA compliance max: plan 20, arm file 10"},
      {[](pcc_arm_t* a) { a->gravity_on = 0; }, "gravity: plan off, arm file on"},
      {[](pcc_arm_t* a) { a->gravity_dir_W[0] = 1.0, a->gravity_dir_W[1] = 0.0; },
       "gravity direction x: plan 1, arm file 0"},
      {[](pcc_arm_t* a) { a->gravity_dir_W[1] = -0.9; }, "gravity direction y: plan -0.9, arm file -1"},
  };
  for (const Case& c : cases) {
    pcc_arm_t theirs = mine;
    c.change(&theirs);
    const pcc_plan_header_t h = MadeFor(theirs, fx.cfg.name);
    int err = 0;
    EXPECT_EQ(Check(h, mine, fx.cfg.name, &err), c.why);
    EXPECT_EQ(err, PCC_RT_ERR_ARM) << c.why;
  }
}

TEST(PlanArm, ADamagedBlockOrAnotherNameIsRefused) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  pcc_plan_header_t h = MadeFor(fx.cfg.arm, fx.cfg.name);
  int err = 0;
  EXPECT_EQ(Check(h, fx.cfg.arm, "another-arm", &err), "the same parameters, another name");
  EXPECT_EQ(err, PCC_RT_ERR_ARM);
  pcc_plan_header_t damaged = h;
  damaged.arm_link_weight[1] = 0.5;  // the block no longer matches the header's own CRC
  char crc[16];
  std::snprintf(crc, sizeof crc, "%08x", static_cast<unsigned>(h.arm_crc32));
  EXPECT_EQ(Check(damaged, fx.cfg.arm, fx.cfg.name, &err),
            std::string("its arm block does not match its arm_crc32 ") + crc + " (damaged header)");
  EXPECT_EQ(err, PCC_RT_ERR_CRC);
  pcc_plan_header_t more = h;
  more.n_joints = 4;
  EXPECT_EQ(Check(more, fx.cfg.arm, fx.cfg.name, &err), "joints: plan 4, arm file 3");
  EXPECT_EQ(err, PCC_RT_ERR_DIMS);
  char why[8];
  EXPECT_EQ(pcc_plan_header_check_arm(nullptr, &fx.cfg.arm, "x", why, sizeof why), PCC_RT_ERR_ARG);
  EXPECT_EQ(pcc_plan_header_check_arm(&h, &fx.cfg.arm, "x", why, 0), PCC_RT_ERR_ARG);
}

}  // namespace
