#include "global/route_planner.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <tuple>

#include "global/parallel.h"
#include "local/instantaneous.h"
#include "model/geometry.h"

namespace pcc {

std::vector<char> PromisingClasses(const std::vector<double>& lower_bounds, double upper_bound, double rel_tol) {
  std::vector<char> keep(lower_bounds.size());
  for (size_t i = 0; i < lower_bounds.size(); ++i) {
    keep[i] = BoundAdmits(lower_bounds[i], upper_bound, rel_tol);
  }
  return keep;
}

namespace {

constexpr double kHuge = std::numeric_limits<double>::infinity();

// One run of the bb-algorithm (header's steps), one method per step.
class RoutePlanner {
 public:
  RoutePlanner(const Model& model, const TaskSpec& spec, const Roadmap& rm, const RouteSpace& space,
               const GlobalOptions& opt, const std::function<void(const std::string&, int, int)>& progress)
      : model_(model), spec_(spec), rm_(rm), space_(space), opt_(opt), progress_(progress),
        cyclic_(spec.boundary == Boundary::kPeriodic), routes_(rm.Routes(cyclic_, opt.max_routes > 0 ? opt.max_routes : kMaxRoutesHeld)),
        threads_(ThreadCount(opt.threads)) {
    for (int w = 0; w < threads_; ++w) solvers_.emplace_back(model, spec.criterion, spec.diagonal_weights);
    nr_ = static_cast<int>(routes_.size());
    res_.resize(nr_);
    corridor_.resize(nr_);
    usable_.assign(nr_, 0);
    route_subs_.resize(nr_);
  }

  GlobalResult Run() {
    CutIntoSubTasks();
    OptimizeSubTasks();
    const std::vector<int> order = ByLowerBound();
    const size_t next = FirstUpperBound(order);
    DeformPromising(order, next);
    std::stable_sort(res_.begin(), res_.end(), [](const RouteOptimum& a, const RouteOptimum& b) {
      if (a.ok != b.ok) return a.ok;
      if (a.ok) return a.cost < b.cost;
      return a.lower_bound < b.lower_bound;
    });
    if (opt_.polish_nodes > 0 && !res_.empty() && res_.front().ok) Polish(&res_.front());
    Certify();
    out_.routes = std::move(res_);
    return std::move(out_);
  }

 private:
  // Steps 1-2: the corridor of every route, cut into sub-tasks at the singular points it
  // crosses; routes share sub-tasks, which are optimized once.
  void CutIntoSubTasks() {
    std::map<std::vector<double>, int> sub_index;
    for (int i = 0; i < nr_; ++i) {
      res_[i].route = i;
      res_[i].edges = routes_[i];
      if (!space_.Corridor(routes_[i], &corridor_[i], &res_[i].reason)) continue;
      usable_[i] = 1;
      const auto& st = corridor_[i];
      int first = 0;
      for (int a = 1; a < static_cast<int>(st.size()); ++a) {
        if (st[a].coregular < 0 && a + 1 < static_cast<int>(st.size())) continue;
        const std::vector<double> key = space_.SubTaskKey(st, first, a);
        auto it = sub_index.find(key);
        if (it == sub_index.end()) {
          it = sub_index.emplace(key, static_cast<int>(subs_.size())).first;
          subs_.emplace_back(i, first, a);
        }
        route_subs_[i].push_back(it->second);
        first = a;
      }
    }
    out_.sub_tasks = static_cast<int>(subs_.size());
  }

  // Step 3: sub-task optima with free boundary conditions (crossed singular points move along
  // their coregular self-motions); a sub-task that does not deform is bounded by the windows of
  // it that do.
  void OptimizeSubTasks() {
    sub_cost_.assign(subs_.size(), 0.0);
    sub_path_.assign(subs_.size(), {});
    std::atomic<int> done{0};
    ParallelFor(static_cast<int>(subs_.size()), threads_, [&](int p, int w) {
      const auto [i, first, last] = subs_[p];
      std::vector<PathSample> path;
      if (OptimizeStretch(i, first, last, w, &sub_cost_[p], &path)) {
        sub_path_[p] = std::move(path);
      } else if (opt_.bound_windows > 1) {
        sub_cost_[p] = WindowBound(i, first, last, w);
      }
      if (progress_) progress_("sub-tasks", ++done, static_cast<int>(subs_.size()));
    });
  }

  // The optimum over stations [first, last] of route i's corridor with free ends, if it deforms
  // and stays in the corridor.
  bool OptimizeStretch(int i, int first, int last, int w, double* cost, std::vector<PathSample>* path) const {
    CorridorSeed seed;
    std::string why;
    if (!space_.Seed(solvers_[w], corridor_[i], first, last, false, opt_.seed_cells, &seed, &why)) return false;
    DeformOptions d = opt_.deform;
    d.boundary = Boundary::kFree;
    d.pinned = seed.pinned;
    const DeformResult dr = DeformPath(model_, solvers_[w], *spec_.path, seed.samples, d);
    double t_out;
    if (!dr.ok || !space_.Inside(dr.path.samples, corridor_[i], first, last, &t_out)) return false;
    *cost = dr.path.cost;
    *path = dr.path.samples;
    return true;
  }

