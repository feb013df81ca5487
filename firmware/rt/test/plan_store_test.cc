// Plan store at its API boundaries: header and knot checks with their one-line reasons, the
// interpolant at the knots, the segment search, and the pool as a ring (the command-line tests
// cover the refusal of whole plan files).
#include <lcm/eventlog.h>

#include <cmath>
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "rt_test_util.h"

extern "C" {
#include "pcc_crc32.h"
#include "pcc_plan_arm.h"
#include "pcc_plan_header_t.h"
#include "pcc_plan_knot_t.h"
}

namespace {

std::vector<uint8_t> Encode(const pcc_plan_header_t& h) {
  std::vector<uint8_t> b(pcc_plan_header_t_encoded_size(&h));
  pcc_plan_header_t_encode(b.data(), 0, static_cast<int>(b.size()), &h);
  return b;
}

// A knot message with values v and its own CRC.
std::vector<uint8_t> EncodeKnot(int64_t index, double s, const std::vector<double>& v) {
  std::vector<uint8_t> b(31 + 8 * v.size());
  EXPECT_EQ(pcc_plan_knot_encode(b.data(), static_cast<int>(b.size()), index, s, v.data(), static_cast<int>(v.size()), nullptr),
            static_cast<int>(b.size()));
  return b;
}

// A valid header for the fixture's 3R-VSA arm: knots knots of one pass of 2 s, no ramp.
pcc_plan_header_t Header(const RtFixture& fx, int knots) {
  pcc_plan_header_t h{};
  h.format_version = PCC_PLAN_HEADER_T_FORMAT_VERSION;
  pcc_plan_header_set_arm(&h, &fx.cfg.arm, fx.cfg.name);
  h.m_p = 2;
  h.n_q = 6;
  h.m_x = 5;
  h.dt_us = 1000;
  h.knot_count = knots;
  h.s_end = 1.0;
  h.turns = 1;
  h.pass_s = 2.0;
  h.duration_s = 2.0;
  return h;
}

struct Small {
  RtFixture fx;
  std::vector<double> pool = std::vector<double>(4 * 34);  // four 3R-VSA knots
  pcc_plan_store_t st{};
  Small() { fx.Load(); }
  bool Start(pcc_plan_header_t h) {
    pcc_plan_store_init(&st, &fx.cfg.arm, fx.cfg.name, 2, 1000, pool.data(), pool.size());
    const std::vector<uint8_t> b = Encode(h);
    const int err = pcc_plan_store_header(&st, b.data(), static_cast<int>(b.size()));
    EXPECT_EQ(err, PCC_RT_OK) << st.why;
    return err == PCC_RT_OK;
  }
  int Knot(int64_t index, double s, const std::vector<double>& v = std::vector<double>(33, 0.25)) {
    const std::vector<uint8_t> b = EncodeKnot(index, s, v);
    return pcc_plan_store_knot(&st, b.data(), static_cast<int>(b.size()));
  }
};

// The runtime's writer of a knot gives the bytes of the generated LCM encoder.
TEST(PlanStore, KnotEncoderMatchesTheGeneratedOne) {
  std::vector<double> v(33);
  for (size_t i = 0; i < v.size(); ++i) v[i] = std::sin(1.0 + static_cast<double>(i)) * 1e3;
  pcc_plan_knot_t k{};
  k.index = 77;
  k.s = 0.4375;
  k.n_v = 33;
  k.v = v.data();
  uint8_t no_next = 0;
  k.next = &no_next;  // n_next = 0
  std::vector<uint8_t> gen(pcc_plan_knot_t_encoded_size(&k));
  pcc_plan_knot_t_encode(gen.data(), 0, static_cast<int>(gen.size()), &k);
  const std::vector<uint8_t> own = EncodeKnot(77, 0.4375, v);
  ASSERT_EQ(own.size(), gen.size());
  EXPECT_TRUE(std::equal(own.begin(), own.end() - 4, gen.begin()));
  // with the chain hash of a signed plan
  uint8_t next[PCC_PLAN_NEXT_LEN];
  for (int i = 0; i < PCC_PLAN_NEXT_LEN; ++i) next[i] = static_cast<uint8_t>(7 * i + 3);
  k.n_next = PCC_PLAN_NEXT_LEN;
  k.next = next;
  std::vector<uint8_t> gen_chained(pcc_plan_knot_t_encoded_size(&k)), own_chained(gen_chained.size());
  pcc_plan_knot_t_encode(gen_chained.data(), 0, static_cast<int>(gen_chained.size()), &k);
  ASSERT_EQ(pcc_plan_knot_encode(own_chained.data(), static_cast<int>(own_chained.size()), 77, 0.4375, v.data(), 33, next),
            static_cast<int>(gen_chained.size()));
  EXPECT_TRUE(std::equal(own_chained.begin(), own_chained.end() - 4, gen_chained.begin()));
  const uint32_t crc = pcc_crc32_update(0, own.data(), own.size() - 4);
  EXPECT_EQ(own[own.size() - 4], crc >> 24);
  EXPECT_EQ(own[own.size() - 1], crc & 0xff);
  uint8_t small[100];
  EXPECT_EQ(pcc_plan_knot_encode(small, sizeof small, 0, 0.0, v.data(), 33, nullptr), PCC_RT_ERR_ARG);
  EXPECT_EQ(pcc_plan_knot_encode(small, sizeof small, 0, 0.0, v.data(), 0, nullptr), PCC_RT_ERR_ARG);
}

TEST(PlanStore, CallOrderAndArgumentsAreChecked) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  double v[3 * (PCC_MAX_Q + PCC_MAX_X)];
  int64_t hint = 0;
  EXPECT_EQ(pcc_plan_store_eval(&fx.plan, NAN, &hint, v), PCC_RT_ERR_ARG);
  EXPECT_EQ(pcc_plan_store_eval(&fx.plan, 0.5, nullptr, v), PCC_RT_ERR_ARG);
  EXPECT_EQ(pcc_plan_store_header(&fx.plan, "x", 1), PCC_RT_ERR_ORDER);  // second header
  EXPECT_EQ(pcc_plan_store_set_ring(&fx.plan), PCC_RT_ERR_ORDER);       // after the header

