// The CAN transport (pcc_transport_can.c) without a CAN kernel: the runtime's descriptor is one
// end of a socketpair(AF_UNIX, SOCK_SEQPACKET), which carries struct can_frame / canfd_frame
// bytes per message as a raw CAN socket does; the other end is a plant made of the codec (its
// plant-role receiver and pcc_can_encode_state), a perfect one that reports phi_p as the link
// angle. Runtime and plant are ticked in lock step, 1 ms each.
#include <fcntl.h>
#include <sodium.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include "rt_test_util.h"

extern "C" {
#include "pcc_actuator_cmd_t.h"
#include "pcc_can_e2e.h"
#include "pcc_can_socket.h"
#include "pcc_joint_state_t.h"
#include "pcc_transport_can.h"
}

namespace {

// The runtime's own commands, as it handed them to the transport.
std::vector<pcc_actuator_cmd_t>* g_sent = nullptr;

int RecordingSend(void* ctx, const char* channel, const void* buf, int len) {
  pcc_actuator_cmd_t c;
  if (g_sent && std::strcmp(channel, PCC_CH_ACTUATOR_CMD) == 0 && pcc_actuator_cmd_t_decode(buf, 0, len, &c) > 0) {
    g_sent->push_back(c);
  }
  return pcc_transport_can_ops.send(ctx, channel, buf, len);
}

const pcc_transport_ops_t kRecordingOps = {"can-recorded", pcc_transport_can_ops.open, pcc_transport_can_ops.poll,
                                           RecordingSend, pcc_transport_can_ops.close};

int OpenPair(void* user, const char*, pcc_can_mode_t, pcc_can_role_t) { return *static_cast<int*>(user); }

int OpenFails(void*, const char*, pcc_can_mode_t, pcc_can_role_t) { return -EAFNOSUPPORT; }

// Authenticated FD: HMAC-SHA256 with a fixed key, freshness from a fixed clock.
void Hmac(void* user, const uint8_t* msg, int len, uint8_t* out) {
  crypto_auth_hmacsha256(out, msg, static_cast<unsigned long long>(len), static_cast<const uint8_t*>(user));
}

constexpr uint64_t kClockUs = 1700000000000000ull;  // 2023-11-14 in microseconds

// A clock that advances 1 ms per reading.
uint64_t StepClock(void* user) { return *static_cast<uint64_t*>(user) += 1000; }

struct Keys {
  uint8_t good[PCC_CAN_SECOC_KEY_LEN], other[PCC_CAN_SECOC_KEY_LEN];
  Keys() {
    for (int i = 0; i < PCC_CAN_SECOC_KEY_LEN; ++i) {
      good[i] = static_cast<uint8_t>(0x11 * i + 3);
      other[i] = static_cast<uint8_t>(0x11 * i + 4);
    }
  }
};

struct Plant {
  int fd = -1;
  pcc_can_cfg_t cfg{};
  pcc_can_rx_t rx{};
  bool answer = true, heartbeats = true, corrupt_next = false, forge = false;
  pcc_can_secoc_t sec{};          // the plant's key (authenticated FD)
  pcc_can_secoc_t forger{};       // an attacker's frames: another key
  uint64_t fv = kClockUs;         // the plant's freshness
  int64_t forged = 0;
  int64_t periods = 0;
  unsigned hb_counter[PCC_MAX_JOINTS] = {};
  std::vector<pcc_can_cmd_t> cmds;

