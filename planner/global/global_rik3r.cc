#include "global/global_rik3r.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <tuple>

#include "global/parallel.h"
#include "global/rik_chart_3r.h"
#include "global/route_planner.h"
#include "model/errors.h"

namespace pcc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// x(t0 + s (t1 - t0)) for s in [0, 1]: a sub-task as a task of its own.
class SubTaskPath : public TaskPath {
 public:
  SubTaskPath(const TaskPath& full, double t0, double t1)
      : TaskPath(full.m_p(), full.kinematic_only()), full_(full), t0_(t0), len_(t1 - t0) {}
  VectorXd X(double s) const override { return full_.X(t0_ + s * len_); }
  VectorXd XDot(double s) const override { return len_ * full_.XDot(t0_ + s * len_); }
  std::string Kind() const override { return "sub-task of " + full_.Kind(); }

 private:
  const TaskPath& full_;
  double t0_, len_;
};

// h range of a sub-task's classes without full self-motion cycles.
int MaxH(const RikSubTask& s, const RikChart3R& chart) {
  if (s.kind != SubTaskKind::kCoregular) return 0;
  return chart.kind() == RikChartKind::kRings ? 1 : 2;
}

// Branch by which a sub-task class leaves (S, C), given the branch it is keyed by.
int ExitSigma(const RikChart3R& chart, int sigma, int h) {
  return chart.kind() == RikChartKind::kRings || h % 2 == 0 ? sigma : -sigma;
}

std::string SigmaName(int sigma) { return sigma > 0 ? "a" : "b"; }

std::vector<PathSample> Slice(const std::vector<PathSample>& s, double t0, double t1) {
  std::vector<PathSample> out;
  PathSample first = s.front();
  first.t = t0;
  first.q = InterpolatePath(s, t0);
  out.push_back(first);
  for (const PathSample& p : s)
    if (p.t > t0 && p.t < t1) out.push_back(p);
  PathSample last = s.back();
  last.t = t1;
  last.q = InterpolatePath(s, t1);
  out.push_back(last);
  return out;
}

std::string Label(const RikRoadmap& rm, int sigma0, const std::vector<int>& h) {
  std::string l = SigmaName(sigma0);
  for (size_t k = 0; k < rm.subtasks.size(); ++k) {
    if (rm.subtasks[k].kind != SubTaskKind::kCoregular) continue;
    l += h[k] > 0 ? "|+" + std::to_string(h[k]) : "|" + std::to_string(h[k]);
  }
  return l;
}

// Visits every sub-task class (k, sigma, h) and the branch it hands on.
template <class F>
void ForEachSubClass(const RikRoadmap& rm, const std::vector<RikChart3R>& charts, int k, int sigma, F&& f) {
  const RikSubTask& st = rm.subtasks[k];
  if (st.kind == SubTaskKind::kWhole && charts[k].kind() != RikChartKind::kRings && sigma < 0) return;  // one manifold
  for (int h = -MaxH(st, charts[k]); h <= MaxH(st, charts[k]); ++h) f(h, ExitSigma(charts[k], sigma, h));
}

// Samples of the straight chart line u0 -> u1 over [a, b] on manifold / branch sigma.
bool ChartLine(const Model& model, const RikChart3R& ch, int sigma, double a, double b, double u0, double u1,
               std::vector<PathSample>* out) {
  const int n = 24;
  std::vector<double> ts;
  std::vector<VectorXd> qs(n + 1);
  for (int i = 0; i <= n; ++i) {
    const double f = static_cast<double>(i) / n;
    ts.push_back(a + f * (b - a));
    if (!ch.Configuration(ts.back(), u0 + f * (u1 - u0), sigma, &qs[i])) return false;
  }
  *out = SamplesThrough(model, ts, qs);
  return true;
}

std::vector<RikChart3R> Charts(const Model& model, const TaskPath& task, const RikRoadmap& rm) {
  std::vector<RikChart3R> c;
  for (const RikSubTask& s : rm.subtasks) c.emplace_back(model, task, 0.5 * (s.t0 + s.t1));
  return c;
}

}  // namespace

uint64_t RikClassCount(const Model& model, const TaskPath& task, const RikRoadmap& rm) {
  const std::vector<RikChart3R> charts = Charts(model, task, rm);
  const int K = static_cast<int>(rm.subtasks.size());
  std::map<int, uint64_t> next = {{1, 1}, {-1, 1}};
  for (int k = K - 1; k >= 0; --k) {
    std::map<int, uint64_t> cur;
    for (int sigma : {1, -1}) {
      cur[sigma] = 0;
      ForEachSubClass(rm, charts, k, sigma, [&](int, int out) { cur[sigma] += next[out]; });
    }
    next = cur;
  }
  // the first sub-task is keyed by the branch it leaves (S) or enters (C, T, ST): both free
  return next[1] + next[-1];
}