  pcc_plan_store_t st;
  std::vector<double> pool(64);
  EXPECT_EQ(pcc_plan_store_init(&st, &fx.cfg.arm, "anthropomorphic-3r", 4, 1000, pool.data(), pool.size()),
            PCC_RT_ERR_ARG);  // m_p 4
  ASSERT_EQ(pcc_plan_store_init(&st, &fx.cfg.arm, fx.cfg.name, 2, 1000, pool.data(), pool.size()), PCC_RT_OK);
  const uint8_t junk[4] = {1, 2, 3, 4};
  EXPECT_EQ(pcc_plan_store_knot(&st, junk, 4), PCC_RT_ERR_ORDER);  // before the header
  EXPECT_EQ(pcc_plan_store_eval(&st, 0.0, &hint, v), PCC_RT_ERR_DRY);
  EXPECT_EQ(pcc_plan_store_header(&st, junk, 4), PCC_RT_ERR_DECODE);
  EXPECT_EQ(pcc_plan_store_finish(&st), PCC_RT_ERR_TRUNCATED);
  EXPECT_EQ(pcc_plan_store_covers(&st, 0.0), 0);
  EXPECT_EQ(pcc_plan_store_knot_at(&st, 0), nullptr);
}

TEST(PlanStore, HeaderChecksSayWhatIsWrong) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  std::vector<double> pool(2 * 34);  // two 3R-VSA knots
  auto refused = [&](const pcc_plan_header_t& h, int err, const std::string& why) {
    pcc_plan_store_t st;
    pcc_plan_store_init(&st, &fx.cfg.arm, fx.cfg.name, 2, 1000, pool.data(), pool.size());
    const std::vector<uint8_t> b = Encode(h);
    EXPECT_EQ(pcc_plan_store_header(&st, b.data(), static_cast<int>(b.size())), err) << st.why;
    EXPECT_EQ(std::string(st.why), why);
  };
  pcc_plan_header_t h = Header(fx, 3);
  refused(h, PCC_RT_ERR_FULL, "plan: 3 knots, the store holds 2 to 2");
  h = Header(fx, 2);
  h.format_version = 1;
  refused(h, PCC_RT_ERR_VERSION, "plan: format version 1, expected " + std::to_string(PCC_PLAN_HEADER_T_FORMAT_VERSION));
  h = Header(fx, 2);
  h.ramp_s = 3.0;  // longer than the one pass
  refused(h, PCC_RT_ERR_DIMS,
          "plan: pass 2 s, ramp 3 s, 1 turns, duration 2 s: need pass >= a tick, ramp in [0, turns pass], "
          "duration turns pass + ramp");
  h = Header(fx, 2);
  h.pass_s = h.duration_s = 1e-300;  // shorter than a tick
  refused(h, PCC_RT_ERR_DIMS,
          "plan: pass 1e-300 s, ramp 0 s, 1 turns, duration 1e-300 s: need pass >= a tick, ramp in [0, turns "
          "pass], duration turns pass + ramp");
  h = Header(fx, 2);
  h.pass_s = h.duration_s = 1e300;  // more ticks than a double counts
  refused(h, PCC_RT_ERR_DIMS,
          "plan: pass 1e+300 s, ramp 0 s, 1 turns, duration 1e+300 s: need pass >= a tick, ramp in [0, turns "
          "pass], duration turns pass + ramp");
  h = Header(fx, 2);
  h.turns = 2;  // a plan that holds one pass and is not periodic plays one
  refused(h, PCC_RT_ERR_DIMS,
          "plan: periodic 0, s_end 1, turns 2: expected periodic 0 with turns = s_end, or periodic 1 with s_end 1");
  h = Header(fx, 2);
  h.winding[0] = 2 * M_PI;
  refused(h, PCC_RT_ERR_DIMS, "plan: winding entry past n_q, or on a plan that is not periodic");
  h = Header(fx, 2);
  h.cost = NAN;
  refused(h, PCC_RT_ERR_NONFINITE, "plan: a header value is NaN or inf");
  h = Header(fx, 2);
  h.dt_us = 500;
  refused(h, PCC_RT_ERR_RATE, "plan: checked for a 500 us tick, the runtime ticks every 1000 us");
  // made for another arm: the store decides by name and CRC, the host's loaders name the field
  pcc_arm_t other = fx.cfg.arm;
  other.link_length[1] = 0.44;
  h = Header(fx, 2);
  pcc_plan_header_set_arm(&h, &other, "my-arm");
  char crcs[96];
  std::snprintf(crcs, sizeof crcs, "(crc %08x), the runtime's arm is 'anthropomorphic-3r' (crc %08x)",
                pcc_arm_crc32(&other), pcc_arm_crc32(&fx.cfg.arm));
  const std::string another = std::string("plan: made for arm 'my-arm' ") + crcs;
  refused(h, PCC_RT_ERR_ARM, another);
  pcc_plan_store_t st;
  pcc_plan_store_init(&st, &fx.cfg.arm, fx.cfg.name, 2, 1000, pool.data(), pool.size());
  const std::vector<uint8_t> b = Encode(h);
  ASSERT_EQ(pcc_plan_store_header(&st, b.data(), static_cast<int>(b.size())), PCC_RT_ERR_ARM);
  pcc_plan_arm_explain(st.why, sizeof st.why, b.data(), static_cast<int>(b.size()), st.arm, st.arm_name);
  EXPECT_EQ(std::string(st.why), another + ": link 2 length: plan 0.44, arm file 0.43");
  // a damaged arm block on a plan of this arm is not a refusal: name and CRC decide
  h = Header(fx, 2);
  h.arm_qc_max[0] = 11.0;
  const std::vector<uint8_t> d = Encode(h);
  std::vector<double> room(4 * 34);
  pcc_plan_store_init(&st, &fx.cfg.arm, fx.cfg.name, 2, 1000, room.data(), room.size());
  EXPECT_EQ(pcc_plan_store_header(&st, d.data(), static_cast<int>(d.size())), PCC_RT_OK) << st.why;
}

