#include "global/global_traced.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "local/instantaneous.h"
#include "model/geometry.h"

namespace pcc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSeedGap = 2e-3;  // in t, between the stations a seed passes

// |a - b|^2 with the joint angles' difference wrapped (a and b may hold the joint angles only)
double WrappedDistanceSq(const Model& model, const VectorXd& a, const VectorXd& b) {
  VectorXd d = a - b;
  for (int i = 0; i < std::min<int>(model.n_p(), d.size()); ++i) d(i) = WrapPi(d(i));
  return d.squaredNorm();
}

class TracedRouteSpace : public RouteSpace {
 public:
  TracedRouteSpace(const Model& model, const TaskSpec& spec, const Roadmap& rm, const std::vector<TracedSlice>& slices)
      : model_(model), spec_(spec), rm_(rm), slices_(slices) {
    base_.push_back(0);
    for (const auto& s : slices_) base_.push_back(base_.back() + static_cast<int>(s.pieces.size()));
    family_.resize(rm.coregular.size());
    has_family_.assign(rm.coregular.size(), 0);
    for (size_t k = 0; k < rm.coregular.size(); ++k) {
      const CoregularValue& c = rm.coregular[k];
      if (c.feasible && c.q.size() == model.n())
        has_family_[k] = AdmissibleCompliances(model, spec.path->X(c.t), c.q, &family_[k]);
    }
  }

  bool Corridor(const std::vector<int>& route, std::vector<RouteStation>* st, std::string* why) const override {
    st->clear();
    for (size_t k = 0; k < route.size(); ++k) {
      const RoadmapEdge& e = rm_.edges[route[k]];
      for (size_t i = 0; i < e.vertices.size(); ++i) {
        if (k > 0 && i == 0) continue;  // the node the previous edge ended at
        if (i == 1 && e.coregular >= 0) {
          if (!has_family_[e.coregular]) {
            *why = "edge " + std::to_string(route[k]) + " crosses a coregular value without an admissible configuration";
            return false;
          }
          RouteStation c;
          c.t = rm_.coregular[e.coregular].t;
          c.coregular = e.coregular;
          st->push_back(c);
        }
        const int v = e.vertices[i];
        RouteStation r;
        r.slice = static_cast<int>(std::upper_bound(base_.begin(), base_.end(), v) - base_.begin()) - 1;
        r.piece = v - base_[r.slice];
        r.t = slices_[r.slice].t;
        if (!st->empty() && !(r.t > st->back().t)) {
          *why = "edge " + std::to_string(route[k]) + " does not advance in t";
          return false;
        }
        st->push_back(r);
      }
    }
    if (st->size() < 2 || st->front().t != 0.0 || st->back().t != 1.0) {
      *why = "route does not span t in [0, 1]";
      return false;
    }
    return true;
  }

  std::vector<double> SubTaskKey(const std::vector<RouteStation>& st, int first, int last) const override {
    std::vector<double> key;
    for (int b = first; b <= last; ++b) key.insert(key.end(), {st[b].t, double(st[b].slice), double(st[b].piece), double(st[b].coregular)});
    return key;
  }

