#include "model/yaml_fields.h"

#include <fstream>
#include <sstream>

#include "model/errors.h"
#include "model/task_file.h"

namespace pcc {
namespace yaml_fields {

[[noreturn]] void Fail(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

std::string OneLine(std::string s) {
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return s;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void CheckKeys(const YAML::Node& n, const std::string& where, const std::set<std::string>& allowed) {
  if (!n.IsMap()) Fail(where, "expected a mapping");
  std::set<std::string> seen;
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!seen.insert(k).second) Fail(where, "duplicate key '" + k + "'");
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(where, "unknown key '" + k + "' (allowed: " + list + ")");
    }
  }
}

YAML::Node Require(const YAML::Node& n, const std::string& key, const std::string& where) {
  const YAML::Node v = n[key];
  if (!v) Fail(where, "missing key '" + key + "'");
  return v;
}

double Scalar(const YAML::Node& n, const std::string& where) {
  if (!n.IsScalar()) Fail(where, "expected a number");
  double v;
  if (!ParseNumber(n.Scalar(), &v)) Fail(where, "expected a number, got '" + n.Scalar() + "'");
  return v;
}

Eigen::VectorXd Vector(const YAML::Node& n, const std::string& where, int expected) {
  if (!n.IsSequence()) Fail(where, "expected a list of numbers");
  if (expected >= 0 && static_cast<int>(n.size()) != expected) {
    Fail(where, ExpectedGot("number of entries", expected, static_cast<long>(n.size())));
  }
  Eigen::VectorXd v(n.size());
  for (size_t i = 0; i < n.size(); ++i) v(i) = Scalar(n[i], where + "[" + std::to_string(i) + "]");
  return v;
}

double Positive(const YAML::Node& n, const std::string& where) {
  const double v = Scalar(n, where);
  if (!(v > 0.0)) Fail(where, "must be > 0, got " + n.Scalar());
  return v;
}

void JointRates(const YAML::Node& n, const std::string& where, double* angle, double* compliance) {
  CheckKeys(n, where, {"angle", "compliance"});
  if (n["angle"]) *angle = Positive(n["angle"], where + ".angle");
  if (n["compliance"]) *compliance = Positive(n["compliance"], where + ".compliance");
}

double NonNegative(const YAML::Node& n, const std::string& where) {
  const double v = Scalar(n, where);
  if (!(v >= 0.0)) Fail(where, "must be >= 0, got " + n.Scalar());
  return v;
}

}  // namespace yaml_fields
}  // namespace pcc