bool RikPathClass(const Model& model, const TaskPath& task, const RikRoadmap& rm, int k,
                  const std::vector<PathSample>& samples, int* sigma, int* h) {
  const RikSubTask& st = rm.subtasks[k];
  const RikChart3R chart(model, task, 0.5 * (st.t0 + st.t1));
  std::vector<double> t;
  std::vector<VectorXd> q;
  for (const PathSample& p : samples) {
    t.push_back(p.t);
    q.push_back(p.q.head(3));
  }
  int ring = 1;
  const std::vector<double> u = chart.Unwrapped(t, q, &ring);
  if (st.kind == SubTaskKind::kWhole) {
    *sigma = chart.kind() == RikChartKind::kRings ? ring : 1;
    *h = 0;
    return true;
  }
  if (st.kind == SubTaskKind::kStart) {
    *sigma = chart.LobeSigma(chart.Lobe(u.back(), chart.PinchU(st.t1)), ring);
    *h = 0;
    return true;
  }
  const int j0 = chart.Lobe(u.front(), chart.PinchU(st.t0));
  *sigma = chart.LobeSigma(j0, ring);
  *h = st.kind == SubTaskKind::kCoregular ? chart.Lobe(u.back(), chart.PinchU(st.t1)) - j0 : 0;
  return std::abs(*h) <= MaxH(st, chart);
}

std::string RikClassLabel(const Model& model, const TaskPath& task, const RikRoadmap& rm,
                          const std::vector<PathSample>& samples) {
  const int K = static_cast<int>(rm.subtasks.size());
  int sigma0 = 0;
  std::vector<int> h(K, 0);
  for (int k = 0; k < K; ++k) {
    int s = 0;
    const std::vector<PathSample> part = Slice(samples, rm.subtasks[k].t0, rm.subtasks[k].t1);
    if (!RikPathClass(model, task, rm, k, part, &s, &h[k])) {
      return "(a full self-motion cycle in sub-task " + std::to_string(k + 1) + ")";
    }
    if (k == 0) sigma0 = s;
  }
  return Label(rm, sigma0, h);
}

namespace {

// One run of the algorithm: the roadmap, the sub-task classes and their optima, and the
// complete classes; one method per step of the header's list.
class RikPlanner {
 public:
  RikPlanner(const Model& model, const TaskSpec& spec, const RikGlobalOptions& opt,
             const std::function<void(const std::string&, int, int)>& progress)
      : model_(model), spec_(spec), task_(*spec.path), opt_(opt), progress_(progress), threads_(ThreadCount(opt.threads)) {
    for (int w = 0; w < threads_; ++w) solvers_.emplace_back(model, spec.criterion, spec.diagonal_weights);
  }

  RikGlobalResult Run() {
    auto t0 = std::chrono::steady_clock::now();
    CutSubTasks();
    DeformWindowSeeds(SubClassSeeds(), "sub-task paths");
    CompletionBounds();
    res_.subtask_wall_s = Since(&t0);
    res_.homotopy_classes = RikClassCount(model_, task_, rm());
    DeformCheapestSeeds();
    if (opt_.pair_bounds) {
      DeformWindowSeeds(PairSeeds(), "sub-task pairs");
      for (RikClassPath& c : res_.deformed) c.lower_bound = ClassBound(c.sigma0, c.h);
    }
    res_.pair_wall_s = Since(&t0);
    DeformPromisingClasses();
    res_.class_wall_s = Since(&t0);
    Certify();
    return std::move(res_);
  }

 private:
  // a seed over sub-tasks k0..k1 (one or two) for sub-task class or pair `target`
  struct Seed {
    int k0, k1;
    int target;
    std::vector<PathSample> samples;
  };

  static double Since(std::chrono::steady_clock::time_point* t0) {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - *t0).count();
    *t0 = now;
    return s;
  }

  const RikRoadmap& rm() const { return res_.roadmap; }
  int SubClass(int k, int sigma, int h) const { return index_.at({k, sigma, h}); }
  // the cost of a sub-task class in a lower bound; 0 (still a bound) while it has no optimum
  double SubCost(int cls) const { return res_.subclasses[cls].found ? res_.subclasses[cls].cost : 0.0; }

  // Step 1: the roadmap, a chart per sub-task, and the sub-tasks shortened at the coregular
  // values between them (a task that starts or ends on one keeps that end: there is no
  // neighbour to join).
  void CutSubTasks() {
    res_.roadmap = BuildRikRoadmap3R(model_, task_);
    K_ = static_cast<int>(rm().subtasks.size());
    charts_ = Charts(model_, task_, rm());
    for (int k = 0; k < K_; ++k) {
      const RikSubTask& s = rm().subtasks[k];
      const double m = std::min(opt_.end_margin, 0.1 * (s.t1 - s.t0));
      span_.emplace_back(k > 0 ? s.t0 + m : s.t0, k + 1 < K_ ? s.t1 - m : s.t1);
    }
  }