  void Init(int f, pcc_can_mode_t mode, int n_p, uint8_t* key = nullptr, uint8_t* other = nullptr) {
    fd = f;
    cfg = {mode, n_p, key != nullptr ? 1 : 0};
    pcc_can_rx_cfg_t rc{};
    rc.can = cfg;
    if (key != nullptr) {
      sec = {Hmac, key};
      forger = {Hmac, other};
      rc.secoc = sec;
      rc.fv_start = kClockUs - 1000000;  // the runtime's clock is 1 s ahead of ours at most
    }
    rc.role = PCC_CAN_ROLE_PLANT;
    rc.period_us = 1000;
    rc.hb_timeout_us = 250000;
    ASSERT_EQ(pcc_can_rx_init(&rx, &rc), PCC_CAN_OK);
  }
  void Write(const pcc_can_frame_t& f) { ASSERT_EQ(pcc_can_socket_write(fd, &f), 0); }
  void Answer(const pcc_can_cmd_t& c) {
    pcc_can_state_t s{};
    s.seq = c.tick;
    s.n_q = c.n_q;
    const int n = c.n_q / 2;
    for (int j = 0; j < n; ++j) s.q[j] = c.phi[j];
    for (int i = 0; i < c.n_q; ++i) s.phi[i] = c.phi[i];
    pcc_can_frame_t f[PCC_CAN_MAX_FRAMES];
    const int k = pcc_can_encode_state(&cfg, &s, f);
    ASSERT_GT(k, 0);
    if (corrupt_next) f[k - 1].data[5] ^= 0x10, corrupt_next = false;  // one bit of the last frame
    if (cfg.auth) {
      if (forge) {  // before the genuine answer: an attacker's state, far off, same counter
        pcc_can_frame_t bad[PCC_CAN_MAX_FRAMES];
        for (int j = 0; j < n; ++j) s.q[j] = s.phi[j] = 1.5;
        ASSERT_EQ(pcc_can_encode_state(&cfg, &s, bad), 1);
        ASSERT_EQ(pcc_can_secoc_protect(&forger, fv + 500, &bad[0]), PCC_CAN_OK);
        Write(bad[0]);
        ++forged;
      }
      ASSERT_EQ(pcc_can_secoc_protect(&sec, fv, &f[0]), PCC_CAN_OK);
      fv += 1000;
    }
    for (int i = 0; i < k; ++i) Write(f[i]);
  }
  // One period: every waiting frame, each complete command answered, heartbeats every 100 ms.
  void Period() {
    for (;;) {
      pcc_can_frame_t f;
      pcc_can_errframe_t e;
      const int r = pcc_can_socket_read(fd, &f, &e);
      ASSERT_GE(r, 0);
      if (r == PCC_CAN_IO_NONE) break;
      if (r == PCC_CAN_IO_FRAME && pcc_can_rx_frame(&rx, &f) == PCC_CAN_RX_CMD) {
        cmds.push_back(rx.cmd);
        if (answer) Answer(rx.cmd);
      }
    }
    if (heartbeats && periods % 100 == 0) {
      const int nodes = cfg.mode == PCC_CAN_FD ? 1 : cfg.n_p;
      for (int j = 0; j < nodes; ++j) {
        const pcc_can_heartbeat_t hb = {static_cast<uint8_t>(j + 1), PCC_CAN_NMT_OPERATIONAL, 1, 0};
        pcc_can_frame_t f;
        ASSERT_EQ(pcc_can_encode_heartbeat(&hb, hb_counter[j]++, &f), 1);
        Write(f);
      }
    }
    pcc_can_rx_process(&rx, 1000);
    ++periods;
  }
  // A controller's error frame, as the kernel hands it to a socket with an error mask.
  void ErrorFrame(uint32_t classes, uint8_t crtl) {
    struct can_frame cf {};
    cf.can_id = CAN_ERR_FLAG | classes;
    cf.len = CAN_ERR_DLC;
    cf.data[1] = crtl;
    ASSERT_EQ(write(fd, &cf, sizeof cf), static_cast<ssize_t>(sizeof cf));
  }
};

struct CanLoop : ::testing::Test {
  RtFixture fx;
  int sv[2] = {-1, -1};
  pcc_transport_can_t can{};
  pcc_runtime_t rt{};
  Plant plant;
  std::vector<pcc_actuator_cmd_t> sent;

  Keys keys;
  uint64_t clock_us = kClockUs;

