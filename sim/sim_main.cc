// pcc-sim: the software-in-the-loop plant on LCM or CAN (docs/simulator.md). Exit codes: 0 done,
// 1 no command arrived, LCM or the CAN interface could not be opened or a publish failed, 2 bad
// input.
#include <lcm/lcm.h>
#include <time.h>

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "environment.h"
#include "model/errors.h"
#include "model/initial_config.h"
#include "link_loss.h"
#include "sim_can.h"
#include "sim_lcm.h"
#include "simulator.h"
#include "model/arm_file.h"
#include "model/task_file.h"

extern "C" {
#include "pcc_plan_file.h"
#include "pcc_plan_player.h"
}

namespace {

const char kUsage[] =
    "usage: pcc-sim --task TASK.yaml [--arm ARM.yaml] [--env ENV.yaml] [--lcm-url URL] [--rate HZ]\n"
    "               [--substeps N] [--duration S] [--timeout S] [--probe-times t1,t2,...] [--probe-load F]\n"
    "               [--log-state FILE.csv] [--start-plan PLAN.lcm] [--link-loss-at S]\n"
    "               [--can IFACE [--can-fd]] [--time-scale K] [--auth-key FILE [--auth-window S]]\n"
    "       pcc-sim --arm ARM.yaml --start-plan PLAN.lcm [the same options]\n"
    "  --task FILE        the arm and the planned start q0 (the plant starts at rest there)\n"
    "  --arm FILE         the arm file (docs/arm_format.md) pcc-rt --arm reads: the arm, and the\n"
    "                     plant's dynamics and actuator speed from its runtime section; with --task\n"
    "                     it must be the task's arm; a task whose arm is {file: ...} has its plant\n"
    "                     from that file too\n"
    "  --start-plan FILE  start at rest at the first sample of this plan (pcc-plan --out) instead\n"
    "  --env FILE         walls, crank and obstacles (YAML, docs/simulator.md); default the task\n"
    "                     file's environment, else free space\n"
    "  --lcm-url URL      LCM provider; default LCM's own default\n"
    "  --can IFACE        talk to the runtime on SocketCAN interface IFACE (e.g. vcan0) instead of LCM:\n"
    "                     commands in, joint state and heartbeats out (docs/can.md); contact and\n"
    "                     probe results stay on LCM only when --lcm-url is given as well\n"
    "  --can-fd           with --can: CAN FD frames; default classic CAN\n"
    "  --rate HZ          joint-state publish rate, default 1000\n"
    "  --substeps N       RK4 steps per period, default 10\n"
    "  --duration S       stop after S s of simulated time; default when commands stop\n"
    "  --timeout S        stop when no command arrived for S s of simulated time, default 1\n"
    "  --probe-times LIST compliance probes at these simulated times (s), results on PCC_PROBE_RESULT\n"
    "  --probe-load F     static probe load, arm weights, default 1e-4\n"
    "  --log-state FILE   one CSV row per period: t, command tick, q, phi, end effector, reference, force\n"
    "  --playout N        apply the command of tick k N periods after its due period (a playout\n"
    "                     buffer against the runtime's jitter; clock set by the first command),\n"
    "                     default 0: the latest command at once\n"
    "  --link-loss-at S[:D]  stop publishing at S s of simulated time (a lost link; the plant runs\n"
    "                     on); with D, until it has heard D s of the runtime's commands (a\n"
    "                     silence of D s in the runtime's ticks), then publish again\n"
    "  --auth-key FILE    authenticate every LCM message (HMAC-SHA256, the key of pcc-rt --auth-key,\n"
    "                     mode 0600): published ones sealed, commands that do not verify refused and\n"
    "                     counted (docs/security.md)\n"
    "  --auth-window S    with --auth-key: a message older or newer than S s is stale; default 2\n"
    "  --time-scale K     pace K times slower than real time (a period of K / rate s of wall time);\n"
    "                     the messages are those of the real rate (a slow host, e.g. an emulator)\n";

struct Args {
  std::string task, arm, env, url, log, start_plan, can, auth_key;
  bool can_fd = false;
  double auth_window = PCC_AUTH_WINDOW_US_DEFAULT * 1e-6;
  double duration = 0.0, timeout = 1.0, link_loss_at = -1.0, link_loss_for = -1.0, time_scale = 1.0;
  pcc::SimOptions opt;
};

double Number(const std::string& opt, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) {
    throw pcc::InputError(opt + ": expected a number, got '" + text + "'");
  }
  return v;
}

