// Reading checked fields of a YAML document: every error names the YAML path of the offending
// node ("arm.links[1].length: must be > 0, got -1") and throws InputError.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include <Eigen/Dense>

#include "model/errors.h"

namespace pcc {
namespace yaml_fields {

[[noreturn]] void Fail(const std::string& where, const std::string& what);
// Bad input is reported on one line: control characters that came from the file (a key, a value,
// yaml-cpp's quote of an offending character) are shown as '?'.
std::string OneLine(std::string s);
// The whole file; throws InputError("PATH: cannot open").
std::string ReadText(const std::string& path);
// A mapping whose keys are all in `allowed`, none twice.
void CheckKeys(const YAML::Node& n, const std::string& where, const std::set<std::string>& allowed);
YAML::Node Require(const YAML::Node& n, const std::string& key, const std::string& where);
// A number or a pi expression (ParseNumber).
double Scalar(const YAML::Node& n, const std::string& where);
// A list of numbers, of `expected` entries unless it is negative.
Eigen::VectorXd Vector(const YAML::Node& n, const std::string& where, int expected = -1);
double Positive(const YAML::Node& n, const std::string& where);
double NonNegative(const YAML::Node& n, const std::string& where);
// `{angle: rad/s, compliance: 1/s}`, the joint rate bounds of the runtime arm file and of a
// task's execution; keys left out leave their value.
void JointRates(const YAML::Node& n, const std::string& where, double* angle, double* compliance);

// parse(root) of the YAML document `text`; every error, yaml-cpp's or parse's, is rethrown as one
// InputError line "ORIGIN: ..." ("ORIGIN: YAML: line L: ..." for syntax); an empty document is
// "ORIGIN: empty KIND".
template <class Parse>
auto ParseDocument(const std::string& text, const std::string& origin, const char* kind, Parse&& parse) {
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root || root.IsNull()) throw InputError(std::string("empty ") + kind);
    return parse(root);
  } catch (const YAML::Exception& e) {
    throw InputError(OneLine(origin + ": YAML: line " + std::to_string(e.mark.line + 1) + ": " + e.msg));
  } catch (const InputError& e) {
    throw InputError(OneLine(origin + ": " + e.what()));
  }
}

}  // namespace yaml_fields
}  // namespace pcc