  void Start(pcc_can_mode_t mode, bool auth = false) {
    ASSERT_TRUE(fx.Load());
    ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, sv), 0);
    ASSERT_EQ(pcc_transport_can_init(&can, &fx.cfg.arm, mode, 1000), PCC_RT_OK);
    can.open_fn = OpenPair;
    can.open_user = &sv[0];
    if (auth) {
      ASSERT_EQ(pcc_transport_can_set_key(&can, keys.good), PCC_RT_OK);
      can.fv_clock = StepClock;
      can.fv_clock_user = &clock_us;
    }
    ASSERT_EQ(kRecordingOps.open(&can, "pair"), PCC_RT_OK);
    plant.Init(sv[1], mode, fx.cfg.arm.n_joints, auth ? keys.good : nullptr, keys.other);
    pcc_sup_cfg_t sup;
    pcc_sup_cfg_default(&sup);
    ASSERT_EQ(pcc_runtime_init(&rt, &fx.player, &fx.cfg.tick, &sup, &kRecordingOps, &can), PCC_RT_OK);
    g_sent = &sent;
  }
  void TearDown() override {
    g_sent = nullptr;
    kRecordingOps.close(&can);  // closes sv[0]
    if (sv[1] >= 0) close(sv[1]);
  }
  // One runtime tick, then one plant period; the runtime's state.
  int Tick() {
    const int s = pcc_runtime_process(&rt, 1000);
    plant.Period();
    return s;
  }
  // Ticks until RUN (at most 10).
  void UntilRun() {
    for (int k = 0; k < 10 && rt.sup.state != PCC_SUP_RUN; ++k) Tick();
    ASSERT_EQ(rt.sup.state, PCC_SUP_RUN);
  }
};

// phi decoded by the plant against what the runtime sent, tick by tick.
double MaxCmdDiff(const std::vector<pcc_actuator_cmd_t>& sent, const std::vector<pcc_can_cmd_t>& got,
                  int64_t* matched) {
  double worst = 0.0;
  *matched = 0;
  for (const pcc_can_cmd_t& g : got) {
    if (g.tick < 0 || g.tick >= static_cast<int64_t>(sent.size())) continue;
    const pcc_actuator_cmd_t& s = sent[static_cast<size_t>(g.tick)];
    EXPECT_EQ(s.tick, g.tick);
    EXPECT_EQ(s.n_q, g.n_q);
    for (int i = 0; i < g.n_q; ++i) worst = std::fmax(worst, std::fabs(g.phi[i] - s.phi[i]));
    ++*matched;
  }
  return worst;
}

double Lsb(pcc_can_mode_t mode, int vsa) { return pcc_can_field_lsb(pcc_can_field(mode, vsa)); }

TEST_F(CanLoop, PlaysThePlanWithCommandsWithinTheCodecsQuantization) {
  Start(PCC_CAN_CLASSIC);
  const int ticks = static_cast<int>((fx.player.last + 1)) + 100;
  for (int k = 0; k < ticks; ++k) ASSERT_GE(Tick(), 0);
  EXPECT_EQ(rt.sup.state, PCC_SUP_RUN);
  EXPECT_EQ(rt.bad_frames, 0);
  EXPECT_EQ(rt.plan_index, fx.player.last);
  int64_t matched = 0;
  // classic: phi_p LSB 2^-13, phi_c LSB 2^-15 rad; the larger half-LSB bounds both
  const double diff = MaxCmdDiff(sent, plant.cmds, &matched);
  EXPECT_EQ(matched, ticks);
  EXPECT_LE(diff, Lsb(PCC_CAN_CLASSIC, 0) / 2 + 1e-12);
  std::printf("classic: %lld commands, max |phi_can - phi_rt| %.3g rad (LSB/2 %.3g)\n",
              static_cast<long long>(matched), diff, Lsb(PCC_CAN_CLASSIC, 0) / 2);
  // every command frame and state frame arrived, nothing refused
  EXPECT_EQ(plant.rx.stats.hold, 0);
  EXPECT_EQ(plant.rx.stats.lost, 0);
  EXPECT_EQ(can.rx.stats.hold, 0);
  EXPECT_EQ(can.rx.stats.lost, 0);
  EXPECT_EQ(can.stats.tx_drop, 0);
  EXPECT_EQ(can.stats.states, ticks - 1);  // the last tick's state is still on its way
  // 2 command frames per tick, heartbeats: at tick 0 (INIT), at RUN, then every 100 ms of ticks
  const int64_t hb = can.stats.heartbeats_tx;
  EXPECT_EQ(can.stats.frames_tx, 2 * ticks + hb);
  EXPECT_GE(hb, ticks / 100);
  EXPECT_LE(hb, ticks / 100 + 2);
}

