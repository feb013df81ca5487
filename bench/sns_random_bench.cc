// SNS alone on random problems: J with N(0,1) entries, x_dot N(0,1), bounds set so that 0 to 2
// coordinates saturate (0 to 4 for the 3 x 7 set) and the whole task stays admissible, 2,000
// problems per size from a fixed seed, the sizes interleaved and each problem timed on its own
// with its data in cache;
// beside them 9 x 10 problems whose task has to be scaled.
//   pcc-bench-sns-random [--problems N] [--repeat R] [--json] [--calls N --set NAME]
// W = I for every size; W = J_phi^T J_phi (2.33) at a random configuration of the thesis arms
// for the 5 x 6 and 9 x 10 sizes: the 3R arm in its vertical plane (sec. 2.5, W full), the 5R
// arm in its horizontal one (sec. 2.6, W diagonal), and beside them the 5R arm turned vertical. With --calls N --set NAME it only solves that
// set N times (the workload for callgrind's instructions per call: --toggle-collect=*RunCalls*).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#ifdef __linux__
#include <sched.h>
#endif

extern "C" {
#include "pcc_actuator.h"
#include "pcc_sns.h"
}

namespace {

struct Problem {
  pcc_mat_t J, W;
  double xd[PCC_MAX_X], lo[PCC_MAX_Q], hi[PCC_MAX_Q];
};

struct Set {
  std::string name;
  int m, n, max_saturated;
  bool actuator_weight;
  int target;  // problems
  std::vector<Problem> problems;
  std::vector<double> us;
  Set(std::string name_, int m_, int n_, int max_saturated_, bool actuator_weight_, int target_)
      : name(std::move(name_)), m(m_), n(n_), max_saturated(max_saturated_), actuator_weight(actuator_weight_),
        target(target_) {}
  int saturated = 0, scaled = 0, svd = 0, fallback = 0;  // over the first pass
};

pcc_arm_t ThesisArm(int joints, bool vertical) {
  pcc_arm_t a{};
  const double l3[3] = {0.46, 0.43, 0.11}, l5[5] = {0.4, 0.3, 0.15, 0.1, 0.05};
  a.n_joints = joints;
  for (int i = 0; i < joints; ++i) {
    a.link_length[i] = joints == 3 ? l3[i] : l5[i];
    a.link_weight[i] = a.link_length[i];  // weight proportional to length, as in sec. 2.5
    a.com_fraction[i] = 0.5;
    a.qp_min[i] = -INFINITY;
    a.qp_max[i] = INFINITY;
    a.vsa[i].kind = PCC_VSA_EXPONENTIAL;
    a.vsa[i].phi_max = M_PI / 2;
    a.vsa[i].qc_min = 0.001;
    a.vsa[i].qc_max = 10.0;
  }
  a.gravity_on = vertical ? 1 : 0;  // vertical: W is full; horizontal: diagonal
  a.gravity_dir_W[1] = -1.0;
  if (pcc_arm_init(&a, nullptr) != PCC_OK) std::abort();
  return a;
}

// The unbounded solution, then k of its coordinates capped at 80 % of their value (on their own
// side) and the others given room, k = 0..max_saturated; while the whole task is then not
// admissible one cap fewer (those problems go to `scaled` if it is given).
void MakeProblem(std::mt19937& rng, Set* s, const pcc_arm_t* arm, Set* scaled) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Problem p;
  p.J.rows = s->m;
  p.J.cols = s->n;
  for (int i = 0; i < s->m; ++i)
    for (int j = 0; j < s->n; ++j) p.J.a[i][j] = g(rng);
  p.W.rows = p.W.cols = s->n;
  if (arm != nullptr) {
    double q[PCC_MAX_Q];
    for (int i = 0; i < arm->n_joints; ++i) {
      q[i] = M_PI * (2 * u(rng) - 1);
      q[arm->n_joints + i] = 0.05 + 4.0 * u(rng);
    }
    if (pcc_actuator_weight(arm, q, &p.W) != PCC_OK) std::abort();
  } else {
    for (int i = 0; i < s->n; ++i)
      for (int j = 0; j < s->n; ++j) p.W.a[i][j] = i == j ? 1.0 : 0.0;
  }
  for (int i = 0; i < s->m; ++i) p.xd[i] = g(rng);
  double qd0[PCC_MAX_Q], inf_lo[PCC_MAX_Q], inf_hi[PCC_MAX_Q];
  for (int i = 0; i < s->n; ++i) {
    inf_lo[i] = -INFINITY;
    inf_hi[i] = INFINITY;
  }
  static pcc_sns_ws_t ws;
  pcc_sns_result_t r;
  const pcc_sns_problem_t free_p{&p.J, &p.W, p.xd, nullptr, inf_lo, inf_hi, 0.0, nullptr, 0, nullptr, 0};
  if (pcc_sns_solve(&free_p, qd0, &r, &ws) != PCC_OK) std::abort();
  std::vector<int> idx(s->n);
  for (int i = 0; i < s->n; ++i) idx[i] = i;
  std::shuffle(idx.begin(), idx.end(), rng);
  for (int k = static_cast<int>(u(rng) * (s->max_saturated + 1)) % (s->max_saturated + 1); k >= 0; --k) {
    for (int i = 0; i < s->n; ++i) {
      const double a = std::fabs(qd0[i]);
      p.lo[i] = -(1.5 * a + 1.0);
      p.hi[i] = 1.5 * a + 1.0;
    }
    for (int c = 0; c < k; ++c) {
      const int i = idx[c];
      if (qd0[i] > 0) p.hi[i] = 0.8 * qd0[i];
      else p.lo[i] = 0.8 * qd0[i];
    }
    const pcc_sns_problem_t sp{&p.J, &p.W, p.xd, nullptr, p.lo, p.hi, 0.0, nullptr, 1, nullptr, 0};
    double qd[PCC_MAX_Q];
    if (pcc_sns_solve(&sp, qd, &r, &ws) != PCC_OK) std::abort();
    if (r.status != PCC_SNS_SCALED) break;
    if (scaled != nullptr && static_cast<int>(scaled->problems.size()) < s->target) scaled->problems.push_back(p);
  }
  s->problems.push_back(p);
}

