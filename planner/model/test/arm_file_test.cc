// Arm files (arms/NAME.yaml): the arm section read as the task file reads it, the runtime section's
// defaults and checks, one-line messages with key paths.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "model/arm_file.h"
#include "model/errors.h"
#include "model/yaml_fields.h"

namespace pcc {
namespace {

std::string Message(const std::string& text) {
  try {
    ParseArmText(text, "a.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

uint32_t Crc(pcc_arm_t arm) {
  int bad = -1;
  EXPECT_EQ(pcc_arm_init(&arm, &bad), PCC_OK);
  return pcc_arm_crc32(&arm);
}

// A plan carries the task's arm name and CRC; the runtime compares them with its arm file's.
TEST(ArmFile, ShippedArmsAreTheTaskFilesArms) {
  const struct {
    const char* arm;
    const char* task;
  } pairs[] = {{"arms/anthropomorphic_3r.yaml", "tasks/block_3r.yaml"},
               {"arms/anthropomorphic_3r_horizontal.yaml", "tasks/crank_3r_gamma2.yaml"},
               {"arms/anthropomorphic_3r_horizontal.yaml", "tasks/crank_3r_gamma10.yaml"}};
  for (const auto& p : pairs) {
    const ArmFile a = LoadArmFile(std::string(PCC_SOURCE_DIR "/") + p.arm);
    const TaskSpec t = LoadTaskFile(std::string(PCC_SOURCE_DIR "/") + p.task);
    EXPECT_EQ(a.arm.name, t.arm_name) << p.arm;
    EXPECT_EQ(Crc(a.arm.arm), Crc(t.arm)) << p.arm << " vs " << p.task;
    EXPECT_EQ(a.runtime.m_p, t.m_p);
    EXPECT_TRUE(a.runtime.has_dynamics);
    EXPECT_EQ(a.runtime.feedforward, Feedforward::kDynamic);
    EXPECT_EQ(a.runtime.actuator_rate, 20.0);
    EXPECT_EQ(a.runtime.primary_max, 2.0 * M_PI);
  }
}

TEST(ArmFile, DefaultsWithoutARuntimeSection) {
  const ArmFile a = ParseArmText("arm: {links: [{length: 1}], vsa: {profile: linear, phi: [0, 1], compliance: [0, 1]}}",
                                 "a.yaml");
  EXPECT_EQ(a.file, "a.yaml");
  EXPECT_EQ(a.arm.name, "arm");
  EXPECT_EQ(a.arm.arm.n_joints, 1);
  EXPECT_EQ(a.runtime.m_p, 2);
  EXPECT_EQ(a.runtime.criterion, Criterion::kActuator);
  EXPECT_EQ(a.runtime.gain, 200.0);
  EXPECT_EQ(a.runtime.null_gain, 10.0);
  EXPECT_TRUE(std::isinf(a.runtime.angle_rate) && std::isinf(a.runtime.compliance_rate));
  EXPECT_EQ(a.runtime.primary_min, -2.0 * M_PI);
  EXPECT_EQ(a.runtime.actuator_rate, 10.0);
  EXPECT_FALSE(a.runtime.has_dynamics);
  EXPECT_EQ(a.runtime.feedforward, Feedforward::kStatic);
  EXPECT_EQ(a.runtime.link_mass.size(), 0);
}

TEST(ArmFile, RejectsBadInputWithOneClearLine) {
  const std::string arm = "arm: {links: [{length: 0.5}, {length: 0.3}], vsa: {profile: exponential, phi: [0, pi/2], "
                          "compliance: [0.001, 10]}}\n";
  EXPECT_EQ(Message(arm), "");
  EXPECT_EQ(Message(arm + "runtime: {null_gain: -0.5}"), "a.yaml: runtime.null_gain: must be >= 0, got -0.5");
  EXPECT_EQ(Message(arm + "runtime: {dynamics: {link_mass: [1, 2, 3]}}"),
            "a.yaml: runtime.dynamics.link_mass: number of entries: expected 2, got 3");
  EXPECT_EQ(Message(arm + "runtime: {actuator: {primary: [-1]}}"),
            "a.yaml: runtime.actuator.primary: number of entries: expected 2, got 1");
  EXPECT_EQ(Message(arm + "runtime: {joint_rate: {angle: fast}}"),
            "a.yaml: runtime.joint_rate.angle: expected a number, got 'fast'");
  EXPECT_EQ(Message(arm + "runtime: {gain: 1, gain: 2}"), "a.yaml: runtime: duplicate key 'gain'");
  EXPECT_EQ(Message(arm + "runtime: 5"), "a.yaml: runtime: expected a mapping");
  // the arm section's messages are the task file's
  EXPECT_EQ(Message("arm: {links: [{length: 0.5}, {length: 0.3}], joint_limits: {min: [0, 0], max: [1, 0]},"
                    " vsa: {profile: linear, phi: [0, 1], compliance: [0, 1]}}"),
            "a.yaml: arm.joint_limits: joint 2 needs min < max");
  EXPECT_EQ(Message("arm: {links: [{length: 0.5}], vsa: {profile: exponential, phi: [0, 1], compliance: [0, 1]}}"),
            "a.yaml: arm.vsa.compliance: exponential profile needs min > 0");
  EXPECT_EQ(Message("arm: {links: [{length: 0.5, com: 2}], vsa: {profile: linear, phi: [0, 1], compliance: [0, 1]}}"),
            "a.yaml: arm.links[0].com: must be in [0, 1]");
  EXPECT_EQ(Message("arm: {links: [{length: 0.5}], gravity: [0, 0], vsa: {profile: linear, phi: [0, 1], "
                    "compliance: [0, 1]}}"),
            "a.yaml: arm.gravity: direction must be non-zero (or 'off')");
  EXPECT_EQ(Message("- 1\n"), "a.yaml: arm file: expected a mapping");
  EXPECT_NE(Message("arm: {links: [\x01]}").find("a.yaml: "), std::string::npos);
  EXPECT_EQ(Message("arm: {links: [\x01]}").find('\x01'), std::string::npos);
  try {
    LoadArmFile("/nonexistent/arm.yaml");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/arm.yaml: cannot open");
  }
}

TEST(ArmFile, ARuntimeSectionThatContradictsTheArmIsRefused) {
  const std::string arm = "arm: {links: [{length: 0.5}, {length: 0.3}, {length: 0.2}], joint_limits: {min: [-3, -3, -3],"
                          " max: [3, 3, 3.5]}, vsa: {profile: exponential, phi: [0, pi/2], compliance: [0.001, 10]}}\n";
  EXPECT_EQ(Message(arm), "");
  EXPECT_EQ(Message(arm + "runtime: {coordinates: general}"),
            "a.yaml: runtime.coordinates: general tasks have 9 task coordinates, the arm's 3 joints give 6 joint "
            "coordinates: no redundancy (needs at least 5 joints)");
  EXPECT_EQ(Message(arm + "runtime: {actuator: {primary: [-3.2, 3.2]}}"),
            "a.yaml: runtime.actuator.primary: [-3.2, 3.2] does not hold joint 3's limits [-3, 3.5] (arm.joint_limits)");
  EXPECT_EQ(Message(arm + "runtime: {actuator: {primary: [-3.5, 3.5]}}"), "");
  EXPECT_EQ(Message(arm + "runtime: {actuator: {rate: 20}, input_limits: {joint_state: {rate: {actuator: 19}}}}"),
            "a.yaml: runtime.input_limits.joint_state.rate.actuator: must be >= runtime.actuator.rate 20, got 19: "
            "states at the commanded speed would be refused");
  EXPECT_EQ(Message(arm + "runtime: {joint_rate: {angle: 10}, input_limits: {joint_state: {rate: {angle: 5}}}}"),
            "a.yaml: runtime.input_limits.joint_state.rate.angle: must be >= runtime.joint_rate.angle 10, got 5: "
            "states at the commanded speed would be refused");
  EXPECT_EQ(Message(arm + "runtime: {actuator: {rate: 20}, input_limits: {joint_state: {rate: {actuator: 20}}}}"), "");
}

// `arm: {file: PATH}` in a task: the arm file's arm section, exactly as if written inline.
TEST(ArmFile, ATaskNamesItsArmFile) {
  const std::string dir = (std::filesystem::path(::testing::TempDir()) / "pcc_task_arm_file").lexically_normal().string();
  std::filesystem::create_directories(dir + "/arms");
  std::filesystem::copy_file(PCC_SOURCE_DIR "/arms/anthropomorphic_3r.yaml", dir + "/arms/a.yaml",
                             std::filesystem::copy_options::overwrite_existing);
  std::string inline_task = yaml_fields::ReadText(PCC_SOURCE_DIR "/tasks/block_3r.yaml");
  const size_t begin = inline_task.find("\narm:\n") + 1, end = inline_task.find("\ntask:\n") + 1;
  ASSERT_LT(begin, end);
  auto task_with = [&](const std::string& arm_line) {
    std::string t = inline_task;
    t.replace(begin, end - begin, arm_line + "\n");
    std::ofstream(dir + "/task.yaml") << t;
    return dir + "/task.yaml";
  };
  const TaskSpec ref = LoadTaskFile(PCC_SOURCE_DIR "/tasks/block_3r.yaml");
  const TaskSpec t = LoadTaskFile(task_with("arm: {file: arms/a.yaml}"));  // relative to the task's folder
  EXPECT_EQ(t.arm_name, ref.arm_name);
  EXPECT_EQ(Crc(t.arm), Crc(ref.arm));
  EXPECT_EQ(t.arm_file, dir + "/arms/a.yaml");
  EXPECT_TRUE(ref.arm_file.empty());
  auto message = [&](const std::string& arm_line) {
    try {
      LoadTaskFile(task_with(arm_line));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string task = dir + "/task.yaml";
  EXPECT_EQ(message("arm: {file: arms/a.yaml, name: x}"), task + ": arm: unknown key 'name' (allowed: file)");
  EXPECT_EQ(message("arm: {file: arms/none.yaml}"), task + ": arm.file: " + dir + "/arms/none.yaml: cannot open");
  std::ofstream(dir + "/arms/bad.yaml") << "arm: {links: [{length: 0}], vsa: {profile: linear, phi: [0, 1], "
                                           "compliance: [0, 1]}}\n";
  EXPECT_EQ(message("arm: {file: arms/bad.yaml}"),
            task + ": arm.file: " + dir + "/arms/bad.yaml: arm.links[0].length: must be > 0, got 0");
}

}  // namespace
}  // namespace pcc
