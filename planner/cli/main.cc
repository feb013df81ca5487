// pcc-plan: offline planner CLI. Exit codes: 0 done, 1 planning did not complete, 2 bad input.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/check_arm.h"
#include "cli/cli_args.h"
#include "cli/cli_global_rik.h"
#include "cli/cli_output.h"
#include "cli/output_files.h"
#include "cli/report.h"
#include "export/plan_export.h"
#include "global/global_3r.h"
#include "global/global_traced.h"
#include "global/multistart.h"
#include "global/optimize.h"
#include "local/null_space_deformation.h"
#include "global/roadmap_3r.h"
#include "global/roadmap_rik3r.h"
#include "global/traced_roadmap.h"
#include "local/instantaneous.h"
#include "model/clearance.h"
#include "model/errors.h"
#include "model/initial_config.h"
#include "model/task_file.h"

namespace {

using pcc::Args;
using pcc::Mode;
using pcc::ModeName;
using pcc::PsiOf;
using pcc::PsiPath;
using pcc::RunTool;
using pcc::StartConfiguration;
using pcc::SurfaceTask;
using pcc::WriteSurface;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Progress on stderr: one line rewritten in place on a terminal; otherwise, if `log`, a line at
// every tenth of the total.
void Progress(const char* mode, bool tty, bool log, const std::string& what, int done, int total) {
  if (tty) {
    std::fprintf(stderr, "\rpcc-plan %s: %d/%d %s", mode, done, total, what.c_str());
    if (done == total) std::fprintf(stderr, "\n");
  } else if (log && (done == total || done % std::max(1, total / 10) == 0)) {
    std::fprintf(stderr, "pcc-plan %s: %d/%d %s\n", mode, done, total, what.c_str());
  }
}

// roadmap and global (3R-VSA) work on the solution surface of a 3R particle task.
pcc::RoadmapOptions RoadmapOptionsOf(const pcc::TaskSpec& spec) {
  pcc::RoadmapOptions ro;
  ro.elbow_up = spec.initial.elbow_up;
  return ro;
}

void RequireOneRedundancy(const Args& args, const pcc::Model& model) {
  if (!pcc::ModePlans(args.mode, model.n() - model.m())) {
    throw pcc::InputError(args.task + ": " + ModeName(args.mode) + ": expected one degree of redundancy (n - m = 1), got n - m = " +
                          std::to_string(model.n() - model.m()) + " (n = " + std::to_string(model.n()) + ", m = " +
                          std::to_string(model.m()) + ")");
  }
}

// --- roadmap ---

// Kinematic-only task: the sub-task roadmap of ch. 3, reported as counts.
int RunRoadmapKinematic(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model, Clock::time_point t0) {
  if (!args.dot.empty() || !args.plot.empty() || args.period_start) {
    throw pcc::InputError("roadmap: --dot, --plot and --period-start are for compliance tasks; kinematic tasks report counts");
  }
  const pcc::RikRoadmap rk = pcc::BuildRikRoadmap3R(model, *spec.path);
  const double wall = SecondsSince(t0);
  nlohmann::json j;
  j["mode"] = "roadmap";
  j["status"] = "completed";
  j["task"] = {{"name", spec.name}, {"file", spec.file}, {"path", spec.path->Kind()}, {"kinematic_only", true}};
  j["coregular_radii"] = rk.coregular_radii;
  j["crossings"] = nlohmann::json::array();
  for (const auto& c : rk.crossings) j["crossings"].push_back({{"t", c.t}, {"radius", c.radius}});
  j["sub_tasks"] = rk.sequence;
  j["homotopy_classes"] = rk.homotopy_classes;
  j["wall_time_s"] = wall;
  pcc::OutputSet outputs;
  if (!args.summary.empty()) pcc::WriteText(outputs.Add(args.summary), j.dump(2) + "\n");
  outputs.Commit();
  std::fprintf(stderr, "pcc-plan roadmap: %zu coregular crossings, %s: %llu homotopy classes, %.3f s\n",
               rk.crossings.size(), rk.sequence.c_str(), static_cast<unsigned long long>(rk.homotopy_classes), wall);
  return 0;
}

// The summary of a 3R-VSA roadmap.
nlohmann::json RoadmapSummary(const pcc::TaskSpec& spec, const pcc::RoadmapOptions& ro, const pcc::Roadmap& rm,
                              double wall) {
  nlohmann::json j;
  j["mode"] = "roadmap";
  j["status"] = rm.routes > 0 ? "completed" : "infeasible";
  if (rm.routes == 0) j["reason"] = "no route through the roadmap: no feasible joint path realizes the whole task";
  j["task"] = {{"name", spec.name}, {"file", spec.file}, {"path", spec.path->Kind()}, {"m_p", spec.m_p}};
  if (spec.arm.n_joints == 3 && spec.m_p == 2) j["elbow"] = ro.elbow_up ? "up" : "down";
  if (rm.node_source == pcc::NodeSource::kTraced) {
    j["coordinate"] = spec.m_p == 2 ? "end-effector orientation" : "q_p1";
  }
  j["routes"] = rm.routes;
  j["cyclic_routes"] = rm.cyclic_routes;
  j["periodic_task"] = rm.periodic_task;
  j["homotopy_classes"] = spec.boundary == pcc::Boundary::kPeriodic ? rm.cyclic_routes : rm.routes;
  j["nodes"] = rm.nodes.size();
  j["edges"] = rm.edges.size();
  j["slices"] = rm.slices;
  j["coregular_values"] = nlohmann::json::array();
  for (const auto& c : rm.coregular) {
    if (rm.node_source == pcc::NodeSource::kTraced) {  // a singular configuration, no alignment case
      j["coregular_values"].push_back({{"t", c.t}, {"psi", c.psi}, {"q", std::vector<double>(c.q.data(), c.q.data() + c.q.size())},
                                       {"feasible", c.feasible}});
      continue;
    }
    j["coregular_values"].push_back({{"t", c.t}, {"psi", c.psi}, {"alignment", c.alignment}, {"q_cc", c.q_cc},
                                     {"q_ck", c.q_ck}, {"alpha", c.alpha}, {"psi_c", {c.psi_c_min, c.psi_c_max}},
                                     {"feasible", c.feasible}});
  }
  std::map<std::string, int> kinds;
  for (const auto& n : rm.nodes) ++kinds[NodeKindName(n.kind)];
  j["node_kinds"] = kinds;
  j.update(pcc::RoadmapNodeSummary(rm));
  j["wall_time_s"] = wall;
  return j;
}

// --period-start of a closed task in (0, 1), or 0. first-coregular: the midpoint between the first
// feasible coregular value and the next roadmap node after it (every cut in between counts the
// same; a node exactly at the cut has no region across it).
double PeriodStart(const Args& args, const pcc::Roadmap& rm) {
  double t = 0.0;
  if (*args.period_start != "first-coregular") {
    pcc::ParseNumber(*args.period_start, &t);
    return t;
  }
  double tc = HUGE_VAL;
  for (const auto& c : rm.coregular) {
    if (c.feasible && c.t > 0.0 && c.t < 1.0) tc = std::min(tc, c.t);
  }
  if (!std::isfinite(tc)) {
    throw pcc::InputError(args.task + ": --period-start first-coregular: the task has no feasible coregular value");
  }
  double next = 1.0;
  for (const auto& n : rm.nodes) {
    if (n.t > tc + 1e-9) next = std::min(next, n.t);
  }
  return 0.5 * (tc + next);
}

// The counts for every cut: constant between consecutive node times, so one count per interval
// (at its midpoint), neighbours with equal counts merged.
nlohmann::json CutTable(const pcc::Roadmap& rm) {
  std::vector<double> ts{0.0, 1.0};
  for (const auto& n : rm.nodes) ts.push_back(n.t);
  std::sort(ts.begin(), ts.end());
  nlohmann::json out = nlohmann::json::array();
  for (size_t i = 0; i + 1 < ts.size(); ++i) {
    if (ts[i + 1] - ts[i] < 1e-8) continue;
    uint64_t routes = 0, cyclic = 0;
    if (!rm.RoutesCutAt(0.5 * (ts[i] + ts[i + 1]), &routes, &cyclic)) continue;
    nlohmann::json* last = out.empty() ? nullptr : &out.back();
    if (last && (*last)["routes"] == routes && (*last)["cyclic_routes"] == cyclic) {
      (*last)["t"][1] = ts[i + 1];
    } else {
      out.push_back({{"t", {ts[i], ts[i + 1]}}, {"routes", routes}, {"cyclic_routes", cyclic}});
    }
  }
  return out;
}

void RequireClosed(const Args& args, const pcc::TaskSpec& spec) {
  if (const double gap = (spec.path->X(1.0) - spec.path->X(0.0)).norm(); gap > 1e-9) {
    std::ostringstream os;
    os << args.task << ": --period-start: expected a closed task (x(1) = x(0)), got |x(1) - x(0)| = " << gap;
    throw pcc::InputError(os.str());
  }
}

// The period cut, the summary, the Graphviz file and the surface plot of a roadmap.
int FinishRoadmap(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model, const pcc::RoadmapOptions& ro,
                  pcc::Roadmap* rmp, Clock::time_point t0) {
  pcc::Roadmap& rm = *rmp;
  const uint64_t routes_t0 = rm.routes;
  const double cut = args.period_start ? PeriodStart(args, rm) : 0.0;
  if (cut > 0.0 && !rm.RoutesCutAt(cut, &rm.routes, &rm.cyclic_routes)) {
    std::ostringstream os;
    os << args.task << ": --period-start: a roadmap node lies at t = " << cut << "; expected a cut between nodes";
    throw pcc::InputError(os.str());
  }
  const double wall = SecondsSince(t0);
  nlohmann::json j = RoadmapSummary(spec, ro, rm, wall);
  if (args.period_start) {
    j["period_start"] = cut;
    j["routes_cut_at_0"] = routes_t0;
    j["cuts"] = CutTable(rm);
  }
  pcc::OutputSet outputs;
  if (!args.summary.empty()) pcc::WriteText(outputs.Add(args.summary), j.dump(2) + "\n");
  if (!args.dot.empty()) pcc::WriteText(outputs.Add(args.dot), rm.Dot(spec.name));
  if (!args.plot.empty()) WriteSurface(model, spec, rm, j, {}, args.task, outputs.Add(args.plot));
  outputs.Commit();
  if (args.period_start) std::fprintf(stderr, "pcc-plan roadmap: period cut at t = %.6g\n", cut);
  if (rm.status != pcc::RoadmapStatus::kOk) {
    std::fprintf(stderr, "pcc-plan roadmap: warning: roadmap status %s, the counts are not reliable\n",
                 pcc::RoadmapStatusName(rm.status));
  }
  std::fprintf(stderr, "pcc-plan roadmap: %llu routes (%llu cyclic), %zu nodes, %zu edges, %zu coregular values, %.2f s\n",
               static_cast<unsigned long long>(rm.routes), static_cast<unsigned long long>(rm.cyclic_routes),
               rm.nodes.size(), rm.edges.size(), rm.coregular.size(), wall);
  return rm.routes > 0 && rm.status == pcc::RoadmapStatus::kOk ? 0 : 1;
}

// 3R-VSA task: the bifurcation-branch roadmap through the chart.
int RunRoadmapVsa(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model, Clock::time_point t0) {
  pcc::RoadmapOptions ro = RoadmapOptionsOf(spec);
  ro.node_source = args.nodes == "boundary-edges" ? pcc::NodeSource::kBoundaryEdges : pcc::NodeSource::kSweep;
  if (args.period_start) RequireClosed(args, spec);
  const bool tty = isatty(2);
  pcc::Roadmap rm = pcc::BuildRoadmap3R(model, *spec.path, ro, [tty](int done, int total) {
    Progress("roadmap", tty, false, "slices", done, total);
  });
  return FinishRoadmap(args, spec, model, ro, &rm, t0);
}

// Any arm with n - m = 1: the roadmap from traced self-motions (global/traced_roadmap.h). On a
// 3R arm the chosen elbow only, so that it matches the chart construction.
int RunRoadmapTraced(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model, Clock::time_point t0) {
  if (args.period_start) RequireClosed(args, spec);
  const pcc::VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
  const pcc::TracedRoadmapOptions to = pcc::TracedOptionsForTask(spec);
  const bool tty = isatty(2);
  pcc::Roadmap rm = pcc::BuildTracedRoadmap(model, solver, *spec.path, to, [tty](int done, int total) {
    Progress("roadmap", tty, false, "slices", done, total);
  });
  return FinishRoadmap(args, spec, model, RoadmapOptionsOf(spec), &rm, t0);
}

// roadmap: only --elbow of the overrides applies.
int RunRoadmap(const Args& args, const pcc::TaskSpec& spec, Clock::time_point t0) {
  if (!args.csv.empty() || !args.out.empty()) throw pcc::InputError("roadmap writes --summary, --dot and --plot");
  const pcc::Model model = pcc::MakeModel(spec);
  RequireOneRedundancy(args, model);
  const bool chart = spec.arm.n_joints == 3 && spec.m_p == 2;
  if (args.nodes == "traced" || !chart) {
    if (model.kinematic_only()) {
      throw pcc::InputError(args.task + ": roadmap: traced self-motions are for compliance tasks; kinematic-only 3R "
                            "particle tasks get the closed-manifold roadmap of ch. 3, got " +
                            std::to_string(spec.arm.n_joints) + " joints");
    }
    if (args.nodes_given && args.nodes != "traced") {
      throw pcc::InputError(args.task + ": --nodes " + args.nodes + " needs the 3R chart (3R arm, particle task), got " +
                            std::to_string(spec.arm.n_joints) + " joints and m_p = " + std::to_string(spec.m_p) +
                            "; other arms use --nodes traced");
    }
    return RunRoadmapTraced(args, spec, model, t0);
  }
  return model.kinematic_only() ? RunRoadmapKinematic(args, spec, model, t0) : RunRoadmapVsa(args, spec, model, t0);
}

// --- task, overrides, start ---

pcc::TaskSpec LoadTask(const Args& args) {
  pcc::TaskSpec spec = pcc::LoadTaskFile(args.task);
  if (args.env == "none") {
    spec.environment = {};
    spec.environment_file.clear();
  } else if (!args.env.empty()) {
    pcc::SetEnvironmentFile(&spec, args.env);
  }
  // the one-degree-of-redundancy deformation behind multistart and global knows no obstacles
  if (!spec.environment.obstacles.empty() && (args.mode == Mode::kMultistart || args.mode == Mode::kGlobal)) {
    throw pcc::InputError(args.task + ": environment: obstacles are kept clear by modes instantaneous and optimize, got " +
                          ModeName(args.mode) + " (--env none plans without them)");
  }
  if (args.elbow) spec.initial.elbow_up = *args.elbow == "up";
  return spec;
}

// --psi/--elbow, --boundary, --turns and --ramp over the task file's values.
void ApplyOverrides(const Args& args, pcc::TaskSpec* spec) {
  if (args.psi || args.elbow) {
    if (spec->initial.mode == pcc::InitialSpec::Mode::kExplicit) {
      throw pcc::InputError("--psi/--elbow apply to elbow/psi starts; the task file gives q0");
    }
    spec->initial.mode = pcc::InitialSpec::Mode::kAnalytic3R;
    if (args.psi) spec->initial.psi = *args.psi;
    if (args.elbow) spec->initial.elbow_up = *args.elbow == "up";
  }
  if (args.boundary) {
    spec->boundary = *args.boundary == "free" ? pcc::Boundary::kFree
                     : *args.boundary == "fixed" ? pcc::Boundary::kFixedStart : pcc::Boundary::kPeriodic;
  }
  if (args.turns) spec->execution.turns = *args.turns;
  if (args.ramp) spec->execution.ramp_s = *args.ramp;
  try {
    pcc::CheckExecution(*spec, args.turns ? "--turns" : "execution.turns", args.ramp ? "--ramp" : "execution.ramp_s");
  } catch (const pcc::InputError& e) {
    // a value from the task file names the file, one from the command line its option
    const std::string what = e.what();
    throw pcc::InputError(what.rfind("execution", 0) == 0 ? args.task + ": " + what : what);
  }
}

// The task's model; its input errors name the task file.
pcc::Model TaskModel(const Args& args, const pcc::TaskSpec& spec) {
  try {
    return pcc::MakeModel(spec);
  } catch (const pcc::InputError& e) {
    throw pcc::InputError(args.task + ": " + e.what());
  }
}

// The task file's start configuration; global planning picks its own starts and needs it only
// for the multistart comparison (--compare-starts).
pcc::InitialResult TaskStart(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model) {
  if (args.mode == Mode::kGlobal && args.compare_starts == 0) return {};
  pcc::InitialResult init;
  try {
    init = StartConfiguration(spec, model);
  } catch (const pcc::InputError& e) {
    throw pcc::InputError(args.task + ": " + e.what());
  }
  // a start in an obstacle (or within its clearance) is bad input, not a planning result
  if (const auto c = pcc::SmallestMargin(model, spec.environment, init.q); c && pcc::Violates(*c)) {
    const pcc::Obstacle& ob = spec.environment.obstacles[c->obstacle];
    std::ostringstream os;
    os << args.task << ": initial: link " << c->link + 1 << " of the start configuration is " << c->closest.distance
       << " from obstacle '" << ob.name << "', expected at least its clearance " << ob.clearance;
    throw pcc::InputError(os.str());
  }
  return init;
}

// --- planning, one function per mode ---

// What a planning mode produced, for the summary and the outputs.
struct Planned {
  pcc::PathResult path;
  nlohmann::json extra;                    // summary entries of the mode
  std::vector<PsiPath> found;              // locally optimal paths, for the surface plot
  std::unique_ptr<pcc::Roadmap> roadmap;   // global 3R-VSA: the roadmap planned over
  int homotopy_class = -1;                 // global: index of the best route among the roadmap's routes
};

// init: the start configuration alone.
void PlanInitMode(const pcc::Model& model, const pcc::InitialResult& init, Planned* p) {
  p->path.status = pcc::PathStatus::kCompleted;
  pcc::ModelWorkspace ws;
  p->path.samples.push_back({0.0, init.q, pcc::VectorXd::Zero(model.n()), model.JacobianCondition(init.q, &ws),
                             init.task_error, 0});
  p->path.max_task_error = init.task_error;
}

// instantaneous: the instantaneously optimal path from the start.
void PlanInstantaneousMode(const pcc::TaskSpec& spec, const pcc::Model& model, pcc::VelocitySolver* solver,
                           const pcc::InitialResult& init, Planned* p) {
  p->path = pcc::PlanInstantaneous(model, *spec.path, solver, init.q, spec.integrator, &spec.environment);
}

// multistart: the starts, the local optima (best first) and the failed seeds in the summary.
void NoteMultistart(const Args& args, const pcc::TaskSpec& spec, const pcc::MultistartResult& ms, Planned* p) {
  nlohmann::json& extra = p->extra;
  extra["starts"] = ms.starts;
  extra["admissible_starts"] = ms.admissible;
  extra["completed_seeds"] = ms.completed;
  extra["initial_cost_range"] = {ms.initial_cost_min, ms.initial_cost_max};
  extra["boundary"] = args.boundary ? *args.boundary : std::string(spec.boundary == pcc::Boundary::kFree ? "free"
                                                          : spec.boundary == pcc::Boundary::kPeriodic ? "periodic" : "fixed");
  extra["locally_optimal"] = nlohmann::json::array();
  for (const auto& o : ms.optima) {
    if (SurfaceTask(spec)) p->found.push_back(PsiOf(o.path));
    extra["locally_optimal"].push_back(
        {{"cost", o.cost}, {"initial_cost", o.initial_cost}, {"start", o.start}, {"seeds", o.seeds}});
  }
  extra["failed_seeds"] = nlohmann::json::array();
  for (const auto& [i, why] : ms.failures) extra["failed_seeds"].push_back({{"start", i}, {"reason", why}});
}

// multistart: every start planned and deformed; the best local optimum is the result.
void PlanMultistartMode(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model,
                        const pcc::VelocitySolver& solver, pcc::InitialResult* init, Planned* p) {
  if (!pcc::ModePlans(Mode::kMultistart, model.n() - model.m())) {
    throw pcc::InputError(args.task + ": multistart needs one degree of redundancy, got n - m = " +
                          std::to_string(model.n() - model.m()));
  }
  pcc::MultistartOptions mo;
  mo.starts = args.starts;
  mo.deform.boundary = spec.boundary;
  const auto starts = pcc::StartConfigurations(model, solver, spec, args.starts, init->q);
  const bool tty = isatty(2);
  const pcc::MultistartResult ms = pcc::RunMultistart(model, spec, starts, mo, [tty](int done, int total) {
    Progress("multistart", tty, true, "seeds", done, total);
  });
  NoteMultistart(args, spec, ms, p);
  if (ms.optima.empty()) {
    p->path.status = pcc::PathStatus::kInfeasible;
    p->path.reason = "no start produced a complete path";
  } else {
    p->path = ms.optima.front().path;
    init->q = p->path.samples.front().q;
    init->method = "multistart, best of " + std::to_string(ms.optima.size()) + " local optima";
  }
}

// optimize: any degree of redundancy k >= 1; starts on the start self-motion manifold, each
// instantaneous seed deformed in null-space coordinates; the best local optimum is the result.
void PlanOptimizeMode(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model,
                      const pcc::VelocitySolver& solver, pcc::InitialResult* init, Planned* p) {
  const int dor = model.n() - model.m();
  pcc::MultistartOptions mo;
  mo.starts = args.starts;
  mo.deform = pcc::NullSpaceDeformOptions(spec.boundary);
  pcc::StartSamplingOptions so;
  if (!spec.environment.obstacles.empty()) mo.deform.environment = so.environment = &spec.environment;
  const auto starts = pcc::NullSpaceStarts(model, solver, spec.path->X(0.0), init->q, args.starts, so);
  const bool tty = isatty(2);
  const pcc::MultistartResult ms = pcc::RunOptimize(model, spec, starts, mo, [tty](int done, int total) {
    Progress("optimize", tty, true, "starts", done, total);
  });
  NoteMultistart(args, spec, ms, p);
  nlohmann::json& extra = p->extra;
  extra["dor"] = dor;
  extra["method"] = "null-space path deformation, SLSQP";
  extra["local_optima"] = nlohmann::json::array();
  for (const auto& o : ms.optima) extra["local_optima"].push_back({{"cost", o.cost}, {"starts", o.seeds}});
  if (ms.optima.empty()) {
    p->path.status = pcc::PathStatus::kInfeasible;
    p->path.reason = "no start produced an optimized path";
  } else {
    p->path = ms.optima.front().path;
    init->q = p->path.samples.front().q;
    init->method = "optimize, best of " + std::to_string(ms.optima.size()) + " local optima";
  }
}

// global (3R-VSA): the roadmap's routes in the summary, deformed, culled or failed.
void NoteGlobalRoutes(const pcc::TaskSpec& spec, const pcc::Roadmap& rm, const pcc::GlobalResult& gr, Planned* p) {
  nlohmann::json& extra = p->extra;
  extra["routes"] = rm.routes;
  extra["cyclic_routes"] = rm.cyclic_routes;
  extra["homotopy_classes"] = spec.boundary == pcc::Boundary::kPeriodic ? rm.cyclic_routes : rm.routes;
  extra["sub_tasks"] = gr.sub_tasks;
  extra["upper_bound"] = gr.upper_bound;
  extra["promising_classes"] = gr.promising;
  pcc::NoteCertificate(gr.certified, gr.classes_deformed, gr.classes_culled_by_bound, gr.best_bound_gap, &extra);
  extra["classes_unresolved"] = gr.classes_unresolved;
  extra["bound_violations"] = gr.bound_violations;
  extra["locally_optimal"] = nlohmann::json::array();
  extra["culled_routes"] = nlohmann::json::array();
  extra["failed_routes"] = nlohmann::json::array();
  for (const auto& r : gr.routes) {
    if (r.ok) {
      extra["locally_optimal"].push_back({{"cost", r.cost}, {"lower_bound", r.lower_bound}, {"seed_cost", r.seed_cost},
                                          {"promising", r.promising}, {"route", r.edges}});
      p->found.push_back(PsiOf(r.path));
    } else if (r.culled) {
      extra["culled_routes"].push_back({{"route", r.edges}, {"lower_bound", r.lower_bound}});
    } else {
      extra["failed_routes"].push_back({{"route", r.edges}, {"lower_bound", r.lower_bound}, {"reason", r.reason}});
    }
  }
}

// global (3R-VSA): the best deformed route is the result; else why there is none.
void TakeBestRoute(const pcc::GlobalResult& gr, pcc::InitialResult* init, Planned* p) {
  const auto& res = gr.routes;
  if (res.empty()) {
    p->path.status = pcc::PathStatus::kInfeasible;
    p->path.reason = "no route through the roadmap: no feasible joint path realizes the whole task";
  } else if (!res.front().ok) {
    p->path.status = pcc::PathStatus::kTerminated;  // the task is feasible; the planner failed
    p->path.reason = "no route could be deformed (" + std::to_string(res.size()) + " tried): " + res.front().reason;
  } else {
    p->path = res.front().path;
    p->extra["best_route"] = res.front().edges;
    p->extra["best_class"] = p->homotopy_class = res.front().route;
    init->q = p->path.samples.front().q;
    init->method = std::string(gr.certified ? "global (certified)" : "global (not certified)") + ": best of " +
                   std::to_string(gr.promising) + " promising of " + std::to_string(res.size()) + " routes";
  }
}

// global (3R-VSA): the bb-algorithm over the routes of the bifurcation-branch roadmap.
void PlanGlobalVsaMode(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model,
                       pcc::InitialResult* init, Planned* p) {
  p->roadmap = std::make_unique<pcc::Roadmap>(pcc::BuildRoadmap3R(model, *spec.path, RoadmapOptionsOf(spec)));
  const bool tty = isatty(2);
  pcc::GlobalOptions go;
  go.max_routes = static_cast<size_t>(args.max_routes);
  go.cull = !args.all_classes;
  const pcc::GlobalResult gr = pcc::PlanGlobal3R(model, spec, *p->roadmap, go,
                                                 [tty](const std::string& what, int done, int total) {
                                                   Progress("global", tty, true, what, done, total);
                                                 });
  NoteGlobalRoutes(spec, *p->roadmap, gr, p);
  TakeBestRoute(gr, init, p);
}

// --compare-starts N: an N-start multistart on the same task beside the global result.
// `class_of` (if given) names the homotopy class of each local optimum.
void CompareStarts(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model, const pcc::VectorXd& q0,
                   const std::function<int(const std::vector<pcc::PathSample>&)>& class_of, Planned* p) {
  const Clock::time_point t0 = Clock::now();
  const pcc::VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
  pcc::MultistartOptions mo;
  mo.starts = args.compare_starts;
  mo.deform.boundary = spec.boundary;
  const auto starts = pcc::StartConfigurations(model, solver, spec, mo.starts, q0);
  const bool tty = isatty(2);
  const pcc::MultistartResult ms = pcc::RunMultistart(model, spec, starts, mo, [tty](int done, int total) {
    Progress("multistart", tty, true, "seeds", done, total);
  });
  nlohmann::json m = {{"starts", ms.starts}, {"completed_seeds", ms.completed}, {"optima", ms.optima.size()},
                      {"wall_time_s", SecondsSince(t0)}};
  if (!ms.optima.empty()) m["cost"] = ms.optima.front().cost;
  m["locally_optimal"] = nlohmann::json::array();
  for (const auto& o : ms.optima) {
    nlohmann::json j = {{"cost", o.cost}, {"seeds", o.seeds}};
    if (class_of) j["class"] = class_of(o.path.samples);
    m["locally_optimal"].push_back(j);
  }
  p->extra["multistart"] = m;
}

// global, any other arm with n - m = 1: the bb-algorithm over the routes of the roadmap from
// traced self-motions.
void PlanGlobalTracedMode(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model,
                          pcc::InitialResult* init, Planned* p) {
  RequireOneRedundancy(args, model);
  const Clock::time_point t0 = Clock::now();
  const pcc::VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
  const bool tty = isatty(2);
  std::vector<pcc::TracedSlice> slices;
  p->roadmap = std::make_unique<pcc::Roadmap>(pcc::BuildTracedRoadmap(
      model, solver, *spec.path, pcc::TracedOptionsForTask(spec),
      [tty](int done, int total) { Progress("global", tty, true, "roadmap slices", done, total); }, &slices));
  const double roadmap_s = SecondsSince(t0);
  if (p->roadmap->status != pcc::RoadmapStatus::kOk) {  // its routes are not the homotopy classes
    p->path.status = pcc::PathStatus::kTerminated;
    p->path.reason = std::string("the traced roadmap is not complete (") + pcc::RoadmapStatusName(p->roadmap->status) + ")";
    p->extra["roadmap_wall_time_s"] = roadmap_s;
    return;
  }
  pcc::GlobalOptions go;
  go.max_routes = static_cast<size_t>(args.max_routes);
  go.cull = !args.all_classes;
  go.polish_nodes = go.deform.max_nodes;
  const pcc::GlobalResult gr = pcc::PlanGlobalTraced(model, spec, *p->roadmap, slices, go,
                                                     [tty](const std::string& what, int done, int total) {
                                                       Progress("global", tty, true, what, done, total);
                                                     });
  NoteGlobalRoutes(spec, *p->roadmap, gr, p);
  p->extra["node_source"] = "traced";
  p->extra["coregular_values"] = nlohmann::json::array();
  for (const auto& c : p->roadmap->coregular) p->extra["coregular_values"].push_back({{"t", c.t}, {"feasible", c.feasible}});
  p->extra["roadmap_wall_time_s"] = roadmap_s;
  p->extra["global_wall_time_s"] = SecondsSince(t0);
  p->extra["polished_nodes"] = gr.polished ? go.polish_nodes : 0;
  p->extra["deformed_classes"] = std::count_if(gr.routes.begin(), gr.routes.end(), [](const auto& r) { return r.ok; });
  p->found.clear();  // no psi chart to draw them on
  TakeBestRoute(gr, init, p);
  if (args.compare_starts > 0) {
    const auto routes = p->roadmap->Routes(spec.boundary == pcc::Boundary::kPeriodic,
                                            go.max_routes > 0 ? go.max_routes : pcc::kMaxRoutesHeld);
    CompareStarts(args, spec, model, init->q, [&](const std::vector<pcc::PathSample>& path) {
      return pcc::TracedClassOf(model, spec, *p->roadmap, slices, routes, path);
    }, p);
  }
}

// global (kinematic-only): the bb-algorithm over the sub-task classes of the ch. 3 roadmap.
void PlanGlobalKinematicMode(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model,
                             pcc::InitialResult* init, Planned* p) {
  pcc::RunGlobalRik(args, spec, model, init->q, &p->path, init, &p->extra);
}

// The planning step of the mode; global and multistart replace the start by the result's.
Planned Plan(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model, pcc::VelocitySolver* solver,
             pcc::InitialResult* init) {
  Planned p;
  switch (args.mode) {
    case Mode::kInit: PlanInitMode(model, *init, &p); break;
    case Mode::kInstantaneous: PlanInstantaneousMode(spec, model, solver, *init, &p); break;
    case Mode::kMultistart: PlanMultistartMode(args, spec, model, *solver, init, &p); break;
    case Mode::kOptimize: PlanOptimizeMode(args, spec, model, *solver, init, &p); break;
    case Mode::kGlobal:
      if (spec.kinematic_only) PlanGlobalKinematicMode(args, spec, model, init, &p);
      else if (SurfaceTask(spec) && args.nodes != "traced") PlanGlobalVsaMode(args, spec, model, init, &p);
      else PlanGlobalTracedMode(args, spec, model, init, &p);
      break;
    case Mode::kRoadmap: throw std::logic_error("roadmap is planned by RunRoadmap");
  }
  return p;
}

// --- summary and outputs ---

nlohmann::json MakeSummary(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model,
                           const pcc::InitialResult& init, const Planned& p, double wall) {
  nlohmann::json summary = pcc::Summary(spec, model, init, p.path, wall);
  summary["mode"] = ModeName(args.mode);
  if (!spec.environment.obstacles.empty() || !spec.environment_file.empty()) {
    nlohmann::json& env = summary["environment"];
    env["file"] = spec.environment_file;
    env["obstacles"] = nlohmann::json::array();
    for (const auto& ob : spec.environment.obstacles) {
      nlohmann::json o = {{"name", ob.name}, {"clearance", ob.clearance}};
      if (ob.shape == pcc::ObstacleShape::kPolygon) {
        for (const auto& v : ob.vertices_W) o["polygon"].push_back({v.x(), v.y()});
      } else {
        o["half_plane"] = {{"point", {ob.contact.point.x(), ob.contact.point.y()}},
                           {"normal", {ob.contact.normal.x(), ob.contact.normal.y()}}};
      }
      env["obstacles"].push_back(o);
    }
    // the start is checked in every mode, the path by instantaneous and optimize
    env["path_checked"] = args.mode == Mode::kInstantaneous || args.mode == Mode::kOptimize;
  }
  for (auto& e : summary["events"]) {
    if (e["kind"] == "collision") e["obstacle_name"] = spec.environment.obstacles.at(e["obstacle"].get<int>()).name;
  }
  for (auto it = p.extra.begin(); it != p.extra.end(); ++it) summary[it.key()] = it.value();
  return summary;
}

// --out: the plan for the runtime, of completed paths only; noted in the summary.
void ExportPlan(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model, pcc::VelocitySolver* solver,
                const Planned& p, pcc::OutputSet* outputs, nlohmann::json* summary) {
  if (p.path.status != pcc::PathStatus::kCompleted) {
    std::cerr << "pcc-plan: " << pcc::PathStatusName(p.path.status) << " at t = " << p.path.t_end
              << "; no plan written to " << args.out << "\n";
    return;
  }
  pcc::PlanExportOptions opt;
  opt.unroll = args.unroll;
  opt.periodic = spec.boundary == pcc::Boundary::kPeriodic;
  opt.sign = !args.sign.empty();
  opt.sign_seed = args.sign_seed;
  const pcc::PlanExportInfo info = pcc::WritePlan(outputs->Add(args.out), model, *spec.path, solver, p.path,
                                                  spec.execution, spec.integrator.task_tol, p.homotopy_class, opt);
  (*summary)["plan"] = {{"file", args.out},
                        {"bytes", info.bytes},
                        {"knots", info.knot_count},
                        {"periodic", info.periodic && !args.unroll},
                        {"dt_us", info.dt_us},
                        {"duration_s", info.duration_s},
                        {"turns", spec.execution.turns},
                        {"ramp_s", spec.execution.ramp_s},
                        {"knots_crc32", info.knots_crc32},
                        {"signer", info.signer.empty() ? nlohmann::json(nullptr) : nlohmann::json(info.signer)},
                        {"checked_ticks", info.checked_ticks},
                        {"max_task_error", info.max_task_error},
                        {"interpolation", {{"position", info.interp_position},
                                           {"compliance", info.interp_compliance},
                                           {"reference", info.interp_reference},
                                           {"joint", info.interp_joint},
                                           {"budget", {{"position", opt.budget.position},
                                                       {"compliance", opt.budget.compliance},
                                                       {"reference", opt.budget.reference},
                                                       {"joint", opt.budget.joint}}}}}};
  const pcc::RateCheck& rc = info.rate;
  if (!rc.checked) return;
  nlohmann::json runs = nlohmann::json::array();
  for (const pcc::ScaledRun& r : rc.runs) {
    runs.push_back({{"kind", "scaled"}, {"tau_start", r.tau_start}, {"tau_end", r.tau_end}, {"t_start", r.t_start},
                    {"t_end", r.t_end}, {"min_scale", r.min_scale}, {"samples", r.samples}});
  }
  auto bound = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  (*summary)["plan"]["joint_rate"] = {{"angle", bound(spec.execution.angle_rate)},
                                      {"compliance", bound(spec.execution.compliance_rate)},
                                      {"realizable_at_speed", rc.scaled_samples == 0},
                                      {"scaled_samples", rc.scaled_samples},
                                      {"min_scale", rc.min_scale},
                                      {"tau_min_scale", rc.tau_min_scale},
                                      {"t_min_scale", rc.t_min_scale},
                                      {"plan_rate_max", rc.plan_rate_max},
                                      {"events", runs}};
  if (rc.scaled_samples > 0) {
    std::fprintf(stderr,
                 "pcc-plan: warning: the plan is not realizable at its speed: at %ld of %ld checked ticks the joint rates "
                 "(execution.joint_rate) admit only part of the task velocity, down to %.3g of it at t = %.4g "
                 "(%.3f s); the runtime would scale its task there (slow the task by %.3g or more)\n",
                 rc.scaled_samples, info.checked_ticks, rc.min_scale, rc.t_min_scale, rc.tau_min_scale,
                 rc.min_scale > 0.0 ? 1.0 / rc.min_scale : INFINITY);
  }
}

// --plot of global and multistart on 3R-VSA tasks: the solution surface with the roadmap and
// the locally optimal paths (best first).
void PlotSurface(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model, const nlohmann::json& summary,
                 Planned* p, pcc::OutputSet* outputs) {
  if (!p->roadmap) {
    p->roadmap = std::make_unique<pcc::Roadmap>(pcc::BuildRoadmap3R(model, *spec.path, RoadmapOptionsOf(spec)));
  }
  WriteSurface(model, spec, *p->roadmap, summary, p->found, args.task, outputs->Add(args.plot));
}

// --plot otherwise: tools/plot_plan.py reads the CSV and summary, from temporaries when they
// were not requested.
void PlotPath(const Args& args, const std::string& csv_text, const std::string& summary_text, std::string csv_path,
              std::string summary_path, pcc::OutputSet* outputs) {
  pcc::OutputSet scratch;
  if (csv_path.empty()) pcc::WriteText(csv_path = scratch.Add(args.plot + ".csv"), csv_text);
  if (summary_path.empty()) pcc::WriteText(summary_path = scratch.Add(args.plot + ".json"), summary_text);
  RunTool("plot_plan.py", {"--csv", csv_path, "--summary", summary_path, "--out", outputs->Add(args.plot)});
}

// --out, --csv, --summary and --plot, all committed together.
void WriteOutputs(const Args& args, const pcc::TaskSpec& spec, const pcc::Model& model, pcc::VelocitySolver* solver,
                  Planned* p, nlohmann::json* summary) {
  pcc::OutputSet outputs;
  if (!args.out.empty()) ExportPlan(args, spec, model, solver, *p, &outputs, summary);
  const std::string csv_text = pcc::PathCsv(model, *spec.path, p->path);
  const std::string summary_text = summary->dump(2) + "\n";
  std::string csv_path, summary_path;
  if (!args.csv.empty()) pcc::WriteText(csv_path = outputs.Add(args.csv), csv_text);
  if (!args.summary.empty()) pcc::WriteText(summary_path = outputs.Add(args.summary), summary_text);
  if (!args.plot.empty() && (args.mode == Mode::kGlobal || args.mode == Mode::kMultistart) && SurfaceTask(spec)) {
    PlotSurface(args, spec, model, *summary, p, &outputs);
  } else if (!args.plot.empty()) {
    PlotPath(args, csv_text, summary_text, csv_path, summary_path, &outputs);
  }
  outputs.Commit();
}

// The closing line on stderr; exit status 0 for a completed path, else 1.
int Finish(const Args& args, const pcc::TaskSpec& spec, const nlohmann::json& summary, const pcc::PathResult& path,
           double wall) {
  // other criteria than the actuator one: also the cost the planner minimized
  char criterion[96] = "";
  if (spec.criterion != pcc::Criterion::kActuator && summary["criterion_cost"].is_number()) {
    std::snprintf(criterion, sizeof criterion, " (%s criterion %.6g)", pcc::CriterionName(spec.criterion),
                  summary["criterion_cost"].get<double>());
  }
  std::fprintf(stderr, "pcc-plan %s: %s, t_end = %.6g, cost = %.6g%s, max task error = %.3g, %zu events, %.2f s\n",
               ModeName(args.mode), pcc::PathStatusName(path.status), path.t_end, path.cost, criterion,
               path.max_task_error, path.events.size(), wall);
  const bool completed = path.status == pcc::PathStatus::kCompleted;
  if (!completed) std::fprintf(stderr, "pcc-plan: %s\n", path.reason.c_str());
  return completed ? 0 : 1;
}

int Run(const Args& args) {
  const auto t0 = Clock::now();
  pcc::TaskSpec spec = LoadTask(args);
  if (args.mode == Mode::kRoadmap) return RunRoadmap(args, spec, t0);
  ApplyOverrides(args, &spec);
  const pcc::Model model = TaskModel(args, spec);
  // before the start, whose solver needs n >= m too
  if (const int dor = model.n() - model.m(); args.mode == Mode::kOptimize && !pcc::ModePlans(args.mode, dor)) {
    throw pcc::InputError(args.task + ": optimize: expected redundancy n - m >= 1, got n - m = " + std::to_string(dor));
  }
  pcc::InitialResult init = TaskStart(args, spec, model);
  pcc::VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
  Planned planned = Plan(args, spec, model, &solver, &init);
  const double wall = SecondsSince(t0);
  nlohmann::json summary = MakeSummary(args, spec, model, init, planned, wall);
  WriteOutputs(args, spec, model, &solver, &planned, &summary);
  return Finish(args, spec, summary, planned.path, wall);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc > 1 && std::string(argv[1]) == "check-arm") return pcc::RunCheckArm(argc, argv);
    return Run(pcc::ParseArgs(argc, argv));
  } catch (const pcc::InputError& e) {
    std::string msg = e.what();
    for (char& ch : msg) {
      if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) >= 0x7f) ch = '?';
    }
    std::fprintf(stderr, "pcc-plan: %s\n", msg.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pcc-plan: internal error: %s\n", e.what());
    return 3;
  }
}
