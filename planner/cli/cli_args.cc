#include "cli/cli_args.h"

#include <cstdlib>
#include <iostream>
#include <vector>

#include "model/errors.h"
#include "model/task_file.h"

extern "C" {
#include "pcc_key_file.h"
}

namespace pcc {

const char* const kUsage = R"(usage: pcc-plan MODE TASK.yaml [options]
       pcc-plan check-arm ARM.yaml [--rate HZ] [--summary FILE.json]

Plans a joint manipulation path (joint angles and compliances) that realizes the task path of
TASK.yaml (position and compliance over normalized time t in [0, 1]); schema: docs/task_format.md.

modes:
  init            admissible initial configuration q0 with f(q0) = x(0): analytic for 3R
                  particle-planar arms (elbow, psi), compliance-extended Newton from q0 otherwise
  instantaneous   integrate the instantaneously optimal joint velocity (weighted pseudoinverse
                  with SNS at the limits) from q0 to t = 1, or to a fold where it must stop
  global          any arm with n - m = 1, bb-algorithm over the roadmap routes (homotopy classes,
                  cyclic ones for periodic boundary conditions): lower bounds from the sub-task
                  optima, classes deformed in that order, those whose bound exceeds the first
                  locally optimal cost culled; the best deformed class is the result (3R-VSA
                  particle tasks over the psi chart, other arms over traced self-motions).
                  Kinematic-only 3R particle tasks (closed self-motion manifolds): the same
                  algorithm over the sub-task classes of the ch. 3 roadmap
  roadmap         bifurcation-branch roadmap of any arm with one degree of redundancy (n - m = 1):
                  coregular values, nodes, edges, routes = homotopy classes; 3R-VSA particle
                  tasks through the psi chart, other arms from traced self-motions
  multistart      instantaneous paths from equally spaced start configurations, each deformed
                  into a locally optimal path (one degree of redundancy); the best is the result
  optimize        any planar arm with redundancy k = n - m >= 1: starts spread over the
                  k-dimensional start self-motion manifold (farthest-point sampling, fixed
                  seed), an instantaneous path from each deformed in k null-space coordinates
                  per node (SLSQP, limits as constraints); the best local optimum is the result
  check-arm       validate an arm file (docs/arm_format.md) and print what follows from it:
                  reach, redundancy per task kind, VSA ranges, the CAN budget (--help there)

options:
  --summary FILE.json   status, t_end, cost, max_task_error, q0, q1, events, ...
  --csv FILE.csv        one row per sample: t, q_p.., q_c.., phi_p.., phi_c.., x.., extras
  --out PLAN.lcm        the plan resampled at the runtime rate, an LCM log (completed paths only)
  --plot FILE.png       stroboscopic arm with compliance ellipses, actuator profiles, cond(J);
                        roadmap / global / multistart on 3R-VSA tasks: the solution surface
                        with bifurcations and the locally optimal paths
  --psi RAD             override initial.psi (3R arms; accepts pi expressions, e.g. pi/2)
  --elbow up|down       override initial.elbow (3R arms)
  --dot FILE.dot        roadmap: the roadmap as a Graphviz digraph
  --period-start T      roadmap, closed (periodic) compliance tasks: count the routes with the period
                        cut at t = T in [0, 1) instead of t = 0, or `first-coregular`: just after
                        the first feasible coregular value (sec. 4.3); the cyclic count is the
                        same for every cut, the total is not (summary: period_start)
  --nodes SOURCE        roadmap, 3R-VSA particle tasks: joint-limit nodes from the sweep over t of
                        the psi chart (default), from the boundary-edge planner started at the S,
                        T and C self-motions (sec. 4.4), or `traced`: slices of traced
                        self-motions, no chart (the only construction for other arms);
                        global --nodes traced: the bb-algorithm over that roadmap on a 3R-VSA task
  --max-routes N        global: consider at most N routes (3R-VSA, traced) / deform at most N
                        classes (kinematic-only); an opt-out of the certificate: by default every
                        class is deformed or culled by its bound (summary: certified)
  --all-classes         global: deform every class, also those the bounds cull (for comparison;
                        kinematic-only tasks of at most 100000 classes)
  --compare-starts N    global (kinematic-only tasks, arms without the chart): also run an N-start
                        multistart and report its best cost and time beside the global one
  --starts N            multistart, optimize: number of start configurations (default 24)
  --boundary B          override the task's boundary condition: free, fixed or periodic
  --turns N             --out: play t = 0 -> 1 N times in a row (periodic tasks; overrides
                        execution.turns, default 1); a periodic plan holds one pass and
                        plays N by default (pcc-rt --turns overrides it)
  --unroll              --out: knots for every one of the N passes (a plan that is not
                        periodic, e.g. to stream it), not one periodic pass
  --sign KEY            --out: sign the plan with the Ed25519 key file KEY (pcc-keygen sign;
                        mode 0600); pcc-rt --trust-key KEY.pub plays only plans so signed
  --ramp S              --out: speed up from rest over the first S seconds and slow down to rest
                        over the last S (overrides execution.ramp_s, default 0: full speed from
                        start to end); the plan lasts N duration_s + S seconds
  --env FILE.yaml       the environment (walls, crank, obstacles; docs/task_format.md) instead of
                        the task file's `environment:`, or `none` (free space); instantaneous
                        stops with status collision where a link comes closer to an obstacle
                        than its clearance, optimize keeps the clearance at every sample
  -h, --help            this text

task file (full schema: docs/task_format.md):
  arm:        links [{length, weight, com}], gravity [dx, dy] | off, joint_limits {min, max},
              vsa {profile: exponential|linear, phi: [min, max], compliance: [min, max]}
  task:       coordinates particle|general, path {kind: linear|block|crank|spline, ...}
  criterion:  actuator | joint | {diagonal: [...]}
  initial:    {elbow: up|down, psi: RAD} or {q0: [...], units: deg|rad, hold: [k, ...]}
  execution:  {duration_s, rate_hz, turns, ramp_s}
  integrator: {step_tol, task_tol, cond_max, dt_max, dt_min}
  environment: {file: ENV.yaml} or {walls, crank, obstacles: [{polygon | half_plane, clearance}]}
  Numbers may be pi expressions (pi/2, -3*pi/4).

Outputs appear whole or not at all. Exit status: 0 completed, 1 the path terminated before
t = 1 or at a collision (outputs still written, except --out), 2 bad input or usage (one line on stderr).
)";

