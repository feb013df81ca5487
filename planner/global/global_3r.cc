#include "global/global_3r.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <tuple>

#include "local/self_motion.h"
#include "model/geometry.h"
#include "model/initial_config.h"

namespace pcc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Index of the sweep slice at time t (node times are slice times), or -1.
int SliceAt(const Roadmap& rm, double t) {
  const auto it = std::lower_bound(rm.surface.begin(), rm.surface.end(), t,
                                   [](const auto& s, double v) { return s.first < v; });
  if (it == rm.surface.end() || std::abs(it->first - t) > 1e-12) return -1;
  return static_cast<int>(it - rm.surface.begin());
}

// [lo, hi] shifted by a multiple of 2 pi so that it overlaps [ref_lo, ref_hi] most (or, failing
// any overlap, lies nearest to it).
std::pair<double, double> Unwrapped(double lo, double hi, double ref_lo, double ref_hi) {
  double best_lo = lo, best_score = -kInf;
  for (int k = -3; k <= 3; ++k) {
    const double a = lo + kTwoPi * k, b = hi + kTwoPi * k;
    const double score = std::min(b, ref_hi) - std::max(a, ref_lo);  // overlap (negative: gap)
    if (score > best_score) {
      best_score = score;
      best_lo = a;
    }
  }
  return {best_lo, best_lo + (hi - lo)};
}

bool Overlaps(const std::pair<double, double>& a, double lo, double hi) {
  for (int k = -1; k <= 1; ++k) {
    if (a.first < hi + kTwoPi * k && lo + kTwoPi * k < a.second) return true;
  }
  return false;
}

// Compliance indices of a coregular value: i and j aligned (j = joint 3), k independent.
void AlignedJoints(const CoregularValue& c, int* i, int* j, int* k) {
  const bool links23 = c.alignment[0] == 'a';
  *i = links23 ? 1 : 0;
  *j = 2;
  *k = links23 ? 0 : 1;
}

}  // namespace

bool RouteCorridor(const Roadmap& rm, const std::vector<int>& route, std::vector<RouteStation>* out,
                   std::string* why) {
  out->clear();
  auto push_slice = [&](int j, const std::pair<double, double>& raw) {
    RouteStation st;
    st.t = rm.surface[j].first;
    std::tie(st.lo, st.hi) = raw;
    if (!out->empty()) std::tie(st.lo, st.hi) = Unwrapped(raw.first, raw.second, out->back().lo, out->back().hi);
    out->push_back(st);
  };
  for (size_t k = 0; k < route.size(); ++k) {
    const RoadmapEdge& e = rm.edges[route[k]];
    const RoadmapNode &a = rm.nodes[e.from], &b = rm.nodes[e.to];
    const int ja = SliceAt(rm, a.t), jb = SliceAt(rm, b.t);
    if (ja < 0 || jb <= ja) {
      *why = "edge " + std::to_string(route[k]) + " does not join two slices of the sweep";
      return false;
    }
    if (k == 0) push_slice(ja, {a.psi_lo, a.psi_hi});
    if (e.coregular >= 0) {
      const CoregularValue& c = rm.coregular[e.coregular];
      RouteStation st;
      st.t = c.t;
      // psi*: the copy nearest the slice before
      const double mid = 0.5 * (out->back().lo + out->back().hi);
      st.lo = st.hi = mid + WrapPi(c.psi - mid);
      st.coregular = e.coregular;
      out->push_back(st);
      push_slice(jb, {b.psi_lo, b.psi_hi});
      continue;
    }
    // the edge's region: a chain of overlapping intervals from a's to b's through the edge's
    // centreline points (which tell the branches of a split apart); depth first, as a wrong branch
    // is left at the next centreline point or at the end node
    auto on_centreline = [&](int j, const std::pair<double, double>& iv) {
      const double t = rm.surface[j].first;
      const auto it = std::lower_bound(e.centreline.begin(), e.centreline.end(), t,
                                       [](const auto& p, double v) { return p.first < v; });
      return it == e.centreline.end() || it->first != t || Overlaps({it->second, it->second}, iv.first, iv.second);
    };
    std::vector<std::pair<double, double>> chain;
    const std::pair<double, double> end_iv{b.psi_lo, b.psi_hi};
    std::function<bool(int, const std::pair<double, double>&)> follow = [&](int j, const std::pair<double, double>& cur) {
      if (j == jb) return Overlaps(cur, end_iv.first, end_iv.second);
      for (const auto& iv : rm.surface[j].second) {
        if (!Overlaps(cur, iv.first, iv.second) || !on_centreline(j, iv)) continue;
        chain.push_back(iv);
        if (follow(j + 1, iv)) return true;
        chain.pop_back();
      }
      return false;
    };
    if (!follow(ja + 1, {a.psi_lo, a.psi_hi})) {
      *why = "edge " + std::to_string(route[k]) + ": its region is not followed from t = " + std::to_string(a.t) +
             " to t = " + std::to_string(b.t);
      return false;
    }
    for (size_t m = 0; m < chain.size(); ++m) push_slice(ja + 1 + static_cast<int>(m), chain[m]);
    push_slice(jb, end_iv);
  }
  if (out->size() < 2 || out->front().t != 0.0 || out->back().t != 1.0) {
    *why = "route does not span t in [0, 1]";
    return false;
  }
  return true;
}

