#include "cli/check_arm.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "cli/cli_args.h"
#include "cli/output_files.h"
#include "model/errors.h"
#include "model/model.h"

extern "C" {
#include "pcc_can_load.h"
}

namespace pcc {
namespace {

const char kCheckArmUsage[] = R"(usage: pcc-plan check-arm ARM.yaml [--rate HZ] [--summary FILE.json]

Validates an arm file (docs/arm_format.md) as pcc-rt --arm and pcc-sim --arm read it, and prints
what follows from it: reach, the degrees of redundancy of every task kind and the modes that
plan them, the VSA ranges, the runtime's settings, and the worst-case CAN bus load of its
commands and states at the tick rate: classic CAN or CAN FD (docs/can.md).
  --rate HZ            the runtime's tick rate, default 1000 (pcc-rt --rate)
  --summary FILE.json  the same as JSON
A bad arm file is one line naming the file and the key, exit 2.
)";

// JSON has no infinity: an unbounded value is null.
nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

std::string Num(const nlohmann::json& v) {
  if (v.is_null()) return "inf";
  std::ostringstream o;
  o << v.get<double>();
  return o.str();
}

std::string Range(const nlohmann::json& r) {
  const std::string lo = r[0].is_null() ? "-inf" : Num(r[0]);
  return "[" + lo + ", " + Num(r[1]) + "]";
}

std::string Percent(double load) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100.0 * load);
  return b;
}

// What a task kind leaves of the arm's joint coordinates, and which modes plan it.
nlohmann::json Redundancy(int n_q, int m_x) {
  const int k = n_q - m_x;
  nlohmann::json modes = nlohmann::json::array();
  for (Mode m : {Mode::kInstantaneous, Mode::kOptimize, Mode::kGlobal, Mode::kRoadmap, Mode::kMultistart}) {
    if (ModePlans(m, k)) modes.push_back(ModeName(m));
  }
  return {{"n_q", n_q}, {"m_x", m_x}, {"k", k}, {"modes", modes}};
}

// Worst-case load of one CAN set-up at rate_hz; null when the protocol has no layout for it.
nlohmann::json CanLoad(int n_p, double rate_hz, pcc_can_mode_t mode, double data_bps, bool auth) {
  pcc_can_bus_t bus;
  pcc_can_bus_default(&bus);
  bus.data_bps = data_bps;
  bus.auth = auth ? 1 : 0;
  pcc_can_load_t l;
  if (pcc_can_bus_load(n_p, rate_hz, mode, &bus, &l) != PCC_CAN_OK) return nullptr;
  nlohmann::json j = {{"frames_per_tick", {l.cmd_frames, l.state_frames}},
                      {"bits_per_ms", l.bits_per_ms},
                      {"load", l.load},
                      {"fits", l.load <= kCanLoadBudget}};
  if (mode == PCC_CAN_FD) j["data_bps"] = data_bps;
  // the load is affine in the rate (cyclic frames plus heartbeats): the rate at the budget
  pcc_can_load_t l2;
  if (pcc_can_bus_load(n_p, 2.0 * rate_hz, mode, &bus, &l2) == PCC_CAN_OK && l2.load > l.load) {
    const double per_hz = (l2.load - l.load) / rate_hz;
    j["max_rate_hz"] = std::floor(rate_hz + (kCanLoadBudget - l.load) / per_hz);
  }
  return j;
}

}  // namespace

