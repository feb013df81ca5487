// Input limits: offsets and joint states beyond the arm's bounds are refused, counted, never
// applied, and a run of them holds the arm.
#include <cmath>
#include <vector>

#include "rt_test_util.h"

extern "C" {
#include "pcc_input_limits.h"
#include "pcc_rt_status_t.h"
#include "pcc_task_offset_t.h"
}

namespace {

pcc_input_limits_t Defaults() {
  pcc_input_limits_t l;
  pcc_input_limits_default(&l, 20.0);
  return l;
}

TEST(InputLimits, DefaultsAreTheDocumentedOnes) {
  const pcc_input_limits_t l = Defaults();
  EXPECT_EQ(l.offset_position, 0.01);
  EXPECT_EQ(l.offset_position_step, 0.0005);
  EXPECT_EQ(l.offset_compliance, 0.2);
  EXPECT_EQ(l.offset_compliance_step, 0.01);
  EXPECT_EQ(l.state_angle_rate, 50.0);
  EXPECT_EQ(l.state_actuator_rate, 100.0);
  EXPECT_EQ(l.refusals_hold, 10);
  EXPECT_EQ(l.refusals_window, 100);
  EXPECT_EQ(pcc_input_limits_check(&l), PCC_RT_OK);
  pcc_input_limits_t bad = l;
  bad.offset_position = NAN;
  EXPECT_EQ(pcc_input_limits_check(&bad), PCC_RT_ERR_ARG);
  bad = l;
  bad.refusals_hold = 0;
  EXPECT_EQ(pcc_input_limits_check(&bad), PCC_RT_ERR_ARG);
  bad = l;
  bad.state_margin_angle = 0.0;
  EXPECT_EQ(pcc_input_limits_check(&bad), PCC_RT_ERR_ARG);
}

TEST(InputLimits, OffsetMagnitudeAndStep) {
  const pcc_input_limits_t l = Defaults();
  const double zero[5] = {0, 0, 0, 0, 0}, x_c[3] = {0.3, 0.0, 0.4};  // |x_c| = 0.5
  auto ok = [&](std::vector<double> dx, const double* now, int64_t ticks) {
    return pcc_input_limits_offset_ok(&l, 2, 5, dx.data(), now, x_c, ticks);
  };
  EXPECT_TRUE(ok({0.0004, 0.0003, 0, 0, 0}, zero, 1));  // 0.5 mm in one tick
  EXPECT_FALSE(ok({0.0004, 0.0004, 0, 0, 0}, zero, 1));  // 0.57 mm
  EXPECT_TRUE(ok({0.0040, 0.0030, 0, 0, 0}, zero, 10));  // 5 mm over ten ticks
  EXPECT_FALSE(ok({0.0040, 0.0031, 0, 0, 0}, zero, 10));
  EXPECT_FALSE(ok({0.0040, 0.0031, 0, 0, 0}, zero, 1000));  // ten steps at most
  const double at_9mm[5] = {0.009, 0, 0, 0, 0};
  EXPECT_TRUE(ok({0.0099, 0.0, 0, 0, 0}, at_9mm, 2));
  EXPECT_FALSE(ok({0.0101, 0.0, 0, 0, 0}, at_9mm, 2));  // beyond 10 mm
  // compliance: relative to |x_c| = 0.5: 0.1 in all, 0.005 per tick
  EXPECT_TRUE(ok({0, 0, 0.003, 0.0, 0.004}, zero, 1));
  EXPECT_FALSE(ok({0, 0, 0.0031, 0.0, 0.004}, zero, 1));
  const double at_c[5] = {0, 0, 0.06, 0, 0.079};
  EXPECT_TRUE(ok({0, 0, 0.06, 0, 0.0799}, at_c, 1));
  EXPECT_FALSE(ok({0, 0, 0.06, 0, 0.0801}, at_c, 10));  // |dx_c| > 0.1
  EXPECT_FALSE(ok({NAN, 0, 0, 0, 0}, zero, 1));
  EXPECT_FALSE(ok({0, 0, 0, 0, 0}, zero, 0));  // ticks >= 1
}

TEST(InputLimits, JointStateWithinLimitsAndRates) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  const pcc_input_limits_t l = Defaults();
  const pcc_arm_t& arm = fx.cfg.arm;
  const int n = 2 * arm.n_joints;
  const pcc_plan_point_t p = fx.At(0);
  std::vector<double> q(p.q, p.q + n), phi(n, 0.0);
  EXPECT_TRUE(pcc_input_limits_state_ok(&l, &arm, q.data(), phi.data(), nullptr, nullptr, 1, 1000));
  std::vector<double> q2 = q;
  q2[arm.n_joints] = arm.vsa[0].qc_max * 1.2;  // compliance beyond its range and margin
  EXPECT_FALSE(pcc_input_limits_state_ok(&l, &arm, q2.data(), phi.data(), nullptr, nullptr, 1, 1000));
  q2 = q;
  q2[arm.n_joints] = arm.vsa[0].qc_max * 1.05;  // within the 10 % margin
  EXPECT_TRUE(pcc_input_limits_state_ok(&l, &arm, q2.data(), phi.data(), nullptr, nullptr, 1, 1000));
  // a jump: 50 rad/s over two ticks' time (one elapsed + one of slack) is 0.1 rad
  q2 = q;
  q2[0] += 0.099;
  EXPECT_TRUE(pcc_input_limits_state_ok(&l, &arm, q2.data(), phi.data(), q.data(), phi.data(), 1, 1000));
  q2[0] += 0.002;
  EXPECT_FALSE(pcc_input_limits_state_ok(&l, &arm, q2.data(), phi.data(), q.data(), phi.data(), 1, 1000));
  EXPECT_TRUE(pcc_input_limits_state_ok(&l, &arm, q2.data(), phi.data(), q.data(), phi.data(), 2, 1000));
  std::vector<double> phi2 = phi;
  phi2[n - 1] = 0.21;  // 100 rad/s over 2 ms: 0.2
  EXPECT_FALSE(pcc_input_limits_state_ok(&l, &arm, q.data(), phi2.data(), q.data(), phi.data(), 1, 1000));
}

