// Property tests with fixed seeds (docs/reliability.md): random arms (2..8 joints, link lengths,
// weights, joint limits, VSA ranges and profiles), random tick configurations (gains, rate
// limits, actuator ranges, feedforward) and random plans and task offsets, many of them
// infeasible or pushing against the limits. Whatever the input:
//   - SNS (pcc_sns_solve, called directly and through the tick) returns a velocity inside its
//     bounds, and the integrated q_cmd never leaves the joint limits nor moves faster than the
//     joint rate limits;
//   - every command pcc_tick_process / pcc_tick_hold emit is finite, inside the actuator range
//     and within phi_rate dt of the previous one; a refused tick leaves the command unchanged.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

extern "C" {
#include "pcc_actuator.h"
#include "pcc_arm.h"
#include "pcc_compliance.h"
#include "pcc_dynamics.h"
#include "pcc_sns.h"
#include "pcc_tick.h"
}

namespace {

constexpr double kDt = 1e-3;
constexpr int64_t kDtUs = 1000;
// rounding allowance of the bounds: the step is computed as a difference of O(1) numbers
constexpr double kTol = 1e-12;

struct Rng {
  std::mt19937_64 g;
  explicit Rng(uint64_t seed) : g(seed) {}
  double u(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); }
  int i(int a, int b) { return std::uniform_int_distribution<int>(a, b)(g); }
  bool coin(double p) { return u(0, 1) < p; }
};

// A random arm; false if the core refuses it (then the case is drawn again).
bool RandomArm(Rng& r, pcc_arm_t* arm) {
  *arm = pcc_arm_t{};
  const int n = r.i(2, PCC_MAX_JOINTS);
  arm->n_joints = n;
  double sum = 0.0;
  for (int j = 0; j < n; ++j) sum += arm->link_length[j] = r.u(0.05, 1.0);
  for (int j = 0; j < n; ++j) {
    arm->link_length[j] /= sum;  // normalized by the reach
    arm->link_weight[j] = r.u(0.0, 1.0) / n;
    arm->com_fraction[j] = r.u(0.0, 1.0);
    const double half = r.coin(0.2) ? INFINITY : r.u(0.3, 3.0);
    const double mid = r.u(-0.5, 0.5);
    arm->qp_min[j] = mid - half;
    arm->qp_max[j] = mid + half;
    pcc_vsa_t& v = arm->vsa[j];
    v.kind = r.coin(0.7) ? PCC_VSA_EXPONENTIAL : PCC_VSA_LINEAR;
    v.phi_min = r.u(-0.5, 0.5);
    v.phi_max = v.phi_min + r.u(0.3, 2.0);
    v.qc_min = std::pow(10.0, r.u(-3.0, -1.0));
    v.qc_max = v.qc_min * std::pow(10.0, r.u(0.5, 4.0));
  }
  arm->gravity_on = r.coin(0.7);
  const double g = r.u(0, 2 * M_PI);
  arm->gravity_dir_W[0] = std::cos(g);
  arm->gravity_dir_W[1] = std::sin(g);
  return pcc_arm_init(arm, nullptr) == PCC_OK;
}

// A random configuration inside the limits (angles in [-pi, pi] where unlimited).
void RandomQ(Rng& r, const pcc_arm_t& arm, double* q) {
  const int n = arm.n_joints;
  for (int j = 0; j < n; ++j) {
    const double lo = std::fmax(arm.qp_min[j], -M_PI), hi = std::fmin(arm.qp_max[j], M_PI);
    q[j] = r.u(lo, hi);
    const double cl = std::log(arm.vsa[j].qc_min), ch = std::log(arm.vsa[j].qc_max);
    q[n + j] = std::exp(r.u(cl, ch));
  }
}

struct Case {
  pcc_arm_t arm;
  pcc_tick_cfg_t cfg;
  double q0[PCC_MAX_Q];
};

