#include "model/arm_file.h"

#include <yaml-cpp/yaml.h>

#include <sstream>

#include "model/errors.h"
#include "model/yaml_fields.h"

namespace pcc {
namespace {

using yaml_fields::CheckKeys;
using yaml_fields::Fail;
using yaml_fields::NonNegative;
using yaml_fields::Positive;
using yaml_fields::Require;
using yaml_fields::Vector;

std::string Word(const YAML::Node& n, const std::string& where) {
  if (!n.IsScalar()) Fail(where, "expected a word");
  return n.Scalar();
}

void ParseActuator(const YAML::Node& n, RuntimeSpec* rt) {
  const std::string w = "runtime.actuator";
  CheckKeys(n, w, {"primary", "rate"});
  if (n["primary"]) {
    const VectorXd r = Vector(n["primary"], w + ".primary", 2);
    if (!(r(1) > r(0))) Fail(w + ".primary", "limits need min < max");
    rt->primary_min = r(0);
    rt->primary_max = r(1);
  }
  if (n["rate"]) rt->actuator_rate = Positive(n["rate"], w + ".rate");
}

// Per-link values, each >= 0.
VectorXd LinkValues(const YAML::Node& n, const std::string& where, int n_p) {
  const VectorXd v = Vector(n, where, n_p);
  for (int i = 0; i < n_p; ++i) NonNegative(n[i], where + "[" + std::to_string(i) + "]");
  return v;
}

void ParseDynamics(const YAML::Node& n, int n_p, RuntimeSpec* rt) {
  const std::string w = "runtime.dynamics";
  CheckKeys(n, w, {"link_mass", "link_inertia", "joint_damping", "actuator_time_constant"});
  rt->has_dynamics = true;
  if (n["link_mass"]) rt->link_mass = LinkValues(n["link_mass"], w + ".link_mass", n_p);
  if (n["link_inertia"]) rt->link_inertia = LinkValues(n["link_inertia"], w + ".link_inertia", n_p);
  if (n["joint_damping"]) rt->joint_damping = NonNegative(n["joint_damping"], w + ".joint_damping");
  if (n["actuator_time_constant"]) {
    rt->actuator_time_constant = NonNegative(n["actuator_time_constant"], w + ".actuator_time_constant");
  }
}

// runtime.input_limits: every bound > 0 (.inf allowed), refusals_hold a count >= 1.
void ParseInputLimits(const YAML::Node& n, InputLimitsSpec* lim) {
  const std::string w = "runtime.input_limits";
  CheckKeys(n, w, {"offset", "joint_state", "refusals_hold", "refusals_window"});
  auto positive = [](const YAML::Node& v, const std::string& where) {
    const double x = Positive(v, where);
    return std::optional<double>(x);
  };
  if (const YAML::Node o = n["offset"]) {
    CheckKeys(o, w + ".offset", {"position", "position_step", "compliance", "compliance_step"});
    if (o["position"]) lim->offset_position = positive(o["position"], w + ".offset.position");
    if (o["position_step"]) lim->offset_position_step = positive(o["position_step"], w + ".offset.position_step");
    if (o["compliance"]) lim->offset_compliance = positive(o["compliance"], w + ".offset.compliance");
    if (o["compliance_step"]) lim->offset_compliance_step = positive(o["compliance_step"], w + ".offset.compliance_step");
  }
  if (const YAML::Node j = n["joint_state"]) {
    CheckKeys(j, w + ".joint_state", {"margin", "rate"});
    if (const YAML::Node m = j["margin"]) {
      CheckKeys(m, w + ".joint_state.margin", {"angle", "compliance"});
      if (m["angle"]) lim->state_margin_angle = positive(m["angle"], w + ".joint_state.margin.angle");
      if (m["compliance"]) lim->state_margin_compliance = positive(m["compliance"], w + ".joint_state.margin.compliance");
    }
    if (const YAML::Node r = j["rate"]) {
      CheckKeys(r, w + ".joint_state.rate", {"angle", "actuator"});
      if (r["angle"]) lim->state_angle_rate = positive(r["angle"], w + ".joint_state.rate.angle");
      if (r["actuator"]) lim->state_actuator_rate = positive(r["actuator"], w + ".joint_state.rate.actuator");
    }
  }
  auto count = [&](const char* key) {
    const double v = Positive(n[key], w + "." + key);
    if (v != std::floor(v) || v > 1e6) Fail(w + "." + key, "expected a whole count in [1, 1000000]");
    return static_cast<int>(v);
  };
  if (n["refusals_hold"]) lim->refusals_hold = count("refusals_hold");
  if (n["refusals_window"]) lim->refusals_window = count("refusals_window");
}

RuntimeSpec ParseRuntime(const YAML::Node& n, int n_p) {
  const std::string w = "runtime";
  RuntimeSpec rt;
  if (!n) return rt;
  CheckKeys(n, w, {"coordinates", "criterion", "gain", "null_gain", "joint_rate", "actuator", "dynamics",
                   "feedforward", "input_limits"});
  if (n["input_limits"]) ParseInputLimits(n["input_limits"], &rt.input_limits);
  if (n["coordinates"]) {
    const std::string c = Word(n["coordinates"], w + ".coordinates");
    if (c == "particle") rt.m_p = 2;
    else if (c == "general") rt.m_p = 3;
    else Fail(w + ".coordinates", "expected particle or general, got '" + c + "'");
  }
  if (n["criterion"]) {
    const std::string c = Word(n["criterion"], w + ".criterion");
    if (c == "actuator") rt.criterion = Criterion::kActuator;
    else if (c == "joint") rt.criterion = Criterion::kJoint;
    else Fail(w + ".criterion", "expected actuator or joint, got '" + c + "'");
  }
  if (n["gain"]) rt.gain = NonNegative(n["gain"], w + ".gain");
  if (n["null_gain"]) rt.null_gain = NonNegative(n["null_gain"], w + ".null_gain");
  if (n["joint_rate"]) {
    yaml_fields::JointRates(n["joint_rate"], "runtime.joint_rate", &rt.angle_rate, &rt.compliance_rate);
  }
  if (n["actuator"]) ParseActuator(n["actuator"], &rt);
  if (n["dynamics"]) ParseDynamics(n["dynamics"], n_p, &rt);
  // a dynamics section turns the dynamic feedforward on unless feedforward says otherwise
  rt.feedforward = rt.has_dynamics ? Feedforward::kDynamic : Feedforward::kStatic;
  if (n["feedforward"]) {
    const std::string f = Word(n["feedforward"], w + ".feedforward");
    if (!ParseFeedforward(f, &rt.feedforward)) {
      Fail(w + ".feedforward", "expected static, dynamic or none, got '" + f + "'");
    }
    if (rt.feedforward == Feedforward::kDynamic && !rt.has_dynamics) {
      Fail(w + ".feedforward", "dynamic needs a runtime.dynamics section");
    }
  }
  return rt;
}

std::string Num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// What the runtime section says about the arm must hold for the arm's kinematics and limits.
// Task coordinates are checked when the file names them (the default is reported by check-arm).
void CheckRuntimeAgainstArm(const ArmFile& f, const YAML::Node& runtime) {
  const pcc_arm_t& arm = f.arm.arm;
  const RuntimeSpec& rt = f.runtime;
  const int n_p = arm.n_joints, n_q = 2 * n_p, m_x = pcc_task_m(rt.m_p);
  if (runtime && runtime["coordinates"] && n_q <= m_x) {
    Fail("runtime.coordinates", std::string(rt.m_p == 2 ? "particle" : "general") + " tasks have " +
                                    std::to_string(m_x) + " task coordinates, the arm's " + std::to_string(n_p) +
                                    " joints give " + std::to_string(n_q) +
                                    " joint coordinates: no redundancy (needs at least " +
                                    std::to_string(m_x / 2 + 1) + " joints)");
  }
  for (int i = 0; i < n_p; ++i) {
    // the primary motor sets the link angle through the spring: it must reach every allowed angle
    const bool finite = std::isfinite(arm.qp_min[i]) && std::isfinite(arm.qp_max[i]);
    if (finite && (arm.qp_min[i] < rt.primary_min || arm.qp_max[i] > rt.primary_max)) {
      Fail("runtime.actuator.primary", "[" + Num(rt.primary_min) + ", " + Num(rt.primary_max) +
                                           "] does not hold joint " + std::to_string(i + 1) + "'s limits [" +
                                           Num(arm.qp_min[i]) + ", " + Num(arm.qp_max[i]) + "] (arm.joint_limits)");
    }
  }
  const InputLimitsSpec& lim = rt.input_limits;
  const std::string w = "runtime.input_limits.joint_state.rate";
  if (lim.state_actuator_rate && *lim.state_actuator_rate < rt.actuator_rate) {
    Fail(w + ".actuator", "must be >= runtime.actuator.rate " + Num(rt.actuator_rate) + ", got " +
                              Num(*lim.state_actuator_rate) + ": states at the commanded speed would be refused");
  }
  if (lim.state_angle_rate && std::isfinite(rt.angle_rate) && *lim.state_angle_rate < rt.angle_rate) {
    Fail(w + ".angle", "must be >= runtime.joint_rate.angle " + Num(rt.angle_rate) + ", got " +
                           Num(*lim.state_angle_rate) + ": states at the commanded speed would be refused");
  }
}

ArmFile Parse(const YAML::Node& root) {
  CheckKeys(root, "arm file", {"arm", "runtime"});
  ArmFile f;
  f.arm = ParseArm(Require(root, "arm", "arm file"), false);
  const int n_p = f.arm.arm.n_joints;
  for (int i = 0; i < n_p; ++i) {
    // the runtime plays compliance-extended plans: every joint has its VSA
    if (f.arm.transmission(i) != 1.0) {
      Fail("arm.links[" + std::to_string(i) + "].transmission", "kinematic-only arms have no arm file");
    }
  }
  f.runtime = ParseRuntime(root["runtime"], n_p);
  CheckRuntimeAgainstArm(f, root["runtime"]);
  (void)Model(f.arm.arm, f.runtime.m_p, f.arm.name);  // the core's own checks of the arm
  return f;
}

}  // namespace

bool ParseFeedforward(const std::string& word, Feedforward* ff) {
  if (word == "static") *ff = Feedforward::kStatic;
  else if (word == "dynamic") *ff = Feedforward::kDynamic;
  else if (word == "none") *ff = Feedforward::kNone;
  else return false;
  return true;
}

ArmFile ParseArmText(const std::string& text, const std::string& origin) {
  return yaml_fields::ParseDocument(text, origin, "arm file", [&](const YAML::Node& root) {
    ArmFile f = Parse(root);
    f.file = origin;
    return f;
  });
}

ArmFile LoadArmFile(const std::string& path) { return ParseArmText(yaml_fields::ReadText(path), path); }

}  // namespace pcc