  // Step 2: the sub-task classes and their seeds (straight lines in the chart between lobe points).
  std::vector<Seed> SubClassSeeds() {
    std::vector<Seed> seeds;
    const double lambdas[3][2] = {{0.5, 0.5}, {0.2, 0.2}, {0.8, 0.8}};
    for (int k = 0; k < K_; ++k) {
      const RikSubTask& st = rm().subtasks[k];
      const RikChart3R& ch = charts_[k];
      const bool rings = ch.kind() == RikChartKind::kRings;
      for (int sigma : {1, -1})
        ForEachSubClass(rm(), charts_, k, sigma, [&](int h, int) {
          const int cls = static_cast<int>(res_.subclasses.size());
          index_[{k, sigma, h}] = cls;
          RikSubClass sc;
          sc.subtask = k;
          sc.sigma = sigma;
          sc.h = h;
          res_.subclasses.push_back(sc);
          const int lobe = rings ? 0 : (sigma > 0 ? 0 : 1);
          for (const auto& lam : lambdas) {
            // S: constant u in the exit lobe, T: in the entry lobe, ST: spread over the manifold
            double u0, u1;
            if (st.kind == SubTaskKind::kCoregular) {
              u0 = ch.LobePoint(lobe, lam[0], ch.PinchU(st.t0));
              u1 = ch.LobePoint(lobe + h, lam[1], ch.PinchU(st.t1));
            } else if (st.kind == SubTaskKind::kWhole) {
              u0 = u1 = rings ? 2.0 * M_PI * lam[0] - M_PI : 2.0 * M_PI * lam[0];
            } else {
              u0 = u1 = ch.LobePoint(lobe, lam[0], ch.PinchU(st.kind == SubTaskKind::kStart ? st.t1 : st.t0));
            }
            std::vector<PathSample> line;
            if (ChartLine(model_, ch, sigma, span_[k].first, span_[k].second, u0, u1, &line)) {
              seeds.push_back({k, k, cls, line});
            }
            ++res_.subclasses[cls].seeds;
          }
        });
    }
    return seeds;
  }

  // Steps 3 and 4: every seed deformed with free boundary conditions over its shortened
  // sub-task (or pair of them); each result is filed under the class (or pair) it lies in, the
  // cheapest of a class being its optimum.
  void DeformWindowSeeds(const std::vector<Seed>& seeds, const char* what) {
    std::mutex mu;
    std::atomic<int> done{0};
    ParallelFor(static_cast<int>(seeds.size()), threads_, [&](int i, int w) {
      const Seed& sd = seeds[i];
      const double a = span_[sd.k0].first, len = span_[sd.k1].second - span_[sd.k0].first;
      const SubTaskPath sub(task_, a, span_[sd.k1].second);
      std::vector<PathSample> s_seed = sd.samples;
      for (PathSample& p : s_seed) {
        p.t = (p.t - a) / len;
        p.qd *= len;
      }
      DeformOptions d = opt_.sub_deform;
      d.boundary = Boundary::kFree;
      const DeformResult dr = DeformPath(model_, solvers_[w], sub, s_seed, d);
      if (dr.ok) {
        PathResult path = dr.path;
        for (PathSample& p : path.samples) {
          p.t = a + p.t * len;
          p.qd /= len;
        }
        path.cost = dr.path.cost / len;  // G over t = G over s / (t1 - t0)
        std::lock_guard<std::mutex> lock(mu);
        if (sd.k0 == sd.k1) {
          FileSubTaskPath(sd, std::move(path));
        } else {
          FilePairPath(sd, path.cost, path.samples);
        }
      }
      if (progress_) progress_(what, ++done, static_cast<int>(seeds.size()));
    });
  }

  void FileSubTaskPath(const Seed& sd, PathResult path) {
    int sigma = 0, h = 0;
    if (!RikPathClass(model_, task_, rm(), sd.k0, path.samples, &sigma, &h)) return;
    RikSubClass& found = res_.subclasses[SubClass(sd.k0, sigma, h)];
    if (found.sigma == res_.subclasses[sd.target].sigma && found.h == res_.subclasses[sd.target].h) ++found.converged;
    if (!found.found || path.cost < found.cost) {
      found.found = true;
      found.cost = path.cost;
      found.path = std::move(path);
    }
  }

  void FilePairPath(const Seed& sd, double cost, const std::vector<PathSample>& samples) {
    const double tc = rm().subtasks[sd.k0].t1;  // the coregular value between them
    int cls[2];
    for (int side = 0; side < 2; ++side) {
      const int k = sd.k0 + side;
      int sigma = 0, h = 0;
      const std::vector<PathSample> part =
          side == 0 ? Slice(samples, span_[k].first, tc) : Slice(samples, tc, span_[k].second);
      if (!RikPathClass(model_, task_, rm(), k, part, &sigma, &h)) return;
      cls[side] = SubClass(k, sigma, h);
    }
    const auto it = pair_index_.find({cls[0], cls[1]});
    if (it == pair_index_.end()) return;  // the branches do not agree at the crossing
    RikPairClass& found = res_.pairs[it->second];
    if (!found.found || cost < found.cost) {
      found.found = true;
      found.cost = cost;
    }
  }

