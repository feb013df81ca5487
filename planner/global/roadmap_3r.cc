#include "global/roadmap_3r.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <sstream>
#include <thread>

#include "global/parallel.h"
#include "global/roadmap_3r_internal.h"
#include "model/geometry.h"
#include "model/initial_config.h"

namespace pcc {
namespace {

constexpr double kPi = M_PI;
// slices within this distance in t of a coregular value sample psi* +- the half width finely
constexpr double kPinchNeighbourhood = 2e-3;
constexpr double kPinchWindowHalfWidth = 0.05;  // rad
constexpr int kPinchWindowCells = 2000;
// intervals narrower than this many grid cells are sampled finely in the slices bisected next to them
constexpr double kNarrowCells = 10.0;
constexpr int kNarrowWindowCells = 200;

}  // namespace

const char* NodeSourceName(NodeSource s) {
  switch (s) {
    case NodeSource::kSweep: return "sweep";
    case NodeSource::kBoundaryEdges: return "boundary_edges";
    case NodeSource::kTraced: return "traced";
  }
  return "?";
}

const char* NodeKindName(NodeKind k) {
  switch (k) {
    case NodeKind::kStart: return "start";
    case NodeKind::kEnd: return "end";
    case NodeKind::kSplit: return "split";
    case NodeKind::kMerge: return "merge";
    case NodeKind::kBirth: return "birth";
    case NodeKind::kDeath: return "death";
    case NodeKind::kSingularity: return "singularity";
  }
  return "?";
}

const char* RoadmapStatusName(RoadmapStatus s) {
  switch (s) {
    case RoadmapStatus::kOk: return "ok";
    case RoadmapStatus::kMissedNode: return "missed_node";
    case RoadmapStatus::kKindMismatch: return "kind_mismatch";
    case RoadmapStatus::kInconsistentSlices: return "inconsistent_slices";
  }
  return "?";
}

const char* NodeRefinementName(NodeRefinement r) {
  switch (r) {
    case NodeRefinement::kRefined: return "refined";
    case NodeRefinement::kNoConvergence: return "no_convergence";
  }
  return "?";
}

Surface3R::Surface3R(const Model& model, const TaskPath& task, bool elbow_up)
    : model_(model), task_(task), elbow_up_(elbow_up) {}

bool Surface3R::Compliance(const VectorXd& x, double psi, double* qc, double* p) const {
  const double p_E_W[2] = {x(0), x(1)}, x_c[3] = {x(2), x(3), x(4)};
  double q_p[3];
  if (!WristIk3R(model_.arm().link_length, p_E_W, psi, elbow_up_, 0.0, false, q_p)) return false;
  if (!JointCompliances3R(model_.arm(), q_p, x_c, 1e-18, qc)) return false;
  if (p) std::copy(q_p, q_p + 3, p);
  return true;
}

double Surface3R::Margin(double t, double psi) const {
  const VectorXd x = task_.X(t);
  double qc[3], qp[3];
  if (!Compliance(x, psi, qc, qp)) return -INFINITY;
  const pcc_arm_t& arm = model_.arm();
  double margin = INFINITY;
  for (int i = 0; i < 3; ++i) {
    if (!(qc[i] > 0.0)) return -INFINITY;
    margin = std::min({margin, std::log(qc[i] / arm.vsa[i].qc_min), std::log(arm.vsa[i].qc_max / qc[i])});
    if (std::isfinite(arm.qp_min[i]) || std::isfinite(arm.qp_max[i])) {
      const double a = WrapPi(qp[i]);
      margin = std::min({margin, a - arm.qp_min[i], arm.qp_max[i] - a});
    }
  }
  return margin;
}

bool Surface3R::Feasible(double t, double psi) const { return Margin(t, psi) >= 0.0; }

bool Surface3R::Configuration(double t, double psi, VectorXd* q) const {
  return Configuration3R(model_, task_.X(t), psi, elbow_up_, q) == Config3R::kOk;
}

namespace {

struct AlignmentCase {
  const char* name;
  bool links23;   // a: t2 || t3; b: t1 || t3
  bool straight;  // a+: q_p3 = 0, a-: pi; b+: link 3 radially outward, b-: inward
};
constexpr AlignmentCase kCases[] = {{"a+", true, true}, {"a-", true, false}, {"b+", false, true}, {"b-", false, false}};

// Joint positions of the arm in an alignment case at x; false if it cannot be reached.
bool AlignedPositions(const double* l, const AlignmentCase& c, const Eigen::Vector2d& pe, bool elbow_up,
                      Eigen::Vector2d* p2, Eigen::Vector2d* p3) {
  double q1, q2;
  if (c.links23) {
    const double L = c.straight ? l[1] + l[2] : std::abs(l[1] - l[2]);
    if (!TwoLinkIk(l[0], L, pe.data(), elbow_up, 0.0, &q1, &q2)) return false;
    *p2 = l[0] * Eigen::Vector2d(std::cos(q1), std::sin(q1));
    const Eigen::Vector2d u = (pe - *p2).normalized();
    *p3 = *p2 + l[1] * (c.straight || l[1] > l[2] ? u : Eigen::Vector2d(-u));
  } else {
    const Eigen::Vector2d u = pe.normalized();
    *p3 = c.straight ? Eigen::Vector2d(pe - l[2] * u) : Eigen::Vector2d(pe + l[2] * u);
    if (!TwoLinkIk(l[0], l[1], p3->data(), elbow_up, 0.0, &q1, &q2)) return false;
    *p2 = l[0] * Eigen::Vector2d(std::cos(q1), std::sin(q1));
  }
  return true;
}

// (4.8): r_i^T C_x r_k with i an aligned joint and k the independent one; NaN if not reachable.
double RealizationResidual(const Surface3R& s, const AlignmentCase& c, double t) {
  const VectorXd x = s.task().X(t);
  const Eigen::Vector2d pe(x(0), x(1));
  Eigen::Vector2d p2 = Eigen::Vector2d::Zero(), p3 = Eigen::Vector2d::Zero();
  if (!AlignedPositions(s.model().arm().link_length, c, pe, s.elbow_up(), &p2, &p3)) return NAN;
  Eigen::Matrix2d C;
  C << x(2), x(3), x(3), x(4);
  const Eigen::Vector2d ri = c.links23 ? Eigen::Vector2d(pe - p2) : pe;
  const Eigen::Vector2d rk = c.links23 ? pe : Eigen::Vector2d(pe - p2);
  return ri.dot(C * rk);
}

}  // namespace

std::vector<CoregularValue> FindCoregularValues(const Surface3R& s) {
  std::vector<CoregularValue> out;
  const int grid = 4000;
  const pcc_arm_t& arm = s.model().arm();
  for (const AlignmentCase& c : kCases) {
    double prev = RealizationResidual(s, c, 0.0);
    for (int k = 1; k <= grid; ++k) {
      const double tk = static_cast<double>(k) / grid;
      const double cur = RealizationResidual(s, c, tk);
      if (std::isfinite(prev) && std::isfinite(cur) && (prev == 0.0 || prev * cur < 0.0)) {
        double lo = tk - 1.0 / grid, hi = tk;
        const double flo = RealizationResidual(s, c, lo);
        for (int it = 0; it < 80; ++it) {
          const double mid = 0.5 * (lo + hi), fm = RealizationResidual(s, c, mid);
          if ((fm < 0.0) == (flo < 0.0)) lo = mid;
          else hi = mid;
        }
        CoregularValue v;
        v.t = 0.5 * (lo + hi);
        v.alignment = c.name;
        const VectorXd x = s.task().X(v.t);
        const Eigen::Vector2d pe(x(0), x(1));
        Eigen::Vector2d p2 = Eigen::Vector2d::Zero(), p3 = Eigen::Vector2d::Zero();
        if (!AlignedPositions(arm.link_length, c, pe, s.elbow_up(), &p2, &p3)) {
          prev = cur;
          continue;
        }
        v.psi = std::atan2(pe(1) - p3(1), pe(0) - p3(0));
        // joints: i aligned (kept), j aligned with i, k independent
        const int i = c.links23 ? 1 : 0, j = 2, kk = c.links23 ? 0 : 1;
        const Eigen::Vector2d r[3] = {pe, pe - p2, pe - p3};
        const Eigen::Vector2d ti = Twist(r[i]), tj = Twist(r[j]), tk2 = Twist(r[kk]);
        // 2R realization C_x = q_cc t_i t_i^T + q_ck t_k t_k^T (4.6)
        Eigen::Matrix<double, 3, 2> A;
        A << ti(0) * ti(0), tk2(0) * tk2(0), ti(0) * ti(1), tk2(0) * tk2(1), ti(1) * ti(1), tk2(1) * tk2(1);
        const Eigen::Vector2d sol = A.colPivHouseholderQr().solve(Eigen::Vector3d(x(2), x(3), x(4)));
        v.q_cc = sol(0);
        v.q_ck = sol(1);
        v.alpha = tj.dot(ti) / ti.squaredNorm();
        // (4.11)-(4.13): q_ci = psi_c q_cc, q_cj = (1 - psi_c) q_cc / alpha^2
        const double a2 = v.alpha * v.alpha;
        v.psi_c_min = std::max(arm.vsa[i].qc_min / v.q_cc, 1.0 - a2 * arm.vsa[j].qc_max / v.q_cc);
        v.psi_c_max = std::min(arm.vsa[i].qc_max / v.q_cc, 1.0 - a2 * arm.vsa[j].qc_min / v.q_cc);
        v.feasible = v.q_cc > 0.0 && v.q_ck >= arm.vsa[kk].qc_min && v.q_ck <= arm.vsa[kk].qc_max &&
                     v.psi_c_min < v.psi_c_max;
        out.push_back(v);
      }
      prev = cur;
    }
  }
  std::sort(out.begin(), out.end(), [](const CoregularValue& a, const CoregularValue& b) { return a.t < b.t; });
  return out;
}

namespace roadmap_internal {

bool Overlap(const Interval& a, const Interval& b) {
  for (int k = -1; k <= 1; ++k) {
    if (a.lo < b.hi + kTwoPi * k && b.lo + kTwoPi * k < a.hi) return true;
  }
  return false;
}

namespace {

// psi of the largest Margin in the window by golden-section search: near the tip of a region that
// starts or ends the margin has one maximum there.

double MarginPeak(const Surface3R& s, double t, const Window& w) {
  constexpr double kInvPhi = 0.6180339887498949;
  double a = w.centre - w.half_width, b = w.centre + w.half_width;
  double c = b - kInvPhi * (b - a), d = a + kInvPhi * (b - a);
  double fc = s.Margin(t, WrapPi(c)), fd = s.Margin(t, WrapPi(d));
  for (int it = 0; it < 60; ++it) {
    if (fc > fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - kInvPhi * (b - a);
      fc = s.Margin(t, WrapPi(c));
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + kInvPhi * (b - a);
      fd = s.Margin(t, WrapPi(d));
    }
  }
  return WrapPi(0.5 * (a + b));
}

}  // namespace

std::vector<Interval> Slice(const Surface3R& s, double t, int cells, const std::vector<Window>& windows) {
  std::vector<double> psi;  // sample points, wrapped to [-pi, pi]
  for (int i = 0; i < cells; ++i) psi.push_back(-kPi + kTwoPi * (i + 0.5) / cells);
  for (const Window& w : windows) {
    for (int i = 0; i <= w.cells; ++i) psi.push_back(WrapPi(w.centre + w.half_width * (2.0 * i / w.cells - 1.0)));
    if (w.peak) psi.push_back(MarginPeak(s, t, w));
  }
  std::sort(psi.begin(), psi.end());
  psi.erase(std::unique(psi.begin(), psi.end()), psi.end());
  const int np = static_cast<int>(psi.size());
  std::vector<char> f(np);
  int n_feasible = 0;
  for (int i = 0; i < np; ++i) n_feasible += (f[i] = s.Feasible(t, psi[i]));
  if (n_feasible == 0) return {};
  if (n_feasible == np) return {{-kPi, kPi}};
  int k0 = 0;
  while (f[k0]) ++k0;  // an infeasible sample
  std::vector<double> bounds;  // alternating rising (infeasible -> feasible) and falling
  for (int m = 0; m < np; ++m) {
    const int a = (k0 + m) % np, b = (k0 + m + 1) % np;
    if (f[a] == f[b]) continue;
    double lo = psi[a] + (k0 + m >= np ? kTwoPi : 0.0);
    double hi = psi[b] + (k0 + m + 1 >= np ? kTwoPi : 0.0);
    const bool rising = !f[a];
    for (int it = 0; it < 48; ++it) {
      const double mid = 0.5 * (lo + hi);
      const bool fm = s.Feasible(t, WrapPi(mid));
      if (fm == rising) hi = mid;
      else lo = mid;
    }
    bounds.push_back(0.5 * (lo + hi));
  }
  std::vector<Interval> out;
  for (size_t m = 0; m + 1 < bounds.size(); m += 2) {
    Interval iv{bounds[m], bounds[m + 1]};
    const double shift = kTwoPi * std::floor((iv.lo + kPi) / kTwoPi);
    iv.lo -= shift;
    iv.hi -= shift;
    out.push_back(iv);
  }
  return out;
}

std::vector<std::vector<Interval>> SliceAll(const Surface3R& s, int cells, const Pinches& pinches,
                                            const std::vector<double>& times,
                                            const std::vector<std::vector<Window>>& extra, int threads,
                                            const std::function<void(int, int)>& progress) {
  const int n = static_cast<int>(times.size());
  std::vector<std::vector<Interval>> out(n);
  std::atomic<int> done{0};
  ParallelFor(n, std::max(1, threads), [&](int j, int) {
    std::vector<Window> windows = pinches.WindowsAt(times[j]);
    if (!extra.empty()) windows.insert(windows.end(), extra[j].begin(), extra[j].end());
    out[j] = Slice(s, times[j], cells, windows);
    const int d = ++done;
    if (progress && (d % 100 == 0 || d == n)) progress(d, n);
  });
  return out;
}

int Pinches::PairOf(double ta, double tb) const {
  for (size_t p = 0; p < values.size(); ++p)
    if (std::abs(ta - (values[p].t - eps[p])) <= 1e-12 && std::abs(tb - (values[p].t + eps[p])) <= 1e-12) {
      return static_cast<int>(p);
    }
  return -1;
}

std::vector<Window> Pinches::WindowsAt(double t) const {
  std::vector<Window> w;
  for (const auto& c : values)
    if (std::abs(t - c.t) < kPinchNeighbourhood) w.push_back({c.psi, kPinchWindowHalfWidth, kPinchWindowCells});
  return w;
}

double Pinches::EpsOf(int k) const {
  for (size_t p = 0; p < values.size(); ++p)
    if (coregular_index[p] == k) return eps[p];
  return 0.0;
}

Pinches FindPinches(const std::vector<CoregularValue>& coregular, double pinch_window) {
  Pinches p;
  for (size_t k = 0; k < coregular.size(); ++k)
    if (coregular[k].feasible) {
      p.values.push_back(coregular[k]);
      p.coregular_index.push_back(static_cast<int>(k));
    }
  p.eps.resize(p.values.size());
  for (size_t a = 0; a < p.values.size(); ++a) {
    double gap = 1.0;
    for (size_t b = 0; b < p.values.size(); ++b)
      if (b != a) gap = std::min(gap, std::abs(p.values[b].t - p.values[a].t));
    p.eps[a] = std::min(pinch_window, 0.4 * gap);
  }
  return p;
}

void SliceGraph::Index() {
  const int nc = static_cast<int>(cols.size());
  base.assign(nc + 1, 0);
  for (int j = 0; j < nc; ++j) base[j + 1] = base[j] + static_cast<int>(cols[j].size());
  out.assign(base[nc], {});
  in.assign(base[nc], {});
  singular.assign(base[nc], 0);
  through_singularity.clear();
}

void SliceGraph::Link(int a, int b) {
  if (std::find(out[a].begin(), out[a].end(), b) != out[a].end()) return;
  out[a].push_back(b);
  in[b].push_back(a);
}

int SliceGraph::ColumnOf(int v) const {
  return static_cast<int>(std::upper_bound(base.begin(), base.end(), v) - base.begin()) - 1;
}

namespace {

// Two consecutive slices are resolved when overlap pairs their intervals one to one: then no
// region starts, ends, splits or merges between them, and none moved further than its width.
bool OneToOne(const std::vector<Interval>& a, const std::vector<Interval>& b) {
  if (a.size() != b.size()) return false;
  for (const Interval& u : a) {
    int n = 0;
    for (const Interval& v : b) n += Overlap(u, v);
    if (n != 1) return false;
  }
  for (const Interval& v : b) {
    int n = 0;
    for (const Interval& u : a) n += Overlap(u, v);
    if (n != 1) return false;
  }
  return true;
}

// Does the segment from the singular point to the part of `iv` nearest to it, at time t, stay
// feasible? (A region reaching the singular point contains such a segment: near the point the
// region is a wedge.)
bool ReachesSingularity(const Surface3R& s, const CoregularValue& c, double t, const Interval& iv) {
  const double margin = 0.1 * (iv.hi - iv.lo);
  double target = 0.5 * (iv.lo + iv.hi), best = 1e9;
  for (int k = -1; k <= 1; ++k) {  // psi* (or a copy 2 pi away) clamped into the interval
    const double p = std::clamp(c.psi + kTwoPi * k, iv.lo + margin, iv.hi - margin);
    const double dist = std::abs(WrapPi(p - c.psi));
    if (dist < best) {
      best = dist;
      target = p;
    }
  }
  const double d = WrapPi(target - c.psi);
  for (int k = 1; k <= 400; ++k) {
    const double f = 1e-3 + (1.0 - 1e-3) * k / 400.0;
    if (!s.Feasible(c.t + f * (t - c.t), WrapPi(c.psi + f * d))) return false;
  }
  return true;
}

}  // namespace

void JoinAtSingularPoints(const Surface3R& s, const Pinches& pinches, SliceGraph* g) {
  for (size_t j = 0; j + 1 < g->ts.size(); ++j) {
    const int p = pinches.PairOf(g->ts[j], g->ts[j + 1]);
    if (p < 0) continue;
    const CoregularValue& c = pinches.values[p];
    // the coregular self-motion joins every region that reaches the singular point
    for (size_t a = 0; a < g->cols[j].size(); ++a) {
      if (!ReachesSingularity(s, c, g->ts[j], g->cols[j][a])) continue;
      for (size_t b = 0; b < g->cols[j + 1].size(); ++b) {
        if (!ReachesSingularity(s, c, g->ts[j + 1], g->cols[j + 1][b])) continue;
        const int va = g->base[j] + static_cast<int>(a), vb = g->base[j + 1] + static_cast<int>(b);
        g->singular[va] = g->singular[vb] = 1;
        const bool overlapped = std::find(g->out[va].begin(), g->out[va].end(), vb) != g->out[va].end();
        if (!overlapped) g->through_singularity[{va, vb}] = pinches.coregular_index[p];
        g->Link(va, vb);
      }
    }
  }
}

std::vector<int> AssembleRoadmap(const SliceGraph& g, const TaskPath& task, Roadmap* rm) {
  const auto& ts = g.ts;
  const auto& cols = g.cols;
  const int nc = static_cast<int>(ts.size());
  const int nv = g.base[nc];
  rm->slices = nc;
  // roadmap nodes: slice ends, splits, merges, births, deaths, singular points
  std::vector<int> node_of(nv, -1);
  for (int v = 0; v < nv; ++v) {
    const int j = g.ColumnOf(v);
    const bool is_node = j == 0 || j == nc - 1 || g.in[v].size() != 1 || g.out[v].size() != 1 || g.singular[v];
    // an interval linked to neither neighbouring slice: a region living no longer than the final
    // gap (at the tip of a region that starts or ends, where it is narrower than the sampling);
    // it carries no route
    const bool isolated = j > 0 && j < nc - 1 && g.in[v].empty() && g.out[v].empty();
    if (!is_node || isolated) continue;
    const Interval& iv = cols[j][v - g.base[j]];
    RoadmapNode n;
    n.t = ts[j];
    n.psi_lo = iv.lo;
    n.psi_hi = iv.hi;
    if (g.end_regions && (j == 0 || j == nc - 1)) n.region = v - g.base[j];
    if (j == 0) n.kind = NodeKind::kStart;
    else if (j == nc - 1) n.kind = NodeKind::kEnd;
    else if (g.singular[v]) n.kind = NodeKind::kSingularity;
    else if (g.in[v].empty()) n.kind = NodeKind::kBirth;
    else if (g.out[v].empty()) n.kind = NodeKind::kDeath;
    else if (g.in[v].size() > 1) n.kind = NodeKind::kMerge;
    else n.kind = NodeKind::kSplit;
    node_of[v] = static_cast<int>(rm->nodes.size());
    rm->nodes.push_back(n);
    if (j == 0) rm->start_nodes.push_back(node_of[v]);
    if (j == nc - 1) rm->end_nodes.push_back(node_of[v]);
  }
  for (int v = 0; v < nv; ++v) {
    if (node_of[v] < 0) continue;
    for (int w : g.out[v]) {
      RoadmapEdge e;
      e.from = node_of[v];
      const auto it = g.through_singularity.find({v, w});
      if (it != g.through_singularity.end()) e.coregular = it->second;
      e.vertices = {v};
      int u = w;
      while (node_of[u] < 0) {
        e.vertices.push_back(u);
        const int j = g.ColumnOf(u);
        const Interval& iv = cols[j][u - g.base[j]];
        if (e.centreline.empty() || ts[j] - e.centreline.back().first > 0.01) {
          e.centreline.emplace_back(ts[j], WrapPi(0.5 * (iv.lo + iv.hi)));
        }
        u = g.out[u][0];
      }
      e.to = node_of[u];
      e.vertices.push_back(u);
      rm->edges.push_back(e);
    }
  }
  // count routes: nodes are in slice order, so edges go forward
  const int nn = static_cast<int>(rm->nodes.size());
  std::vector<std::vector<int>> adj(nn);
  for (const auto& e : rm->edges) adj[e.from].push_back(e.to);
  const VectorXd x0 = task.X(0.0), x1 = task.X(1.0);
  rm->periodic_task = (x0 - x1).norm() < 1e-9;
  rm->routes = rm->cyclic_routes = 0;
  for (int sn : rm->start_nodes) {
    std::vector<uint64_t> count(nn, 0);
    count[sn] = 1;
    for (int v = sn; v < nn; ++v) {
      if (!count[v]) continue;
      for (int w : adj[v]) count[w] += count[v];
    }
    for (int en : rm->end_nodes) {
      rm->routes += count[en];
      if (rm->periodic_task && rm->SameRegion(sn, en)) rm->cyclic_routes += count[en];
    }
  }
  rm->surface.clear();
  for (int j = 0; j < nc; ++j) {
    std::vector<std::pair<double, double>> ivs;
    for (const auto& iv : cols[j]) ivs.emplace_back(iv.lo, iv.hi);
    rm->surface.emplace_back(ts[j], ivs);
  }
  return node_of;
}

}  // namespace roadmap_internal

using namespace roadmap_internal;

namespace {

Roadmap BuildSweepRoadmap3R(const Model& model, const TaskPath& task, const RoadmapOptions& opt,
                            const std::function<void(int, int)>& progress) {
  Roadmap rm;
  rm.node_source = NodeSource::kSweep;
  const Surface3R s(model, task, opt.elbow_up);
  rm.coregular = FindCoregularValues(s);
  const Pinches pinches = FindPinches(rm.coregular, opt.pinch_window);
  const auto& pv = pinches.values;
  const auto& eps = pinches.eps;

  // slice times: uniform, denser towards each coregular value, and a pair straddling it
  std::vector<double> ts;
  for (int k = 0; k < opt.columns; ++k) ts.push_back(static_cast<double>(k) / (opt.columns - 1));
  for (size_t p = 0; p < pv.size(); ++p)
    for (int k = 0; k < 5; ++k)
      for (double sg : {-1.0, 1.0}) ts.push_back(pv[p].t + sg * 0.01 * std::ldexp(1.0, -k));
  std::vector<double> kept;
  for (double t : ts) {
    if (t < 0.0 || t > 1.0) continue;
    bool inside = false;
    for (size_t p = 0; p < pv.size(); ++p) inside = inside || std::abs(t - pv[p].t) < eps[p] * 0.999;
    if (!inside) kept.push_back(t);
  }
  for (size_t p = 0; p < pv.size(); ++p) {
    kept.push_back(std::max(0.0, pv[p].t - eps[p]));
    kept.push_back(std::min(1.0, pv[p].t + eps[p]));
  }
  std::sort(kept.begin(), kept.end());
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
  ts = kept;

  // Near a singular point the regions that reach it are wedges, narrower than the uniform grid
  // close to t_c: slices near a coregular value also sample a fine window around psi*.
  const int threads = ThreadCount(opt.threads);
  // `extra`: more fine windows for each time (or none)
  auto slice_all = [&](const std::vector<double>& times, const std::vector<std::vector<Window>>& extra, bool report) {
    return SliceAll(s, opt.psi_cells, pinches, times, extra, threads, report ? progress : nullptr);
  };
  std::vector<std::vector<Interval>> cols = slice_all(ts, {}, true);
  // Bisect in t every pair of slices whose intervals overlap other than one to one, until they
  // do or the pair is `min_slice_gap` apart. A thin region that moves across psi faster than its
  // width per slice (the steep bands next to the singular points) then stays connected, and a
  // split, merge, start or end is located to within the gap. A region starting or ending is
  // narrower than the grid for a while (its width grows like sqrt|t - t_node|): the new slice
  // samples finely around every interval of its neighbours narrower than kNarrowCells cells, and
  // at the largest feasibility margin there.
  const double cell = kTwoPi / opt.psi_cells;
  for (int pass = 0; pass < 64; ++pass) {
    std::vector<double> mids;
    std::vector<std::vector<Window>> mid_windows;
    for (size_t j = 0; j + 1 < ts.size(); ++j) {
      if (ts[j + 1] - ts[j] < 2.0 * opt.min_slice_gap || pinches.PairOf(ts[j], ts[j + 1]) >= 0) continue;
      if (OneToOne(cols[j], cols[j + 1])) continue;
      mids.push_back(0.5 * (ts[j] + ts[j + 1]));
      std::vector<Window> w;
      for (size_t k = j; k <= j + 1; ++k)
        for (const Interval& iv : cols[k])
          if (iv.hi - iv.lo < kNarrowCells * cell)
            w.push_back({0.5 * (iv.lo + iv.hi), 2.0 * (iv.hi - iv.lo) + cell, kNarrowWindowCells, true});
      mid_windows.push_back(std::move(w));
    }
    if (mids.empty()) break;
    std::vector<std::vector<Interval>> mid_cols = slice_all(mids, mid_windows, false);
    std::vector<double> ts2;
    std::vector<std::vector<Interval>> cols2;
    for (size_t j = 0, k = 0; j < ts.size(); ++j) {
      ts2.push_back(ts[j]);
      cols2.push_back(std::move(cols[j]));
      if (k < mids.size() && j + 1 < ts.size() && mids[k] < ts[j + 1]) {
        ts2.push_back(mids[k]);
        cols2.push_back(std::move(mid_cols[k++]));
      }
    }
    ts.swap(ts2);
    cols.swap(cols2);
  }

  // links between consecutive slices: overlap, and the coregular self-motions
  SliceGraph g;
  g.ts = std::move(ts);
  g.cols = std::move(cols);
  g.Index();
  for (size_t j = 0; j + 1 < g.ts.size(); ++j)
    for (size_t a = 0; a < g.cols[j].size(); ++a)
      for (size_t b = 0; b < g.cols[j + 1].size(); ++b)
        if (Overlap(g.cols[j][a], g.cols[j + 1][b])) {
          g.Link(g.base[j] + static_cast<int>(a), g.base[j + 1] + static_cast<int>(b));
        }
  JoinAtSingularPoints(s, pinches, &g);
  AssembleRoadmap(g, task, &rm);
  return rm;
}

}  // namespace

Roadmap BuildRoadmap3R(const Model& model, const TaskPath& task, const RoadmapOptions& opt,
                       const std::function<void(int, int)>& progress) {
  if (opt.node_source == NodeSource::kBoundaryEdges) return BuildBoundaryEdgeRoadmap3R(model, task, opt, progress);
  return BuildSweepRoadmap3R(model, task, opt, progress);
}

bool Roadmap::SameRegion(int s, int e) const {
  const RoadmapNode &a = nodes[s], &b = nodes[e];
  if (a.region >= 0 && b.region >= 0) return a.region == b.region;
  return Overlap({a.psi_lo, a.psi_hi}, {b.psi_lo, b.psi_hi});
}

std::vector<std::vector<int>> Roadmap::Routes(bool cyclic, size_t limit) const {
  std::vector<std::vector<int>> out_edges(nodes.size());
  for (size_t e = 0; e < edges.size(); ++e) out_edges[edges[e].from].push_back(static_cast<int>(e));
  std::vector<std::vector<int>> routes;
  std::vector<int> stack;
  std::function<void(int, int)> walk = [&](int start, int v) {
    if (limit > 0 && routes.size() >= limit) return;
    if (nodes[v].kind == NodeKind::kEnd) {
      if (!cyclic || SameRegion(start, v)) routes.push_back(stack);
      return;
    }
    for (int e : out_edges[v]) {
      stack.push_back(e);
      walk(start, edges[e].to);
      stack.pop_back();
    }
  };
  for (int s : start_nodes) walk(s, s);
  return routes;
}

bool Roadmap::RoutesCutAt(double t_cut, uint64_t* routes_cut, uint64_t* cyclic_cut) const {
  if (!periodic_task || !(t_cut > 0.0 && t_cut < 1.0)) return false;
  const int nn = static_cast<int>(nodes.size()), ne = static_cast<int>(edges.size());
  for (const RoadmapNode& n : nodes) {
    if (std::abs(n.t - t_cut) < 1e-9) return false;
  }
  std::vector<int> order(nn);  // by time: every edge goes forward in it
  for (int v = 0; v < nn; ++v) order[v] = v;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return nodes[a].t < nodes[b].t; });
  std::vector<std::vector<int>> out(nn);
  for (int e = 0; e < ne; ++e) out[edges[e].from].push_back(e);
  auto across = [&](int e) { return nodes[edges[e].from].t < t_cut && nodes[edges[e].to].t > t_cut; };
  *routes_cut = *cyclic_cut = 0;
  for (int first = 0; first < ne; ++first) {
    if (!across(first)) continue;
    // on to t = 1
    std::vector<uint64_t> count(nn, 0);
    count[edges[first].to] = 1;
    for (int v : order) {
      if (nodes[v].t < t_cut || !count[v]) continue;
      for (int e : out[v]) count[edges[e].to] += count[v];
    }
    // the end slice is the start slice: each end region continues as the start regions it overlaps
    std::vector<uint64_t> again(nn, 0);
    for (int en : end_nodes) {
      for (int sn : start_nodes) {
        if (count[en] && SameRegion(sn, en)) again[sn] += count[en];
      }
    }
    // and from t = 0 up to the cut
    for (int v : order) {
      if (nodes[v].t > t_cut) break;
      if (!again[v]) continue;
      for (int e : out[v]) {
        if (across(e)) {
          *routes_cut += again[v];
          if (e == first) *cyclic_cut += again[v];
        } else {
          again[edges[e].to] += again[v];
        }
      }
    }
  }
  return true;
}

std::string Roadmap::Dot(const std::string& name) const {
  std::ostringstream os;
  os << "digraph \"" << name << "\" {\n  rankdir=LR;\n  node [fontsize=10];\n";
  for (size_t i = 0; i < nodes.size(); ++i) {
    const RoadmapNode& n = nodes[i];
    const bool end = n.kind == NodeKind::kStart || n.kind == NodeKind::kEnd;
    const bool singular = n.kind == NodeKind::kSingularity;
    const char* shape = end ? "circle" : singular ? "box" : "ellipse";
    const char* fill = end ? "white" : singular ? "black" : "gray";
    os << "  n" << i << " [label=\"" << NodeKindName(n.kind) << "\\nt=" << n.t << "\", shape=" << shape
       << ", style=filled, fillcolor=" << fill << (singular ? ", fontcolor=white" : "") << "];\n";
  }
  for (size_t e = 0; e < edges.size(); ++e) os << "  n" << edges[e].from << " -> n" << edges[e].to << " [label=\"" << e << "\"];\n";
  os << "}\n";
  return os.str();
}

}  // namespace pcc