  // A shortest path over a grid of states (samples along each station's piece, points of each
  // crossed compliance family) with the transition cost of (4.19) for piecewise linear motion.
  bool Seed(const VelocitySolver& solver, const std::vector<RouteStation>& st, int first, int last, bool periodic,
            int cells, CorridorSeed* seed, std::string* why) const override {
    // Stations at least kSeedGap apart (and every crossing, the first and the last): pieces of
    // slices closer than that hold their samples at unrelated places along the curve, and a jump
    // between them over a tiny dt would dominate the cost.
    std::vector<int> kept;
    for (int a = first; a <= last; ++a) {
      const bool must = a == first || a == last || st[a].coregular >= 0;
      bool clear = true;
      for (int b = first; b <= last && clear; ++b)
        if (b != a && (b == first || b == last || st[b].coregular >= 0)) clear = std::abs(st[b].t - st[a].t) >= kSeedGap;
      if (!must && !clear) continue;
      if (!must && !kept.empty() && st[a].t - st[kept.back()].t < kSeedGap) continue;
      kept.push_back(a);
    }
    const int ns = static_cast<int>(kept.size());
    std::vector<std::vector<VectorXd>> Q(ns);
    std::vector<std::vector<MatrixXd>> W(ns);
    for (int a = 0; a < ns; ++a) {
      for (VectorXd q : States(st[kept[a]], cells)) {
        MatrixXd w;
        if (!solver.Weight(q, &w) || !w.allFinite()) continue;
        Q[a].push_back(q);
        W[a].push_back(w);
      }
      if (Q[a].empty()) {
        *why = "no admissible state at t = " + std::to_string(st[kept[a]].t);
        return false;
      }
    }
    // the actuator criterion: 1/2 |phi_b - phi_a|^2 / dt, exact for piecewise linear actuator
    // motion (the W-norm of the step would misjudge steps towards a small compliance, where W
    // grows fast); other criteria: the W-norm with W averaged over the step's ends
    const bool actuator = solver.criterion() == Criterion::kActuator;
    std::vector<std::vector<VectorXd>> Phi(ns);
    for (int a = 0; a < ns; ++a)
      for (const VectorXd& q : Q[a]) Phi[a].push_back(actuator ? model_.Actuator(q) : VectorXd());
    auto step = [&](int a, int i, int j) {
      const double dt = st[kept[a + 1]].t - st[kept[a]].t;
      const VectorXd d = WrapJointAngles(model_.n_p(), (Q[a + 1][j] - Q[a][i]).eval());
      if (!actuator) return 0.25 * d.dot((W[a][i] + W[a + 1][j]) * d) / dt;
      const VectorXd qb = Q[a][i] + d;  // the windings of the state before
      return 0.5 * (model_.Actuator(qb) - Phi[a][i]).squaredNorm() / dt;
    };
    double best = kInf;
    std::vector<int> best_path;
    const int starts = periodic ? static_cast<int>(std::min(Q[0].size(), Q[ns - 1].size())) : 1;
    for (int s0 = 0; s0 < starts; ++s0) {
      std::vector<std::vector<int>> from(ns);
      std::vector<double> V(Q[0].size(), kInf);
      for (size_t i = 0; i < Q[0].size(); ++i) V[i] = !periodic || static_cast<int>(i) == s0 ? 0.0 : kInf;
      for (int a = 0; a + 1 < ns; ++a) {
        std::vector<double> Vn(Q[a + 1].size(), kInf);
        from[a + 1].assign(Q[a + 1].size(), -1);
        for (size_t j = 0; j < Q[a + 1].size(); ++j)
          for (size_t i = 0; i < Q[a].size(); ++i) {
            if (V[i] == kInf) continue;
            const double c = V[i] + step(a, static_cast<int>(i), static_cast<int>(j));
            if (c < Vn[j]) {
              Vn[j] = c;
              from[a + 1][j] = static_cast<int>(i);
            }
          }
        V.swap(Vn);
      }
      for (size_t j = 0; j < V.size(); ++j) {
        if (periodic && static_cast<int>(j) != s0) continue;
        if (V[j] < best) {
          best = V[j];
          best_path.assign(ns, -1);
          best_path[ns - 1] = static_cast<int>(j);
          for (int a = ns - 1; a > 0; --a) best_path[a - 1] = from[a][best_path[a]];
        }
      }
    }
    if (!std::isfinite(best)) {
      *why = "no seed through the corridor";
      return false;
    }
    std::vector<double> t;
    std::vector<VectorXd> q;
    for (int a = 0; a < ns; ++a) {
      t.push_back(st[kept[a]].t);
      q.push_back(Q[a][best_path[a]]);
    }
    seed->samples = SamplesThrough(model_, t, q);  // joint angles made continuous
    seed->grid_cost = best;
    seed->pinned.clear();
    for (int a = 0; a < ns; ++a) {
      const RouteStation& r = st[kept[a]];
      if (r.coregular < 0) continue;
      PinnedNode pin;
      if (!Crossing(solver, r.coregular, seed->samples[a].q, &pin)) {
        *why = "no self-motion at the coregular value at t = " + std::to_string(r.t);
        return false;
      }
      seed->pinned.push_back(pin);
    }
    return true;
  }