  // Step 4, pairs: every compatible pair of adjacent sub-task classes; those that some class
  // below the upper bound passes (by the sub-task optima alone) are seeded by the optimum of one
  // continued by a chart line through the other (both ways round where both have one).
  std::vector<Seed> PairSeeds() {
    for (int k = 0; k + 1 < K_; ++k)
      for (int a : ClassesAt(k))
        for (int b : ClassesAt(k + 1)) {
          if (ExitOf(a) != res_.subclasses[b].sigma) continue;
          pair_index_[{a, b}] = static_cast<int>(res_.pairs.size());
          RikPairClass pc;
          pc.first = a;
          pc.second = b;
          res_.pairs.push_back(pc);
        }
    std::vector<char> used(res_.pairs.size(), !std::isfinite(ub_.load()));
    if (std::isfinite(ub_.load())) Enumerate(ub_.load(), 0, nullptr, &used);
    std::vector<Seed> seeds;
    for (size_t p = 0; p < res_.pairs.size(); ++p) {
      if (!used[p]) continue;
      RikPairClass& pc = res_.pairs[p];
      const int a = pc.first, b = pc.second, k = res_.subclasses[a].subtask;
      const RikSubClass &sa = res_.subclasses[a], &sb = res_.subclasses[b];
      for (int kept = 0; kept < 2; ++kept) {
        const RikSubClass& keep = kept == 0 ? sa : sb;
        if (!keep.found) continue;
        std::vector<PathSample> line;
        const bool ok = kept == 0 ? LinePiece(k + 1, sb.sigma, sb.h, ExitOf(b), &sa.path.samples.back(), nullptr, &line)
                                  : LinePiece(k, sa.sigma, sa.h, sb.sigma, nullptr, &sb.path.samples.front(), &line);
        std::vector<double> ts;
        std::vector<VectorXd> qs;
        if (!ok || !Append(k, sa.sigma, kept == 0 ? sa.path.samples : line, &ts, &qs) ||
            !Append(k + 1, sb.sigma, kept == 0 ? line : sb.path.samples, &ts, &qs)) {
          continue;
        }
        seeds.push_back({k, k + 1, static_cast<int>(p), SamplesThrough(model_, ts, qs)});
        ++pc.seeds;
      }
    }
    return seeds;
  }

  // What joining a at k and b at k + 1 costs beyond their own optima (>= 0; 0 without a pair optimum).
  double Join(int a, int b) const {
    if (!opt_.pair_bounds) return 0.0;
    const auto it = pair_index_.find({a, b});
    if (it == pair_index_.end() || !res_.pairs[it->second].found) return 0.0;
    return std::max(0.0, (1.0 - opt_.pair_slack) * res_.pairs[it->second].cost - SubCost(a) - SubCost(b));
  }

  // The bound over a chain of crossings: the largest sum of joins over crossings no two of which
  // are adjacent, kept as (with the last crossing, without it) while the chain grows.
  struct JoinChain {
    double with = -kInf, without = 0.0;
    JoinChain Then(double join) const { return {without + join, std::max(with, without)}; }
    double Best() const { return std::max(with, without); }
  };

  // The lower bound of a complete class (step 4).
  double ClassBound(int sigma0, const std::vector<int>& h) const {
    double sum = 0.0;
    JoinChain chain;
    int sigma = sigma0, prev = -1;
    for (int k = 0; k < K_; ++k) {
      const int cls = SubClass(k, sigma, h[k]);
      sum += SubCost(cls);
      if (prev >= 0) chain = chain.Then(Join(prev, cls));
      prev = cls;
      sigma = ExitOf(cls);
    }
    return sum + chain.Best();
  }

  // Step 4, bounds: rest_[k][sigma] is the least lower bound of a completion from sub-task k
  // entered on branch sigma.
  void CompletionBounds() {
    rest_.assign(K_ + 1, {});
    rest_[K_] = {{1, 0.0}, {-1, 0.0}};
    for (int k = K_ - 1; k >= 0; --k)
      for (int sigma : {1, -1}) {
        rest_[k][sigma] = kInf;
        ForEachSubClass(rm(), charts_, k, sigma, [&](int h, int out) {
          rest_[k][sigma] = std::min(rest_[k][sigma], SubCost(SubClass(k, sigma, h)) + rest_[k + 1][out]);
        });
      }
  }

  // Complete classes with lower bound <= bound (depth first, pruned by the completion bound):
  // their number, and in *out the `limit` ones of least lower bound, sorted.
  uint64_t Enumerate(double bound, size_t limit, std::vector<RikClassPath>* out,
                     std::vector<char>* used_pairs = nullptr) const {
    uint64_t n = 0;
    std::vector<int> h(K_, 0), seq(K_, -1);
    auto worse = [](const RikClassPath& x, const RikClassPath& y) { return x.lower_bound < y.lower_bound; };
    std::vector<RikClassPath> heap;  // max-heap on the lower bound
    // lb: sub-task optima so far; the joins ahead are >= 0, so lb + rest + chain bounds every completion
    std::function<void(int, int, double, int, int, JoinChain)> dfs = [&](int k, int sigma, double lb, int sigma0,
                                                                        int prev, JoinChain chain) {
      if (!BoundAdmits(lb + rest_[k].at(sigma) + chain.Best(), bound, opt_.bound_tol)) return;
      if (k == K_) {
        lb += chain.Best();
        ++n;
        for (int j = 0; used_pairs && j + 1 < K_; ++j) (*used_pairs)[pair_index_.at({seq[j], seq[j + 1]})] = 1;
        if (limit > 0 && (heap.size() < limit || lb < heap.front().lower_bound)) {
          RikClassPath c;
          c.h = h;
          c.sigma0 = sigma0;
          c.lower_bound = lb;
          heap.push_back(std::move(c));
          std::push_heap(heap.begin(), heap.end(), worse);
          if (heap.size() > limit) {
            std::pop_heap(heap.begin(), heap.end(), worse);
            heap.pop_back();
          }
        }
        return;
      }
      ForEachSubClass(rm(), charts_, k, sigma, [&](int hk, int out) {
        h[k] = hk;
        const int cls = SubClass(k, sigma, hk);
        seq[k] = cls;
        dfs(k + 1, out, lb + SubCost(cls), k == 0 ? sigma : sigma0, cls, prev >= 0 ? chain.Then(Join(prev, cls)) : chain);
      });
      h[k] = 0;
    };
    for (int sigma : {1, -1}) dfs(0, sigma, 0.0, sigma, -1, JoinChain());
    if (out) {
      std::sort_heap(heap.begin(), heap.end(), worse);
      *out = std::move(heap);
    }
    return n;
  }