struct Ws {
  pcc_sns_ws_t ws;
  double qd[PCC_MAX_Q];
};

inline int SolveOne(const Problem& p, Ws* w, pcc_sns_result_t* r) {
  const pcc_sns_problem_t sp{&p.J, &p.W, p.xd, nullptr, p.lo, p.hi, 0.0, nullptr, 1, nullptr, 0};
  return pcc_sns_solve(&sp, w->qd, r, &w->ws);
}

// The callgrind workload, a function of its own so that --toggle-collect can count only it.
__attribute__((noinline)) int RunCalls(const Set& s, long calls, Ws* w) {
  pcc_sns_result_t r;
  for (long c = 0; c < calls; ++c) {
    if (SolveOne(s.problems[c % s.problems.size()], w, &r) != PCC_OK) return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int problems = 2000, repeat = 5;
  long calls = -1;
  bool json = false;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--problems" && i + 1 < argc) problems = std::atoi(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (a == "--calls" && i + 1 < argc) calls = std::atol(argv[++i]);
    else if (a == "--set" && i + 1 < argc) only = argv[++i];
    else if (a == "--json") json = true;
    else {
      std::fprintf(stderr,
                   "usage: pcc-bench-sns-random [--problems N] [--repeat R] [--json] [--calls N --set NAME]\n");
      return 2;
    }
  }
  if (problems < 1 || repeat < 1) {
    std::fprintf(stderr, "pcc-bench-sns-random: --problems and --repeat: expected >= 1\n");
    return 2;
  }
#ifdef __linux__
  cpu_set_t cpus;  // one core, so the timings do not move between caches
  CPU_ZERO(&cpus);
  CPU_SET(0, &cpus);
  sched_setaffinity(0, sizeof cpus, &cpus);
#endif
  const pcc_arm_t arm3 = ThesisArm(3, true), arm5 = ThesisArm(5, false), arm5v = ThesisArm(5, true);
  // the last set: 9 x 10 problems whose whole task is not admissible (task scaled)
  std::vector<Set> sets = {Set("5x6", 5, 6, 2, false, problems),
                           Set("9x10", 9, 10, 2, false, problems),
                           Set("6x7", 6, 7, 2, false, problems),
                           Set("3x7", 3, 7, 4, false, problems),
                           Set("5x6_actuator", 5, 6, 2, true, problems),
                           Set("9x10_actuator", 9, 10, 2, true, problems),
                           Set("9x10_actuator_vertical", 9, 10, 2, true, problems),
                           Set("9x10_scaled", 9, 10, 2, false, problems)};
  std::mt19937 rng(20261224);
  Set& scaled = sets.back();
  for (Set& s : sets) {
    if (&s == &scaled) continue;
    const pcc_arm_t* arm = !s.actuator_weight ? nullptr
                           : s.n == 6                           ? &arm3
                           : s.name == "9x10_actuator_vertical" ? &arm5v
                                                                : &arm5;
    for (int k = 0; k < problems; ++k) MakeProblem(rng, &s, arm, s.name == "9x10" ? &scaled : nullptr);
  }
  while (static_cast<int>(scaled.problems.size()) < problems) MakeProblem(rng, &sets[1], nullptr, &scaled);
  sets[1].problems.resize(problems);
  static Ws w;
  pcc_sns_result_t r;
  if (calls >= 0) {  // callgrind workload
    for (const Set& s : sets) {
      if (s.name == only) return RunCalls(s, calls, &w);
    }
    std::fprintf(stderr, "pcc-bench-sns-random: --set: unknown set '%s'\n", only.c_str());
    return 2;
  }
  for (int rep = 0; rep < repeat; ++rep) {
    for (int k = 0; k < problems; ++k) {
      for (Set& s : sets) {  // interleaved
        // into a hot buffer first: in a tick J and W have just been computed, so in cache
        static Problem hot;
        std::memcpy(&hot, &s.problems[k % s.problems.size()], sizeof hot);
        const auto t0 = std::chrono::steady_clock::now();
        const int err = SolveOne(hot, &w, &r);
        const auto t1 = std::chrono::steady_clock::now();
        if (err != PCC_OK) {
          std::fprintf(stderr, "pcc-bench-sns-random: %s problem %d: error %d\n", s.name.c_str(), k, err);
          return 1;
        }
        s.us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        if (rep == 0) {
          s.fallback += r.fallback;
          s.saturated += r.n_saturated > 0;
          s.scaled += r.status == PCC_SNS_SCALED;
          s.svd += r.path == PCC_SNS_PATH_SVD;
        }
      }
    }
  }
  for (size_t i = 0; i < sets.size(); ++i) {
    Set& s = sets[i];
    std::sort(s.us.begin(), s.us.end());
    const double med = s.us[s.us.size() / 2];
    const double p99 = s.us[std::min(s.us.size() - 1, static_cast<size_t>(0.99 * s.us.size()))];
    if (json) {
      std::printf("%s{\"set\": \"%s\", \"m\": %d, \"n\": %d, \"weight\": \"%s\", \"problems\": %d, \"repeat\": %d, "
                  "\"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f, \"with_saturation\": %d, "
                  "\"scaled\": %d, \"svd_path\": %d, \"qp_fallback\": %d}%s\n",
                  i == 0 ? "[" : " ", s.name.c_str(), s.m, s.n, s.actuator_weight ? "J_phi^T J_phi" : "I", problems,
                  repeat, med, p99, s.us.back(), s.saturated, s.scaled, s.svd, s.fallback, i + 1 == sets.size() ? "]" : ",");
    } else {
      std::printf("%-22s W = %-13s median %.2f us, p99 %.2f us (of %d: %d saturated, %d scaled, %d QP)\n",
                  s.name.c_str(), s.actuator_weight ? "J_phi^T J_phi" : "I", med, p99, problems, s.saturated,
                  s.scaled, s.fallback);
    }
  }
  return 0;
}
