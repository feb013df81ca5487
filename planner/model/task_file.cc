#include "model/task_file.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "model/arm_file.h"
#include "model/errors.h"
#include "model/yaml_fields.h"

namespace pcc {
namespace {

using yaml_fields::CheckKeys;
using yaml_fields::Fail;
using yaml_fields::NonNegative;
using yaml_fields::OneLine;
using yaml_fields::Positive;
using yaml_fields::Require;
using yaml_fields::Scalar;
using yaml_fields::Vector;

// Compliance: an m_p x m_p symmetric positive definite matrix, or m_p diagonal entries.
MatrixXd Compliance(const YAML::Node& n, int m_p, const std::string& where) {
  if (!n.IsSequence()) Fail(where, "expected a matrix (list of rows) or a list of diagonal entries");
  MatrixXd C(m_p, m_p);
  if (n.size() > 0 && n[0].IsScalar()) {
    C = Vector(n, where, m_p).asDiagonal();
  } else {
    if (static_cast<int>(n.size()) != m_p) Fail(where, ExpectedGot("rows", m_p, static_cast<long>(n.size())));
    for (int i = 0; i < m_p; ++i) C.row(i) = Vector(n[i], where + "[" + std::to_string(i) + "]", m_p).transpose();
  }
  if ((C - C.transpose()).norm() > 1e-12 * (1.0 + C.norm())) Fail(where, "compliance matrix must be symmetric");
  if (Eigen::LLT<MatrixXd>(C).info() != Eigen::Success) {
    Fail(where, "compliance matrix must be positive definite");
  }
  return C;
}

// A pose + compliance node: {position, orientation (general planar only), compliance}.
VectorXd TaskPoint(const YAML::Node& n, int m_p, const std::string& where, std::set<std::string> extra = {},
                   bool kinematic_only = false) {
  std::set<std::string> keys = {"position"};
  if (!kinematic_only) keys.insert("compliance");
  if (m_p == 3) keys.insert("orientation");
  keys.insert(extra.begin(), extra.end());
  CheckKeys(n, where, keys);
  VectorXd pose(m_p);
  pose.head(2) = Vector(Require(n, "position", where), where + ".position", 2);
  if (m_p == 3) pose(2) = Scalar(Require(n, "orientation", where), where + ".orientation");
  if (kinematic_only) return pose;
  return TaskVector(pose, Compliance(Require(n, "compliance", where), m_p, where + ".compliance"));
}

pcc_vsa_t Vsa(const YAML::Node& n, const std::string& where) {
  CheckKeys(n, where, {"profile", "phi", "compliance"});
  pcc_vsa_t v{};
  const std::string kind = Require(n, "profile", where).as<std::string>();
  if (kind == "exponential") v.kind = PCC_VSA_EXPONENTIAL;
  else if (kind == "linear") v.kind = PCC_VSA_LINEAR;
  else Fail(where + ".profile", "expected 'exponential' or 'linear', got '" + kind + "'");
  const VectorXd phi = Vector(Require(n, "phi", where), where + ".phi", 2);
  const VectorXd qc = Vector(Require(n, "compliance", where), where + ".compliance", 2);
  if (!(phi(1) > phi(0))) Fail(where + ".phi", "limits need min < max");
  if (!(qc(1) > qc(0))) Fail(where + ".compliance", "limits need min < max");
  if (v.kind == PCC_VSA_EXPONENTIAL && !(qc(0) > 0.0)) Fail(where + ".compliance", "exponential profile needs min > 0");
  v.phi_min = phi(0);
  v.phi_max = phi(1);
  v.qc_min = qc(0);
  v.qc_max = qc(1);
  return v;
}

}  // namespace

ArmSpec ParseArm(const YAML::Node& n, bool kinematic_only) {
  const std::string w = "arm";
  CheckKeys(n, w, {"name", "links", "gravity", "joint_limits", "vsa"});
  ArmSpec spec;
  spec.name = n["name"] ? n["name"].as<std::string>() : std::string("arm");
  const YAML::Node links = Require(n, "links", w);
  if (!links.IsSequence() || links.size() < 1 || links.size() > PCC_MAX_JOINTS) {
    Fail(w + ".links", "expected a list of 1 to " + std::to_string(PCC_MAX_JOINTS) + " links");
  }
  pcc_arm_t& arm = spec.arm;
  arm.n_joints = static_cast<int>(links.size());
  const int n_p = arm.n_joints;
  for (int i = 0; i < n_p; ++i) {
    const std::string wi = w + ".links[" + std::to_string(i) + "]";
    CheckKeys(links[i], wi, {"length", "weight", "com", "transmission"});
    arm.link_length[i] = Positive(Require(links[i], "length", wi), wi + ".length");
    arm.link_weight[i] = links[i]["weight"] ? Scalar(links[i]["weight"], wi + ".weight") : 0.0;
    arm.com_fraction[i] = links[i]["com"] ? Scalar(links[i]["com"], wi + ".com") : 0.5;
    if (arm.link_weight[i] < 0.0) Fail(wi + ".weight", "must be >= 0");
    if (arm.com_fraction[i] < 0.0 || arm.com_fraction[i] > 1.0) Fail(wi + ".com", "must be in [0, 1]");
    arm.qp_min[i] = -INFINITY;
    arm.qp_max[i] = INFINITY;
  }
  spec.transmission = VectorXd::Ones(n_p);
  for (int i = 0; i < n_p; ++i) {
    const std::string wi = w + ".links[" + std::to_string(i) + "]";
    if (links[i]["transmission"]) spec.transmission(i) = Positive(links[i]["transmission"], wi + ".transmission");
  }
  const YAML::Node g = n["gravity"];
  if (!g || (g.IsScalar() && g.Scalar() == "off")) {
    arm.gravity_on = 0;
  } else {
    const VectorXd d = Vector(g, w + ".gravity", 2);
    if (!(d.norm() > 0.0)) Fail(w + ".gravity", "direction must be non-zero (or 'off')");
    arm.gravity_on = 1;
    arm.gravity_dir_W[0] = d(0) / d.norm();
    arm.gravity_dir_W[1] = d(1) / d.norm();
  }
  if (const YAML::Node lim = n["joint_limits"]) {
    CheckKeys(lim, w + ".joint_limits", {"min", "max"});
    const VectorXd lo = Vector(Require(lim, "min", w + ".joint_limits"), w + ".joint_limits.min", n_p);
    const VectorXd hi = Vector(Require(lim, "max", w + ".joint_limits"), w + ".joint_limits.max", n_p);
    for (int i = 0; i < n_p; ++i) {
      if (!(hi(i) > lo(i))) Fail(w + ".joint_limits", "joint " + std::to_string(i + 1) + " needs min < max");
      arm.qp_min[i] = lo(i);
      arm.qp_max[i] = hi(i);
    }
  }
  // kinematic-only tasks do not use VSAs; the core still validates one, so they get a default
  const YAML::Node vsa = n["vsa"] ? YAML::Node(n["vsa"])
                         : kinematic_only
                             ? YAML::Load("{profile: exponential, phi: [0, 1.5707963267948966], compliance: [0.001, 10]}")
                             : Require(n, "vsa", w);
  for (int i = 0; i < n_p; ++i) {
    if (vsa.IsSequence()) {
      if (static_cast<int>(vsa.size()) != n_p) Fail(w + ".vsa", ExpectedGot("VSA entries", n_p, static_cast<long>(vsa.size())));
      arm.vsa[i] = Vsa(vsa[i], w + ".vsa[" + std::to_string(i) + "]");
    } else {
      arm.vsa[i] = Vsa(vsa, w + ".vsa");
    }
  }
  return spec;
}

namespace {

std::unique_ptr<TaskPath> ParsePath(const YAML::Node& n, int m_p, bool kin) {
  const std::string w = "task.path";
  if (!n.IsMap()) Fail(w, "expected a mapping");
  const std::string kind = Require(n, "kind", w).as<std::string>();
  if (kind == "linear") {
    CheckKeys(n, w, {"kind", "start", "end"});
    return MakeLinearPath(TaskPoint(Require(n, "start", w), m_p, w + ".start", {}, kin),
                          TaskPoint(Require(n, "end", w), m_p, w + ".end", {}, kin), m_p, kin);
  }
  if (kind == "block" || kind == "crank") {
    if (m_p != 2 || kin) Fail(w, "'" + kind + "' is a particle-planar compliance path (task.coordinates: particle)");
  }
  if (kind == "block") {
    CheckKeys(n, w, {"kind", "start", "end", "lambda2"});
    const VectorXd p0 = Vector(Require(n, "start", w), w + ".start", 2);
    const VectorXd p1 = Vector(Require(n, "end", w), w + ".end", 2);
    return MakeBlockPath(p0, p1, Positive(Require(n, "lambda2", w), w + ".lambda2"));
  }
  if (kind == "crank") {
    CheckKeys(n, w, {"kind", "centre", "radius", "lambda2", "gamma", "turns"});
    const VectorXd c = Vector(Require(n, "centre", w), w + ".centre", 2);
    const double turns = n["turns"] ? Positive(n["turns"], w + ".turns") : 1.0;
    return MakeCrankPath(c, Positive(Require(n, "radius", w), w + ".radius"),
                         Positive(Require(n, "lambda2", w), w + ".lambda2"),
                         Positive(Require(n, "gamma", w), w + ".gamma"), turns);
  }
  if (kind == "spline") {
    CheckKeys(n, w, {"kind", "waypoints"});
    const YAML::Node wp = Require(n, "waypoints", w);
    if (!wp.IsSequence() || wp.size() < 2) Fail(w + ".waypoints", "expected a list of at least 2 waypoints");
    std::vector<double> t;
    std::vector<VectorXd> x;
    for (size_t i = 0; i < wp.size(); ++i) {
      const std::string wi = w + ".waypoints[" + std::to_string(i) + "]";
      t.push_back(Scalar(Require(wp[i], "t", wi), wi + ".t"));
      x.push_back(TaskPoint(wp[i], m_p, wi, {"t"}, kin));
      if (i > 0 && !(t[i] > t[i - 1])) Fail(wi + ".t", "waypoint times must increase strictly");
    }
    if (t.front() != 0.0 || t.back() != 1.0) Fail(w + ".waypoints", "first waypoint needs t: 0 and last t: 1");
    return MakeSplinePath(t, x, m_p, kin);
  }
  Fail(w + ".kind", "expected linear, block, crank or spline, got '" + kind + "'");
}

void ParseInitial(const YAML::Node& n, TaskSpec* spec, int n_q) {
  const std::string w = "initial";
  CheckKeys(n, w, {"elbow", "psi", "q0", "units", "hold"});
  InitialSpec& in = spec->initial;
  if (n["q0"]) {
    if (n["psi"] || n["elbow"]) Fail(w, "give either q0 or elbow/psi, not both");
    in.mode = InitialSpec::Mode::kExplicit;
    in.q0 = Vector(n["q0"], w + ".q0", n_q);
    const std::string units = n["units"] ? n["units"].as<std::string>() : "rad";
    if (units == "deg") in.q0.head(spec->arm.n_joints) *= M_PI / 180.0;
    else if (units != "rad") Fail(w + ".units", "expected 'rad' or 'deg' (applies to the joint angles)");
    if (const YAML::Node h = n["hold"]) {
      if (!h.IsSequence()) Fail(w + ".hold", "expected a list of 1-based q indices");
      for (size_t i = 0; i < h.size(); ++i) {
        const int k = h[i].as<int>();
        if (k < 1 || k > n_q) Fail(w + ".hold", "index " + std::to_string(k) + " outside 1.." + std::to_string(n_q));
        in.hold.push_back(k - 1);
      }
    }
  } else {
    if (n["units"] || n["hold"]) Fail(w, "units/hold go with q0");
    in.mode = InitialSpec::Mode::kAnalytic3R;
    in.psi = n["psi"] ? Scalar(n["psi"], w + ".psi") : 0.0;
    const std::string e = n["elbow"] ? n["elbow"].as<std::string>() : "up";
    if (e != "up" && e != "down") Fail(w + ".elbow", "expected 'up' or 'down', got '" + e + "'");
    in.elbow_up = e == "up";
  }
}

// A path of a task file's {file: PATH}, relative to the task file's folder.
std::string NextToTask(const YAML::Node& n, const std::string& origin) {
  std::filesystem::path file = n.as<std::string>();
  if (file.is_relative()) file = std::filesystem::path(origin).parent_path() / file;
  return file.lexically_normal().string();
}

// `arm:` is {file: PATH}, an arm file (docs/arm_format.md) whose arm section is the task's, or
// the arm itself.
ArmSpec ParseTaskArm(const YAML::Node& n, const std::string& origin, bool kinematic_only, std::string* arm_file) {
  if (!(n.IsMap() && n["file"])) return ParseArm(n, kinematic_only);
  CheckKeys(n, "arm", {"file"});
  *arm_file = NextToTask(n["file"], origin);
  try {
    return LoadArmFile(*arm_file).arm;
  } catch (const InputError& e) {
    Fail("arm.file", e.what());
  }
}

// `environment:` is {file: PATH} (relative to the task file's folder) or the environment itself.
void ParseTaskEnvironment(const YAML::Node& n, const std::string& origin, TaskSpec* spec) {
  if (n.IsMap() && n["file"]) {
    CheckKeys(n, "environment", {"file"});
    try {
      SetEnvironmentFile(spec, NextToTask(n["file"], origin));
    } catch (const InputError& e) {
      Fail("environment.file", e.what());
    }
    return;
  }
  spec->environment = ParseEnvironment(n, "environment");
}

TaskSpec Parse(const YAML::Node& root, const std::string& origin) {
  TaskSpec spec;
  CheckKeys(root, "task file",
            {"name", "arm", "task", "criterion", "boundary", "initial", "execution", "integrator", "environment"});
  spec.name = root["name"] ? root["name"].as<std::string>() : std::string("task");
  const YAML::Node task = Require(root, "task", "task file");
  CheckKeys(task, "task", {"coordinates", "path"});
  const std::string coords = task["coordinates"] ? task["coordinates"].as<std::string>() : "particle";
  if (coords == "particle" || coords == "particle-kinematic") spec.m_p = 2;
  else if (coords == "general" || coords == "general-kinematic") spec.m_p = 3;
  else Fail("task.coordinates", "expected particle, general, particle-kinematic or general-kinematic, got '" + coords + "'");
  spec.kinematic_only = coords.find("-kinematic") != std::string::npos;
  ArmSpec arm = ParseTaskArm(Require(root, "arm", "task file"), origin, spec.kinematic_only, &spec.arm_file);
  spec.arm_name = std::move(arm.name);
  spec.arm = arm.arm;
  spec.transmission = std::move(arm.transmission);
  spec.path = ParsePath(Require(task, "path", "task"), spec.m_p, spec.kinematic_only);
  const int n_q = (spec.kinematic_only ? 1 : 2) * spec.arm.n_joints;
  if (const YAML::Node c = root["criterion"]) {
    if (c.IsScalar()) {
      const std::string s = c.Scalar();
      if (s == "actuator") spec.criterion = Criterion::kActuator;
      else if (s == "joint") spec.criterion = Criterion::kJoint;
      else Fail("criterion", "expected actuator, joint or {diagonal: [...]}, got '" + s + "'");
    } else {
      CheckKeys(c, "criterion", {"diagonal"});
      spec.criterion = Criterion::kDiagonal;
      spec.diagonal_weights = Vector(c["diagonal"], "criterion.diagonal", n_q);
      if (!(spec.diagonal_weights.minCoeff() > 0.0)) Fail("criterion.diagonal", "weights must be > 0");
    }
  }
  if (const YAML::Node b = root["boundary"]) {
    const std::string v = b.as<std::string>();
    if (v == "free") spec.boundary = Boundary::kFree;
    else if (v == "fixed") spec.boundary = Boundary::kFixedStart;
    else if (v == "periodic") spec.boundary = Boundary::kPeriodic;
    else Fail("boundary", "expected free, fixed or periodic, got '" + v + "'");
  }
  if (const YAML::Node i = root["initial"]) ParseInitial(i, &spec, n_q);
  if (const YAML::Node e = root["execution"]) {
    CheckKeys(e, "execution", {"duration_s", "rate_hz", "turns", "ramp_s", "joint_rate"});
    if (e["joint_rate"]) {
      yaml_fields::JointRates(e["joint_rate"], "execution.joint_rate", &spec.execution.angle_rate,
                              &spec.execution.compliance_rate);
    }
    if (e["duration_s"]) spec.execution.duration_s = Positive(e["duration_s"], "execution.duration_s");
    if (e["rate_hz"]) spec.execution.rate_hz = Positive(e["rate_hz"], "execution.rate_hz");
    if (e["turns"]) {
      const double v = Scalar(e["turns"], "execution.turns");
      if (!(v >= 1.0 && v <= 1e6 && v == std::floor(v))) {
        Fail("execution.turns", "expected an integer in 1..1000000, got " + e["turns"].Scalar());
      }
      spec.execution.turns = static_cast<int>(v);
    }
    if (e["ramp_s"]) spec.execution.ramp_s = NonNegative(e["ramp_s"], "execution.ramp_s");
  }
  CheckExecution(spec);
  if (const YAML::Node g = root["integrator"]) {
    CheckKeys(g, "integrator", {"step_tol", "task_tol", "cond_max", "dt_max", "dt_min"});
    IntegratorSpec& it = spec.integrator;
    if (g["step_tol"]) it.step_tol = Positive(g["step_tol"], "integrator.step_tol");
    if (g["task_tol"]) it.task_tol = Positive(g["task_tol"], "integrator.task_tol");
    if (g["cond_max"]) it.cond_max = Positive(g["cond_max"], "integrator.cond_max");
    if (g["dt_max"]) it.dt_max = Positive(g["dt_max"], "integrator.dt_max");
    if (g["dt_min"]) it.dt_min = Positive(g["dt_min"], "integrator.dt_min");
  }
  if (const YAML::Node env = root["environment"]) ParseTaskEnvironment(env, origin, &spec);
  return spec;
}

}  // namespace

bool ParseNumber(const std::string& text, double* value) {
  std::string s;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) s += c;
  auto number = [](const std::string& t, double* v) {
    if (t.empty()) return false;
    std::istringstream is(t);
    is >> *v;
    std::string rest;
    return !is.fail() && !(is >> rest);
  };
  double v = 0.0;
  const size_t p = s.find("pi");
  if (p == std::string::npos) {
    if (!number(s, &v)) return false;
  } else {
    std::string pre = s.substr(0, p), post = s.substr(p + 2);
    double sign = 1.0, k = 1.0, d = 1.0;
    if (!pre.empty() && pre[0] == '-') {
      sign = -1.0;
      pre.erase(0, 1);
    }
    if (!pre.empty() && pre.back() == '*') pre.pop_back();
    if (!pre.empty() && !number(pre, &k)) return false;
    if (!post.empty() && (post[0] != '/' || !number(post.substr(1), &d))) return false;
    v = sign * k * M_PI / d;
  }
  if (!std::isfinite(v)) return false;
  *value = v;
  return true;
}

