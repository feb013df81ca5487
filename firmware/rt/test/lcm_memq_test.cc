// The LCM transport in process (memq://): the test publishes joint states and a task offset on
// the runtime's own LCM instance and reads back commands and status.
#include <lcm/lcm.h>

#include <cstring>
#include <vector>

#include "rt_test_util.h"

extern "C" {
#include "pcc_actuator_cmd_t.h"
#include "pcc_joint_state_t.h"
#include "pcc_rt_status_t.h"
#include "pcc_task_offset_t.h"
}

namespace {

struct Received {
  int commands = 0, status = 0;
  pcc_actuator_cmd_t cmd{};
  pcc_rt_status_t st{};
};

void OnFrame(const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
  auto* r = static_cast<Received*>(user);
  if (std::strcmp(channel, PCC_CH_ACTUATOR_CMD) == 0 &&
      pcc_actuator_cmd_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &r->cmd) > 0) {
    r->commands++;
  } else if (std::strcmp(channel, PCC_CH_RT_STATUS) == 0 &&
             pcc_rt_status_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &r->st) > 0) {
    r->status++;
  }
}

template <typename T, typename Enc>
void Publish(lcm_t* lcm, const char* ch, const T& msg, Enc encode) {
  uint8_t buf[PCC_TRANSPORT_MAX_FRAME];
  const int len = encode(buf, 0, sizeof buf, &msg);
  ASSERT_GT(len, 0);
  ASSERT_EQ(lcm_publish(lcm, ch, buf, static_cast<unsigned>(len)), 0);
}

TEST(LcmTransport, MemqRoundTripWithATaskOffset) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  pcc_transport_lcm_t lcm{};
  ASSERT_EQ(pcc_transport_lcm_ops.open(&lcm, "memq://"), PCC_RT_OK);
  Received got;
  lcm_subscribe(lcm.lcm, PCC_CH_ACTUATOR_CMD, OnFrame, &got);
  lcm_subscribe(lcm.lcm, PCC_CH_RT_STATUS, OnFrame, &got);
  pcc_sup_cfg_t sup;
  pcc_sup_cfg_default(&sup);
  pcc_runtime_t rt;
  ASSERT_EQ(pcc_runtime_init(&rt, &fx.player, &fx.cfg.tick, &sup, &pcc_transport_lcm_ops, &lcm),
            PCC_RT_OK);
  pcc_task_offset_t off{};
  off.seq = 1;
  off.n_x = fx.plan.m_x;
  off.dx[0] = 0.005;
  Publish(lcm.lcm, PCC_CH_TASK_OFFSET, off, pcc_task_offset_t_encode);
  const int ticks = 600;
  for (int k = 0; k < ticks; ++k) {
    pcc_joint_state_t s{};
    s.seq = k + 1;
    s.n_q = fx.plan.n_q;
    for (int i = 0; i < fx.plan.n_q; ++i) s.q[i] = rt.tick.q_cmd[i];
    Publish(lcm.lcm, PCC_CH_JOINT_STATE, s, pcc_joint_state_t_encode);
    ASSERT_EQ(pcc_runtime_process(&rt, 1000), PCC_SUP_RUN) << "tick " << k;
  }
  lcm_handle_timeout(lcm.lcm, 0);  // the last tick's frames
  EXPECT_EQ(rt.have_offset, 1);
  EXPECT_EQ(rt.bad_frames, 0);
  EXPECT_GE(got.commands, ticks - 1);
  EXPECT_GE(got.status, ticks - 1);
  EXPECT_EQ(got.cmd.n_q, fx.plan.n_q);
  EXPECT_EQ(got.st.state, PCC_SUP_RUN);
  EXPECT_LT(got.st.task_error, 1e-6);  // the runtime's own error to the shifted task
  pcc_transport_lcm_ops.close(&lcm);
}

}  // namespace