// The runtime's side, over the loopback transport.
struct Limited : LoopRuntime {
  int64_t offset_seq = 0;
  void SendOffset(std::vector<double> dx) {
    pcc_task_offset_t o{};
    o.seq = ++offset_seq;
    o.n_x = dx.empty() ? 0 : rt.tick.m;
    for (size_t i = 0; i < dx.size(); ++i) o.dx[i] = dx[i];
    Inject(PCC_CH_TASK_OFFSET, o, pcc_task_offset_t_encode);
  }
  pcc_rt_status_t Status() {
    pcc_rt_status_t st{};
    EXPECT_GT(pcc_rt_status_t_decode(loop.last_status.data, 0, loop.last_status.len, &st), 0);
    return st;
  }
};

TEST(RuntimeLimits, AnOffsetBeyondItsBoundIsRefusedCountedAndNotApplied) {
  Limited r;
  ASSERT_TRUE(r.Start());
  ASSERT_EQ(r.Run(20, true), PCC_SUP_RUN);
  std::vector<double> big(r.rt.tick.m, 0.0), small(r.rt.tick.m, 0.0), step(r.rt.tick.m, 0.0);
  big[0] = 0.05;      // 50 mm
  small[0] = 0.0004;  // 0.4 mm
  step[0] = 0.0013;   // within 10 mm, but 0.9 mm from the offset in force, one tick later
  r.SendOffset(big);
  r.SendState();
  EXPECT_EQ(pcc_runtime_process(&r.rt, 1000), PCC_SUP_RUN);
  EXPECT_EQ(r.rt.offsets_refused, 1);
  EXPECT_FALSE(r.rt.have_offset);
  r.SendOffset(small);
  r.Run(1, true);
  EXPECT_TRUE(r.rt.have_offset);
  EXPECT_EQ(r.rt.offset[0], 0.0004);
  r.SendOffset(step);
  r.Run(1, true);
  EXPECT_EQ(r.rt.offsets_refused, 2);
  EXPECT_EQ(r.rt.offset[0], 0.0004);  // the one in force stays
  EXPECT_EQ(r.rt.bad_frames, 0);
  EXPECT_EQ(r.Status().offsets_refused, 2);
  EXPECT_EQ(r.rt.sup.state, PCC_SUP_RUN);  // two refusals are no run of ten
  // clearing is a change too: 0.4 mm back to zero is within one step
  r.SendOffset({});
  r.Run(1, true);
  EXPECT_FALSE(r.rt.have_offset);
}