TEST_F(CanLoop, FdModeCarriesTheFinerFields) {
  Start(PCC_CAN_FD);
  for (int k = 0; k < 500; ++k) ASSERT_GE(Tick(), 0);
  EXPECT_EQ(rt.sup.state, PCC_SUP_RUN);
  EXPECT_EQ(rt.bad_frames, 0);
  int64_t matched = 0;
  const double diff = MaxCmdDiff(sent, plant.cmds, &matched);
  EXPECT_EQ(matched, 500);
  EXPECT_LE(diff, Lsb(PCC_CAN_FD, 0) / 2 + 1e-12);  // 7.6e-6 rad
  EXPECT_EQ(can.stats.frames_tx, 500 + can.stats.heartbeats_tx);  // one FD frame per tick
}

// Authenticated FD: the plan plays; an attacker's state before every genuine one (another key,
// the same counter) is refused and counted each time and never moves the arm's state or HOLDs.
TEST_F(CanLoop, FdWithAKeyRefusesForgedStatesAndKeepsRunning) {
  ASSERT_GE(sodium_init(), 0);
  Start(PCC_CAN_FD, true);
  for (int k = 0; k < 200; ++k) ASSERT_GE(Tick(), 0);
  EXPECT_EQ(rt.sup.state, PCC_SUP_RUN);
  EXPECT_EQ(can.stats.auth_refused, 0);
  EXPECT_EQ(plant.rx.stats.auth_mac + plant.rx.stats.auth_fresh, 0);
  EXPECT_EQ(plant.rx.stats.hold, 0);
  EXPECT_EQ(plant.cmds.size(), 200u);  // every SYNC verified
  plant.forge = true;
  const int64_t states = can.stats.states;
  for (int k = 0; k < 300; ++k) ASSERT_EQ(Tick(), PCC_SUP_RUN) << k;
  EXPECT_EQ(plant.forged, 300);
  EXPECT_EQ(can.rx.stats.auth_mac, 299);  // the last forgery is still on its way
  EXPECT_EQ(can.stats.auth_refused, 299);
  EXPECT_EQ(can.stats.states - states, 300);  // every genuine one, none of the forged
  EXPECT_EQ(can.rx.stats.hold, 0);
  EXPECT_EQ(can.stats.hold_polls, 0);
  EXPECT_EQ(rt.bad_frames, 0);
  int64_t matched = 0;
  EXPECT_LE(MaxCmdDiff(sent, plant.cmds, &matched), Lsb(PCC_CAN_FD, 0) / 2 + 1e-12);
  EXPECT_EQ(matched, 500);
  // the forged q = 1.5 never arrived: the last state is the plant's answer to the last command
  EXPECT_LT(std::fabs(can.rx.state.q[0] - plant.cmds[498].phi[0]), Lsb(PCC_CAN_FD, 0));
  EXPECT_NE(can.rx.state.q[0], 1.5);
}

TEST_F(CanLoop, BusOffHoldsWithinOneTickUntilTheControllerRestarts) {
  Start(PCC_CAN_CLASSIC);
  UntilRun();
  for (int k = 0; k < 50; ++k) Tick();
  plant.ErrorFrame(CAN_ERR_BUSOFF, 0);
  EXPECT_EQ(Tick(), PCC_SUP_HOLD);  // the tick that reads it
  EXPECT_EQ(rt.sup.reason, PCC_SUP_REASON_BAD_FRAME);
  EXPECT_EQ(can.stats.bus_off, 1);
  EXPECT_EQ(can.stats.err_frames, 1);
  for (int k = 0; k < 300; ++k) EXPECT_EQ(Tick(), PCC_SUP_HOLD);  // latched: the bus is gone
  plant.ErrorFrame(CAN_ERR_RESTARTED, 0);
  int ticks = 0;
  while (Tick() != PCC_SUP_RUN && ticks < 1000) ++ticks;
  EXPECT_EQ(can.stats.restarted, 1);
  // back after resume_ticks (100) clean ticks
  EXPECT_GE(ticks, 99);
  EXPECT_LE(ticks, 101);
}

