// Command line of pcc-plan: options, usage text, parsing (errors throw InputError).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace pcc {

// The modes of pcc-plan (see kUsage).
enum class Mode { kInit, kInstantaneous, kGlobal, kRoadmap, kMultistart, kOptimize };
// The mode as on the command line: the summary's "mode" and the messages.
const char* ModeName(Mode m);
// Whether a mode plans tasks of k = n - m degrees of redundancy: init and instantaneous k >= 0
// (the velocity solver needs n >= m), optimize k >= 1, roadmap, global and multistart k = 1.
bool ModePlans(Mode m, int k);

struct Args {
  Mode mode = Mode::kInstantaneous;
  std::string task, summary, csv, out, plot, dot;
  std::string env;  // --env: replaces the task file's environment
  std::optional<double> psi;
  std::optional<std::string> elbow;
  int starts = 24;
  int max_routes = 0;  // 0: no limit (the global result is certified only then)
  int compare_starts = 0;
  bool all_classes = false;
  std::string nodes = "sweep";  // roadmap: sweep | boundary-edges
  bool nodes_given = false;
  std::optional<std::string> period_start;  // roadmap: a number in [0, 1) or "first-coregular"
  std::optional<std::string> boundary;
  std::optional<int> turns;     // overrides execution.turns
  bool unroll = false;          // --unroll: every pass as knots
  std::string sign;             // --sign KEY: the signing key file (pcc-keygen sign)
  std::array<uint8_t, 32> sign_seed{};  // read from it at parse time
  std::optional<double> ramp;   // overrides execution.ramp_s, seconds
};

extern const char* const kUsage;

// Parses argv; prints the usage and exits 0 on --help.
Args ParseArgs(int argc, char** argv);

}  // namespace pcc