  // At every piece station: the path's configuration there lies nearer to the station's piece
  // than to any other piece of its slice.
  bool Inside(const std::vector<PathSample>& path, const std::vector<RouteStation>& st, int first, int last,
              double* t_out) const override {
    const double ta = path.front().t, tb = path.back().t;
    for (int a = first; a <= last; ++a) {
      const RouteStation& r = st[a];
      if (r.piece < 0 || r.t < ta - 1e-12 || r.t > tb + 1e-12) continue;
      const VectorXd q = InterpolatePath(path, r.t);
      const auto& pieces = slices_[r.slice].pieces;
      int nearest = -1;
      double best = kInf;
      for (size_t p = 0; p < pieces.size(); ++p)
        for (const VectorXd& s : pieces[p].path.q) {
          const double d = WrappedDistanceSq(model_, q, s);
          if (d < best) {
            best = d;
            nearest = static_cast<int>(p);
          }
        }
      if (nearest != r.piece) {
        *t_out = r.t;
        return false;
      }
    }
    return true;
  }

  // The compliance family of coregular value k as a self-motion (arc length in the W-norm, 0 at
  // the point nearest q), with q's joint-angle windings; a point where the compliances are unique.
  bool Crossing(const VelocitySolver& solver, int k, const VectorXd& q, PinnedNode* pin) const override {
    if (k < 0 || k >= static_cast<int>(family_.size()) || !has_family_[k]) return false;
    const ComplianceFamily& f = family_[k];
    const int np = model_.n_p();
    VectorXd wind = VectorXd::Zero(model_.n());
    for (int i = 0; i < np; ++i) wind(i) = kTwoPi * std::round((q(i) - f.q0(i)) / kTwoPi);
    pin->t = rm_.coregular[k].t;
    if (f.dir.size() == 0) {
      pin->self_motion = PointSelfMotion(f.q0 + wind);
      return true;
    }
    // a fine polyline along z, then knots equally spaced in arc length (the W-norm grows fast
    // towards a small compliance; equal z steps would let the spline overshoot the limits there)
    const double span = f.z_hi - f.z_lo, lo = f.z_lo + 1e-9 * span, hi = f.z_hi - 1e-9 * span;
    if (!(hi > lo)) {
      pin->self_motion = PointSelfMotion(f.q0 + wind + 0.5 * (f.z_lo + f.z_hi) * f.dir);
      return true;
    }
    const int fine = 2000;
    std::vector<double> z(fine + 1), arc(fine + 1, 0.0);
    MatrixXd W_prev;
    for (int m = 0; m <= fine; ++m) {
      z[m] = lo + (hi - lo) * m / fine;
      MatrixXd W;
      if (!solver.Weight(f.q0 + z[m] * f.dir, &W)) return false;
      if (m > 0) {
        const VectorXd d = (z[m] - z[m - 1]) * f.dir;
        arc[m] = arc[m - 1] + 0.5 * (std::sqrt(d.dot(W_prev * d)) + std::sqrt(d.dot(W * d)));
      }
      W_prev = W;
    }
    const double z0 = std::clamp(f.dir.dot(q - f.q0 - wind) / f.dir.squaredNorm(), lo, hi);
    auto arc_at = [&](double zz) {
      const int m = std::clamp(static_cast<int>((zz - lo) / (hi - lo) * fine), 0, fine - 1);
      const double u = (zz - z[m]) / (z[m + 1] - z[m]);
      return arc[m] + u * (arc[m + 1] - arc[m]);
    };
    auto z_at = [&](double s) {
      const int m = std::clamp(static_cast<int>(std::lower_bound(arc.begin(), arc.end(), s) - arc.begin()) - 1, 0, fine - 1);
      const double u = arc[m + 1] > arc[m] ? (s - arc[m]) / (arc[m + 1] - arc[m]) : 0.0;
      return z[m] + std::clamp(u, 0.0, 1.0) * (z[m + 1] - z[m]);
    };
    const double s0 = arc_at(z0);
    std::vector<double> s;
    for (int m = 0; m <= 128; ++m) s.push_back(arc.back() * m / 128.0);
    s.push_back(s0);
    std::sort(s.begin(), s.end());
    s.erase(std::unique(s.begin(), s.end(), [](double a, double b) { return std::abs(a - b) < 1e-12; }), s.end());
    SelfMotionPath& p = pin->self_motion;
    p = SelfMotionPath();
    for (double a : s) {
      p.psi.push_back(a - s0);
      p.q.push_back(f.q0 + wind + z_at(a) * f.dir);
    }
    p.end_lo = p.end_hi = SelfMotionEnd::kLimit;
    MatrixXd y(p.q.size(), model_.n());
    for (size_t m = 0; m < p.q.size(); ++m) y.row(m) = p.q[m].transpose();
    p.spline = CubicSpline(p.psi, y);  // collinear knots: the spline stays on the segment
    return true;
  }