TEST(PlanStore, KnotChecksSayWhatIsWrong) {
  {
    Small sm;  // damaged on the way: its own CRC
    ASSERT_TRUE(sm.Start(Header(sm.fx, 3)));
    std::vector<uint8_t> b = EncodeKnot(0, 0.0, std::vector<double>(33, 0.25));
    b[40] ^= 0x10;
    EXPECT_EQ(pcc_plan_store_knot(&sm.st, b.data(), static_cast<int>(b.size())), PCC_RT_ERR_CRC);
    EXPECT_STREQ(sm.st.why, "plan: knot 0: its CRC does not match (damaged)");
  }
  {
    Small sm;  // wrong number of values for the arm
    ASSERT_TRUE(sm.Start(Header(sm.fx, 3)));
    EXPECT_EQ(sm.Knot(0, 0.0, std::vector<double>(30, 0.0)), PCC_RT_ERR_DECODE);
    EXPECT_STREQ(sm.st.why, "plan: knot 0 does not decode as pcc.plan_knot_t with 33 values (271 bytes)");
  }
  {
    Small sm;  // a lost knot, then s not increasing, then a NaN
    ASSERT_TRUE(sm.Start(Header(sm.fx, 3)));
    ASSERT_EQ(sm.Knot(0, 0.0), PCC_RT_OK);
    EXPECT_EQ(sm.Knot(2, 1.0), PCC_RT_ERR_GAP);
    EXPECT_STREQ(sm.st.why, "plan: gap: knot 2 where 1 was due");
    EXPECT_EQ(sm.Knot(1, 0.0), PCC_RT_ERR_GAP);
    EXPECT_STREQ(sm.st.why, "plan: knot 1 at s = 0: expected 0 first, increasing, 1 last");
    std::vector<double> v(33, 0.25);
    v[7] = NAN;
    EXPECT_EQ(sm.Knot(1, 0.5, v), PCC_RT_ERR_NONFINITE);
    EXPECT_STREQ(sm.st.why, "plan: knot 1: value is NaN or inf");
    ASSERT_EQ(sm.Knot(1, 0.5), PCC_RT_OK);
    EXPECT_EQ(sm.Knot(2, 0.9), PCC_RT_ERR_GAP);  // the last knot ends the path
    ASSERT_EQ(sm.Knot(2, 1.0), PCC_RT_OK);
    EXPECT_EQ(sm.Knot(3, 1.5), PCC_RT_ERR_GAP);
    EXPECT_STREQ(sm.st.why, "plan: more than the 3 knots the header announces");
    EXPECT_EQ(pcc_plan_store_finish(&sm.st), PCC_RT_ERR_CRC);  // header CRC 0
  }
  {
    Small sm;  // periodic: the last knot must be the first plus the winding
    pcc_plan_header_t h = Header(sm.fx, 2);
    h.periodic = 1;
    h.turns = 5;
    h.duration_s = 10.0;
    h.winding[0] = 2 * M_PI;
    ASSERT_TRUE(sm.Start(h));
    ASSERT_EQ(sm.Knot(0, 0.0), PCC_RT_OK);
    EXPECT_EQ(sm.Knot(1, 1.0), PCC_RT_ERR_GAP);
    EXPECT_STREQ(sm.st.why, "plan: periodic, but the last knot is not the first plus the winding");
    std::vector<double> v(33, 0.25);
    v[0] += 2 * M_PI;
    EXPECT_EQ(sm.Knot(1, 1.0, v), PCC_RT_OK);
  }
}