nlohmann::json DeriveArm(const ArmFile& f, double rate_hz) {
  // the model derives the VSA constants (xi); the file's checks leave it nothing to refuse
  const Model model(f.arm.arm, f.runtime.m_p, f.arm.name);
  const pcc_arm_t& arm = model.arm();
  const RuntimeSpec& rt = f.runtime;
  const int n_p = arm.n_joints;
  nlohmann::json d;
  d["file"] = f.file;
  d["arm"] = f.arm.name;
  d["joints"] = n_p;
  double reach = 0.0, weight = 0.0;
  nlohmann::json links = nlohmann::json::array(), limits = nlohmann::json::array(), vsa = nlohmann::json::array();
  for (int i = 0; i < n_p; ++i) {
    reach += arm.link_length[i];
    weight += arm.link_weight[i];
    links.push_back({{"length", arm.link_length[i]}, {"weight", arm.link_weight[i]}, {"com", arm.com_fraction[i]}});
    limits.push_back({Finite(arm.qp_min[i]), Finite(arm.qp_max[i])});
    const pcc_vsa_t& v = arm.vsa[i];
    nlohmann::json j = {{"profile", v.kind == PCC_VSA_LINEAR ? "linear" : "exponential"},
                        {"phi", {v.phi_min, v.phi_max}},
                        {"compliance", {v.qc_min, v.qc_max}}};
    if (v.kind == PCC_VSA_EXPONENTIAL) j["xi"] = v.xi;
    vsa.push_back(j);
  }
  d["reach"] = reach;
  d["weight"] = weight;
  d["gravity"] = arm.gravity_on ? nlohmann::json({arm.gravity_dir_W[0], arm.gravity_dir_W[1]}) : nlohmann::json("off");
  d["links"] = links;
  d["joint_limits"] = limits;
  d["vsa"] = vsa;
  d["redundancy"] = {{"particle", Redundancy(2 * n_p, pcc_task_m(2))},
                     {"general", Redundancy(2 * n_p, pcc_task_m(3))},
                     {"particle-kinematic", Redundancy(n_p, 2)},
                     {"general-kinematic", Redundancy(n_p, 3)}};
  d["runtime"] = {{"coordinates", rt.m_p == 2 ? "particle" : "general"},
                  {"criterion", CriterionName(rt.criterion)},
                  {"gain", rt.gain},
                  {"null_gain", rt.null_gain},
                  {"joint_rate", {{"angle", Finite(rt.angle_rate)}, {"compliance", Finite(rt.compliance_rate)}}},
                  {"actuator", {{"primary", {rt.primary_min, rt.primary_max}}, {"rate", rt.actuator_rate}}},
                  {"dynamics", rt.has_dynamics},
                  {"feedforward", rt.feedforward == Feedforward::kDynamic  ? "dynamic"
                                  : rt.feedforward == Feedforward::kStatic ? "static"
                                                                           : "none"}};
  nlohmann::json can = {{"rate_hz", rate_hz},
                        {"budget", kCanLoadBudget},
                        {"classic", CanLoad(n_p, rate_hz, PCC_CAN_CLASSIC, 2e6, false)},
                        {"fd", CanLoad(n_p, rate_hz, PCC_CAN_FD, 2e6, false)},
                        {"fd_mac", CanLoad(n_p, rate_hz, PCC_CAN_FD, 2e6, true)}};
  const bool classic = can["classic"]["fits"].get<bool>(), fd = can["fd"]["fits"].get<bool>();
  can["needs"] = classic ? "classic" : fd ? "fd" : "none";
  d["can"] = can;
  return d;
}

