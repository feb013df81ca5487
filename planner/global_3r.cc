#include "global_3r.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "self_motion.h"

namespace pcc {
namespace {

double WrapPi(double a) { return std::remainder(a, 2.0 * M_PI); }

double Mid(const RoadmapNode& n) { return WrapPi(0.5 * (n.psi_lo + n.psi_hi)); }

// Configuration at the singular point of a coregular value: the limit of the compliance solution
// from both sides of the twist alignment.
bool SingularConfiguration(const Surface3R& s, const CoregularValue& c, VectorXd* q) {
  VectorXd a, b;
  const double d = 1e-6;
  if (!s.Configuration(c.t, c.psi - d, &a) || !s.Configuration(c.t, c.psi + d, &b)) return false;
  *q = 0.5 * (a + b);
  return q->allFinite();
}

}  // namespace

bool RouteSeed(const Surface3R& s, const Roadmap& rm, const std::vector<int>& route, std::vector<PathSample>* out,
               std::vector<std::pair<double, VectorXd>>* pinned, std::string* why) {
  // (t, psi) points along the route; psi unwrapped so the seed is continuous
  std::vector<std::pair<double, double>> pts;
  std::vector<int> singular_at;  // index into rm.coregular for points that are singular
  auto add = [&](double t, double psi, int cor) {
    if (!pts.empty() && t <= pts.back().first + 1e-12) return;
    pts.emplace_back(t, psi);
    singular_at.push_back(cor);
  };
  for (size_t k = 0; k < route.size(); ++k) {
    const RoadmapEdge& e = rm.edges[route[k]];
    const RoadmapNode& a = rm.nodes[e.from];
    if (k == 0) add(a.t, Mid(a), -1);
    if (e.coregular >= 0) {
      const CoregularValue& c = rm.coregular[e.coregular];
      add(c.t, c.psi, e.coregular);
    }
    for (const auto& p : e.centreline) add(p.first, p.second, -1);
    const RoadmapNode& b = rm.nodes[e.to];
    add(b.t, Mid(b), -1);
  }
  if (pts.size() < 2 || pts.front().first != 0.0 || pts.back().first != 1.0) {
    *why = "route does not span t in [0, 1]";
    return false;
  }
  out->clear();
  pinned->clear();
  for (size_t i = 0; i < pts.size(); ++i) {
    VectorXd q;
    const bool ok = singular_at[i] >= 0 ? SingularConfiguration(s, rm.coregular[singular_at[i]], &q)
                                        : s.Configuration(pts[i].first, pts[i].second, &q);
    if (!ok) {
      *why = "no configuration on the route at t = " + std::to_string(pts[i].first);
      return false;
    }
    // keep joint angles continuous along the seed
    if (!out->empty()) {
      const VectorXd& prev = out->back().q;
      for (int j = 0; j < 3; ++j) q(j) = prev(j) + WrapPi(q(j) - prev(j));
    }
    out->push_back({pts[i].first, q, VectorXd::Zero(6), 0.0, 0.0, 0});
    if (singular_at[i] >= 0) pinned->emplace_back(pts[i].first, q);
  }
  // velocities by finite differences (the seed only initializes the deformation)
  for (size_t i = 0; i < out->size(); ++i) {
    const size_t a = i == 0 ? 0 : i - 1, b = i + 1 == out->size() ? i : i + 1;
    (*out)[i].qd = ((*out)[b].q - (*out)[a].q) / ((*out)[b].t - (*out)[a].t);
  }
  return true;
}

std::vector<RouteOptimum> PlanGlobal3R(const Model& model, const TaskSpec& spec, const Roadmap& rm,
                                       const GlobalOptions& opt, const std::function<void(int, int)>& progress) {
  const bool cyclic = spec.boundary == Boundary::kPeriodic;
  const std::vector<std::vector<int>> routes = rm.Routes(cyclic, opt.max_routes);
  const Surface3R surface(model, *spec.path, spec.initial.elbow_up);
  std::vector<RouteOptimum> res(routes.size());
  std::atomic<int> next{0}, done{0};
  const int threads = std::max(1, opt.threads > 0 ? opt.threads : static_cast<int>(std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int w = 0; w < threads; ++w) {
    pool.emplace_back([&]() {
      VelocitySolver solver(model, spec.criterion, spec.diagonal_weights);
      for (int i = next++; i < static_cast<int>(routes.size()); i = next++) {
        RouteOptimum& r = res[i];
        r.route = i;
        r.edges = routes[i];
        std::vector<PathSample> seed;
        std::vector<std::pair<double, VectorXd>> pinned;
        if (RouteSeed(surface, rm, routes[i], &seed, &pinned, &r.reason)) {
          r.seed_cost = ActuatorCost(model, seed);
          DeformOptions d = opt.deform;
          d.boundary = spec.boundary;
          d.pinned = pinned;  // the class crosses these singular points
          const DeformResult dr = DeformPath(model, solver, *spec.path, seed, d);
          r.ok = dr.ok;
          r.reason = dr.reason;
          if (dr.ok) {
            r.cost = dr.path.cost;
            r.path = dr.path;
          }
        }
        const int dn = ++done;
        if (progress) progress(dn, static_cast<int>(routes.size()));
      }
    });
  }
  for (auto& th : pool) th.join();
  std::sort(res.begin(), res.end(), [](const RouteOptimum& a, const RouteOptimum& b) {
    if (a.ok != b.ok) return a.ok;
    return a.cost < b.cost;
  });
  return res;
}

}  // namespace pcc
