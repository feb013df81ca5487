// The plan player on a periodic plan (a crank turn, fixture rt.make_plans): passes played phase
// continuous, without end until a stop, which ends at rest where a pass ends; and the runtime
// on a streamed plan of 30 minutes of plan time through a 64 KiB ring, fed in step with its
// ticks as a publisher with a lead would, with a pause of the publisher (HOLD, resume).
#include <lcm/eventlog.h>

#include <cmath>
#include <string>
#include <vector>

#include "rt_test_util.h"

extern "C" {
#include "pcc_plan_stream.h"
#include "pcc_transport.h"
}

namespace {

// The periodic crank turn and the horizontal arm it is for.
struct CrankFixture : RtFixture {
  bool Load() { return RtFixture::Load(PCC_RT_CRANK_ARM, PCC_RT_CRANK_PLAN); }
};

double Wrap(double a) { return a - 2 * M_PI * std::round(a / (2 * M_PI)); }

TEST(PlanPlayer, PeriodicPlanPlaysWithoutEndPhaseContinuousUntilAStop) {
  CrankFixture fx;
  ASSERT_TRUE(fx.Load());
  ASSERT_EQ(fx.plan.periodic, 1);
  ASSERT_EQ(fx.plan.turns, 1);
  pcc_plan_player_t pl;
  ASSERT_EQ(pcc_plan_player_init(&pl, &fx.plan, PCC_TIME_LAW_FOREVER), PCC_RT_OK);
  EXPECT_EQ(pl.last, INT64_MAX);
  const int n = fx.plan.n_q;
  const double D = fx.plan.pass_s, R = fx.plan.ramp_s;
  const int64_t pass = std::llround(D * 1000);
  pcc_plan_point_t p0, p, prev, prev2;
  ASSERT_EQ(pcc_plan_player_point(&pl, 0, &p0), PCC_RT_OK);
  // 25 passes: every pass at full speed repeats the first (up to whole turns of the angles),
  // and the played path has no step or kink where one pass ends and the next begins
  double repeat = 0.0, d2_max = 0.0, d2_jump = 0.0;
  const int64_t ticks = 25 * pass;
  std::vector<double> d2_prev(n, 0.0);
  for (int64_t k = 0; k < ticks; ++k) {
    ASSERT_EQ(pcc_plan_player_point(&pl, k, &p), PCC_RT_OK);
    if (k >= 2) {
      for (int i = 0; i < n; ++i) {
        const double d2 = (p.q[i] - 2 * prev.q[i] + prev2.q[i]) / 1e-6;
        d2_max = std::fmax(d2_max, std::fabs(d2));
        if (k >= 3) d2_jump = std::fmax(d2_jump, std::fabs(d2 - d2_prev[i]));
        d2_prev[i] = d2;
      }
    }
    if (k >= std::llround(R * 1000) + pass && k % 7 == 0) {
      pcc_plan_point_t q1;
      ASSERT_EQ(pcc_plan_player_point(&pl, k - pass, &q1), PCC_RT_OK);
      for (int i = 0; i < n; ++i) {
        const double d = i < n / 2 ? Wrap(p.q[i] - q1.q[i]) : p.q[i] - q1.q[i];
        repeat = std::fmax(repeat, std::fabs(d));
        repeat = std::fmax(repeat, std::fabs(p.q_dot[i] - q1.q_dot[i]));
      }
    }
    prev2 = prev;
    prev = p;
  }
  EXPECT_LT(repeat, 1e-9);
  // the jerk of this path times a tick bounds how much the acceleration changes per tick
  EXPECT_LT(d2_jump, 0.015 * d2_max);
  // a stop now: at rest where a pass ends, back at the start configuration
  const int64_t last = pcc_plan_player_stop(&pl, ticks);
  EXPECT_EQ(last, std::llround((25 * D + R) * 1000));
  EXPECT_EQ(pl.law.turns, 25);
  ASSERT_EQ(pcc_plan_player_point(&pl, last, &p), PCC_RT_OK);
  EXPECT_EQ(p.s, 25.0);
  EXPECT_EQ(p.t, 1.0);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(p.q_dot[i], 0.0);
    EXPECT_NEAR(i < n / 2 ? Wrap(p.q[i] - p0.q[i]) : p.q[i] - p0.q[i], 0.0, 1e-12);
  }
  std::printf("25 passes without end: repeat to %.3g, acceleration up to %.3g rad/s^2 changes by at most %.3g a tick; "
              "stopped at rest at tick %lld\n", repeat, d2_max, d2_jump, static_cast<long long>(last));
}

TEST(PlanPlayer, TurnsOnlyForPeriodicPlans) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  ASSERT_EQ(fx.plan.periodic, 0);
  pcc_plan_player_t pl;
  EXPECT_EQ(pcc_plan_player_init(&pl, &fx.plan, 3), PCC_RT_ERR_ARG);
  EXPECT_EQ(pcc_plan_player_init(&pl, &fx.plan, PCC_TIME_LAW_FOREVER), PCC_RT_ERR_ARG);
  EXPECT_EQ(pcc_plan_player_init(&pl, &fx.plan, 1), PCC_RT_OK);  // its own
  // a stop changes nothing on a plan that is not periodic
  EXPECT_EQ(pcc_plan_player_stop(&pl, 10), pl.last);
  pcc_plan_point_t p;
  EXPECT_EQ(pcc_plan_player_point(&pl, -1, &p), PCC_RT_ERR_ARG);
  EXPECT_EQ(pcc_plan_player_point(&pl, pl.last + 100, &p), PCC_RT_OK);  // held at the end
  EXPECT_EQ(p.index, pl.last);
}