bool RandomCase(Rng& r, Case* c, bool hard = true) {
  if (!RandomArm(r, &c->arm)) return false;
  const int n_p = c->arm.n_joints, n = 2 * n_p;
  pcc_tick_cfg_t& cfg = c->cfg;
  cfg = pcc_tick_cfg_t{};
  cfg.arm = &c->arm;
  cfg.m_p = n_p >= 5 && r.coin(0.3) ? 3 : 2;
  cfg.weight = r.coin(0.5) ? PCC_TICK_W_ACTUATOR : PCC_TICK_W_JOINT;
  cfg.gain = r.u(0.0, 500.0);
  cfg.null_gain = r.u(0.0, 20.0);
  const double prim = r.u(0.5, 7.0), rate = r.u(0.5, 30.0);
  for (int i = 0; i < n; ++i) {
    const double scale = hard ? 1.0 : 10.0;
    cfg.qd_max[i] = r.coin(0.1) ? INFINITY : (i < n_p ? r.u(0.2, 2.0) : r.u(0.5, 20.0)) * scale;
    cfg.phi_min[i] = i < n_p ? -prim : c->arm.vsa[i - n_p].phi_min;
    cfg.phi_max[i] = i < n_p ? prim : c->arm.vsa[i - n_p].phi_max;
    cfg.phi_rate[i] = r.coin(0.5) ? rate : r.u(0.5, 30.0);
  }
  cfg.feedforward = static_cast<pcc_tick_ff_t>(r.i(0, 2));
  cfg.min_compliance = r.coin(0.1);
  pcc_link_inertia_default(&c->arm, &cfg.inertia);
  cfg.joint_damping = r.u(0.0, 0.2);
  cfg.actuator_lag_s = r.u(0.0, 0.01);
  RandomQ(r, c->arm, c->q0);
  return true;
}

// A random plan: each joint a sine about a start, amplitude and frequency drawn, the task
// reference its forward map (consistent) or that plus a random drift (inconsistent).
struct Plan {
  double q0[PCC_MAX_Q], amp[PCC_MAX_Q], w[PCC_MAX_Q], ph[PCC_MAX_Q];
  double drift[PCC_MAX_X];
  int n, m, m_p;
  const pcc_arm_t* arm;

  void At(int k, double* q, double* qd, double* x, double* xd) const {
    const double t = k * kDt;
    for (int i = 0; i < n; ++i) {
      q[i] = q0[i] + amp[i] * std::sin(w[i] * t + ph[i]);
      qd[i] = amp[i] * w[i] * std::cos(w[i] * t + ph[i]);
    }
    // compliances must stay positive for the exponential profile: reflect into the range
    for (int i = n / 2; i < n; ++i) {
      if (q[i] <= 1e-6) q[i] = 1e-6;
    }
    pcc_mat_t J;
    if (pcc_forward(arm, m_p, q, x) != PCC_OK || pcc_total_jacobian(arm, m_p, q, &J) != PCC_OK) {
      for (int i = 0; i < m; ++i) x[i] = xd[i] = 0.0;
      return;
    }
    for (int a = 0; a < m; ++a) {
      xd[a] = drift[a];
      for (int b = 0; b < n; ++b) xd[a] += J.a[a][b] * qd[b];
      x[a] += drift[a] * t;
    }
  }
};

// hard: fast, large motions, drifting references, rate bounds that cannot follow them; otherwise
// motions the bounds admit (most ticks then have an admissible velocity).
Plan RandomPlan(Rng& r, const Case& c, bool hard) {
  Plan p{};
  p.arm = &c.arm;
  p.n = 2 * c.arm.n_joints;
  p.m_p = c.cfg.m_p;
  p.m = pcc_task_m(p.m_p);
  const int n_p = c.arm.n_joints;
  for (int i = 0; i < p.n; ++i) {
    p.q0[i] = c.q0[i];
    p.amp[i] = (i < n_p ? r.u(0.0, 1.5) : r.u(0.0, 0.5) * c.q0[i]) * (hard ? 1.0 : 0.1);
    p.w[i] = hard ? r.u(0.0, 40.0) : r.u(0.0, 3.0);  // up to motions the rate limits must cut
    p.ph[i] = r.u(0, 2 * M_PI);
  }
  const bool consistent = !hard || r.coin(0.5);
  for (int a = 0; a < p.m; ++a) p.drift[a] = consistent ? 0.0 : r.u(-1.0, 1.0);
  return p;
}