std::vector<double> Numbers(const std::string& opt, const std::string& text) {
  std::vector<double> out;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    out.push_back(Number(opt, text.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

// Returns false for --help.
bool Parse(int argc, char** argv, Args* a) {
  for (int i = 1; i < argc; ++i) {
    const std::string opt = argv[i];
    if (opt == "--help" || opt == "-h") return false;
    if (opt == "--can-fd") {
      a->can_fd = true;
      continue;
    }
    if (i + 1 >= argc) throw pcc::InputError(opt.rfind("--", 0) == 0 ? opt + ": missing value" : "unexpected argument '" + opt + "'");
    const std::string val = argv[++i];
    if (opt == "--task") {
      a->task = val;
    } else if (opt == "--arm") {
      a->arm = val;
    } else if (opt == "--env") {
      a->env = val;
    } else if (opt == "--lcm-url") {
      a->url = val;
    } else if (opt == "--time-scale") {
      a->time_scale = Number(opt, val);
      if (!(a->time_scale >= 1.0 && a->time_scale <= 1000.0)) {
        throw pcc::InputError("--time-scale: expected a factor in [1, 1000], got " + val);
      }
    } else if (opt == "--can") {
      if (val.empty()) throw pcc::InputError("--can: an interface name, e.g. vcan0");
      a->can = val;
    } else if (opt == "--auth-key") {
      a->auth_key = val;
    } else if (opt == "--auth-window") {
      a->auth_window = Number(opt, val);
      if (!(a->auth_window >= 0.001 && a->auth_window <= 3600.0)) {
        throw pcc::InputError("--auth-window: expected seconds in [0.001, 3600], got " + val);
      }
    } else if (opt == "--log-state") {
      a->log = val;
    } else if (opt == "--start-plan") {
      a->start_plan = val;
    } else if (opt == "--link-loss-at") {
      const size_t colon = val.find(':');
      a->link_loss_at = Number(opt, val.substr(0, colon));
      if (!(a->link_loss_at >= 0.0)) throw pcc::InputError("--link-loss-at: must be >= 0, got " + val);
      if (colon != std::string::npos) {
        a->link_loss_for = Number(opt, val.substr(colon + 1));
        if (!(a->link_loss_for > 0.0)) throw pcc::InputError("--link-loss-at: a duration > 0 after ':', got " + val);
      }
    } else if (opt == "--rate") {
      a->opt.rate_hz = Number(opt, val);
      if (!(a->opt.rate_hz > 0.0)) throw pcc::InputError("--rate: must be > 0, got " + val);
    } else if (opt == "--substeps") {
      const double n = Number(opt, val);
      if (!(n >= 1.0) || n != std::floor(n) || n > 1e6) throw pcc::InputError("--substeps: expected an integer >= 1, got " + val);
      a->opt.substeps = static_cast<int>(n);
    } else if (opt == "--duration") {
      a->duration = Number(opt, val);
      if (!(a->duration > 0.0)) throw pcc::InputError("--duration: must be > 0, got " + val);
    } else if (opt == "--timeout") {
      a->timeout = Number(opt, val);
      if (!(a->timeout > 0.0)) throw pcc::InputError("--timeout: must be > 0, got " + val);
    } else if (opt == "--probe-times") {
      a->opt.probe_times = Numbers(opt, val);
    } else if (opt == "--playout") {
      const double n = Number(opt, val);
      if (!(n >= 0.0) || n != std::floor(n) || n > 1000) throw pcc::InputError("--playout: expected an integer 0 to 1000, got " + val);
      a->opt.playout_periods = static_cast<int>(n);
    } else if (opt == "--probe-load") {
      a->opt.probe_load = Number(opt, val);
      if (!(a->opt.probe_load > 0.0)) throw pcc::InputError("--probe-load: must be > 0, got " + val);
    } else {
      throw pcc::InputError("unknown option '" + opt + "' (see --help)");
    }
  }
  if (a->task.empty() && a->arm.empty()) throw pcc::InputError("--task: required (see --help)");
  if (a->task.empty() && a->start_plan.empty()) {
    throw pcc::InputError("--arm: without --task the start is the plan's: give --start-plan PLAN.lcm");
  }
  if (a->can_fd && a->can.empty()) throw pcc::InputError("--can-fd: only with --can IFACE");
  if (!a->auth_key.empty() && !a->can.empty() && !a->can_fd) {
    throw pcc::InputError("--auth-key: classic CAN frames have no room for a MAC; use --can-fd (docs/can.md)");
  }
  return true;
}

// The first configuration of a plan file, which must be valid for the task's arm (the runtime's
// plan store checks: CRC, dimensions, arm, tick).
pcc::VectorXd PlanStart(const std::string& path, const pcc::Model& model, double rate_hz) {
  std::vector<double> pool(1 << 21);
  pcc_plan_store_t plan{};
  pcc_plan_store_init(&plan, &model.arm(), model.arm_name().c_str(), model.m_p(), std::lround(1e6 / rate_hz),
                      pool.data(), pool.size());
  if (pcc_plan_file_load(&plan, path.c_str()) != PCC_RT_OK) throw pcc::InputError(path + ": " + plan.why);
  pcc_plan_player_t player;
  pcc_plan_point_t p0;
  if (pcc_plan_player_init(&player, &plan, 0) != PCC_RT_OK || pcc_plan_player_point(&player, 0, &p0) != PCC_RT_OK) {
    throw pcc::InputError(path + ": no plan to play");
  }
  return Eigen::Map<const pcc::VectorXd>(p0.q, model.n());
}

// The plant of an arm file: its runtime.dynamics (as the runtime's feedforward models the arm)
// and its actuators' speed bound; the plant's defaults where the file has no dynamics section.
pcc::PlantParams ArmFilePlant(const pcc::ArmFile& f) {
  const pcc::RuntimeSpec& rt = f.runtime;
  pcc::PlantParams p;
  if (rt.has_dynamics) {
    if (!(rt.actuator_time_constant > 0.0)) {
      throw pcc::InputError(f.file + ": runtime.dynamics.actuator_time_constant: the simulated actuators need a "
                            "lag > 0, got 0");
    }
    p.joint_damping = rt.joint_damping;
    p.actuator_time_constant = rt.actuator_time_constant;
    p.link_mass = rt.link_mass;
    p.link_inertia = rt.link_inertia;
  }
  p.primary_velocity_max = rt.actuator_rate;
  p.vsa_velocity_max = rt.actuator_rate;
  return p;
}

// The arm, its name, task coordinates and plant: from the arm file (--arm, or the task's
// `arm: {file: ...}`), else the task's inline arm with the plant's defaults.
struct SimArm {
  std::optional<pcc::TaskSpec> task;
  std::unique_ptr<pcc::Model> model;
  pcc::PlantParams plant;
};

SimArm LoadSimArm(const Args& a) {
  SimArm s;
  if (!a.task.empty()) s.task = pcc::LoadTaskFile(a.task);
  const std::string arm_file = !a.arm.empty() ? a.arm : s.task ? s.task->arm_file : std::string();
  std::optional<pcc::ArmFile> file;
  if (!arm_file.empty()) {
    file = pcc::LoadArmFile(arm_file);
    s.plant = ArmFilePlant(*file);
    if (s.task && (pcc_arm_crc32(&s.task->arm) != pcc_arm_crc32(&file->arm.arm) || s.task->arm_name != file->arm.name)) {
      throw pcc::InputError("--arm: " + arm_file + " is not the arm of " + a.task);
    }
  }
  // the task's coordinates with a task, else the runtime's
  s.model = s.task ? std::make_unique<pcc::Model>(pcc::MakeModel(*s.task))
                   : std::make_unique<pcc::Model>(file->arm.arm, file->runtime.m_p, file->arm.name);
  return s;
}

void SleepUntil(const timespec& t0, double seconds) {
  timespec t = t0;
  const double whole = std::floor(seconds);
  t.tv_sec += static_cast<time_t>(whole);
  t.tv_nsec += static_cast<long>((seconds - whole) * 1e9);
  if (t.tv_nsec >= 1000000000L) t.tv_sec += 1, t.tv_nsec -= 1000000000L;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) != 0) {
  }
}

// The periodic loop of either node: receive, step, sleep to the next period. Returns the exit
// status; *why says why it ended.
template <typename Node>
int Run(Node& node, pcc::Simulator& sim, const Args& a, const char* link, const char** why) {
  timespec t0;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  double last_command_time = 0.0;
  int64_t commands = 0;
  pcc::LinkLoss loss(a.link_loss_at, a.link_loss_for, a.opt.rate_hz);
  *why = "duration";
  for (;;) {
    if (node.Receive() < 0) {
      std::fprintf(stderr, "pcc-sim: %s failed while receiving\n", link);
      return 1;
    }
    if (a.link_loss_at >= 0.0) node.Mute(loss.Muted(sim.time(), sim.counters().commands));
    if (sim.counters().commands != commands) commands = sim.counters().commands, last_command_time = sim.time();
    if (!node.Step()) {
      std::fputs("pcc-sim: a publish failed\n", stderr);
      return 1;
    }
    if (a.duration > 0.0 && sim.time() >= a.duration - 0.5 / a.opt.rate_hz) return 0;
    if (sim.time() - last_command_time > a.timeout) {
      *why = commands > 0 ? "commands stopped" : "no command";
      return commands == 0 ? 1 : 0;
    }
    SleepUntil(t0, sim.time() * a.time_scale);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  try {
    if (!Parse(argc, argv, &a)) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    pcc_msg_auth_t auth{};
    char key_why[PCC_KEY_WHY_LEN];
    if (!a.auth_key.empty() && pcc_msg_auth_init_file(&auth, a.auth_key.c_str(), std::llround(a.auth_window * 1e6),
                                                      key_why, sizeof key_why) != PCC_KEY_OK) {
      throw pcc::InputError(std::string("--auth-key: ") + key_why);
    }
    const SimArm arm = LoadSimArm(a);
    const pcc::Model& model = *arm.model;
    const pcc::VectorXd q0 = a.start_plan.empty() ? pcc::StartConfiguration(*arm.task, model).q
                                                   : PlanStart(a.start_plan, model, a.opt.rate_hz);
    // the task file's environment (its `environment:`) unless --env names another
    pcc::Environment env = !a.env.empty() ? pcc::LoadEnvironmentFile(a.env)
                           : arm.task     ? arm.task->environment
                                          : pcc::Environment{};
    pcc::Simulator sim(model, q0, std::move(env), arm.plant, a.opt);

    std::FILE* log = nullptr;
    if (!a.log.empty() && (log = std::fopen(a.log.c_str(), "w")) == nullptr) {
      throw pcc::InputError(a.log + ": cannot write the state log");
    }
    // LCM carries the plant's link, or with --can only contact and probes (when --lcm-url is given)
    const bool use_lcm = a.can.empty() || !a.url.empty();
    lcm_t* lcm = use_lcm ? lcm_create(a.url.empty() ? nullptr : a.url.c_str()) : nullptr;
    if (use_lcm && lcm == nullptr) {
      std::fprintf(stderr, "pcc-sim: cannot open LCM '%s'\n", a.url.empty() ? "(default)" : a.url.c_str());
      if (log) std::fclose(log);
      return 1;
    }
    int status = 0;
    const char* why = "duration";
    if (a.can.empty()) {
      pcc::SimLcmNode node(&sim, lcm, log, a.auth_key.empty() ? nullptr : &auth);
      status = Run(node, sim, a, "LCM", &why);
      char counts[256];
      if (!a.auth_key.empty()) std::printf("pcc-sim: auth %s\n", pcc_msg_auth_counts(&auth, counts, sizeof counts));
    } else {
      const pcc_can_mode_t mode = a.can_fd ? PCC_CAN_FD : PCC_CAN_CLASSIC;
      const int fd = pcc_can_socket_open(a.can.c_str(), mode, PCC_CAN_ROLE_PLANT);
      if (fd < 0) {
        std::fprintf(stderr, "pcc-sim: cannot open CAN interface %s: %s\n", a.can.c_str(), std::strerror(-fd));
        if (lcm) lcm_destroy(lcm);
        if (log) std::fclose(log);
        return 1;
      }
      pcc::SimCanNode node(&sim, fd, mode, lcm, log);
      if (!a.auth_key.empty()) {
        node.SetAuthKey(auth.key);
        node.SetLcmAuth(&auth);
      }
      status = Run(node, sim, a, "CAN", &why);
      const pcc::SimCanCounters& k = node.counters();
      const pcc_can_rx_stats_t& r = node.rx_stats();
      std::printf(
          "pcc-sim: can %s frames_tx %lld frames_rx %lld commands %lld states_tx %lld heartbeats_tx %lld tx_drop %lld "
          "tx_err %lld rx_err %lld encode_err %lld err_frames %lld other_frames %lld accepted %lld ignored %lld "
          "unknown_id %lld bad_dlc %lld bad_crc %lld repeated %lld reordered %lld lost %lld mixed %lld "
          "incomplete %lld resync %lld hb_timeout %lld peer_fault %lld emcy %lld auth_refused %lld\n",
          a.can.c_str(), static_cast<long long>(k.frames_tx), static_cast<long long>(k.frames_rx),
          static_cast<long long>(k.commands), static_cast<long long>(k.states_tx), static_cast<long long>(k.heartbeats_tx),
          static_cast<long long>(k.tx_drop), static_cast<long long>(k.tx_err), static_cast<long long>(k.rx_err),
          static_cast<long long>(k.encode_err), static_cast<long long>(k.err_frames), static_cast<long long>(k.other_frames),
          static_cast<long long>(r.accepted), static_cast<long long>(r.ignored), static_cast<long long>(r.unknown_id),
          static_cast<long long>(r.bad_dlc), static_cast<long long>(r.bad_crc), static_cast<long long>(r.repeated),
          static_cast<long long>(r.reordered), static_cast<long long>(r.lost), static_cast<long long>(r.mixed),
          static_cast<long long>(r.incomplete), static_cast<long long>(r.resync), static_cast<long long>(r.hb_timeout),
          static_cast<long long>(r.peer_fault), static_cast<long long>(r.emcy), static_cast<long long>(k.auth_refused));
      close(fd);
    }
    if (lcm) lcm_destroy(lcm);
    if (log) std::fclose(log);
    const pcc::SimCounters& c = sim.counters();
    std::printf(
        "pcc-sim: %s at t = %.3f s, %lld states, %lld commands, ignored %lld (size %lld, non-finite %lld, "
        "order %lld, undecodable %lld), playout late %lld superseded %lld, %lld probes (%lld failed, max relative error %.2e)\n",
        why, sim.time(), static_cast<long long>(c.states), static_cast<long long>(c.commands),
        static_cast<long long>(c.ignored()), static_cast<long long>(c.ignored_size),
        static_cast<long long>(c.ignored_nonfinite), static_cast<long long>(c.ignored_order),
        static_cast<long long>(c.undecodable), static_cast<long long>(c.applied_late),
        static_cast<long long>(c.superseded), static_cast<long long>(c.probes), static_cast<long long>(c.probes_failed), c.probe_error_max);
    return status;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pcc-sim: %s\n", e.what());
    return 2;
  }
}
