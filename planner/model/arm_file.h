// The arm file (arms/NAME.yaml, docs/arm_format.md): one arm, its `arm:` section exactly as in a
// task file, and a `runtime:` section with the settings pcc-rt plays that arm's plans with.
#pragma once

#include <cmath>
#include <optional>
#include <string>

#include "model/task_file.h"

namespace pcc {

// How the runtime turns the corrected q into actuator commands (docs/runtime.md#feedforward).
enum class Feedforward { kStatic, kDynamic, kNone };

// runtime.input_limits (pcc_input_limits.h): each unset one keeps the runtime's default.
struct InputLimitsSpec {
  std::optional<double> offset_position, offset_position_step, offset_compliance, offset_compliance_step;
  std::optional<double> state_margin_angle, state_margin_compliance, state_angle_rate, state_actuator_rate;
  std::optional<int> refusals_hold, refusals_window;
};

struct RuntimeSpec {
  int m_p = 2;                                   // coordinates: particle 2, general 3
  Criterion criterion = Criterion::kActuator;    // W of the SNS correction: actuator or joint
  double gain = 200.0;                           // K of the task feedback, 1/s
  double null_gain = 10.0;                       // pull towards the planned q, 1/s
  double angle_rate = INFINITY;                  // |dq_p/dt| bound, rad/s
  double compliance_rate = INFINITY;             // |dq_c/dt| bound, 1/s
  double primary_min = -2.0 * M_PI;              // primary motor range, rad
  double primary_max = 2.0 * M_PI;
  double actuator_rate = 10.0;                   // every actuator's speed bound, rad/s
  bool has_dynamics = false;                     // a dynamics section was given
  VectorXd link_mass, link_inertia;              // empty: the defaults (weights; m l^2 / 12)
  double joint_damping = 0.0;                    // b, N m s / rad
  double actuator_time_constant = 0.0;           // T_a of the actuators' first-order lag, s
  Feedforward feedforward = Feedforward::kStatic;  // kDynamic by default with dynamics
  InputLimitsSpec input_limits;
};

struct ArmFile {
  std::string file;
  ArmSpec arm;  // a valid arm (pcc_arm_init passed on a copy)
  RuntimeSpec runtime;
};

// "static", "dynamic", "none"; false otherwise.
bool ParseFeedforward(const std::string& word, Feedforward* ff);

// Parses and validates an arm file; throws InputError("FILE: key.path: what") on any problem.
ArmFile LoadArmFile(const std::string& path);
// Same from YAML text (tests); `origin` names it in messages.
ArmFile ParseArmText(const std::string& text, const std::string& origin);

}  // namespace pcc