void CheckExecution(const TaskSpec& spec, const std::string& turns_key, const std::string& ramp_key) {
  const ExecutionSpec& e = spec.execution;
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return std::string(buf);
  };
  // a non-periodic path ends elsewhere than it starts: a second turn would begin with a jump
  if (e.turns != 1 && spec.boundary != Boundary::kPeriodic) {
    Fail(turns_key, "expected 1 for a non-periodic task, got " + std::to_string(e.turns));
  }
  // the start and stop ramps may meet but not overlap
  if (e.ramp_s > e.turns * e.duration_s) {
    Fail(ramp_key, "expected at most turns * duration_s = " + num(e.turns * e.duration_s) + " s, got " + num(e.ramp_s));
  }
  if ((e.turns * e.duration_s + e.ramp_s) * e.rate_hz > 1e7) Fail("execution", "more than 1e7 plan samples");
}

void SetEnvironmentFile(TaskSpec* spec, const std::string& path) {
  spec->environment = LoadEnvironmentFile(path);
  spec->environment_file = path;
}

Model MakeModel(const TaskSpec& spec) {
  return Model(spec.arm, spec.m_p, spec.arm_name, spec.kinematic_only, spec.transmission);
}

TaskSpec ParseTaskText(const std::string& text, const std::string& origin) {
  return yaml_fields::ParseDocument(text, origin, "task file", [&](const YAML::Node& root) {
    TaskSpec spec = Parse(root, origin);
    spec.file = origin;
    return spec;
  });
}

TaskSpec LoadTaskFile(const std::string& path) { return ParseTaskText(yaml_fields::ReadText(path), path); }

}  // namespace pcc