TEST_F(CanLoop, ErrorPassiveHoldsUntilErrorActive) {
  Start(PCC_CAN_CLASSIC);
  UntilRun();
  plant.ErrorFrame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  EXPECT_EQ(Tick(), PCC_SUP_HOLD);
  EXPECT_EQ(can.stats.err_passive, 1);
  for (int k = 0; k < 150; ++k) EXPECT_EQ(Tick(), PCC_SUP_HOLD);
  plant.ErrorFrame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE);
  for (int k = 0; k < 102; ++k) Tick();
  EXPECT_EQ(rt.sup.state, PCC_SUP_RUN);
  // a warning level alone (no passive) is counted, not held
  plant.ErrorFrame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING);
  EXPECT_EQ(Tick(), PCC_SUP_RUN);
  EXPECT_EQ(can.stats.err_frames, 3);
}

TEST_F(CanLoop, ACorruptedFrameIsCountedAndHolds) {
  Start(PCC_CAN_CLASSIC);
  UntilRun();
  plant.corrupt_next = true;
  Tick();                            // the plant answers this tick's command with a bad frame
  EXPECT_EQ(Tick(), PCC_SUP_HOLD);   // the runtime reads it in its next tick
  EXPECT_EQ(can.rx.stats.bad_crc, 1);
  EXPECT_EQ(can.rx.stats.hold, 1);
  EXPECT_EQ(can.stats.hold_polls, 1);
  EXPECT_EQ(rt.bad_frames, 1);
}

TEST_F(CanLoop, SilenceHoldsAfterTheStaleLimitAndTimesTheHeartbeatOut) {
  Start(PCC_CAN_CLASSIC);
  UntilRun();
  for (int k = 0; k < 30; ++k) Tick();
  plant.answer = false;
  plant.heartbeats = false;
  int ticks = 0;
  while (Tick() == PCC_SUP_RUN && ticks < 100) ++ticks;
  // stale_ticks = 20: the state of the last answered command arrives in the first silent tick
  EXPECT_GE(ticks, 20);
  EXPECT_LE(ticks, 21);
  EXPECT_EQ(rt.sup.reason, PCC_SUP_REASON_STALE);
  for (int k = 0; k < 300; ++k) Tick();
  EXPECT_EQ(can.rx.stats.hb_timeout, 3);  // the three drives, 250 ms after their last heartbeat
}

TEST_F(CanLoop, AFullTransmitQueueDropsFramesWithoutBlocking) {
  Start(PCC_CAN_CLASSIC);
  int small = 1;  // the kernel's minimum send buffer
  ASSERT_EQ(setsockopt(sv[0], SOL_SOCKET, SO_SNDBUF, &small, sizeof small), 0);
  plant.answer = false;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 2000; ++k) pcc_runtime_process(&rt, 1000);  // nobody reads the plant's end
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(can.stats.tx_drop, 0);
  EXPECT_EQ(can.stats.tx_err, 0);
  EXPECT_EQ(can.stats.frames_tx + can.stats.tx_drop, 2 * 2000 + can.stats.heartbeats_tx);
  EXPECT_LT(s, 2.0);  // 2000 ticks of computing only: no send waited
}

