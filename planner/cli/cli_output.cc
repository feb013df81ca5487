#include "cli/cli_output.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "cli/output_files.h"
#include "model/errors.h"

namespace pcc {
namespace {

std::string ToolsDir() {
  if (const char* env = std::getenv("PCC_TOOLS_DIR")) return env;
  return PCC_TOOLS_DIR;
}

}  // namespace

void RunTool(const std::string& name, const std::vector<std::string>& args) {
  const std::string script = ToolsDir() + "/" + name;
  std::vector<std::string> argv_s = {"python3", script};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw pcc::InputError("plot: fork failed");
  if (pid == 0) {
    execvp("python3", argv.data());
    std::perror("python3");
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw pcc::InputError("plot: " + script + " failed");
}

PsiPath PsiOf(const pcc::PathResult& p) {
  PsiPath out;
  for (const auto& smp : p.samples) out.emplace_back(smp.t, std::remainder(smp.q(0) + smp.q(1) + smp.q(2), 2.0 * M_PI));
  return out;
}

bool SurfaceTask(const TaskSpec& spec) { return spec.arm.n_joints == 3 && spec.m_p == 2 && !spec.kinematic_only; }

namespace {

// VSA positions on a grid over (t, psi) of the 3R chart, normalized to [0, 1]; null where infeasible.
nlohmann::json VsaGrid(const pcc::Model& model, const pcc::TaskSpec& spec) {
  const pcc::Surface3R surface(model, *spec.path, spec.initial.elbow_up);
  const int gt = 300, gp = 360;
  nlohmann::json grid = nlohmann::json::array();
  for (int a = 0; a < gt; ++a) {
    const double t = static_cast<double>(a) / (gt - 1);
    nlohmann::json row = nlohmann::json::array();
    for (int b = 0; b < gp; ++b) {
      const double psi = -M_PI + 2.0 * M_PI * (b + 0.5) / gp;
      pcc::VectorXd q;
      if (!surface.Feasible(t, psi) || !surface.Configuration(t, psi, &q)) {
        row.push_back(nullptr);
        continue;
      }
      const pcc::VectorXd phi = model.Actuator(q);
      nlohmann::json c = nlohmann::json::array();
      for (int i = 0; i < 3; ++i) {
        const pcc_vsa_t& v = spec.arm.vsa[i];
        c.push_back((phi(3 + i) - v.phi_min) / (v.phi_max - v.phi_min));
      }
      row.push_back(c);
    }
    grid.push_back(row);
  }
  return grid;
}

}  // namespace

void WriteSurface(const pcc::Model& model, const pcc::TaskSpec& spec, const pcc::Roadmap& rm, const nlohmann::json& base,
                  const std::vector<PsiPath>& paths, const std::string& task_file, const std::string& out) {
  const bool chart = rm.node_source != pcc::NodeSource::kTraced;
  nlohmann::json surf = base;
  surf["task"] = {{"name", spec.name}};
  surf["elbow"] = spec.arm.n_joints == 3 && spec.m_p == 2 ? (spec.initial.elbow_up ? "up" : "down") : "";
  surf["routes"] = rm.routes;
  surf["cyclic_routes"] = rm.cyclic_routes;
  surf["coregular_values"] = nlohmann::json::array();
  for (const auto& c : rm.coregular) surf["coregular_values"].push_back({{"t", c.t}, {"psi", c.psi}, {"feasible", c.feasible}});
  surf["paths"] = paths;
  surf["arm"] = {{"link_length", std::vector<double>(spec.arm.link_length, spec.arm.link_length + spec.arm.n_joints)}};
  surf["slices_data"] = nlohmann::json::array();
  for (const auto& [t, ivs] : rm.surface) surf["slices_data"].push_back({{"t", t}, {"intervals", ivs}});
  if (chart) {
    surf["vsa_grid"] = VsaGrid(model, spec);
  } else {  // no chart to colour: the traced pieces of every slice by their coordinate range
    surf["coordinate"] = spec.m_p == 2 ? "psi (end-effector orientation), rad" : "q_p1 (first joint angle), rad";
  }
  surf["roadmap_edges"] = nlohmann::json::array();
  for (const auto& e : rm.edges) surf["roadmap_edges"].push_back({{"from", e.from}, {"to", e.to}, {"centreline", e.centreline}});
  surf["roadmap_nodes"] = nlohmann::json::array();
  for (const auto& n : rm.nodes) surf["roadmap_nodes"].push_back({{"t", n.t}, {"psi", {n.psi_lo, n.psi_hi}}, {"kind", NodeKindName(n.kind)}});
  pcc::OutputSet scratch;
  const std::string data = scratch.Add(out + ".json");
  pcc::WriteText(data, surf.dump() + "\n");
  RunTool("plot_surface.py", {"--roadmap", data, "--task", task_file, "--out", out});
}

}  // namespace pcc