 private:
  // `cells` samples evenly along the station's piece, or points of the crossed family
  std::vector<VectorXd> States(const RouteStation& r, int cells) const {
    std::vector<VectorXd> out;
    if (r.coregular >= 0) {
      const ComplianceFamily& f = family_[r.coregular];
      if (f.dir.size() == 0) return {f.q0};
      for (int c = 0; c < cells; ++c) {
        const double u = (c + 0.5) / cells;
        out.push_back(f.q0 + (f.z_lo + u * (f.z_hi - f.z_lo)) * f.dir);
      }
      return out;
    }
    // evenly in the joint angles' arc length: the samples are evenly spaced in the W-norm, which
    // crowds them where a compliance is small
    const auto& q = slices_[r.slice].pieces[r.piece].path.q;
    std::vector<double> arc(q.size(), 0.0);
    for (size_t m = 1; m < q.size(); ++m) arc[m] = arc[m - 1] + std::sqrt(WrappedDistanceSq(model_, q[m].head(model_.n_p()), q[m - 1].head(model_.n_p())));
    int last = -1;
    for (int c = 0; c < cells; ++c) {
      const double target = arc.back() * (cells > 1 ? c / (cells - 1.0) : 0.5);
      const int m = static_cast<int>(std::lower_bound(arc.begin(), arc.end(), target) - arc.begin());
      const int idx = std::min(m, static_cast<int>(q.size()) - 1);
      if (idx != last) out.push_back(q[idx]);
      last = idx;
    }
    return out;
  }

  const Model& model_;
  const TaskSpec& spec_;
  const Roadmap& rm_;
  const std::vector<TracedSlice>& slices_;
  std::vector<int> base_;
  std::vector<ComplianceFamily> family_;
  std::vector<char> has_family_;
};

}  // namespace

int TracedClassOf(const Model& model, const TaskSpec& spec, const Roadmap& rm, const std::vector<TracedSlice>& slices,
                  const std::vector<std::vector<int>>& routes, const std::vector<PathSample>& path) {
  const TracedRouteSpace space(model, spec, rm, slices);
  for (size_t i = 0; i < routes.size(); ++i) {
    std::vector<RouteStation> st;
    std::string why;
    double t_out;
    if (space.Corridor(routes[i], &st, &why) && space.Inside(path, st, 0, static_cast<int>(st.size()) - 1, &t_out)) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

GlobalResult PlanGlobalTraced(const Model& model, const TaskSpec& spec, const Roadmap& rm,
                              const std::vector<TracedSlice>& slices, const GlobalOptions& opt,
                              const std::function<void(const std::string&, int, int)>& progress) {
  const TracedRouteSpace space(model, spec, rm, slices);
  return PlanOverRoutes(model, spec, rm, space, opt, progress);
}

}  // namespace pcc