  // The cost is the integral of a nonnegative integrand, so the optima over disjoint windows of a
  // stretch (free ends each) add up to a lower bound of any path through it; windows that do not
  // deform add 0, which keeps it one. The windows split [first, last] at the stations nearest to
  // equal steps in t.
  double WindowBound(int i, int first, int last, int w) const {
    const std::vector<RouteStation>& st = corridor_[i];
    double sum = 0.0;
    int a = first;
    for (int k = 1; k <= opt_.bound_windows && a < last; ++k) {
      const double t_end = st[first].t + (st[last].t - st[first].t) * k / opt_.bound_windows;
      int b = a + 1;
      while (b < last && st[b].t < t_end) ++b;
      double cost;
      std::vector<PathSample> unused;
      if (OptimizeStretch(i, a, b, w, &cost, &unused)) sum += cost;
      a = b;
    }
    return sum;
  }

  // Step 4: the lower bound of each class, the sum of its sub-task optima; the usable classes
  // in increasing order of it.
  std::vector<int> ByLowerBound() {
    std::vector<int> order;
    for (int i = 0; i < nr_; ++i) {
      if (!usable_[i]) continue;
      for (int p : route_subs_[i]) res_[i].lower_bound += sub_cost_[p];
      order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return res_[a].lower_bound < res_[b].lower_bound; });
    return order;
  }

  // Step 4, seeds: the sub-task optima of class i joined at its crossings, a second seed next to
  // the grid one (it starts a deformation elsewhere in the class and may reach a better local
  // optimum).
  bool JoinedSeed(int i, int w, CorridorSeed* seed) const {
    seed->samples.clear();
    seed->pinned.clear();
    for (int p : route_subs_[i]) {
      if (sub_path_[p].empty()) return false;
      VectorXd shift = VectorXd::Zero(model_.n());
      if (!seed->samples.empty()) {  // the same joint-angle windings on both sides of a crossing
        const VectorXd d = seed->samples.back().q - sub_path_[p].front().q;
        for (int j = 0; j < model_.n_p(); ++j) shift(j) = kTwoPi * std::round(d(j) / kTwoPi);
      }
      for (const PathSample& smp : sub_path_[p]) {
        if (!seed->samples.empty() && smp.t <= seed->samples.back().t) continue;
        seed->samples.push_back(smp);
        seed->samples.back().q += shift;
      }
    }
    for (const RouteStation& r : corridor_[i]) {
      if (r.coregular < 0) continue;
      PinnedNode pin;
      if (!space_.Crossing(solvers_[w], r.coregular, InterpolatePath(seed->samples, r.t), &pin)) return false;
      seed->pinned.push_back(pin);
    }
    return seed->samples.size() >= 2 && seed->samples.front().t == 0.0 && seed->samples.back().t == 1.0;
  }

  // Step 5: class i deformed from its grid seed and its joined seed with the task's boundary
  // condition; the best path that stays in the class's regions is its optimum.
  void DeformRoute(int i, int w) {
    RouteOptimum& r = res_[i];
    const int last = static_cast<int>(corridor_[i].size()) - 1;
    std::vector<CorridorSeed> seeds(1);
    if (!space_.Seed(solvers_[w], corridor_[i], 0, last, cyclic_, opt_.seed_cells, &seeds[0], &r.reason)) {
      return;
    }
    CorridorSeed joined;
    if (route_subs_[i].size() > 1 && JoinedSeed(i, w, &joined)) seeds.push_back(joined);
    for (const CorridorSeed& seed : seeds) {
      DeformOptions d = opt_.deform;
      d.boundary = spec_.boundary;
      d.pinned = seed.pinned;  // the class crosses these singular points
      if (opt_.cull) d.stop = [this, &r]() { return !Promising(r); };
      const DeformResult dr = DeformPath(model_, solvers_[w], *spec_.path, seed.samples, d);
      std::string reason = dr.reason;
      double t_out;
      bool ok = dr.ok;
      if (ok && !space_.Inside(dr.path.samples, corridor_[i], 0, last, &t_out)) {
        ok = false;
        reason = "the deformed path left the class's regions at t = " + std::to_string(t_out);
      }
      if (ok && (!r.ok || dr.path.cost < r.cost)) {
        r.ok = true;
        r.cost = dr.path.cost;
        r.path = dr.path;
        r.seed_cost = ActuatorCost(model_, seed.samples);
      }
      if (!r.ok) r.reason = reason;
    }
  }

  // The best optimum on opt_.polish_nodes nodes, its crossings pinned where it passes them.
  void Polish(RouteOptimum* r) {
    const int i = r->route;
    DeformOptions d = opt_.deform;
    d.boundary = spec_.boundary;
    d.nodes = std::max(d.nodes, opt_.polish_nodes);
    d.max_nodes = std::max(d.max_nodes, d.nodes);
    for (const RouteStation& st : corridor_[i]) {
      if (st.coregular < 0) continue;
      PinnedNode pin;
      if (!space_.Crossing(solvers_[0], st.coregular, InterpolatePath(r->path.samples, st.t), &pin)) return;
      d.pinned.push_back(pin);
    }
    const DeformResult dr = DeformPath(model_, solvers_[0], *spec_.path, r->path.samples, d);
    double t_out;
    const int last = static_cast<int>(corridor_[i].size()) - 1;
    if (dr.ok && dr.path.cost < r->cost && space_.Inside(dr.path.samples, corridor_[i], 0, last, &t_out)) {
      r->cost = dr.path.cost;
      r->path = dr.path;
      out_.polished = true;
    }
  }

