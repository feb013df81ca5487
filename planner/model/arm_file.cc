#include "model/arm_file.h"

#include <yaml-cpp/yaml.h>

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

RuntimeSpec ParseRuntime(const YAML::Node& n, int n_p) {
  const std::string w = "runtime";
  RuntimeSpec rt;
  if (!n) return rt;
  CheckKeys(n, w, {"coordinates", "criterion", "gain", "null_gain", "joint_rate", "actuator", "dynamics",
                   "feedforward"});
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