TEST(RuntimeLimits, TenRefusalsWithoutAPauseHoldUntilTheyStop) {
  Limited r;
  ASSERT_TRUE(r.Start());
  ASSERT_EQ(r.Run(20, true), PCC_SUP_RUN);
  std::vector<double> big(r.rt.tick.m, 0.0);
  big[0] = 0.05;
  // one every 20 ticks (an attacker at 50 Hz): the run goes on, the tenth holds
  int state = PCC_SUP_RUN, ticks = 0;
  while (state == PCC_SUP_RUN && ticks < 1000) {
    if (ticks % 20 == 0) r.SendOffset(big);
    r.SendState();
    state = pcc_runtime_process(&r.rt, 1000);
    ++ticks;
  }
  EXPECT_EQ(state, PCC_SUP_HOLD);
  EXPECT_EQ(ticks, 9 * 20 + 1);
  EXPECT_EQ(r.rt.sup.reason, PCC_SUP_REASON_REFUSED);
  EXPECT_EQ(r.Status().reason, PCC_SUP_REASON_REFUSED);
  EXPECT_EQ(r.rt.offsets_refused, 10);
  EXPECT_FALSE(r.rt.have_offset);
  // while they go on, HOLD; 100 quiet ticks end the run, 100 clean ones resume
  for (int k = 0; k < 300; ++k) {
    if (k % 20 == 0) r.SendOffset(big);
    r.SendState();
    EXPECT_EQ(pcc_runtime_process(&r.rt, 1000), PCC_SUP_HOLD);
  }
  // the last refusal 19 ticks ago: 81 more quiet ticks end the run, the 100th clean tick resumes
  EXPECT_EQ(r.Run(81 + 98, true), PCC_SUP_HOLD);
  EXPECT_EQ(r.Run(1, true), PCC_SUP_RUN);
  // a pause of 100 ticks between refusals: no run
  for (int k = 0; k < 2000; ++k) {
    if (k % 101 == 0) r.SendOffset(big);
    r.SendState();
    EXPECT_EQ(pcc_runtime_process(&r.rt, 1000), PCC_SUP_RUN) << k;
  }
}

TEST(RuntimeLimits, AJumpingOrOutOfRangeStateIsNotFresh) {
  Limited r;
  ASSERT_TRUE(r.Start());
  ASSERT_EQ(r.Run(20, true), PCC_SUP_RUN);
  const int64_t received = r.rt.states_received;
  for (int k = 0; k < 30; ++k) {
    r.SendState(0.0, -1, 2.0);  // 2 rad from the last state: more than 50 rad/s allows over 30 ticks
    pcc_runtime_process(&r.rt, 1000);
  }
  EXPECT_EQ(r.rt.states_refused, 30);
  EXPECT_EQ(r.rt.states_received, received);
  EXPECT_EQ(r.rt.sup.state, PCC_SUP_HOLD);  // refused ten ticks in a row
  EXPECT_EQ(r.rt.sup.reason, PCC_SUP_REASON_REFUSED);
  EXPECT_EQ(r.Status().states_refused, 30);
  EXPECT_EQ(r.rt.bad_frames, 0);
}

TEST(RuntimeLimits, SetLimitsRefusesBadOnes) {
  Limited r;
  ASSERT_TRUE(r.Start());
  pcc_input_limits_t l = r.rt.limits;
  l.offset_compliance = -1.0;
  EXPECT_EQ(pcc_runtime_set_limits(&r.rt, &l), PCC_RT_ERR_ARG);
  EXPECT_EQ(r.rt.limits.offset_compliance, 0.2);
  l.offset_compliance = INFINITY;  // no bound
  EXPECT_EQ(pcc_runtime_set_limits(&r.rt, &l), PCC_RT_OK);
}

}  // namespace