struct Stats {
  int64_t cases = 0, ticks = 0, refused = 0, holds = 0, saturated = 0, admissible = 0, deficient = 0,
          deficient_over = 0, scaled = 0;
  double over_max = 0.0;
};

// Every property of one emitted command against the previous one.
void CheckCommand(const pcc_tick_t& tk, const double* prev_phi, int64_t k, int case_no) {
  for (int i = 0; i < tk.n; ++i) {
    const double v = tk.phi_cmd[i];
    ASSERT_TRUE(std::isfinite(v)) << "case " << case_no << " tick " << k << " phi " << i;
    ASSERT_GE(v, tk.cfg.phi_min[i]) << "case " << case_no << " tick " << k << " phi " << i;
    ASSERT_LE(v, tk.cfg.phi_max[i]) << "case " << case_no << " tick " << k << " phi " << i;
    ASSERT_LE(std::fabs(v - prev_phi[i]), tk.cfg.phi_rate[i] * kDt * (1 + 1e-12) + kTol)
        << "case " << case_no << " tick " << k << " phi " << i;
  }
}

// Joint limits and the joint rate bound on every tick, also where SNS found no admissible
// velocity (the tick then keeps its best effort inside the bounds). Returns the largest step
// over its bound, as a multiple of it (0 inside).
double CheckReference(const pcc_tick_t& tk, const double* prev_q, int64_t k, int case_no) {
  double over = 0.0;
  for (int i = 0; i < tk.n; ++i) {
    const double v = tk.q_cmd[i], bound = tk.cfg.qd_max[i] * kDt;
    EXPECT_TRUE(std::isfinite(v)) << "case " << case_no << " tick " << k << " q " << i;
    EXPECT_GE(v, tk.q_min[i]) << "case " << case_no << " tick " << k << " q " << i;
    EXPECT_LE(v, tk.q_max[i]) << "case " << case_no << " tick " << k << " q " << i;
    const double step = std::fabs(v - prev_q[i]);
    if (step > bound * (1 + 1e-9) + kTol) over = std::fmax(over, step / bound);
    EXPECT_LE(step, bound * (1 + 1e-9) + kTol)
        << "case " << case_no << " tick " << k << " q " << i << " step " << v - prev_q[i];
  }
  return over;
}