  // Step 4, seeds: the complete seed of a class keeps the sub-task optima of every other
  // sub-task (those of one parity); the sub-tasks between them get straight chart lines whose
  // ends continue the neighbouring optima through the lobe they share (same beta relative to
  // the pinch), so the seed is continuous across every coregular value.

  // beta of q at t relative to the pinch, in (0, 2 pi) on a lobe
  double RelBeta(double t, const VectorXd& q, double beta_pinch) const {
    const VectorXd x = task_.X(t);
    const double d = std::remainder(q(0) + q(1) + q(2) - std::atan2(x(1), x(0)) - beta_pinch, 2.0 * M_PI);
    return d < 0.0 ? d + 2.0 * M_PI : d;
  }

  // u moved by whole lobes into `lobe`; false if that needs the other branch
  static bool Lift(const RikChart3R& ch, double u, double pinch, int lobe, double* out) {
    const int shift = lobe - ch.Lobe(u, pinch);
    if (ch.kind() != RikChartKind::kRings && shift % 2 != 0) return false;
    *out = u + ch.LobeWidth() * shift;
    return true;
  }

  // A chart line over the shortened sub-task k of class (sigma, h) (sigma: the key branch; the
  // branches it enters / leaves by are sig_in / sig_out) whose ends continue the neighbouring
  // pieces' ends `prev` / `next` (nullptr: the middle of the lobe).
  bool LinePiece(int k, int sig_in, int h, int sig_out, const PathSample* prev, const PathSample* next,
                 std::vector<PathSample>* out) const {
    const RikSubTask& st = rm().subtasks[k];
    const RikChart3R& ch = charts_[k];
    const double a = span_[k].first, b = span_[k].second;
    const int j0 = ch.kind() == RikChartKind::kRings ? 0 : (sig_in > 0 ? 0 : 1);
    const int j1 = j0 + h;
    double u0 = ch.LobePoint(j0, 0.5, ch.PinchU(st.t0)), u1 = ch.LobePoint(j1, 0.5, ch.PinchU(st.t1));
    VectorXd q;
    double u;
    int s_unused;
    if (prev) {
      const double bp = ch.PinchBeta(st.t0);
      if (!ch.AtBeta(a, bp + RelBeta(prev->t, prev->q, bp), sig_in, true, &q)) return false;
      ch.Coordinate(a, q, &u, &s_unused);
      if (!Lift(ch, u, ch.PinchU(st.t0), j0, &u0)) return false;
    }
    if (next) {
      const double bp = ch.PinchBeta(st.t1);
      if (!ch.AtBeta(b, bp + RelBeta(next->t, next->q, bp), sig_out, true, &q)) return false;
      ch.Coordinate(b, q, &u, &s_unused);
      const int exit_lobe =
          st.kind == SubTaskKind::kStart ? (ch.kind() == RikChartKind::kRings ? 0 : (sig_out > 0 ? 0 : 1)) : j1;
      if (!Lift(ch, u, ch.PinchU(st.t1), exit_lobe, &u1)) return false;
    }
    if (st.kind == SubTaskKind::kStart) u0 = u1;  // free start: hold the orientation of the exit
    if (st.kind == SubTaskKind::kEnd) u1 = u0;
    if (st.kind == SubTaskKind::kWhole) u1 = u0 = ch.LobePoint(0, 0.5, 0.0);
    return ChartLine(model_, ch, sig_in, a, b, u0, u1, out);
  }

  // Appends `piece` of sub-task k (entered by branch sigma) to (ts, qs), across the coregular
  // value before it with beta relative to the pinch interpolated along the lobe.
  bool Append(int k, int sigma, const std::vector<PathSample>& piece, std::vector<double>* ts,
              std::vector<VectorXd>* qs) const {
    if (!ts->empty() && piece.front().t > ts->back() + 1e-12) {
      const RikChart3R& ch = charts_[k];
      const double bp = ch.PinchBeta(rm().subtasks[k].t0);
      const double t0 = ts->back(), t1 = piece.front().t;
      const double d0 = RelBeta(t0, qs->back(), bp), d1 = RelBeta(t1, piece.front().q, bp);
      const int nb = 6;
      for (int i = 1; i < nb; ++i) {
        const double f = static_cast<double>(i) / nb, t = t0 + f * (t1 - t0);
        VectorXd q;
        if (!ch.AtBeta(t, bp + d0 + f * (d1 - d0), sigma, true, &q)) return false;
        ts->push_back(t);
        qs->push_back(q);
      }
    }
    for (const PathSample& p : piece) {
      if (!ts->empty() && p.t <= ts->back() + 1e-12) continue;
      ts->push_back(p.t);
      qs->push_back(p.q.head(3));
    }
    return true;
  }