// At a knot the interpolant is the knot; between knots any hint finds the same segment.
TEST(PlanStore, EvaluatesTheKnotsAndFindsTheSegmentFromAnyHint) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  const pcc_plan_store_t& st = fx.plan;
  ASSERT_GT(st.knot_count, 20);
  const int nv = 3 * (st.n_q + st.m_x);
  double v[3 * (PCC_MAX_Q + PCC_MAX_X)], w[3 * (PCC_MAX_Q + PCC_MAX_X)];
  for (int64_t i = 0; i < st.knot_count; ++i) {
    const double* k = pcc_plan_store_knot_at(&st, i);
    ASSERT_NE(k, nullptr);
    int64_t hint = 0;
    ASSERT_EQ(pcc_plan_store_eval(&st, k[0], &hint, v), PCC_RT_OK);
    for (int j = 0; j < nv; ++j) EXPECT_NEAR(v[j], k[1 + j], 1e-12 * (1.0 + std::fabs(k[1 + j]))) << i << " " << j;
  }
  for (int r = 0; r < 200; ++r) {
    const double s = (r * 0.618034) - std::floor(r * 0.618034);
    int64_t h0 = 0, h1 = (r * 37) % (st.knot_count + 5) - 2;  // also hints outside the knots
    ASSERT_EQ(pcc_plan_store_eval(&st, s, &h0, v), PCC_RT_OK);
    ASSERT_EQ(pcc_plan_store_eval(&st, s, &h1, w), PCC_RT_OK);
    EXPECT_EQ(h0, h1);
    for (int j = 0; j < nv; ++j) EXPECT_EQ(v[j], w[j]);
    EXPECT_LE(pcc_plan_store_knot_at(&st, h0)[0], s);
    EXPECT_GE(pcc_plan_store_knot_at(&st, h0 + 1)[0], s);
  }
  int64_t hint = 0;  // outside [0, s_end]: the ends
  ASSERT_EQ(pcc_plan_store_eval(&st, 7.0, &hint, v), PCC_RT_OK);
  const double* last = pcc_plan_store_knot_at(&st, st.knot_count - 1);
  for (int j = 0; j < nv; ++j) EXPECT_NEAR(v[j], last[1 + j], 1e-12 * (1.0 + std::fabs(last[1 + j])));
}

