// The plan stream's state machine fed the plan file's events by hand: what it ignores, what it
// refuses and with which line, and that a whole stream plays exactly as the file does.
// (Over LCM between processes: plan_stream_netns_test.sh.)
#include <lcm/eventlog.h>

#include <string>
#include <utility>
#include <vector>

#include "rt_test_util.h"

extern "C" {
#include "pcc_plan_stream.h"
}

namespace {

using Event = std::pair<std::string, std::vector<uint8_t>>;

std::vector<Event> ReadPlan() {
  std::vector<Event> out;
  lcm_eventlog_t* log = lcm_eventlog_create(PCC_RT_PLAN, "r");
  if (log == nullptr) return out;
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log)) {
    const uint8_t* d = static_cast<const uint8_t*>(ev->data);
    out.emplace_back(ev->channel, std::vector<uint8_t>(d, d + ev->datalen));
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return out;
}

struct StreamFixture : RtFixture {
  std::vector<Event> events = ReadPlan();
  std::vector<double> pool2 = std::vector<double>(1 << 18);
  pcc_plan_store_t store{};
  pcc_plan_stream_t ps{};

  bool Start() {
    if (!Load() || events.size() < 30) return false;
    pcc_plan_store_init(&store, &cfg.arm, cfg.name, cfg.tick.m_p, 1000, pool2.data(), pool2.size());
    return pcc_plan_stream_init(&ps, &store) == PCC_RT_OK;
  }
  int Feed(size_t i) {
    const Event& e = events[i];
    return pcc_plan_stream_frame(&ps, e.first.c_str(), e.second.data(), static_cast<int>(e.second.size()));
  }
};

TEST(PlanStream, WholeStreamFillsTheStoreAsTheFileDoes) {
  StreamFixture fx;
  ASSERT_TRUE(fx.Start());
  // joined late: knots without a header are ignored, as are other channels
  for (size_t i = 1; i <= 3; ++i) EXPECT_EQ(fx.Feed(i), PCC_STREAM_WAIT_HEADER);
  const uint8_t state[4] = {0, 1, 2, 3};
  EXPECT_EQ(pcc_plan_stream_frame(&fx.ps, "PCC_JOINT_STATE", state, 4), PCC_STREAM_WAIT_HEADER);
  EXPECT_EQ(fx.ps.early_knots, 3);
  EXPECT_EQ(fx.ps.other_frames, 1);
  EXPECT_EQ(fx.ps.progress, 0);
  for (size_t i = 0; i + 1 < fx.events.size(); ++i) EXPECT_EQ(fx.Feed(i), PCC_STREAM_LOADING) << i;
  EXPECT_EQ(fx.Feed(fx.events.size() - 1), PCC_STREAM_COMPLETE);
  EXPECT_EQ(fx.ps.progress, static_cast<int64_t>(fx.events.size()));
  EXPECT_EQ(fx.Feed(0), PCC_STREAM_COMPLETE);  // a header after the end changes nothing
  EXPECT_EQ(pcc_plan_stream_timeout(&fx.ps, 1000), PCC_RT_OK);
  ASSERT_EQ(fx.store.knot_count, fx.plan.knot_count);
  EXPECT_EQ(fx.store.ring, 1);
  pcc_plan_player_t streamed;
  ASSERT_EQ(pcc_plan_player_init(&streamed, &fx.store, 0), PCC_RT_OK);
  for (int64_t k = 0; k <= fx.player.last; k += 97) {
    pcc_plan_point_t a = fx.At(k), b;
    ASSERT_EQ(pcc_plan_player_point(&streamed, k, &b), PCC_RT_OK);
    for (int i = 0; i < fx.plan.n_q; ++i) EXPECT_EQ(a.q[i], b.q[i]);
    for (int i = 0; i < fx.plan.m_x; ++i) EXPECT_EQ(a.x_dot[i], b.x_dot[i]);
  }
}

TEST(PlanStream, RefusesWithOneLine) {
  {
    StreamFixture fx;  // a lost knot
    ASSERT_TRUE(fx.Start());
    for (size_t i = 0; i <= 20; ++i) fx.Feed(i);
    EXPECT_EQ(fx.Feed(22), PCC_STREAM_FAILED);
    EXPECT_EQ(fx.ps.err, PCC_RT_ERR_GAP);
    EXPECT_STREQ(fx.ps.why, "plan stream: gap: knot 21 where 20 was due");
    EXPECT_EQ(fx.Feed(21), PCC_STREAM_FAILED);  // refused stays refused
  }
  {
    StreamFixture fx;  // a second header
    ASSERT_TRUE(fx.Start());
    for (size_t i = 0; i <= 10; ++i) fx.Feed(i);
    EXPECT_EQ(fx.Feed(0), PCC_STREAM_FAILED);
    EXPECT_EQ(fx.ps.err, PCC_RT_ERR_ORDER);
    EXPECT_EQ(std::string(fx.ps.why), "plan stream: a second header after 10 of " +
                                          std::to_string(fx.plan.knot_count) + " knots");
  }
  {
    StreamFixture fx;  // the header against the runtime's tick
    ASSERT_TRUE(fx.Load());
    pcc_plan_store_init(&fx.store, &fx.cfg.arm, fx.cfg.name, fx.cfg.tick.m_p, 500, fx.pool2.data(),
                        fx.pool2.size());
    ASSERT_EQ(pcc_plan_stream_init(&fx.ps, &fx.store), PCC_RT_OK);
    EXPECT_EQ(fx.Feed(0), PCC_STREAM_FAILED);
    EXPECT_EQ(fx.ps.err, PCC_RT_ERR_RATE);
    EXPECT_STREQ(fx.ps.why, "plan stream: checked for a 1000 us tick, the runtime ticks every 500 us");
  }
}

TEST(PlanStream, TimeoutsSayWhereTheStreamStopped) {
  {
    StreamFixture fx;
    ASSERT_TRUE(fx.Start());
    fx.Feed(1);
    fx.Feed(2);
    EXPECT_EQ(pcc_plan_stream_timeout(&fx.ps, 1500), PCC_RT_ERR_TRUNCATED);
    EXPECT_STREQ(fx.ps.why, "plan stream: no plan header within 1.5 s (2 knots without one ignored)");
    EXPECT_EQ(fx.ps.state, PCC_STREAM_FAILED);
  }
  {
    StreamFixture fx;
    ASSERT_TRUE(fx.Start());
    for (size_t i = 0; i <= 10; ++i) fx.Feed(i);
    EXPECT_EQ(pcc_plan_stream_timeout(&fx.ps, 10000), PCC_RT_ERR_TRUNCATED);
    EXPECT_EQ(std::string(fx.ps.why), "plan stream: stopped at knot 10 of " +
                                          std::to_string(fx.plan.knot_count) + " (nothing for 10 s)");
  }
  StreamFixture fx;
  ASSERT_TRUE(fx.Start());
  pcc_plan_stream_timeout(&fx.ps, 25);
  EXPECT_STREQ(fx.ps.why, "plan stream: no plan header within 0.025 s (0 knots without one ignored)");
}

}  // namespace