TEST(CanTransport, OpenFailureKeepsTheErrno) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  pcc_transport_can_t can;
  ASSERT_EQ(pcc_transport_can_init(&can, &fx.cfg.arm, PCC_CAN_CLASSIC, 1000), PCC_RT_OK);
  can.open_fn = OpenFails;
  EXPECT_EQ(pcc_transport_can_ops.open(&can, "vcan0"), PCC_RT_ERR_IO);
  EXPECT_EQ(can.open_errno, EAFNOSUPPORT);
  EXPECT_EQ(can.fd, -1);
  // the real socket on this machine: no CAN in the kernel (EAFNOSUPPORT), or no vcan0 (ENODEV)
  const int fd = pcc_can_socket_open("vcan0", PCC_CAN_CLASSIC, PCC_CAN_ROLE_RUNTIME);
  if (fd >= 0) {
    close(fd);
    GTEST_SKIP() << "this kernel has a vcan0";
  }
  EXPECT_TRUE(fd == -EAFNOSUPPORT || fd == -ENODEV) << std::strerror(-fd);
}

// The receiver of the transport alone: frames written into the socketpair, the states delivered.
struct Delivered {
  std::vector<pcc_joint_state_t> states;
  static void Fn(void* user, const char* channel, const void* buf, int len) {
    pcc_joint_state_t js;
    if (std::strcmp(channel, PCC_CH_JOINT_STATE) == 0 && pcc_joint_state_t_decode(buf, 0, len, &js) > 0) {
      static_cast<Delivered*>(user)->states.push_back(js);
    }
  }
};

TEST(CanTransport, ForgedFdFramesAreRefusedCountedAndNeverDelivered) {
  ASSERT_GE(sodium_init(), 0);
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  Keys keys;
  int sv[2];
  ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, sv), 0);
  pcc_transport_can_t can;
  ASSERT_EQ(pcc_transport_can_init(&can, &fx.cfg.arm, PCC_CAN_FD, 1000), PCC_RT_OK);
  can.open_fn = OpenPair;
  can.open_user = &sv[0];
  uint64_t clock_us = kClockUs;
  can.fv_clock = StepClock;
  can.fv_clock_user = &clock_us;
  ASSERT_EQ(pcc_transport_can_set_key(&can, keys.good), PCC_RT_OK);
  ASSERT_EQ(pcc_transport_can_ops.open(&can, "pair"), PCC_RT_OK);
  EXPECT_EQ(pcc_transport_can_set_key(&can, keys.good), PCC_RT_ERR_ARG);  // open already
  EXPECT_NE(std::strstr(can.key_error, "before open"), nullptr);
  const int n = fx.cfg.arm.n_joints;
  const pcc_can_cfg_t cfg = {PCC_CAN_FD, n, 1};
  const pcc_can_secoc_t good = {Hmac, keys.good}, other = {Hmac, keys.other};
  auto frame = [&](int64_t seq, double q, const pcc_can_secoc_t& sec, uint64_t fv) {
    pcc_can_state_t s{};
    s.seq = seq;
    s.n_q = 2 * n;
    for (int j = 0; j < n; ++j) s.q[j] = s.phi[j] = q, s.phi[n + j] = 0.25;
    pcc_can_frame_t f[PCC_CAN_MAX_FRAMES];
    EXPECT_EQ(pcc_can_encode_state(&cfg, &s, f), 1);
    EXPECT_EQ(pcc_can_secoc_protect(&sec, fv, &f[0]), PCC_CAN_OK);
    return f[0];
  };
  Delivered got;
  auto put = [&](const pcc_can_frame_t& f) {
    EXPECT_EQ(pcc_can_socket_write(sv[1], &f), 0);
    return pcc_transport_can_ops.poll(&can, Delivered::Fn, &got);
  };
  const pcc_can_frame_t first = frame(1, 0.5, good, kClockUs + 10);
  EXPECT_EQ(put(first), 1);
  EXPECT_EQ(put(frame(2, 1.5, other, kClockUs + 1010)), 0);  // another key
  EXPECT_EQ(put(first), 0);                                  // replayed
  pcc_can_frame_t flipped = frame(2, 0.5, good, kClockUs + 1010);
  flipped.data[4] ^= 0x01;                                   // q_p of joint 1, checksum made right
  pcc_can_e2e_protect(&flipped, flipped.data[2]);
  EXPECT_EQ(put(flipped), 0);
  EXPECT_EQ(put(frame(2, 1.5, good, kClockUs - 2000000000ull)), 0);  // older than the reference
  EXPECT_EQ(can.rx.stats.auth_mac, 2);
  EXPECT_EQ(can.rx.stats.auth_fresh, 2);
  EXPECT_EQ(can.stats.auth_refused, 4);
  EXPECT_EQ(can.stats.hold_polls, 0);  // refused, not HOLD
  EXPECT_EQ(put(frame(2, 0.75, good, kClockUs + 1010)), 1);
  ASSERT_EQ(got.states.size(), 2u);
  EXPECT_EQ(got.states[0].seq, 1);
  EXPECT_EQ(got.states[1].seq, 2);
  EXPECT_EQ(got.states[0].q[0], 0.5);
  EXPECT_EQ(got.states[1].q[0], 0.75);
  EXPECT_EQ(can.stats.states, 2);
  // the runtime's SYNC carries the clock's freshness, its MAC verifies with the key
  pcc_actuator_cmd_t c{};
  c.tick = 3;
  c.n_q = 2 * n;
  for (int j = 0; j < n; ++j) c.phi[n + j] = 0.1;
  uint8_t buf[PCC_TRANSPORT_MAX_FRAME];
  const int len = pcc_actuator_cmd_t_encode(buf, 0, sizeof buf, &c);
  ASSERT_GT(len, 0);
  ASSERT_EQ(pcc_transport_can_ops.send(&can, PCC_CH_ACTUATOR_CMD, buf, len), PCC_RT_OK);
  pcc_can_frame_t sync;
  pcc_can_errframe_t e;
  ASSERT_EQ(pcc_can_socket_read(sv[1], &sync, &e), PCC_CAN_IO_FRAME);
  EXPECT_EQ(sync.len, pcc_can_cmd_len(&cfg));
  uint64_t fv = 0;
  EXPECT_EQ(pcc_can_secoc_verify(&good, kClockUs, pcc_can_secoc_window_default(), &sync, &fv), PCC_CAN_OK);
  EXPECT_GT(fv, kClockUs);
  EXPECT_EQ(pcc_can_secoc_verify(&other, kClockUs, pcc_can_secoc_window_default(), &sync, &fv), PCC_CAN_ERR_MAC);
  pcc_transport_can_ops.close(&can);
  close(sv[1]);
}

