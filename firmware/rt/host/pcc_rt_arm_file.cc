// The arm file into the runtime's plain configuration; every C++ exception stops here.
#include "pcc_rt_arm_file.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <new>
#include <string>

#include "model/arm_file.h"
#include "model/errors.h"

namespace {

pcc_tick_ff_t ToTick(pcc::Feedforward f) {
  switch (f) {
    case pcc::Feedforward::kDynamic: return PCC_TICK_FF_DYNAMIC;
    case pcc::Feedforward::kNone: return PCC_TICK_FF_NONE;
    case pcc::Feedforward::kStatic: break;
  }
  return PCC_TICK_FF_STATIC;
}

// The name goes into the plan store's one-line refusals and is compared with the plan header's
// NUL-padded 32 bytes.
void CheckName(const std::string& name) {
  if (name.size() >= PCC_RT_ARM_NAME_LEN) {
    throw pcc::InputError("arm.name: expected at most " + std::to_string(PCC_RT_ARM_NAME_LEN - 1) +
                          " characters, got " + std::to_string(name.size()));
  }
  for (char c : name) {
    if (c < 0x20 || c > 0x7e) throw pcc::InputError("arm.name: expected printable ASCII");
  }
}

// The tick's settings from the runtime section; cfg->arm must have passed pcc_arm_init.
void FillTick(const pcc::RuntimeSpec& rt, pcc_rt_config_t* cfg) {
  pcc_tick_cfg_t& t = cfg->tick;
  const pcc_arm_t& arm = cfg->arm;
  const int n = arm.n_joints;
  t.arm = &cfg->arm;
  t.m_p = rt.m_p;
  t.weight = rt.criterion == pcc::Criterion::kJoint ? PCC_TICK_W_JOINT : PCC_TICK_W_ACTUATOR;
  t.gain = rt.gain;
  t.null_gain = rt.null_gain;
  t.feedforward = ToTick(rt.feedforward);
  t.joint_damping = rt.joint_damping;
  t.actuator_lag_s = rt.actuator_time_constant;
  cfg->has_dynamics = rt.has_dynamics ? 1 : 0;
  pcc_link_inertia_default(&arm, &t.inertia);
  for (int i = 0; i < rt.link_mass.size(); ++i) {
    t.inertia.mass[i] = rt.link_mass(i);
    t.inertia.inertia[i] = rt.link_mass(i) * arm.link_length[i] * arm.link_length[i] / 12.0;
  }
  for (int i = 0; i < rt.link_inertia.size(); ++i) t.inertia.inertia[i] = rt.link_inertia(i);
  for (int i = 0; i < n; ++i) {
    t.qd_max[i] = rt.angle_rate;
    t.qd_max[n + i] = rt.compliance_rate;
    t.phi_min[i] = rt.primary_min;
    t.phi_max[i] = rt.primary_max;
    t.phi_min[n + i] = arm.vsa[i].phi_min;
    t.phi_max[n + i] = arm.vsa[i].phi_max;
    t.phi_rate[i] = t.phi_rate[n + i] = rt.actuator_rate;
  }
}

// runtime.input_limits over the runtime's defaults.
void FillLimits(const pcc::InputLimitsSpec& s, pcc_rt_config_t* cfg) {
  double rate = 0.0;
  for (int i = 0; i < 2 * cfg->arm.n_joints; ++i) rate = std::max(rate, cfg->tick.phi_rate[i]);
  pcc_input_limits_t& l = cfg->limits;
  pcc_input_limits_default(&l, rate);
  l.offset_position = s.offset_position.value_or(l.offset_position);
  l.offset_position_step = s.offset_position_step.value_or(l.offset_position_step);
  l.offset_compliance = s.offset_compliance.value_or(l.offset_compliance);
  l.offset_compliance_step = s.offset_compliance_step.value_or(l.offset_compliance_step);
  l.state_margin_angle = s.state_margin_angle.value_or(l.state_margin_angle);
  l.state_margin_compliance = s.state_margin_compliance.value_or(l.state_margin_compliance);
  l.state_angle_rate = s.state_angle_rate.value_or(l.state_angle_rate);
  l.state_actuator_rate = s.state_actuator_rate.value_or(l.state_actuator_rate);
  l.refusals_hold = s.refusals_hold.value_or(l.refusals_hold);
  l.refusals_window = s.refusals_window.value_or(l.refusals_window);
}

void Fill(const pcc::ArmFile& f, pcc_rt_config_t* cfg) {
  CheckName(f.arm.name);
  std::memset(cfg, 0, sizeof *cfg);
  std::snprintf(cfg->name, sizeof cfg->name, "%s", f.arm.name.c_str());
  cfg->arm = f.arm.arm;
  int bad = -1;
  const int err = pcc_arm_init(&cfg->arm, &bad);
  if (err != PCC_OK) {  // ParseArmText checked the same arm: only a core change gets here
    throw pcc::InputError(std::string("arm: ") + pcc::CoreErrorName(err));
  }
  FillTick(f.runtime, cfg);
  FillLimits(f.runtime.input_limits, cfg);
}

// Runs read(); a refusal becomes one line in why, prefixed with origin unless it has it.
template <typename Read>
int Guard(const char* origin, char* why, int why_len, Read read) {
  const std::string prefix = std::string(origin) + ": ";
  std::string line;
  try {
    read();
    return PCC_RT_OK;
  } catch (const pcc::InputError& e) {
    line = e.what();
    if (line.rfind(prefix, 0) != 0) line = prefix + line;
  } catch (const std::bad_alloc&) {
    line = prefix + "out of memory";
  }
  std::snprintf(why, static_cast<size_t>(why_len), "%s", line.c_str());
  return PCC_RT_ERR_ARG;
}

}  // namespace

extern "C" int pcc_rt_feedforward_parse(const char* word, pcc_tick_ff_t* ff) {
  if (word == nullptr || ff == nullptr) return PCC_RT_ERR_ARG;
  pcc::Feedforward f;
  if (!pcc::ParseFeedforward(word, &f)) return PCC_RT_ERR_ARG;
  *ff = ToTick(f);
  return PCC_RT_OK;
}

extern "C" int pcc_rt_arm_file_parse(const char* text, const char* origin, pcc_rt_config_t* cfg,
                                     char* why, int why_len) {
  if (text == nullptr || origin == nullptr || cfg == nullptr || why == nullptr || why_len < 1) {
    return PCC_RT_ERR_ARG;
  }
  return Guard(origin, why, why_len, [&] { Fill(pcc::ParseArmText(text, origin), cfg); });
}

extern "C" int pcc_rt_arm_file_load(const char* path, pcc_rt_config_t* cfg, char* why, int why_len) {
  if (path == nullptr || cfg == nullptr || why == nullptr || why_len < 1) return PCC_RT_ERR_ARG;
  if (!std::ifstream(path, std::ios::binary)) {
    std::snprintf(why, static_cast<size_t>(why_len), "%s: cannot open", path);
    return PCC_RT_ERR_IO;
  }
  return Guard(path, why, why_len, [&] { Fill(pcc::LoadArmFile(path), cfg); });
}