std::string DescribeArm(const nlohmann::json& d) {
  std::ostringstream o;
  const int n_p = d["joints"];
  o << "arm '" << d["arm"].get<std::string>() << "' (" << d["file"].get<std::string>() << "): " << n_p
    << " joints, reach " << Num(d["reach"]) << ", weight " << Num(d["weight"]) << ", gravity "
    << (d["gravity"].is_string() ? std::string("off") : Range(d["gravity"])) << "\n";
  for (int i = 0; i < n_p; ++i) {
    const nlohmann::json& l = d["links"][i];
    const nlohmann::json& v = d["vsa"][i];
    o << "  joint " << i + 1 << ": link " << Num(l["length"]) << " (weight " << Num(l["weight"]) << ", com "
      << Num(l["com"]) << "), limits " << Range(d["joint_limits"][i]) << " rad; VSA "
      << v["profile"].get<std::string>() << ", phi " << Range(v["phi"]) << " rad, compliance "
      << Range(v["compliance"]);
    if (v.contains("xi")) o << ", xi " << Num(v["xi"]) << " /rad";
    o << "\n";
  }
  const nlohmann::json& rt = d["runtime"];
  o << "redundancy k = n_q - m_x per task kind:\n";
  for (const char* kind : {"particle", "general", "particle-kinematic", "general-kinematic"}) {
    const nlohmann::json& r = d["redundancy"][kind];
    char line[96];
    std::snprintf(line, sizeof line, "  %-19s %2d - %d = %2d  ", kind, r["n_q"].get<int>(), r["m_x"].get<int>(),
                  r["k"].get<int>());
    o << line;
    if (r["modes"].empty()) {
      o << "more task coordinates than joint coordinates: not plannable";
    } else {
      for (size_t i = 0; i < r["modes"].size(); ++i) o << (i ? ", " : "") << r["modes"][i].get<std::string>();
    }
    if (rt["coordinates"] == kind) o << "  (the runtime's coordinates)";
    o << "\n";
  }
  const nlohmann::json& jr = rt["joint_rate"];
  o << "runtime: " << rt["coordinates"].get<std::string>() << " coordinates, criterion "
    << rt["criterion"].get<std::string>() << ", gain " << Num(rt["gain"]) << " 1/s, null gain "
    << Num(rt["null_gain"]) << " 1/s, feedforward " << rt["feedforward"].get<std::string>() << "\n"
    << "  actuators: primary " << Range(rt["actuator"]["primary"]) << " rad, rate " << Num(rt["actuator"]["rate"])
    << " rad/s; joint rates: angle " << Num(jr["angle"]) << " rad/s, compliance " << Num(jr["compliance"])
    << " 1/s\n";
  const nlohmann::json& can = d["can"];
  o << "CAN at " << Num(can["rate_hz"]) << " Hz, worst case at 1 Mbit/s nominal (budget "
    << Percent(can["budget"]) << " of the bus):\n";
  auto line = [&](const char* what, const nlohmann::json& c) {
    o << "  " << what;
    if (c.is_null()) {
      o << "no layout for " << n_p << " joints\n";
      return;
    }
    o << c["frames_per_tick"][0].get<int>() << " + " << c["frames_per_tick"][1].get<int>()
      << " frames per tick, " << Percent(c["load"]) << (c["fits"].get<bool>() ? "  fits" : "  does not fit");
    if (c.contains("max_rate_hz")) o << " (up to " << Num(c["max_rate_hz"]) << " Hz)";
    o << "\n";
  };
  line("classic:                    ", can["classic"]);
  line("CAN FD, 2 Mbit/s data:      ", can["fd"]);
  line("CAN FD + MAC (--auth-key):  ", can["fd_mac"]);
  const std::string needs = can["needs"];
  o << "  -> " << (needs == "classic" ? "classic CAN fits"
                   : needs == "fd"    ? "needs CAN FD (pcc-rt --can IFACE --can-fd)"
                                      : "neither fits at this rate: lower --rate")
    << "\n";
  return o.str();
}

int RunCheckArm(int argc, char** argv) {
  std::string arm, summary;
  double rate_hz = 1000.0;
  for (int i = 2; i < argc; ++i) {
    const std::string opt = argv[i];
    if (opt == "--help" || opt == "-h") {
      std::fputs(kCheckArmUsage, stdout);
      return 0;
    }
    if (opt == "--rate" || opt == "--summary") {
      if (i + 1 >= argc) throw InputError(opt + ": missing value");
      const std::string val = argv[++i];
      if (opt == "--summary") {
        summary = val;
        continue;
      }
      char* end = nullptr;
      rate_hz = std::strtod(val.c_str(), &end);
      if (end == val.c_str() || *end != '\0' || !(rate_hz > 0.0 && rate_hz <= 1e6)) {
        throw InputError("--rate: expected a rate in (0, 1e6] Hz, got '" + val + "'");
      }
      continue;
    }
    if (opt.rfind("--", 0) == 0) throw InputError("unknown option '" + opt + "' (see check-arm --help)");
    if (!arm.empty()) throw InputError("check-arm: one arm file, got '" + arm + "' and '" + opt + "'");
    arm = opt;
  }
  if (arm.empty()) throw InputError("check-arm: expected an arm file (see check-arm --help)");
  const nlohmann::json d = DeriveArm(LoadArmFile(arm), rate_hz);
  OutputSet outputs;
  if (!summary.empty()) WriteText(outputs.Add(summary), d.dump(2) + "\n");
  outputs.Commit();
  std::fputs(DescribeArm(d).c_str(), stdout);
  return 0;
}

}  // namespace pcc
