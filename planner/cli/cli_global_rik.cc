#include "cli/cli_global_rik.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "global/global_rik3r.h"
#include "global/multistart.h"
#include "model/errors.h"

namespace pcc {
namespace {

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void Progress(const char* what, int done, int total) {
  static const bool tty = isatty(2);
  if (tty) {
    std::fprintf(stderr, "\rpcc-plan global: %s %d/%d", what, done, total);
    if (done == total) std::fprintf(stderr, "\n");
  } else if (done == total || done % std::max(1, total / 10) == 0) {
    std::fprintf(stderr, "pcc-plan global: %s %d/%d\n", what, done, total);
  }
}

}  // namespace

void NoteCertificate(bool certified, uint64_t deformed, uint64_t culled, double gap, nlohmann::json* j) {
  (*j)["certified"] = certified;
  (*j)["classes_deformed"] = deformed;
  (*j)["classes_culled_by_bound"] = culled;
  (*j)["best_bound_gap"] = std::isfinite(gap) ? nlohmann::json(gap) : nlohmann::json(nullptr);
}

void RunGlobalRik(const Args& args, const TaskSpec& spec, const Model& model, const VectorXd& q0,
                  PathResult* path, InitialResult* init, nlohmann::json* extra) {
  auto t0 = std::chrono::steady_clock::now();
  RikGlobalOptions opt;
  opt.max_deformed = args.max_routes;
  opt.cull = !args.all_classes;
  if (args.all_classes) {
    const uint64_t n = RikClassCount(model, *spec.path, BuildRikRoadmap3R(model, *spec.path));
    if (n > kMaxAllClasses) {
      throw InputError("--all-classes: the task has " + std::to_string(n) + " homotopy classes, expected at most " +
                       std::to_string(kMaxAllClasses) + " to deform them all");
    }
  }
  const RikGlobalResult g = PlanGlobalRik3R(model, spec, opt, [](const std::string& what, int done, int total) {
    Progress(what.c_str(), done, total);
  });
  const double bb_wall = Since(t0);
  nlohmann::json& j = *extra;
  const RikRoadmap& rm = g.roadmap;
  j["sequence"] = rm.sequence;
  j["coregular_crossings"] = nlohmann::json::array();
  for (const auto& c : rm.crossings) j["coregular_crossings"].push_back({{"t", c.t}, {"radius", c.radius}});
  j["routes"] = g.homotopy_classes;  // routes of the ch. 3 roadmap without self-motion cycles
  j["homotopy_classes"] = g.homotopy_classes;
  j["homotopy_classes_by_3_4"] = rm.homotopy_classes;
  j["promising_classes"] = g.promising_classes;
  j["bound_candidates"] = g.bound_candidates;
  NoteCertificate(g.certified, g.classes_deformed, g.classes_culled_by_bound, g.best_bound_gap, &j);
  j["classes_failed"] = g.classes_failed;
  j["classes_stopped"] = g.classes_stopped;
  j["classes_unresolved"] = g.classes_unresolved;
  j["bound_violations"] = g.bound_violations;
  int found = 0;
  for (const auto& sc : g.subclasses) found += sc.found;
  j["subtask_classes"] = g.subclasses.size();
  j["subtask_optima"] = found;
  found = 0;
  for (const auto& pc : g.pairs) found += pc.found;
  j["pair_classes"] = g.pairs.size();
  j["pair_optima"] = found;
  j["deformed_classes"] = g.deformed.size();
  j["locally_optimal"] = nlohmann::json::array();
  j["failed_classes"] = nlohmann::json::array();
  for (const auto& c : g.deformed) {
    if (c.ok) {
      j["locally_optimal"].push_back({{"cost", c.cost}, {"lower_bound", c.lower_bound}, {"seed_cost", c.seed_cost},
                                      {"route", c.label}, {"class_found", c.found_label},
                                      {"nodes", c.nodes}, {"rounds", c.rounds}, {"evaluations", c.evaluations},
                                      {"wall_time_s", c.wall_time_s}});
    } else {
      j["failed_classes"].push_back({{"route", c.label}, {"reason", c.reason}});
    }
  }
  j["global_wall_time_s"] = bb_wall;
  j["phase_wall_time_s"] = {{"subtasks", g.subtask_wall_s}, {"pairs", g.pair_wall_s}, {"classes", g.class_wall_s}};
  if (g.deformed.empty()) {
    path->status = PathStatus::kInfeasible;
    path->reason = "no homotopy class: no feasible joint path realizes the whole task";
  } else if (g.best < 0) {
    path->status = PathStatus::kTerminated;
    path->reason = "no class could be deformed (" + std::to_string(g.deformed.size()) + " tried): " + g.deformed.front().reason;
  } else {
    *path = g.deformed[g.best].path;
    j["best_route"] = g.deformed[g.best].label;
    init->q = path->samples.front().q;
    init->method = std::string(g.certified ? "global (certified)" : "global (not certified)") + ": best of " +
                   std::to_string(g.classes_deformed) + " deformed classes";
  }
  if (args.compare_starts > 0) {
    // the multi-start baseline of sec. 3.7.3 on the same task, for comparison
    t0 = std::chrono::steady_clock::now();
    MultistartOptions mo;
    mo.starts = args.compare_starts;
    mo.deform.boundary = spec.boundary;
    VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
    const auto starts = StartConfigurations(model, solver, spec, mo.starts, q0);
    const MultistartResult ms = RunMultistart(model, spec, starts, mo, [](int done, int total) {
      Progress("multistart seeds", done, total);
    });
    nlohmann::json m = {{"starts", ms.starts}, {"completed_seeds", ms.completed}, {"optima", ms.optima.size()},
                        {"initial_cost_range", {ms.initial_cost_min, ms.initial_cost_max}}, {"wall_time_s", Since(t0)}};
    if (!ms.optima.empty()) {
      m["cost"] = ms.optima.front().cost;
      m["locally_optimal"] = nlohmann::json::array();
      for (const auto& o : ms.optima) {
        m["locally_optimal"].push_back({{"cost", o.cost}, {"route", RikClassLabel(model, *spec.path, rm, o.path.samples)}});
      }
    }
    j["multistart"] = m;
  }
}

}  // namespace pcc
