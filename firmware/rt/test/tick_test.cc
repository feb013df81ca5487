// The tick on a plan from pcc-plan: zero correction without an offset, convergence with one.
#include <cmath>

#include "rt_test_util.h"

extern "C" {
#include "pcc_actuator.h"
#include "pcc_compliance.h"
#include "pcc_dynamics.h"
}

namespace {

// Plays the whole plan through the tick alone; returns the largest task error and correction
// seen from tick `from` on.
struct PlayResult {
  double max_error = 0.0, max_correction = 0.0, final_error = 0.0;
  int ticks = 0;
};

// After the plan, hold_ticks more ticks hold its last sample still.
PlayResult Play(RtFixture& fx, const double* dx, int from, int to, int hold_ticks = 0) {
  pcc_tick_t tk;
  pcc_plan_point_t p, next;
  p = fx.At(0);
  EXPECT_EQ(pcc_tick_init(&tk, &fx.cfg.tick, p.q), PCC_RT_OK);
  PlayResult r;
  const int64_t last = fx.player.last;
  const double zero[PCC_MAX_Q] = {0};
  for (int64_t k = 0; k < last + hold_ticks; ++k) {
    const bool held = k >= last;
    p = fx.At(held ? last : k);
    next = fx.At(held ? last : k + 1);
    const pcc_tick_ref_t ref = {p.q, held ? zero : p.q_dot, p.x, held ? zero : p.x_dot, next.q, dx, nullptr, nullptr};
    EXPECT_EQ(pcc_tick_process(&tk, &ref, 1000), PCC_RT_OK) << "tick " << k;
    if (k >= from && k < to) {
      r.max_error = std::fmax(r.max_error, tk.task_error);
      r.max_correction = std::fmax(r.max_correction, tk.correction);
    }
    r.ticks++;
  }
  // error of the last command against the last sample
  double f[PCC_MAX_X], e[PCC_MAX_X], goal[PCC_MAX_X];
  p = fx.At(last);
  for (int i = 0; i < fx.plan.m_x; ++i) goal[i] = p.x[i] + (dx ? dx[i] : 0.0);
  pcc_forward(&fx.cfg.arm, fx.cfg.tick.m_p, tk.q_cmd, f);
  pcc_task_error(fx.cfg.tick.m_p, f, goal, e);
  double s = 0.0;
  for (int i = 0; i < fx.plan.m_x; ++i) s += e[i] * e[i];
  r.final_error = std::sqrt(s);
  return r;
}

TEST(Tick, NoOffsetCorrectionIsZeroOnAConsistentPlan) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  const PlayResult r = Play(fx, nullptr, 0, 1 << 30);
  // The plan's interpolant holds f(q) = x to its budget (1e-9 m, 1e-8 relative compliance);
  // the feedback K e (K = 200/s) on that residue changes qd by ~1e-4 per second (measured
  // 7.2e-5), against planned joint rates of up to ~20 per second: a relative correction near
  // 1e-5, and the commanded error stays far below the interpolant's.
  EXPECT_LT(r.max_error, 1e-9);
  EXPECT_LT(r.max_correction, 2e-4);
  EXPECT_LT(r.final_error, 1e-9);
  std::printf("no offset: %d ticks, max task error %.3g, max correction %.3g /s\n", r.ticks,
              r.max_error, r.max_correction);
}

TEST(Tick, TaskOffsetConvergesToTheShiftedTask) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  double dx[PCC_MAX_X] = {0.01, -0.005};  // position offset, length / L; compliance unchanged
  // K = 200/s at 1 ms: the error falls by (1 - K dt) = 0.8 per tick, 1e-2 -> 1e-6 in ~40 ticks;
  // what remains while the plan moves is the lag of the linearized step, ~1e-8 on the first
  // two thirds of the block task and up to ~3e-5 where its compliance changes fastest
  // (t = 0.7 .. 0.8 of a 2 s plan). Held at the end, the error converges to the model's
  // rounding.
  const PlayResult moving = Play(fx, dx, 100, 1300);
  EXPECT_LE(moving.max_error, 1e-6);
  const PlayResult held = Play(fx, dx, 0, 0, 300);
  EXPECT_LE(held.final_error, 1e-6);
  std::printf("offset [0.01, -0.005]: max task error over ticks 100..1300 %.3g; after the plan "
              "%.3g, 300 ticks held %.3g\n", moving.max_error, moving.final_error, held.final_error);
}