bool CoregularConfiguration(const Surface3R& s, const CoregularValue& c, double psi_c, VectorXd* q) {
  const Model& model = s.model();
  if (Configuration3R(model, s.task().X(c.t), c.psi, s.elbow_up(), q) == Config3R::kUnreachable) return false;
  int i, j, k;
  AlignedJoints(c, &i, &j, &k);
  // (4.11)-(4.12): q_ci = psi_c q_cc, q_cj = (1 - psi_c) q_cc / alpha^2; q_ck from the 2R realization
  const int np = model.n_p();
  (*q)(np + i) = psi_c * c.q_cc;
  (*q)(np + j) = (1.0 - psi_c) * c.q_cc / (c.alpha * c.alpha);
  (*q)(np + k) = c.q_ck;
  return q->allFinite();
}

SelfMotionPath CoregularSelfMotion(const Surface3R& s, const VelocitySolver& solver, const CoregularValue& c,
                                   double psi_c0) {
  // psi_c inside its feasible segment (4.13), kept a hair off the compliance limits
  const double span = c.psi_c_max - c.psi_c_min, lo = c.psi_c_min + 1e-9 * span, hi = c.psi_c_max - 1e-9 * span;
  psi_c0 = std::clamp(psi_c0, lo, hi);
  // the actuator arc length grows like ln(psi_c / (1 - psi_c)) / xi (exponential VSAs on both
  // aligned joints): knots equally spaced in that logit keep the spline of q(arc) from overshooting
  // the compliance limits where one of them is small
  auto logit = [](double p) { return std::log(p / (1.0 - p)); };
  const double z_lo = logit(lo), z_hi = logit(hi);
  const int n = 128;
  std::vector<double> pc;
  for (int m = 0; m <= n; ++m) pc.push_back(1.0 / (1.0 + std::exp(-(z_lo + (z_hi - z_lo) * m / n))));
  pc.front() = lo;
  pc.back() = hi;
  pc.push_back(psi_c0);
  std::sort(pc.begin(), pc.end());
  pc.erase(std::unique(pc.begin(), pc.end(), [](double a, double b) { return std::abs(a - b) < 1e-12; }), pc.end());
  SelfMotionPath p;
  double arc = 0.0, arc0 = 0.0;
  MatrixXd W_prev;
  for (size_t m = 0; m < pc.size(); ++m) {
    VectorXd q;
    MatrixXd W;
    if (!CoregularConfiguration(s, c, pc[m], &q) || !solver.Weight(q, &W)) return SelfMotionPath();
    if (m > 0) {  // (3.6) with W averaged over the step
      const VectorXd d = q - p.q.back();
      arc += 0.5 * (std::sqrt(d.dot(W_prev * d)) + std::sqrt(d.dot(W * d)));
    }
    if (std::abs(pc[m] - psi_c0) < 1e-12) arc0 = arc;
    p.psi.push_back(arc);
    p.q.push_back(q);
    W_prev = W;
  }
  for (double& a : p.psi) a -= arc0;
  p.end_lo = p.end_hi = SelfMotionEnd::kLimit;
  MatrixXd y(p.q.size(), p.q.front().size());
  for (size_t m = 0; m < p.q.size(); ++m) y.row(m) = p.q[m].transpose();
  p.spline = CubicSpline(p.psi, y);  // collinear knots: the spline stays on the segment
  return p;
}