TEST(Property, TickCommandsStayInsideEveryLimit) {
  Rng r(20240611);
  Stats s;
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int kCases = 1200, kTicks = 60;
  int drawn = 0;
  while (s.cases < kCases) {
    ++drawn;
    Case c;
    const bool hard = r.coin(0.3);
    if (!RandomCase(r, &c, hard)) continue;
    pcc_tick_t tk;
    if (pcc_tick_init(&tk, &c.cfg, c.q0) != PCC_RT_OK) continue;  // e.g. h(q0) not finite
    const int case_no = static_cast<int>(s.cases++);
    for (int i = 0; i < tk.n; ++i) {
      ASSERT_TRUE(std::isfinite(tk.phi_cmd[i]));
      ASSERT_GE(tk.phi_cmd[i], c.cfg.phi_min[i]);
      ASSERT_LE(tk.phi_cmd[i], c.cfg.phi_max[i]);
    }
    const Plan p = RandomPlan(r, c, hard);
    double dx[PCC_MAX_X] = {0};
    const bool offset = r.coin(0.5);
    for (int a = 0; a < p.m_p && offset; ++a) dx[a] = hard ? r.u(-0.3, 0.3) : r.u(-0.01, 0.01);  // hard: out of reach
    for (int k = 0; k < kTicks; ++k) {
      double q[PCC_MAX_Q], qd[PCC_MAX_Q], x[PCC_MAX_X], xd[PCC_MAX_X];
      double qn[PCC_MAX_Q], qdn[PCC_MAX_Q], xn[PCC_MAX_X], xdn[PCC_MAX_X];
      p.At(k, q, qd, x, xd);
      p.At(k + 1, qn, qdn, xn, xdn);
      double prev_phi[PCC_MAX_Q], prev_q[PCC_MAX_Q];
      for (int i = 0; i < tk.n; ++i) {
        prev_phi[i] = tk.phi_cmd[i];
        prev_q[i] = tk.q_cmd[i];
      }
      int err;
      const bool held = r.coin(0.1);
      if (held) {  // a paused tick now and then: HOLD eases within the rate limits
        err = pcc_tick_hold(&tk, kDtUs);
        s.holds++;
      } else {
        const double zero[PCC_MAX_Q] = {0};
        const pcc_tick_ref_t ref = {q, qd, x, xd, qn, offset ? dx : nullptr, qdn, zero};
        err = pcc_tick_process(&tk, &ref, kDtUs);
        if (err == PCC_RT_OK && tk.saturated) s.saturated++;
      }
      s.ticks++;
      if (err != PCC_RT_OK) {
        s.refused++;
        for (int i = 0; i < tk.n; ++i) {  // nothing committed: the last safe command stays
          ASSERT_EQ(tk.phi_cmd[i], prev_phi[i]) << "case " << case_no << " tick " << k;
          ASSERT_EQ(tk.q_cmd[i], prev_q[i]) << "case " << case_no << " tick " << k;
        }
        continue;
      }
      CheckCommand(tk, prev_phi, k, case_no);
      if (HasFatalFailure()) return;
      const double over = CheckReference(tk, prev_q, k, case_no);
      if (!held && tk.sns_status != PCC_SNS_RANK_DEFICIENT) s.admissible++;
      if (!held && tk.sns_status == PCC_SNS_SCALED) s.scaled++;
      if (!held && tk.sns_status == PCC_SNS_RANK_DEFICIENT) {
        s.deficient++;
        s.deficient_over += over > 0.0;
        s.over_max = std::fmax(s.over_max, over);
      }
      if (HasFailure()) return;
    }
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("tick properties: %lld cases (%d drawn), %lld ticks, %lld refused, %lld holds, %lld "
              "saturated, %lld scaled, %lld without an admissible velocity (%lld of them past a joint rate "
              "bound, up to %.3g times it), %.2f s\n", (long long)s.cases, drawn, (long long)s.ticks,
              (long long)s.refused, (long long)s.holds, (long long)s.saturated, (long long)s.scaled,
              (long long)s.deficient, (long long)s.deficient_over,
              s.over_max, sec);
  EXPECT_LT(sec, 10.0);
  // the draws must exercise the checked case and the limits, not only the free case
  EXPECT_GT(s.admissible, (s.ticks - s.holds) * 2 / 5);  // measured 49 %
  EXPECT_GT(s.saturated, s.ticks / 20);
}

// Ticks whose task the bounds do not admit: SNS scales the plan's task velocity, so the
// velocity the tick commands realizes J qd = s x_dot_ref - K e (e the task error it started
// from) with the direction of x_dot_ref kept, and it stays inside the joint limits and rates.
TEST(Property, ScaledTicksKeepTheTaskDirectionAndTheBounds) {
  Rng r(20261224);
  int64_t scaled = 0, corr_scaled = 0, checked = 0;
  double s_min = 1.0;
  for (int cs = 0; cs < 400; ++cs) {
    Case c;
    while (!RandomCase(r, &c, true)) {
    }
    if (cs % 4 != 0) c.cfg.gain = r.u(0.0, 5.0);  // mostly a feedback the bounds leave room for
    pcc_tick_t tk;
    if (pcc_tick_init(&tk, &c.cfg, c.q0) != PCC_RT_OK) continue;
    Plan p = RandomPlan(r, c, true);
    for (int a = 0; a < p.m; ++a) p.drift[a] = 0.0;  // consistent: the task is the plan's own
    int64_t case_scaled = 0;
    for (int k = 0; k < 40; ++k) {
      double q[PCC_MAX_Q], qd[PCC_MAX_Q], x[PCC_MAX_X], xd[PCC_MAX_X];
      double qn[PCC_MAX_Q], qdn[PCC_MAX_Q], xn[PCC_MAX_X], xdn[PCC_MAX_X];
      p.At(k, q, qd, x, xd);
      p.At(k + 1, qn, qdn, xn, xdn);
      double prev_q[PCC_MAX_Q], f[PCC_MAX_X], e[PCC_MAX_X];
      pcc_mat_t J;
      for (int i = 0; i < tk.n; ++i) prev_q[i] = tk.q_cmd[i];
      ASSERT_EQ(pcc_forward(&c.arm, c.cfg.m_p, prev_q, f), PCC_OK);
      ASSERT_EQ(pcc_total_jacobian(&c.arm, c.cfg.m_p, prev_q, &J), PCC_OK);
      pcc_task_error(c.cfg.m_p, f, x, e);
      const double zero[PCC_MAX_Q] = {0};
      const pcc_tick_ref_t ref = {q, qd, x, xd, qn, nullptr, qdn, zero};
      if (pcc_tick_process(&tk, &ref, kDtUs) != PCC_RT_OK) continue;
      CheckReference(tk, prev_q, k, cs);
      if (HasFailure()) return;
      if (tk.sns_status != PCC_SNS_SCALED) continue;
      scaled++;
      case_scaled++;
      corr_scaled += tk.corr_scale < 1.0;
      s_min = std::fmin(s_min, tk.task_scale);
      ASSERT_GE(tk.task_scale, 0.0);
      ASSERT_LT(tk.task_scale, 1.0);
      // the commanded velocity: q_cmd moved by the plan's step plus (qd - q_dot_plan) dt
      double v[PCC_MAX_Q];
      for (int i = 0; i < tk.n; ++i) v[i] = (tk.q_cmd[i] - prev_q[i] - (qn[i] - q[i])) / kDt + qd[i];
      double xd_norm = 0.0;
      for (int a = 0; a < p.m; ++a) xd_norm = std::fmax(xd_norm, std::fabs(xd[a]) + tk.cfg.gain * std::fabs(e[a]));
      for (int a = 0; a < p.m; ++a) {
        double jv = 0.0;
        for (int i = 0; i < tk.n; ++i) jv += J.a[a][i] * v[i];
        const double want = tk.task_scale * xd[a] - tk.corr_scale * tk.cfg.gain * e[a];
        // v comes from a difference of q_cmd values: rounding of order 1e-16 / dt
        ASSERT_NEAR(jv, want, 1e-7 * (1.0 + xd_norm)) << "case " << cs << " tick " << k << " row " << a;
      }
      checked++;
    }
    EXPECT_EQ(tk.scaled_ticks, static_cast<uint64_t>(case_scaled)) << "case " << cs;  // the counter
  }
  std::printf("scaled ticks: %lld (%lld with the feedback scaled too), smallest scale %.3g\n", (long long)scaled,
              (long long)corr_scaled, s_min);
  EXPECT_GT(checked, 500);  // the draws reach the infeasible case, in both of its forms
  EXPECT_GT(scaled - corr_scaled, 200);
  EXPECT_GT(corr_scaled, 50);
}

TEST(Property, SnsVelocityStaysInsideItsBounds) {
  Rng r(77);
  constexpr int kCases = 3000;
  int solved = 0, saturated = 0, deficient = 0, deficient_outside = 0;
  pcc_sns_ws_t ws;
  for (int c = 0; c < kCases; ++c) {
    Case cs;
    while (!RandomCase(r, &cs)) {
    }
    const int n = 2 * cs.arm.n_joints, m = pcc_task_m(cs.cfg.m_p);
    pcc_mat_t J, W;
    ASSERT_EQ(pcc_total_jacobian(&cs.arm, cs.cfg.m_p, cs.q0, &J), PCC_OK);
    if (r.coin(0.5)) {
      if (pcc_actuator_weight(&cs.arm, cs.q0, &W) != PCC_OK) continue;
    } else {
      W.rows = W.cols = n;
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) W.a[a][b] = a == b ? r.u(0.1, 10.0) : 0.0;
      }
    }
    double xd[PCC_MAX_X], pref[PCC_MAX_Q], lo[PCC_MAX_Q], hi[PCC_MAX_Q], qd[PCC_MAX_Q], ok[PCC_MAX_Q];
    for (int i = 0; i < n; ++i) {
      pref[i] = r.u(-5.0, 5.0);
      lo[i] = -r.u(0.0, 5.0);
      hi[i] = r.coin(0.1) ? lo[i] : r.u(0.0, 5.0);  // some joints pinned
      ok[i] = r.u(lo[i], hi[i]);
    }
    // admissible: x_dot = J qd_ok with qd_ok inside the bounds; otherwise any x_dot
    const bool admissible = r.coin(0.8);
    for (int a = 0; a < m; ++a) {
      xd[a] = 0.0;
      for (int i = 0; i < n && admissible; ++i) xd[a] += J.a[a][i] * ok[i];
      if (!admissible) xd[a] = r.u(-5.0, 5.0);
    }
    const pcc_sns_problem_t p = {&J, &W, xd, pref, lo, hi, 0.0, nullptr, 0, nullptr, 0};
    pcc_sns_result_t res;
    const int err = pcc_sns_solve(&p, qd, &res, &ws);
    if (err != PCC_OK) {
      ASSERT_TRUE(err == PCC_ERR_NO_CONVERGE) << "case " << c << ": error " << err;
      continue;
    }
    solved++;
    saturated += res.status == PCC_SNS_SATURATED;
    deficient += res.status == PCC_SNS_RANK_DEFICIENT;
    if (admissible && n >= m) {  // an admissible velocity exists: SNS must find one
      ASSERT_NE(res.status, PCC_SNS_RANK_DEFICIENT) << "case " << c;
    }
    bool outside = false;
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(std::isfinite(qd[i])) << "case " << c;
      outside = outside || qd[i] < lo[i] - 1e-9 || qd[i] > hi[i] + 1e-9;
      if (res.status == PCC_SNS_RANK_DEFICIENT) continue;
      ASSERT_GE(qd[i], lo[i] - 1e-9) << "case " << c << " joint " << i;
      ASSERT_LE(qd[i], hi[i] + 1e-9) << "case " << c << " joint " << i;
    }
    deficient_outside += outside;
    if (res.status != PCC_SNS_RANK_DEFICIENT) {  // the task is met where SNS says so
      for (int a = 0; a < m; ++a) {
        double v = 0.0;
        for (int i = 0; i < n; ++i) v += J.a[a][i] * qd[i];
        ASSERT_NEAR(v, xd[a], 1e-6 * (1.0 + std::fabs(xd[a]))) << "case " << c << " row " << a;
      }
    }
  }
  std::printf("SNS properties: %d of %d solved, %d saturated, %d without an admissible velocity (%d of "
              "those outside the bounds)\n", solved, kCases, saturated, deficient, deficient_outside);
  EXPECT_GT(solved, kCases * 9 / 10);
  EXPECT_GT(saturated, kCases / 4);
}

}  // namespace