const char* ModeName(Mode m) {
  switch (m) {
    case Mode::kInit: return "init";
    case Mode::kInstantaneous: return "instantaneous";
    case Mode::kGlobal: return "global";
    case Mode::kRoadmap: return "roadmap";
    case Mode::kMultistart: return "multistart";
    case Mode::kOptimize: return "optimize";
  }
  return "?";
}

bool ModePlans(Mode m, int k) {
  switch (m) {
    case Mode::kInit:
    case Mode::kInstantaneous: return k >= 0;
    case Mode::kOptimize: return k >= 1;
    case Mode::kGlobal:
    case Mode::kRoadmap:
    case Mode::kMultistart: return k == 1;
  }
  return false;
}

namespace {

Mode ParseMode(const std::string& s) {
  for (Mode m : {Mode::kInit, Mode::kInstantaneous, Mode::kGlobal, Mode::kRoadmap, Mode::kMultistart, Mode::kOptimize}) {
    if (s == ModeName(m)) return m;
  }
  throw InputError("unknown mode '" + s +
                   "' (expected init, instantaneous, roadmap, global, multistart or optimize; see --help)");
}

// A whole number in 1..max for option `name`.
int Count(const char* name, const std::string& v, long max) {
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (end == v.c_str() || *end != '\0' || n < 1 || n > max) {
    throw InputError(std::string(name) + ": expected an integer in 1.." + std::to_string(max) + ", got '" + v + "'");
  }
  return static_cast<int>(n);
}

}  // namespace