TEST(CanTransport, AKeyNeedsCanFd) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  Keys keys;
  pcc_transport_can_t can;
  ASSERT_EQ(pcc_transport_can_init(&can, &fx.cfg.arm, PCC_CAN_CLASSIC, 1000), PCC_RT_OK);
  EXPECT_EQ(pcc_transport_can_set_key(&can, keys.good), PCC_RT_ERR_ARG);
  ASSERT_NE(can.key_error, nullptr);
  EXPECT_NE(std::strstr(can.key_error, "no room for a MAC"), nullptr) << can.key_error;
  EXPECT_EQ(can.rx_cfg.can.auth, 0);
  EXPECT_EQ(pcc_transport_can_set_key(&can, nullptr), PCC_RT_ERR_ARG);
}

TEST(CanTransport, ErrorFramesAreClassified) {
  pcc_can_errframe_t e;
  const uint8_t passive[8] = {0, CAN_ERR_CRTL_RX_PASSIVE};
  pcc_can_errframe_classify(CAN_ERR_FLAG | CAN_ERR_CRTL, passive, &e);
  EXPECT_TRUE(e.passive);
  EXPECT_FALSE(e.bus_off);
  pcc_can_errframe_classify(CAN_ERR_FLAG | CAN_ERR_BUSOFF, nullptr, &e);
  EXPECT_TRUE(e.bus_off);
  EXPECT_EQ(e.can_id, static_cast<uint32_t>(CAN_ERR_BUSOFF));
  const uint8_t active[8] = {0, CAN_ERR_CRTL_ACTIVE};
  pcc_can_errframe_classify(CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_RESTARTED, active, &e);
  EXPECT_TRUE(e.active);
  EXPECT_TRUE(e.restarted);
  EXPECT_FALSE(e.passive);
}

}  // namespace