using Frame = std::pair<int64_t, std::vector<uint8_t>>;  // publish time (us), bytes

// 30 minutes of the crank (450 passes and 2 s ramps, unrolled: 57,601 knots, 19 MB) streamed
// into a 64 KiB ring (240 knots, 7.5 s of plan) while the runtime plays it against the loopback
// plant. The publisher sends each knot at its timestamp with a 1 s lead, pauses for 3 s at
// 600 s, so the ring runs dry (HOLD, reason PLAN_DRY), and goes on; the runtime resumes once
// the lead is buffered again and plays the plan to its end.
TEST(PlanStreamLong, ThirtyMinutesOfPlanThroughA64KiBRing) {
  pcc_rt_config_t cfg{};
  char why[256];
  ASSERT_EQ(pcc_rt_arm_file_load(PCC_RT_CRANK_ARM, &cfg, why, sizeof why), PCC_RT_OK) << why;
  std::vector<std::string> channels;
  std::vector<Frame> frames;
  lcm_eventlog_t* log = lcm_eventlog_create(PCC_RT_LONG_PLAN, "r");
  ASSERT_NE(log, nullptr);
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log)) {
    const uint8_t* d = static_cast<const uint8_t*>(ev->data);
    channels.emplace_back(ev->channel);
    frames.emplace_back(ev->timestamp, std::vector<uint8_t>(d, d + ev->datalen));
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  ASSERT_GT(frames.size(), 50000u);

  std::vector<double> ring(64 * 1024 / sizeof(double));
  pcc_plan_store_t st;
  pcc_plan_stream_t ps;
  pcc_plan_store_init(&st, &cfg.arm, cfg.name, cfg.tick.m_p, 1000, ring.data(), ring.size());
  ASSERT_EQ(pcc_plan_stream_init(&ps, &st), PCC_RT_OK);
  const int64_t lead_us = 1000000, pause_at_us = 600000000, pause_us = 3000000;
  size_t sent = 0;
  int64_t wall_us = 0;  // the publisher's clock: one tick of the runtime per 1000 us
  auto publish = [&]() {
    const int64_t t = wall_us < pause_at_us ? wall_us : wall_us < pause_at_us + pause_us ? pause_at_us : wall_us - pause_us;
    while (sent < frames.size() && frames[sent].first <= t + lead_us && ps.state != PCC_STREAM_FAILED) {
      // a ring that is full makes a publisher wait (the stream's frames are refused otherwise)
      if (sent > 0 && st.loaded - st.first >= st.capacity) break;
      pcc_plan_stream_frame(&ps, channels[sent].c_str(), frames[sent].second.data(),
                            static_cast<int>(frames[sent].second.size()));
      sent++;
    }
  };
  publish();
  ASSERT_EQ(ps.state, PCC_STREAM_LOADING) << ps.why;
  EXPECT_EQ(st.capacity, 240);
  pcc_plan_player_t pl;
  ASSERT_EQ(pcc_plan_player_init(&pl, &st, 0), PCC_RT_OK);
  ASSERT_EQ(pl.last, 1802000);
  pcc_transport_loop_t loop{};
  loop.echo = 1;
  pcc_sup_cfg_t sup;
  pcc_sup_cfg_default(&sup);
  cfg.tick.feedforward = PCC_TICK_FF_STATIC;
  static pcc_runtime_t rt;
  ASSERT_EQ(pcc_runtime_init(&rt, &pl, &cfg.tick, &sup, &pcc_transport_loop_ops, &loop), PCC_RT_OK);
  rt.lead_ticks = 1000;
  int64_t first_dry = -1, hold_ticks = 0, runs_after_dry = 0;
  double max_error = 0.0;
  int64_t ticks = 0;
  for (; ticks < 2000000 && rt.plan_index < pl.last; ++ticks) {
    wall_us += 1000;
    publish();
    ASSERT_NE(ps.state, PCC_STREAM_FAILED) << ps.why;
    const int state = pcc_runtime_process(&rt, 1000);
    ASSERT_GE(state, 0);
    if (state == PCC_SUP_HOLD) {
      hold_ticks++;
      if (first_dry < 0) first_dry = ticks;
    } else if (state == PCC_SUP_RUN && first_dry >= 0) {
      runs_after_dry++;
    }
    if (state == PCC_SUP_RUN && ticks > 10) max_error = std::fmax(max_error, rt.tick.task_error);
  }
  EXPECT_EQ(ps.state, PCC_STREAM_COMPLETE) << ps.why;
  EXPECT_EQ(rt.plan_index, pl.last);
  EXPECT_GT(first_dry, pause_at_us / 1000);  // dry only after the pause began
  EXPECT_EQ(rt.dry_ticks, hold_ticks);
  // held until the publisher came back and the lead was buffered again: the 3 s pause less
  // the 1 s of lead it had, plus that lead
  EXPECT_NEAR(static_cast<double>(hold_ticks), 3000.0, 50.0);
  EXPECT_GT(runs_after_dry, 1000000);
  EXPECT_LT(max_error, 1e-9);
  EXPECT_EQ(st.loaded, st.knot_count);
  std::printf("30 min of plan (%lld knots) through a ring of %lld knots: %lld ticks, %lld held dry from tick %lld, "
              "largest task error %.3g\n", static_cast<long long>(st.knot_count), static_cast<long long>(st.capacity),
              static_cast<long long>(ticks), static_cast<long long>(hold_ticks), static_cast<long long>(first_dry),
              max_error);
}

}  // namespace