bool CrossingNode(const Surface3R& s, const VelocitySolver& solver, const CoregularValue& c, const VectorXd& q,
                  PinnedNode* pin) {
  const int np = s.model().n_p();
  int i, j, k;
  AlignedJoints(c, &i, &j, &k);
  pin->t = c.t;
  pin->self_motion = CoregularSelfMotion(s, solver, c, q(np + i) / c.q_cc);  // psi_c of q (4.11)
  SelfMotionPath& sm = pin->self_motion;
  if (sm.q.empty()) return false;
  // the joint-angle windings of q
  const VectorXd shift = q - sm.At(0.0);
  for (auto& qq : sm.q) qq.head(np) += shift.head(np);
  MatrixXd y(sm.q.size(), q.size());
  for (size_t m = 0; m < sm.q.size(); ++m) y.row(m) = sm.q[m].transpose();
  sm.spline = CubicSpline(sm.psi, y);
  return true;
}

bool SeedCorridor(const Surface3R& s, const VelocitySolver& solver, const Roadmap& rm,
                  const std::vector<RouteStation>& st, int first, int last, bool periodic, int cells,
                  CorridorSeed* seed, std::string* why) {
  const Model& model = s.model();
  const int ns = last - first + 1, np = model.n_p();
  // states: configurations and actuator positions of each cell of each station
  std::vector<std::vector<VectorXd>> Q(ns), Phi(ns);
  std::vector<std::vector<double>> psi_c(ns);
  for (int a = 0; a < ns; ++a) {
    const RouteStation& r = st[first + a];
    Q[a].resize(cells);
    Phi[a].resize(cells);
    psi_c[a].assign(cells, 0.0);
    for (int c = 0; c < cells; ++c) {
      VectorXd q;
      bool ok;
      if (r.coregular >= 0) {
        const CoregularValue& cv = rm.coregular[r.coregular];
        psi_c[a][c] = cv.psi_c_min + (cv.psi_c_max - cv.psi_c_min) * (c + 0.5) / cells;
        ok = CoregularConfiguration(s, cv, psi_c[a][c], &q);
      } else {
        const double psi = WrapPi(r.lo + (r.hi - r.lo) * (c + 0.5) / cells);
        ok = s.Feasible(r.t, psi) && s.Configuration(r.t, psi, &q);
      }
      if (ok) {
        Q[a][c] = q;
        Phi[a][c] = model.Actuator(q);
      }
    }
  }
  auto step = [&](int a, int ca, int cb) {  // transition cost from station a to a + 1
    const VectorXd &pa = Phi[a][ca], &pb = Phi[a + 1][cb];
    if (pa.size() == 0 || pb.size() == 0) return kInf;
    VectorXd d = pb - pa;
    for (int i = 0; i < np; ++i) d(i) = WrapPi(d(i));
    return 0.5 * d.squaredNorm() / (st[first + a + 1].t - st[first + a].t);
  };
  // the transition costs once: they do not depend on where the path starts
  std::vector<std::vector<double>> T(ns - 1, std::vector<double>(cells * cells));
  for (int a = 0; a + 1 < ns; ++a)
    for (int ca = 0; ca < cells; ++ca)
      for (int cb = 0; cb < cells; ++cb) T[a][ca * cells + cb] = step(a, ca, cb);
  std::vector<std::vector<int>> back(ns, std::vector<int>(cells, -1)), best_back;
  std::vector<double> V(cells), Vn(cells);
  double best = kInf;
  int best_end = -1;
  const int starts = periodic ? cells : 1;
  for (int s0 = 0; s0 < starts; ++s0) {
    for (int c = 0; c < cells; ++c) V[c] = (!periodic || c == s0) && Q[0][c].size() ? 0.0 : kInf;
    for (int a = 0; a + 1 < ns; ++a) {
      for (int cb = 0; cb < cells; ++cb) {
        Vn[cb] = kInf;
        if (periodic && a + 2 == ns && cb != s0) continue;
        for (int ca = 0; ca < cells; ++ca) {
          const double v = V[ca] + T[a][ca * cells + cb];
          if (v < Vn[cb]) {
            Vn[cb] = v;
            back[a + 1][cb] = ca;
          }
        }
      }
      std::swap(V, Vn);
    }
    for (int c = 0; c < cells; ++c) {
      if (V[c] < best) {
        best = V[c];
        best_end = c;
        best_back = back;
      }
    }
  }
  if (!(best < kInf)) {
    *why = "no feasible seed through the route's regions at t = " + std::to_string(st[first].t);
    return false;
  }
  std::vector<int> cell(ns);
  cell[ns - 1] = best_end;
  for (int a = ns - 1; a > 0; --a) cell[a - 1] = best_back[a][cell[a]];
  seed->grid_cost = best;
  seed->samples.clear();
  seed->pinned.clear();
  for (int a = 0; a < ns; ++a) {
    VectorXd q = Q[a][cell[a]];
    if (a > 0) {  // joint angles continuous along the seed
      const VectorXd& prev = seed->samples.back().q;
      for (int i = 0; i < np; ++i) q(i) = prev(i) + WrapPi(q(i) - prev(i));
    }
    seed->samples.push_back({st[first + a].t, q, VectorXd::Zero(model.n()), 0.0, 0.0, 0});
    const int cor = st[first + a].coregular;
    if (cor >= 0) {
      PinnedNode pin;
      if (!CrossingNode(s, solver, rm.coregular[cor], q, &pin)) {
        *why = "no coregular self-motion at t = " + std::to_string(st[first + a].t);
        return false;
      }
      seed->pinned.push_back(pin);
    }
  }
  // velocities by differences (the seed initializes the deformation only)
  auto& sm = seed->samples;
  for (size_t i = 0; i < sm.size(); ++i) {
    const size_t a = i == 0 ? 0 : i - 1, b = i + 1 == sm.size() ? i : i + 1;
    sm[i].qd = (sm[b].q - sm[a].q) / (sm[b].t - sm[a].t);
  }
  return true;
}