  // the branch entering each sub-task of a class, and (last) the one it leaves by
  std::vector<int> Branches(const RikClassPath& c) const {
    std::vector<int> sig(K_ + 1);
    sig[0] = c.sigma0;
    for (int k = 0; k < K_; ++k) sig[k + 1] = ExitSigma(charts_[k], sig[k], c.h[k]);
    return sig;
  }

  bool ClassSeed(const RikClassPath& c, int parity, std::vector<PathSample>* seed) const {
    const std::vector<int> sig = Branches(c);
    std::vector<std::vector<PathSample>> piece(K_);
    for (int k = parity; k < K_; k += 2) {
      const RikSubClass& sc = res_.subclasses[SubClass(k, sig[k], c.h[k])];
      if (sc.found) piece[k] = sc.path.samples;
    }
    for (int k = 0; k < K_; ++k) {
      if (!piece[k].empty()) continue;
      const PathSample* prev = k > 0 && !piece[k - 1].empty() ? &piece[k - 1].back() : nullptr;
      const PathSample* next = k + 1 < K_ && !piece[k + 1].empty() ? &piece[k + 1].front() : nullptr;
      if (!LinePiece(k, sig[k], c.h[k], sig[k + 1], prev, next, &piece[k])) return false;
    }
    std::vector<double> ts;
    std::vector<VectorXd> qs;
    for (int k = 0; k < K_; ++k)
      if (!Append(k, sig[k], piece[k], &ts, &qs)) return false;
    if (ts.front() != 0.0 || ts.back() != 1.0) return false;
    *seed = SamplesThrough(model_, ts, qs);
    return true;
  }

  // of the two joined seeds (optima of the even or of the odd sub-tasks kept), the cheaper
  bool BestSeed(RikClassPath* c, std::vector<PathSample>* seed) const {
    std::vector<PathSample> other;
    const bool ok0 = ClassSeed(*c, 0, seed), ok1 = K_ > 1 && ClassSeed(*c, 1, &other);
    if (!ok0 && !ok1) return false;
    if (!ok0 || (ok1 && ActuatorCost(model_, other) < ActuatorCost(model_, *seed))) seed->swap(other);
    c->seed_cost = ActuatorCost(model_, *seed);
    return true;
  }

  // Seed cost of the chart line of class line_cls over sub-task k between the kept optima's
  // ends prev and next (either may be absent), the bridges into and out of it included.
  bool LineCost(int k, int line_cls, const PathSample* prev, const PathSample* next, int sig_out, double* c) const {
    const RikSubClass& lc = res_.subclasses[line_cls];
    std::vector<PathSample> piece;
    if (!LinePiece(k, lc.sigma, lc.h, sig_out, prev, next, &piece)) return false;
    std::vector<double> ts;
    std::vector<VectorXd> qs;
    if (prev) ts.push_back(prev->t), qs.push_back(prev->q.head(3));
    if (!Append(k, lc.sigma, piece, &ts, &qs)) return false;
    if (next) {
      const std::vector<PathSample> tail = {*next};
      if (!Append(k + 1, sig_out, tail, &ts, &qs)) return false;
    }
    *c = ActuatorCost(model_, SamplesThrough(model_, ts, qs));
    return true;
  }

  int ExitOf(int cls) const {
    const RikSubClass& sc = res_.subclasses[cls];
    return ExitSigma(charts_[sc.subtask], sc.sigma, sc.h);
  }

  std::vector<int> ClassesAt(int k) const {
    std::vector<int> v;
    for (int sigma : {1, -1}) ForEachSubClass(rm(), charts_, k, sigma, [&](int h, int) { v.push_back(SubClass(k, sigma, h)); });
    return v;
  }

  // Seed costs over the kept optima of parity p (dynamic programming): dp[k][cls] is the least
  // seed cost up to and including optimum piece k of sub-class cls, from[k][cls] the (class at
  // k - 2, line class at k - 1) it came by; the chart lines between two optima are costed with
  // the bridges into and out of them.
  void SeedCostsUpTo(int parity, std::vector<std::map<int, double>>* dp,
                     std::vector<std::map<int, std::pair<int, int>>>* from) const {
    dp->assign(K_, {});
    from->assign(K_, {});
    for (int k = parity; k < K_; k += 2) {
      for (int cls : ClassesAt(k)) {
        const RikSubClass& sc = res_.subclasses[cls];
        if (!sc.found) continue;
        const double own = ActuatorCost(model_, sc.path.samples);
        if (k == 0) {
          (*dp)[k][cls] = own;
          continue;
        }
        double bestc = kInf;
        std::pair<int, int> arg{-1, -1};
        for (int lcls : ClassesAt(k - 1)) {
          if (ExitOf(lcls) != sc.sigma) continue;
          const RikSubClass& lc = res_.subclasses[lcls];
          if (k - 1 == 0) {
            double c;
            if (LineCost(0, lcls, nullptr, &sc.path.samples.front(), sc.sigma, &c) && c + own < bestc) bestc = c + own, arg = {-1, lcls};
            continue;
          }
          for (const auto& [pcls, pc] : (*dp)[k - 2]) {
            if (ExitOf(pcls) != lc.sigma) continue;
            double c;
            if (LineCost(k - 1, lcls, &res_.subclasses[pcls].path.samples.back(), &sc.path.samples.front(), sc.sigma, &c) &&
                pc + c + own < bestc) {
              bestc = pc + c + own;
              arg = {pcls, lcls};
            }
          }
        }
        if (std::isfinite(bestc)) {
          (*dp)[k][cls] = bestc;
          (*from)[k][cls] = arg;
        }
      }
    }
  }