TEST(Tick, RefusesNonFiniteInputsAndKeepsTheLastCommand) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  pcc_tick_t tk;
  pcc_plan_point_t p;
  p = fx.At(0);
  ASSERT_EQ(pcc_tick_init(&tk, &fx.cfg.tick, p.q), PCC_RT_OK);
  double phi[PCC_MAX_Q];
  std::copy(tk.phi_cmd, tk.phi_cmd + tk.n, phi);
  double dx[PCC_MAX_X] = {NAN};
  const pcc_tick_ref_t ref = {p.q, p.q_dot, p.x, p.x_dot, nullptr, dx, nullptr, nullptr};
  EXPECT_EQ(pcc_tick_process(&tk, &ref, 1000), PCC_RT_ERR_NONFINITE);
  for (int i = 0; i < tk.n; ++i) EXPECT_EQ(tk.phi_cmd[i], phi[i]);
  EXPECT_EQ(pcc_tick_process(&tk, nullptr, 1000), PCC_RT_ERR_ARG);
  const pcc_tick_ref_t ok = {p.q, p.q_dot, p.x, p.x_dot, nullptr, nullptr, nullptr, nullptr};
  EXPECT_EQ(pcc_tick_process(&tk, &ok, 0), PCC_RT_ERR_ARG);
}

TEST(Tick, CommandsStayInsideActuatorAndRateLimits) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  pcc_tick_cfg_t cfg = fx.cfg.tick;
  for (int i = 0; i < 6; ++i) cfg.phi_rate[i] = 0.2;  // rad/s: far below what the plan needs
  pcc_tick_t tk;
  pcc_plan_point_t p;
  p = fx.At(0);
  ASSERT_EQ(pcc_tick_init(&tk, &cfg, p.q), PCC_RT_OK);
  double prev[PCC_MAX_Q];
  uint32_t clamped = 0;
  for (int64_t k = 0; k < 500; ++k) {
    std::copy(tk.phi_cmd, tk.phi_cmd + tk.n, prev);
    p = fx.At(k);
    const pcc_tick_ref_t ref = {p.q, p.q_dot, p.x, p.x_dot, nullptr, nullptr, nullptr, nullptr};
    ASSERT_EQ(pcc_tick_process(&tk, &ref, 1000), PCC_RT_OK);
    clamped |= tk.clamped;
    for (int i = 0; i < tk.n; ++i) {
      ASSERT_LE(std::fabs(tk.phi_cmd[i] - prev[i]), 0.2e-3 + 1e-15);
      ASSERT_GE(tk.phi_cmd[i], cfg.phi_min[i]);
      ASSERT_LE(tk.phi_cmd[i], cfg.phi_max[i]);
    }
  }
  EXPECT_NE(clamped, 0u);
}

// The feedforward modes at one moving sample: STATIC is h(q_cmd); DYNAMIC adds q_c (tau + b qd)
// to phi_p and the lag term; NONE drops gravity; min_compliance puts every VSA at q_c,min.
TEST(Tick, FeedforwardModesAndMinimumCompliance) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  pcc_plan_point_t p, next;
  p = fx.At(500);
  next = fx.At(501);
  const double qdd[PCC_MAX_Q] = {0.3, -0.2, 0.1, 0, 0, 0};
  const pcc_tick_ref_t ref = {p.q, p.q_dot, p.x, p.x_dot, next.q, nullptr, next.q_dot, qdd};
  const int n = 6;
  double phi[4][PCC_MAX_Q], des[4][PCC_MAX_Q], q_cmd[PCC_MAX_Q];
  const pcc_tick_ff_t modes[4] = {PCC_TICK_FF_STATIC, PCC_TICK_FF_DYNAMIC, PCC_TICK_FF_NONE, PCC_TICK_FF_STATIC};
  for (int m = 0; m < 4; ++m) {
    pcc_tick_cfg_t cfg = fx.cfg.tick;
    cfg.feedforward = modes[m];
    cfg.min_compliance = m == 3;
    for (int i = 0; i < n; ++i) cfg.phi_rate[i] = 1e6;  // no rate limit: the targets themselves
    pcc_tick_t tk;
    ASSERT_EQ(pcc_tick_init(&tk, &cfg, p.q), PCC_RT_OK);
    const std::vector<double> prev(tk.phi_des, tk.phi_des + n);
    ASSERT_EQ(pcc_tick_process(&tk, &ref, 1000), PCC_RT_OK);
    std::copy(tk.phi_cmd, tk.phi_cmd + n, phi[m]);
    std::copy(tk.phi_des, tk.phi_des + n, des[m]);
    std::copy(tk.q_cmd, tk.q_cmd + n, q_cmd);
    if (m == 1) {
      const double lag = cfg.actuator_lag_s;
      ASSERT_GT(lag, 0.0);
      for (int i = 0; i < n; ++i) {
        EXPECT_NEAR(phi[1][i], 0.5 * (prev[i] + des[1][i]) + lag * (des[1][i] - prev[i]) / 1e-3, 1e-12) << i;
      }
    }
  }
  double h[PCC_MAX_Q], tau[3];
  ASSERT_EQ(pcc_actuator_map(&fx.cfg.arm, q_cmd, h), PCC_OK);
  ASSERT_EQ(pcc_inverse_dynamics(&fx.cfg.arm, &fx.cfg.tick.inertia, q_cmd, next.q_dot, qdd, 0, tau), PCC_OK);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(phi[0][i], h[i], 1e-12);
    EXPECT_NEAR(des[1][i], h[i] + q_cmd[3 + i] * (tau[i] + fx.cfg.tick.joint_damping * next.q_dot[i]), 1e-12);
    EXPECT_GT(std::fabs(des[1][i] - h[i]), 1e-6);  // the motion's torques are there
    EXPECT_NEAR(phi[2][i], q_cmd[i], 1e-12);
    EXPECT_NEAR(des[1][3 + i], h[3 + i], 1e-12);  // the VSAs' targets are the planned ones
    double phi_c_min;
    ASSERT_EQ(pcc_vsa_phi(&fx.cfg.arm.vsa[i], fx.cfg.arm.vsa[i].qc_min, &phi_c_min), PCC_OK);
    EXPECT_NEAR(phi[3][3 + i], phi_c_min, 1e-12);
  }
}