// A pool of 4 knots as a ring carries the whole plan when the player releases what it passed;
// it refuses a knot it has no room for, and says when the plan has not arrived that far.
TEST(PlanStore, RingCarriesAPlanLongerThanItself) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  std::vector<std::vector<uint8_t>> frames;
  lcm_eventlog_t* log = lcm_eventlog_create(PCC_RT_PLAN, "r");
  ASSERT_NE(log, nullptr);
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log)) {
    const uint8_t* d = static_cast<const uint8_t*>(ev->data);
    frames.emplace_back(d, d + ev->datalen);
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  std::vector<double> pool(4 * 34);
  pcc_plan_store_t ring;
  pcc_plan_store_init(&ring, &fx.cfg.arm, fx.cfg.name, 2, 1000, pool.data(), pool.size());
  ASSERT_EQ(pcc_plan_store_set_ring(&ring), PCC_RT_OK);
  ASSERT_EQ(pcc_plan_store_header(&ring, frames[0].data(), static_cast<int>(frames[0].size())), PCC_RT_OK) << ring.why;
  const int64_t n = ring.knot_count;
  ASSERT_GT(n, 8);
  auto push = [&](int64_t i) {
    return pcc_plan_store_knot(&ring, frames[1 + i].data(), static_cast<int>(frames[1 + i].size()));
  };
  for (int64_t i = 0; i < 4; ++i) ASSERT_EQ(push(i), PCC_RT_OK) << ring.why;
  EXPECT_EQ(push(4), PCC_RT_ERR_FULL);
  EXPECT_STREQ(ring.why, "plan: knot 4: the ring of 4 knots is full (the stream is too far ahead)");
  double v[3 * (PCC_MAX_Q + PCC_MAX_X)], w[3 * (PCC_MAX_Q + PCC_MAX_X)];
  int64_t hint = 0, hint_whole = 0;
  const double s_far = pcc_plan_store_knot_at(&fx.plan, 5)[0];
  EXPECT_EQ(pcc_plan_store_eval(&ring, s_far, &hint, v), PCC_RT_ERR_DRY);
  EXPECT_EQ(pcc_plan_store_covers(&ring, s_far), 0);
  // play on: evaluate between knots i and i + 1, release what lies before, take the next
  int64_t next = 4;
  for (int64_t i = 0; i + 1 < n; ++i) {
    const double a = pcc_plan_store_knot_at(&fx.plan, i)[0], b = pcc_plan_store_knot_at(&fx.plan, i + 1)[0];
    const double s = 0.5 * (a + b);
    ASSERT_EQ(pcc_plan_store_eval(&ring, s, &hint, v), PCC_RT_OK) << i;
    ASSERT_EQ(pcc_plan_store_eval(&fx.plan, s, &hint_whole, w), PCC_RT_OK);
    for (int j = 0; j < 33; ++j) ASSERT_EQ(v[j], w[j]);
    pcc_plan_store_release(&ring, hint);
    while (next < n && next - ring.first < ring.capacity) ASSERT_EQ(push(next++), PCC_RT_OK) << ring.why;
  }
  EXPECT_EQ(pcc_plan_store_finish(&ring), PCC_RT_OK) << ring.why;
  EXPECT_EQ(ring.first, n - 2);
  // released knots are gone: s before the oldest held one is refused
  EXPECT_EQ(pcc_plan_store_eval(&ring, 0.0, &hint, v), PCC_RT_ERR_ORDER);
}

}  // namespace