  // The end of the cheapest seed: the last optimum piece (index `last`), or a line after it
  // (tail_cls >= 0). False if none.
  bool CheapestEnd(int last, const std::map<int, double>& dp_last, int* end_cls, int* tail_cls) const {
    double bestc = kInf;
    *end_cls = *tail_cls = -1;
    for (const auto& [cls, c] : dp_last) {
      if (last == K_ - 1) {
        if (c < bestc) bestc = c, *end_cls = cls, *tail_cls = -1;
        continue;
      }
      for (int lcls : ClassesAt(K_ - 1)) {
        if (res_.subclasses[lcls].sigma != ExitOf(cls)) continue;
        double lc;
        if (LineCost(K_ - 1, lcls, &res_.subclasses[cls].path.samples.back(), nullptr, ExitOf(lcls), &lc) && c + lc < bestc) {
          bestc = c + lc;
          *end_cls = cls;
          *tail_cls = lcls;
        }
      }
    }
    return *end_cls >= 0;
  }

  // The class whose step-4 seed of parity p is cheapest (the thesis starts step 5 from the
  // cheapest joined path), backtracked from its end.
  bool CheapestSeedClass(int parity, RikClassPath* best) const {
    std::vector<std::map<int, double>> dp;
    std::vector<std::map<int, std::pair<int, int>>> from;
    SeedCostsUpTo(parity, &dp, &from);
    const int last = (K_ - 1 - parity) % 2 == 0 ? K_ - 1 : K_ - 2;
    int end_cls, tail_cls;
    if (last < 0 || !CheapestEnd(last, dp[last], &end_cls, &tail_cls)) return false;
    std::vector<int> chosen(K_, -1);
    if (tail_cls >= 0) chosen[K_ - 1] = tail_cls;
    for (int k = last, cls = end_cls; k >= 0 && cls >= 0; k -= 2) {
      chosen[k] = cls;
      if (k == 0) break;
      const auto [pcls, lcls] = from[k].at(cls);
      chosen[k - 1] = lcls;
      cls = pcls;
    }
    best->h.assign(K_, 0);
    for (int k = 0; k < K_; ++k) {
      if (chosen[k] < 0) return false;
      best->h[k] = res_.subclasses[chosen[k]].h;
    }
    best->sigma0 = res_.subclasses[chosen[0]].sigma;
    best->lower_bound = ClassBound(best->sigma0, best->h);
    return true;
  }

  // Step 5: one complete class deformed from its best joined seed with the task's boundary
  // condition, and checked for the class it ends in; stopped once its lower bound exceeds the
  // best cost found meanwhile (culling on).
  void DeformClass(RikClassPath* c, const VelocitySolver& solver) const {
    c->label = Label(rm(), c->sigma0, c->h);
    std::vector<PathSample> seed;
    if (!BestSeed(c, &seed)) {
      c->reason = "no seed: a lobe could not be joined";
      return;
    }
    DeformOptions d = opt_.deform;
    d.boundary = spec_.boundary;
    if (opt_.cull) d.stop = [this, c]() { return !Promising(*c); };
    const auto t0 = std::chrono::steady_clock::now();
    const DeformResult dr = DeformPath(model_, solver, task_, seed, d);
    c->wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    c->nodes = static_cast<int>(dr.t.size());
    c->rounds = dr.rounds;
    c->evaluations = dr.evaluations;
    c->ok = dr.ok;
    c->stopped = dr.stopped;
    c->reason = dr.reason;
    if (!dr.ok) return;
    c->cost = dr.path.cost;
    c->path = dr.path;
    c->found_label = RikClassLabel(model_, task_, rm(), dr.path.samples);
  }

  static bool Same(const RikClassPath& x, const RikClassPath& y) { return x.h == y.h && x.sigma0 == y.sigma0; }
  bool Promising(const RikClassPath& c) const {
    return BoundAdmits(c.lower_bound, ub_.load(std::memory_order_relaxed), opt_.bound_tol);
  }

  // Deforms `batch` on all cores in its order, each class culled if its bound exceeds the best
  // cost when it comes up (or while it is deformed); the best cost is shared as soon as a
  // deformation ends. `limit` > 0: at most that many deformations in all.
  void DeformBatch(std::vector<RikClassPath>& batch, int limit) {
    std::mutex mu;
    std::atomic<int> started{static_cast<int>(res_.deformed.size())};
    std::atomic<int> done{0};
    const int total = static_cast<int>(batch.size());
    ParallelFor(total, threads_, [&](int i, int w) {
      RikClassPath& c = batch[i];
      const bool deform = (!opt_.cull || Promising(c)) && (limit <= 0 || started++ < limit);
      if (deform) DeformClass(&c, solvers_[w]);
      if (progress_) progress_("complete paths", ++done, total);
      if (!deform) return;
      std::lock_guard<std::mutex> lock(mu);
      if (c.stopped) {
        ++res_.classes_stopped;
        return;
      }
      if (c.ok && c.cost < ub_.load()) ub_.store(c.cost);
      res_.deformed.push_back(std::move(c));
    });
  }