bool InCorridor(const std::vector<PathSample>& path, const std::vector<RouteStation>& st, int first, int last,
                double* t_out) {
  const double ta = path.front().t, tb = path.back().t;
  for (int a = first; a <= last; ++a) {
    const RouteStation& r = st[a];
    if (r.coregular >= 0 || r.t < ta || r.t > tb) continue;
    const VectorXd q = InterpolatePath(path, r.t);
    const double psi = q(0) + q(1) + q(2);
    // slack for the interpolation between samples: 1e-6 rad plus 1 % of the interval; the regions
    // of other classes lie beyond infeasible gaps much wider than that
    const double slack = 1e-6 + 0.01 * (r.hi - r.lo);
    const double mid = 0.5 * (r.lo + r.hi), p = mid + WrapPi(psi - mid);
    if (p < r.lo - slack || p > r.hi + slack) {
      *t_out = r.t;
      return false;
    }
  }
  return true;
}

namespace {

// The corridors of the 3R chart: psi intervals of the sweep slices, seeds over psi cells.
class ChartRouteSpace : public RouteSpace {
 public:
  ChartRouteSpace(const Model& model, const TaskSpec& spec, const Roadmap& rm)
      : rm_(rm), surface_(model, *spec.path, spec.initial.elbow_up) {}
  bool Corridor(const std::vector<int>& route, std::vector<RouteStation>* st, std::string* why) const override {
    return RouteCorridor(rm_, route, st, why);
  }
  // station times and intervals, relative to the first station's unwrapping
  std::vector<double> SubTaskKey(const std::vector<RouteStation>& st, int first, int last) const override {
    std::vector<double> key;
    const double shift = kTwoPi * std::floor(st[first].lo / kTwoPi);
    for (int b = first; b <= last; ++b) key.insert(key.end(), {st[b].t, st[b].lo - shift, st[b].hi - shift, double(st[b].coregular)});
    return key;
  }
  bool Seed(const VelocitySolver& solver, const std::vector<RouteStation>& st, int first, int last, bool periodic,
            int cells, CorridorSeed* seed, std::string* why) const override {
    return SeedCorridor(surface_, solver, rm_, st, first, last, periodic, cells, seed, why);
  }
  bool Inside(const std::vector<PathSample>& path, const std::vector<RouteStation>& st, int first, int last,
              double* t_out) const override {
    return InCorridor(path, st, first, last, t_out);
  }
  bool Crossing(const VelocitySolver& solver, int k, const VectorXd& q, PinnedNode* pin) const override {
    return CrossingNode(surface_, solver, rm_.coregular[k], q, pin);
  }

 private:
  const Roadmap& rm_;
  const Surface3R surface_;
};

}  // namespace

GlobalResult PlanGlobal3R(const Model& model, const TaskSpec& spec, const Roadmap& rm, const GlobalOptions& opt,
                          const std::function<void(const std::string&, int, int)>& progress) {
  const ChartRouteSpace space(model, spec, rm);
  return PlanOverRoutes(model, spec, rm, space, opt, progress);
}

}  // namespace pcc