Args ParseArgs(int argc, char** argv) {
  Args a;
  std::vector<std::string> pos;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) throw InputError(std::string(name) + " needs a value");
      return argv[++i];
    };
    if (s == "-h" || s == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (s == "--summary") a.summary = value("--summary");
    else if (s == "--csv") a.csv = value("--csv");
    else if (s == "--out") a.out = value("--out");
    else if (s == "--plot") a.plot = value("--plot");
    else if (s == "--unroll") a.unroll = true;
    else if (s == "--sign") a.sign = value("--sign");
    else if (s == "--dot") a.dot = value("--dot");
    else if (s == "--env") a.env = value("--env");
    else if (s == "--psi") {
      const std::string v = value("--psi");
      double psi;
      if (!ParseNumber(v, &psi)) throw InputError("--psi: expected a number or k*pi/d, got '" + v + "'");
      a.psi = psi;
    } else if (s == "--elbow") {
      a.elbow = value("--elbow");
      if (*a.elbow != "up" && *a.elbow != "down") throw InputError("--elbow: expected up or down, got '" + *a.elbow + "'");
    } else if (s == "--starts") {
      a.starts = Count("--starts", value("--starts"), 100000);
    } else if (s == "--max-routes") {
      a.max_routes = Count("--max-routes", value("--max-routes"), 10000000);
    } else if (s == "--compare-starts") {
      a.compare_starts = Count("--compare-starts", value("--compare-starts"), 100000);
    } else if (s == "--nodes") {
      a.nodes = value("--nodes");
      if (a.nodes != "sweep" && a.nodes != "boundary-edges" && a.nodes != "traced") {
        throw InputError("--nodes: expected sweep, boundary-edges or traced, got '" + a.nodes + "'");
      }
      a.nodes_given = true;
    } else if (s == "--period-start") {
      const std::string v = value("--period-start");
      double t;
      if (v != "first-coregular" && (!ParseNumber(v, &t) || t < 0.0 || t >= 1.0)) {
        throw InputError("--period-start: expected a t in [0, 1) or first-coregular, got '" + v + "'");
      }
      a.period_start = v;
    } else if (s == "--all-classes") {
      a.all_classes = true;
    } else if (s == "--boundary") {
      a.boundary = value("--boundary");
      if (*a.boundary != "free" && *a.boundary != "fixed" && *a.boundary != "periodic") {
        throw InputError("--boundary: expected free, fixed or periodic, got '" + *a.boundary + "'");
      }
    } else if (s == "--turns") {
      a.turns = Count("--turns", value("--turns"), 1000000);
    } else if (s == "--ramp") {
      const std::string v = value("--ramp");
      double r;
      if (!ParseNumber(v, &r) || r < 0.0) throw InputError("--ramp: expected a number of seconds >= 0, got '" + v + "'");
      a.ramp = r;
    } else if (!s.empty() && s[0] == '-') throw InputError("unknown option '" + s + "' (see --help)");
    else pos.push_back(s);
  }
  if (pos.size() != 2) throw InputError("expected MODE and TASK.yaml (see --help)");
  a.mode = ParseMode(pos[0]);
  a.task = pos[1];
  if (!a.dot.empty() && a.mode != Mode::kRoadmap) throw InputError("--dot goes with the roadmap mode");
  if (a.compare_starts > 0 && a.mode != Mode::kGlobal) throw InputError("--compare-starts goes with the global mode");
  if (a.nodes_given && a.mode != Mode::kRoadmap && !(a.mode == Mode::kGlobal && a.nodes == "traced")) {
    throw InputError("--nodes goes with the roadmap mode (and --nodes traced with global)");
  }
  if (a.period_start && a.mode != Mode::kRoadmap) throw InputError("--period-start goes with the roadmap mode");
  if (a.all_classes && a.mode != Mode::kGlobal) throw InputError("--all-classes goes with the global mode");
  if (!a.sign.empty()) {
    if (a.out.empty()) throw InputError("--sign goes with --out");
    // read before planning, so a key that cannot be used stops the run at once
    char why[PCC_KEY_WHY_LEN];
    if (pcc_key_file_read(a.sign.c_str(), PCC_KEY_SIGN_SECRET, a.sign_seed.data(), why, sizeof why) != PCC_KEY_OK) {
      throw InputError(std::string("--sign: ") + why);
    }
  }
  return a;
}

}  // namespace pcc
