// The arm file into the runtime's configuration (host/pcc_rt_arm_file.h): defaults, the tick
// settings derived from the runtime section, and one-line refusals naming the key path.
#include <cmath>
#include <string>

#include "rt_test_util.h"

namespace {

const std::string kArm = R"(
arm:
  name: two
  links: [{length: 0.5, weight: 0.6}, {length: 0.5, weight: 0.4}]
  gravity: off
  vsa: {profile: linear, phi: [0, 1], compliance: [0.01, 1]}
)";

int Parse(const std::string& text, pcc_rt_config_t* cfg, std::string* why) {
  char buf[256];
  const int err = pcc_rt_arm_file_parse(text.c_str(), "t.yaml", cfg, buf, sizeof buf);
  *why = err == PCC_RT_OK ? "" : buf;
  return err;
}

TEST(RtArmFile, FillsDefaultsAndTheTickSettings) {
  pcc_rt_config_t cfg;
  std::string why;
  ASSERT_EQ(Parse(kArm, &cfg, &why), PCC_RT_OK) << why;
  EXPECT_STREQ(cfg.name, "two");
  EXPECT_EQ(cfg.arm.n_joints, 2);
  EXPECT_EQ(cfg.arm.gravity_on, 0);
  EXPECT_EQ(cfg.tick.m_p, 2);
  EXPECT_EQ(cfg.tick.gain, 200.0);
  EXPECT_EQ(cfg.tick.null_gain, 10.0);
  EXPECT_EQ(cfg.tick.weight, PCC_TICK_W_ACTUATOR);
  EXPECT_TRUE(std::isinf(cfg.arm.qp_max[0]));
  EXPECT_TRUE(std::isinf(cfg.tick.qd_max[3]));
  EXPECT_EQ(cfg.tick.phi_min[0], -2.0 * M_PI);  // primary motor range by default
  EXPECT_EQ(cfg.tick.phi_max[2], 1.0);          // VSA actuator range from arm.vsa.phi
  EXPECT_EQ(cfg.tick.phi_rate[3], 10.0);
  EXPECT_EQ(cfg.tick.arm, &cfg.arm);
  EXPECT_EQ(cfg.tick.feedforward, PCC_TICK_FF_STATIC);  // no dynamics section
  EXPECT_EQ(cfg.has_dynamics, 0);
  EXPECT_EQ(cfg.limits.offset_position, 0.01);  // pcc_input_limits_default
  EXPECT_EQ(cfg.limits.state_actuator_rate, 5 * 10.0);
  EXPECT_EQ(cfg.limits.refusals_hold, 10);

  ASSERT_EQ(Parse(kArm + R"(
runtime:
  input_limits:
    offset: {position: 0.002, compliance_step: 1e9}
    joint_state: {margin: {angle: 0.2}, rate: {actuator: 30}}
    refusals_hold: 3
    refusals_window: 50
)", &cfg, &why), PCC_RT_OK) << why;
  EXPECT_EQ(cfg.limits.offset_position, 0.002);
  EXPECT_EQ(cfg.limits.offset_position_step, 0.0005);
  EXPECT_EQ(cfg.limits.offset_compliance_step, 1e9);
  EXPECT_EQ(cfg.limits.state_margin_angle, 0.2);
  EXPECT_EQ(cfg.limits.state_margin_compliance, 0.1);
  EXPECT_EQ(cfg.limits.state_actuator_rate, 30.0);
  EXPECT_EQ(cfg.limits.refusals_hold, 3);
  EXPECT_EQ(cfg.limits.refusals_window, 50);

  ASSERT_EQ(Parse(kArm + R"(
runtime:
  criterion: joint
  gain: 50
  joint_rate: {angle: 2, compliance: 3}
  actuator: {primary: [-pi, pi], rate: 4}
  dynamics: {link_inertia: [0.5, 0.25], joint_damping: 0.05, actuator_time_constant: 0.005}
)", &cfg, &why), PCC_RT_OK) << why;
  EXPECT_EQ(cfg.tick.weight, PCC_TICK_W_JOINT);
  EXPECT_EQ(cfg.tick.gain, 50.0);
  EXPECT_EQ(cfg.tick.qd_max[1], 2.0);
  EXPECT_EQ(cfg.tick.qd_max[2], 3.0);
  EXPECT_EQ(cfg.tick.phi_max[1], M_PI);
  EXPECT_EQ(cfg.tick.phi_rate[0], 4.0);
  EXPECT_EQ(cfg.tick.feedforward, PCC_TICK_FF_DYNAMIC);  // the default with dynamics
  EXPECT_EQ(cfg.has_dynamics, 1);
  EXPECT_EQ(cfg.tick.inertia.mass[0], 0.6);  // mass = weight with unit gravitational acceleration
  EXPECT_EQ(cfg.tick.inertia.inertia[1], 0.25);
  EXPECT_EQ(cfg.tick.joint_damping, 0.05);
  EXPECT_EQ(cfg.tick.actuator_lag_s, 0.005);
  // general coordinates (x, y, psi and the 3 x 3 compliance) need five joints
  ASSERT_EQ(Parse("arm: {links: [{length: 0.2}, {length: 0.2}, {length: 0.2}, {length: 0.2}, {length: 0.2}],"
                  " vsa: {profile: linear, phi: [0, 1], compliance: [0.01, 1]}}\nruntime: {coordinates: general}",
                  &cfg, &why), PCC_RT_OK) << why;
  EXPECT_EQ(cfg.tick.m_p, 3);

  ASSERT_EQ(Parse(kArm + "runtime: {dynamics: {link_mass: [1.2, 1]}, feedforward: static}", &cfg, &why),
            PCC_RT_OK) << why;
  EXPECT_EQ(cfg.tick.feedforward, PCC_TICK_FF_STATIC);
  EXPECT_DOUBLE_EQ(cfg.tick.inertia.inertia[0], 1.2 * 0.25 / 12.0);  // m l^2 / 12
}

TEST(RtArmFile, RefusesWithOneLineNamingTheKey) {
  const struct {
    std::string text;
    const char* expect;
  } bad[] = {
      {"arm: {links: [{length: 0.5}]}", "t.yaml: arm: missing key 'vsa'"},
      {"runtime: {gain: 1}", "t.yaml: arm file: missing key 'arm'"},
      {kArm + "extra: 1", "t.yaml: arm file: unknown key 'extra' (allowed: arm, runtime)"},
      {"arm: {links: [{length: -1}], vsa: {profile: linear, phi: [0, 1], compliance: [0.1, 1]}}",
       "t.yaml: arm.links[0].length: must be > 0, got -1"},
      {"arm: {links: [{length: 1}], vsa: {profile: linear, phi: [1, 0], compliance: [0.1, 1]}}",
       "t.yaml: arm.vsa.phi: limits need min < max"},
      {kArm + "runtime: {gain: -1}", "t.yaml: runtime.gain: must be >= 0, got -1"},
      {kArm + "runtime: {coordinates: spatial}", "t.yaml: runtime.coordinates: expected particle or general, got 'spatial'"},
      {kArm + "runtime: {coordinates: general}",
       "t.yaml: runtime.coordinates: general tasks have 9 task coordinates, the arm's 2 joints give 4 joint coordinates:"
       " no redundancy (needs at least 5 joints)"},
      {kArm + "runtime: {criterion: {diagonal: [1, 1, 1, 1]}}", "t.yaml: runtime.criterion: expected a word"},
      {kArm + "runtime: {joint_rate: {angle: 0}}", "t.yaml: runtime.joint_rate.angle: must be > 0, got 0"},
      {kArm + "runtime: {actuator: {primary: [1, -1]}}", "t.yaml: runtime.actuator.primary: limits need min < max"},
      {kArm + "runtime: {actuator: {rate: 0}}", "t.yaml: runtime.actuator.rate: must be > 0, got 0"},
      {kArm + "runtime: {dynamics: {link_mass: [1]}}",
       "t.yaml: runtime.dynamics.link_mass: number of entries: expected 2, got 1"},
      {kArm + "runtime: {dynamics: {link_inertia: [1, -2]}}", "t.yaml: runtime.dynamics.link_inertia[1]: must be >= 0, got -2"},
      {kArm + "runtime: {dynamics: {joint_damping: -1}}", "t.yaml: runtime.dynamics.joint_damping: must be >= 0, got -1"},
      {kArm + "runtime: {dynamics: {lag: 1}}", "t.yaml: runtime.dynamics: unknown key 'lag'"},
      {kArm + "runtime: {feedforward: dynamic}", "t.yaml: runtime.feedforward: dynamic needs a runtime.dynamics section"},
      {kArm + "runtime: {feedforward: fast}", "t.yaml: runtime.feedforward: expected static, dynamic or none, got 'fast'"},
      {"arm: {name: a-name-of-more-than-31-characters, links: [{length: 1}],"
       " vsa: {profile: linear, phi: [0, 1], compliance: [0.1, 1]}}",
       "t.yaml: arm.name: expected at most 31 characters, got 33"},
      {"arm: {links: [{length: 1, transmission: 2}], vsa: {profile: linear, phi: [0, 1], compliance: [0.1, 1]}}",
       "t.yaml: arm.links[0].transmission: kinematic-only arms have no arm file"},
      {kArm + "runtime: {input_limits: {offset: {position: 0}}}", "t.yaml: runtime.input_limits.offset.position: must be > 0, got 0"},
      {kArm + "runtime: {input_limits: {offset: {size: 1}}}", "t.yaml: runtime.input_limits.offset: unknown key 'size'"},
      {kArm + "runtime: {input_limits: {joint_state: {rate: {angle: .nan}}}}",
       "t.yaml: runtime.input_limits.joint_state.rate.angle: expected a number, got '.nan'"},
      {kArm + "runtime: {input_limits: {refusals_hold: 2.5}}",
       "t.yaml: runtime.input_limits.refusals_hold: expected a whole count in [1, 1000000]"},
      {"arm: [1, 2\n", "t.yaml: YAML: line "},
      {"", "t.yaml: empty arm file"},
  };
  for (const auto& b : bad) {
    pcc_rt_config_t cfg;
    std::string why;
    EXPECT_EQ(Parse(b.text, &cfg, &why), PCC_RT_ERR_ARG) << b.text;
    EXPECT_EQ(why.rfind(b.expect, 0), 0u) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos);
  }
}

TEST(RtArmFile, LoadNamesTheFile) {
  pcc_rt_config_t cfg;
  char why[256];
  EXPECT_EQ(pcc_rt_arm_file_load("/nonexistent/arm.yaml", &cfg, why, sizeof why), PCC_RT_ERR_IO);
  EXPECT_STREQ(why, "/nonexistent/arm.yaml: cannot open");
  ASSERT_EQ(pcc_rt_arm_file_load(PCC_RT_ARM_CONFIG, &cfg, why, sizeof why), PCC_RT_OK) << why;
  EXPECT_STREQ(cfg.name, "anthropomorphic-3r");
  EXPECT_EQ(cfg.tick.phi_max[0], 2.0 * M_PI);
  EXPECT_EQ(cfg.tick.feedforward, PCC_TICK_FF_DYNAMIC);
  pcc_tick_ff_t ff = PCC_TICK_FF_STATIC;
  EXPECT_EQ(pcc_rt_feedforward_parse("none", &ff), PCC_RT_OK);
  EXPECT_EQ(ff, PCC_TICK_FF_NONE);
  EXPECT_EQ(pcc_rt_feedforward_parse("fast", &ff), PCC_RT_ERR_ARG);
}

}  // namespace