// With --auth-key: forged, unauthenticated and replayed states are refused by the transport and
// counted, never delivered; to the runtime they are silence, so it holds once the genuine states
// stop (the stale-state watchdog, not a bad frame) and resumes when they come back.
TEST(LcmTransport, ForgedStatesAreSilenceAndHoldAfterTheWatchdog) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  uint8_t key[PCC_KEY_LEN], other[PCC_KEY_LEN];
  std::memset(key, 1, sizeof key);
  std::memset(other, 2, sizeof other);
  pcc_msg_auth_t rt_auth, plant, forger;
  ASSERT_EQ(pcc_msg_auth_init(&rt_auth, key, 0, PCC_AUTH_WINDOW_US_DEFAULT), PCC_AUTH_OK);
  ASSERT_EQ(pcc_msg_auth_init(&plant, key, 0, PCC_AUTH_WINDOW_US_DEFAULT), PCC_AUTH_OK);
  ASSERT_EQ(pcc_msg_auth_init(&forger, other, 0, PCC_AUTH_WINDOW_US_DEFAULT), PCC_AUTH_OK);
  pcc_transport_lcm_t lcm{};
  lcm.auth = &rt_auth;
  ASSERT_EQ(pcc_transport_lcm_ops.open(&lcm, "memq://"), PCC_RT_OK);
  Received got;
  lcm_subscribe(lcm.lcm, PCC_CH_RT_STATUS, OnFrame, &got);
  pcc_sup_cfg_t sup;
  pcc_sup_cfg_default(&sup);
  pcc_runtime_t rt;
  ASSERT_EQ(pcc_runtime_init(&rt, &fx.player, &fx.cfg.tick, &sup, &pcc_transport_lcm_ops, &lcm), PCC_RT_OK);
  rt.auth_refused = &rt_auth.refused_total;
  int64_t seq = 0;
  std::vector<uint8_t> last_genuine;
  auto state = [&](pcc_msg_auth_t* a) {
    pcc_joint_state_t s{};
    s.seq = ++seq;
    s.n_q = fx.plan.n_q;
    for (int i = 0; i < fx.plan.n_q; ++i) s.q[i] = rt.tick.q_cmd[i];
    std::vector<uint8_t> b(PCC_TRANSPORT_MAX_FRAME + PCC_AUTH_TRAILER_LEN);
    int len = pcc_joint_state_t_encode(b.data(), 0, PCC_TRANSPORT_MAX_FRAME, &s);
    if (a) len = pcc_msg_auth_seal(a, PCC_CH_JOINT_STATE, b.data(), len, pcc_msg_auth_now_us(), b.data(), static_cast<int>(b.size()));
    b.resize(static_cast<size_t>(len));
    return b;
  };
  auto publish = [&](const std::vector<uint8_t>& b) {
    ASSERT_EQ(lcm_publish(lcm.lcm, PCC_CH_JOINT_STATE, b.data(), static_cast<unsigned>(b.size())), 0);
  };
  for (int k = 0; k < 50; ++k) {
    publish(last_genuine = state(&plant));
    ASSERT_EQ(pcc_runtime_process(&rt, 1000), PCC_SUP_RUN) << k;
  }
  int ticks = 0, st = PCC_SUP_RUN;
  while (st == PCC_SUP_RUN && ticks < 100) {
    publish(state(&forger));   // another key
    publish(state(nullptr));   // no trailer
    publish(last_genuine);     // a replay
    st = pcc_runtime_process(&rt, 1000);
    ++ticks;
  }
  EXPECT_EQ(st, PCC_SUP_HOLD);
  EXPECT_EQ(ticks, sup.stale_ticks);
  EXPECT_EQ(rt.sup.reason, PCC_SUP_REASON_STALE);
  EXPECT_EQ(rt.bad_frames, 0);
  EXPECT_EQ(rt.states_received, 50);
  EXPECT_EQ(rt_auth.refused_total, 3 * ticks);
  EXPECT_EQ(rt_auth.refused[-PCC_AUTH_ERR_TAG], ticks);
  EXPECT_EQ(rt_auth.refused[-PCC_AUTH_ERR_MISSING], ticks);
  EXPECT_EQ(rt_auth.refused[-PCC_AUTH_ERR_REPLAY], ticks);
  for (int k = 0; k < 100; ++k) {
    publish(state(&plant));
    st = pcc_runtime_process(&rt, 1000);
  }
  EXPECT_EQ(st, PCC_SUP_RUN);
  lcm_handle_timeout(lcm.lcm, 0);
  EXPECT_EQ(got.st.auth_refused, 3 * ticks);  // the status carries the count
  pcc_transport_lcm_ops.close(&lcm);
}