  // Step 5, first: the cheapest joined seeds (one per parity of the kept optima) give the first
  // upper bound.
  void DeformCheapestSeeds() {
    std::vector<RikClassPath> first;
    for (int parity : {0, 1}) {
      RikClassPath c;
      if ((parity == 0 || K_ > 1) && CheapestSeedClass(parity, &c) &&
          std::none_of(first.begin(), first.end(), [&](const RikClassPath& f) { return Same(f, c); })) {
        first.push_back(std::move(c));
      }
    }
    DeformBatch(first, opt_.max_deformed);
  }

  // Step 5, then: the classes that can still beat the upper bound (all of them without culling),
  // in the order of their lower bounds.
  void DeformPromisingClasses() {
    std::vector<RikClassPath> queue;
    const double bound = opt_.cull ? ub_.load() : kInf;
    const uint64_t n = Enumerate(bound, static_cast<size_t>(opt_.max_candidates), &queue);
    res_.bound_candidates = std::isfinite(bound) ? n : 0;
    queue.erase(std::remove_if(queue.begin(), queue.end(),
                               [&](const RikClassPath& c) {
                                 return std::any_of(res_.deformed.begin(), res_.deformed.end(),
                                                    [&](const RikClassPath& d) { return Same(d, c); });
                               }),
                queue.end());
    DeformBatch(queue, opt_.max_deformed);
    std::stable_sort(res_.deformed.begin(), res_.deformed.end(),
                     [](const RikClassPath& x, const RikClassPath& y) { return x.lower_bound < y.lower_bound; });
  }

  // The best class, and whether every class that could beat it was deformed to a local optimum.
  void Certify() {
    for (size_t i = 0; i < res_.deformed.size(); ++i) {
      const RikClassPath& c = res_.deformed[i];
      (c.ok ? res_.classes_deformed : res_.classes_failed) += 1;
      if (c.ok && (res_.best < 0 || c.cost < res_.deformed[res_.best].cost)) res_.best = static_cast<int>(i);
    }
    if (res_.best < 0) {
      res_.best_bound_gap = kInf;
      return;
    }
    const double best = res_.deformed[res_.best].cost;
    std::vector<RikClassPath> promising;
    res_.promising_classes = Enumerate(best, static_cast<size_t>(opt_.max_candidates), &promising);
    std::set<std::pair<int, std::vector<int>>> deformed;
    for (const RikClassPath& c : res_.deformed) {
      if (c.ok) deformed.insert({c.sigma0, c.h});
    }
    double least = kInf;  // bound of the first promising class not deformed (they are sorted)
    for (const RikClassPath& c : promising) {
      if (deformed.count({c.sigma0, c.h})) continue;
      ++res_.classes_unresolved;
      least = std::min(least, c.lower_bound);
    }
    res_.classes_unresolved += res_.promising_classes - promising.size();  // beyond max_candidates
    if (res_.promising_classes > promising.size()) least = std::min(least, promising.empty() ? 0.0 : promising.back().lower_bound);
    // a path deformed in its own class below that class's bound shows a sub-task (or pair)
    // optimum that is not its class's best: the bounds, and so the culling, are then not proven
    for (const RikClassPath& c : res_.deformed) {
      if (c.ok && c.found_label == c.label && !BoundAdmits(c.lower_bound, c.cost, opt_.bound_tol)) ++res_.bound_violations;
    }
    res_.certified = res_.classes_unresolved == 0 && res_.bound_violations == 0;
    res_.best_bound_gap = res_.certified ? 0.0 : res_.bound_violations > 0 ? best : std::max(0.0, best - least);
    // a class whose deformation failed counts as culled if its bound is above the best cost,
    // and as unresolved otherwise
    res_.classes_culled_by_bound = res_.homotopy_classes - res_.classes_deformed - res_.classes_unresolved;
  }

  const Model& model_;
  const TaskSpec& spec_;
  const TaskPath& task_;
  const RikGlobalOptions& opt_;
  const std::function<void(const std::string&, int, int)>& progress_;
  const int threads_;
  std::vector<VelocitySolver> solvers_;  // one per worker
  RikGlobalResult res_;
  int K_ = 0;
  std::vector<RikChart3R> charts_;
  std::vector<std::pair<double, double>> span_;
  std::map<std::tuple<int, int, int>, int> index_;  // (sub-task, sigma, h) -> subclasses
  std::map<std::pair<int, int>, int> pair_index_;  // (sub-class at k, sub-class at k + 1) -> pairs
  std::vector<std::map<int, double>> rest_;
  std::atomic<double> ub_{kInf};  // best cost found
};

}  // namespace

RikGlobalResult PlanGlobalRik3R(const Model& model, const TaskSpec& spec, const RikGlobalOptions& opt,
                                const std::function<void(const std::string&, int, int)>& progress) {
  return RikPlanner(model, spec, opt, progress).Run();
}

}  // namespace pcc