  // Step 5, first: the first class in lower-bound order that deforms gives the upper bound.
  // Returns the position in `order` after it.
  size_t FirstUpperBound(const std::vector<int>& order) {
    size_t next = 0;
    while (next < order.size() && !have_upper_) {
      DeformRoute(order[next], 0);
      have_upper_ = res_[order[next]].ok;
      if (have_upper_) out_.upper_bound = res_[order[next]].cost;
      ++next;
    }
    return next;
  }

  bool Promising(const RouteOptimum& r) const {
    return BoundAdmits(r.lower_bound, best_.load(std::memory_order_relaxed), opt_.bound_tol);
  }

  // Step 5, then: the classes after it in lower-bound order, each culled if its bound exceeds the
  // best cost when it comes up or while it is deformed (all of them deformed without culling).
  void DeformPromising(const std::vector<int>& order, size_t next) {
    if (have_upper_) best_.store(out_.upper_bound);
    std::mutex mu;
    std::atomic<int> done{0};
    const int total = static_cast<int>(order.size() - next);
    ParallelFor(total, threads_, [&](int a, int w) {
      RouteOptimum& r = res_[order[next + a]];
      if (!opt_.cull || Promising(r)) DeformRoute(order[next + a], w);
      if (progress_) progress_("routes", ++done, total);
      std::lock_guard<std::mutex> lock(mu);
      if (r.ok && r.cost < best_.load()) best_.store(r.cost);
    });
    for (int i : order) {
      RouteOptimum& r = res_[i];
      r.promising = Promising(r);
      r.culled = opt_.cull && !r.ok && !r.promising;
      if (r.culled && (r.reason.empty() || r.reason == "stopped")) r.reason = "culled: lower bound above the best cost";
    }
    for (int i = 0; i < nr_; ++i) {
      if (!usable_[i]) res_[i].promising = false;
    }
    out_.promising = 0;
    for (int i : order) out_.promising += res_[i].promising;
  }

  // Certified: every class whose bound is not above the best cost was deformed to a local
  // optimum, and every route of the roadmap was considered (a route without a corridor has no
  // bound).
  void Certify() {
    const size_t all = cyclic_ ? static_cast<size_t>(rm_.cyclic_routes) : static_cast<size_t>(rm_.routes);
    const bool best_ok = !res_.empty() && res_.front().ok;
    double least = routes_.size() < all ? 0.0 : kHuge;
    out_.classes_unresolved = static_cast<int>(all - std::min(all, routes_.size()));
    for (const RouteOptimum& r : res_) {
      if (r.ok) {
        ++out_.classes_deformed;
        // below its own bound: a sub-task optimum was not the best of its sub-task
        out_.bound_violations += !BoundAdmits(r.lower_bound, r.cost, opt_.bound_tol);
      } else if (best_ok && r.culled) {
        ++out_.classes_culled_by_bound;
      } else {
        ++out_.classes_unresolved;
        least = std::min(least, r.lower_bound);
      }
    }
    out_.certified = best_ok && out_.classes_unresolved == 0 && out_.bound_violations == 0;
    if (out_.bound_violations > 0) least = 0.0;
    out_.best_bound_gap = !best_ok ? kHuge : out_.certified ? 0.0 : std::max(0.0, res_.front().cost - least);
  }

  const Model& model_;
  const TaskSpec& spec_;
  const Roadmap& rm_;
  const RouteSpace& space_;
  const GlobalOptions& opt_;
  const std::function<void(const std::string&, int, int)>& progress_;
  const bool cyclic_;
  const std::vector<std::vector<int>> routes_;
  const int threads_;
  std::vector<VelocitySolver> solvers_;  // one per worker
  int nr_ = 0;
  GlobalResult out_;
  std::vector<RouteOptimum> res_;
  std::vector<std::vector<RouteStation>> corridor_;
  std::vector<char> usable_;
  std::vector<std::tuple<int, int, int>> subs_;  // route, first station, last station
  std::vector<std::vector<int>> route_subs_;     // the sub-tasks of each route
  std::vector<double> sub_cost_;
  std::vector<std::vector<PathSample>> sub_path_;  // empty where not optimized
  bool have_upper_ = false;
  std::atomic<double> best_{kHuge};  // best cost so far
};

}  // namespace

GlobalResult PlanOverRoutes(const Model& model, const TaskSpec& spec, const Roadmap& rm, const RouteSpace& space,
                            const GlobalOptions& opt, const std::function<void(const std::string&, int, int)>& progress) {
  return RoutePlanner(model, spec, rm, space, opt, progress).Run();
}

}  // namespace pcc