// HOLD: a dynamic command eases, within the rate limits, to the static h(q_cmd) and stays there;
// a static one does not move.
TEST(Tick, HoldEasesToTheStaticCommand) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  pcc_plan_point_t p, next;
  for (const pcc_tick_ff_t ff : {PCC_TICK_FF_DYNAMIC, PCC_TICK_FF_STATIC}) {
    pcc_tick_cfg_t cfg = fx.cfg.tick;
    cfg.feedforward = ff;
    for (int i = 0; i < 6; ++i) cfg.phi_rate[i] = 0.5;  // rad/s: several hold ticks to get there
    pcc_tick_t tk;
    p = fx.At(0);
    ASSERT_EQ(pcc_tick_init(&tk, &cfg, p.q), PCC_RT_OK);
    const double qdd[PCC_MAX_Q] = {2.0, -2.0, 1.0, 0, 0, 0};
    for (int k = 0; k < 300; ++k) {
      p = fx.At(k);
      next = fx.At(k + 1);
      const pcc_tick_ref_t ref = {p.q, p.q_dot, p.x, p.x_dot, next.q, nullptr, next.q_dot, qdd};
      ASSERT_EQ(pcc_tick_process(&tk, &ref, 1000), PCC_RT_OK);
    }
    double h[PCC_MAX_Q];
    ASSERT_EQ(pcc_actuator_map(&fx.cfg.arm, tk.q_cmd, h), PCC_OK);
    std::vector<double> before(tk.phi_cmd, tk.phi_cmd + 6);
    double gap = 0.0;
    for (int i = 0; i < 6; ++i) gap = std::fmax(gap, std::fabs(before[i] - h[i]));
    int k = 0;
    for (; k < 1000; ++k) {
      std::vector<double> prev(tk.phi_cmd, tk.phi_cmd + 6);
      ASSERT_EQ(pcc_tick_hold(&tk, 1000), PCC_RT_OK);
      double step = 0.0, off = 0.0;
      for (int i = 0; i < 6; ++i) {
        step = std::fmax(step, std::fabs(tk.phi_cmd[i] - prev[i]));
        off = std::fmax(off, std::fabs(tk.phi_cmd[i] - h[i]));
      }
      EXPECT_LE(step, 0.5e-3 + 1e-15);
      if (off == 0.0) break;
    }
    if (ff == PCC_TICK_FF_DYNAMIC) {
      EXPECT_GT(gap, 2e-3);  // the command held more than a few rate-limited steps away
      EXPECT_GT(k, 3);
    } else {
      EXPECT_LT(gap, 1e-12);
      EXPECT_EQ(k, 0);
    }
    EXPECT_LT(k, 1000);
  }
  EXPECT_EQ(pcc_tick_hold(nullptr, 1000), PCC_RT_ERR_ARG);
}

}  // namespace
