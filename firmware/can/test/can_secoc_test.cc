// Authenticated CAN FD frames (pcc_can_secoc.h): freshness and truncated HMAC-SHA256 (libsodium
// here, as on the hosts) through the codec and the receiver. Keys and values are fixed.
#include <sodium.h>

#include <array>
#include <cstring>
#include <vector>

#include "can_test_util.h"

extern "C" {
#include "pcc_can_e2e.h"
#include "pcc_can_load.h"
#include "pcc_can_secoc.h"
}

namespace {

using Key = std::array<uint8_t, PCC_CAN_SECOC_KEY_LEN>;

Key MakeKey(uint8_t seed) {
  Key k{};
  for (int i = 0; i < PCC_CAN_SECOC_KEY_LEN; ++i) k[i] = static_cast<uint8_t>(seed + 7 * i);
  return k;
}

void Hmac(void* user, const uint8_t* msg, int len, uint8_t* out) {
  crypto_auth_hmacsha256(out, msg, static_cast<unsigned long long>(len), static_cast<const uint8_t*>(user));
}

pcc_can_secoc_t Sec(Key& k) { return pcc_can_secoc_t{Hmac, k.data()}; }

// A base like a realtime clock in microseconds (2023-11-14), fixed.
constexpr uint64_t kBase = 1700000000000000ull;

struct Sender {
  pcc_can_cfg_t cfg;
  pcc_can_secoc_t sec;
  uint64_t fv;
  Sender(int n, Key& k, uint64_t fv0) : cfg(Cfg(PCC_CAN_FD, n, 1)), sec(Sec(k)), fv(fv0) {}
  pcc_can_frame_t State(const pcc_can_state_t& s, uint64_t step = 1000) {
    pcc_can_frame_t f[PCC_CAN_MAX_FRAMES];
    EXPECT_EQ(pcc_can_encode_state(&cfg, &s, f), 1);
    EXPECT_EQ(pcc_can_secoc_protect(&sec, fv, &f[0]), PCC_CAN_OK);
    fv += step;
    return f[0];
  }
  pcc_can_frame_t Cmd(const pcc_can_cmd_t& c) {
    pcc_can_frame_t f[PCC_CAN_MAX_FRAMES];
    EXPECT_EQ(pcc_can_encode_cmd(&cfg, &c, f), 1);
    EXPECT_EQ(pcc_can_secoc_protect(&sec, fv, &f[0]), PCC_CAN_OK);
    fv += 1000;
    return f[0];
  }
};

struct Receiver {
  pcc_can_rx_t rx{};
  Receiver(int n, pcc_can_role_t role, Key& k, uint64_t fv_start, uint64_t window = 0) {
    pcc_can_rx_cfg_t c = RxCfg(PCC_CAN_FD, n, role);
    c.can.auth = 1;
    c.secoc = Sec(k);
    c.fv_start = fv_start;
    c.fv_window = window;
    EXPECT_EQ(pcc_can_rx_init(&rx, &c), PCC_CAN_OK);
  }
  int Put(const pcc_can_frame_t& f) { return pcc_can_rx_frame(&rx, &f); }
};

TEST(Secoc, LayoutLengthsAndLimits) {
  // payload bytes + 12, rounded up to an FD length
  const int sync[] = {20, 32, 32, 48, 48, 48}, state[] = {24, 32, 48, 48, 64, 64};
  for (int n = 1; n <= 6; ++n) {
    const pcc_can_cfg_t c = Cfg(PCC_CAN_FD, n, 1);
    EXPECT_EQ(pcc_can_cfg_check(&c), PCC_CAN_OK);
    EXPECT_EQ(pcc_can_cmd_len(&c), sync[n - 1]) << n;
    EXPECT_EQ(pcc_can_state_len(&c), state[n - 1]) << n;
  }
  for (int n : {7, 8}) {
    const pcc_can_cfg_t c = Cfg(PCC_CAN_FD, n, 1);
    EXPECT_EQ(pcc_can_cfg_check(&c), PCC_CAN_ERR_ARG);  // no room for 12 bytes in 64
  }
  const pcc_can_cfg_t classic = Cfg(PCC_CAN_CLASSIC, 3, 1);
  EXPECT_EQ(pcc_can_cfg_check(&classic), PCC_CAN_ERR_ARG);  // classic frames have no room
  const pcc_can_cfg_t bad = Cfg(PCC_CAN_FD, 3, 2);
  EXPECT_EQ(pcc_can_cfg_check(&bad), PCC_CAN_ERR_ARG);
  // a receiver without a MAC function, or with a window beyond 2^32, is refused
  pcc_can_rx_cfg_t c = RxCfg(PCC_CAN_FD, 3, PCC_CAN_ROLE_RUNTIME);
  c.can.auth = 1;
  pcc_can_rx_t rx;
  EXPECT_EQ(pcc_can_rx_init(&rx, &c), PCC_CAN_ERR_ARG);
  Key k = MakeKey(1);
  c.secoc = Sec(k);
  c.fv_window = (1ull << 32) + 1;
  EXPECT_EQ(pcc_can_rx_init(&rx, &c), PCC_CAN_ERR_ARG);
  c.fv_window = 1ull << 32;
  EXPECT_EQ(pcc_can_rx_init(&rx, &c), PCC_CAN_OK);
  EXPECT_EQ(pcc_can_secoc_protect(nullptr, 1, nullptr), PCC_CAN_ERR_ARG);
}

TEST(Secoc, FrameCarriesFreshnessAndTheTruncatedHmac) {
  ASSERT_GE(sodium_init(), 0);
  Key k = MakeKey(3);
  Sender tx(3, k, kBase + 0x1234);
  Values rnd(11);
  const pcc_can_frame_t f = tx.State(rnd.State(PCC_CAN_FD, 3, 42));
  ASSERT_EQ(f.len, 48);
  EXPECT_EQ(pcc_can_secoc_fv_low(&f), static_cast<uint32_t>((kBase + 0x1234) & 0xFFFFFFFFu));
  // MAC recomputed here from the documented message
  std::vector<uint8_t> m = {0x81, 0x01, 48};
  for (int i = 0; i < 8; ++i) m.push_back(static_cast<uint8_t>((kBase + 0x1234) >> (8 * i)));
  for (int i = 2; i < 48 - 12; ++i) m.push_back(f.data[i]);
  uint8_t mac[32];
  Hmac(k.data(), m.data(), static_cast<int>(m.size()), mac);
  EXPECT_EQ(std::memcmp(mac, f.data + 40, 8), 0);
  unsigned counter = 0;
  EXPECT_EQ(pcc_can_e2e_check(&f, &counter), PCC_CAN_OK);  // the checksum covers FV and MAC
  EXPECT_EQ(counter, 42u);
}

TEST(Secoc, StateAndCommandRoundTrip) {
  ASSERT_GE(sodium_init(), 0);
  Key k = MakeKey(5);
  for (int n = 1; n <= 6; ++n) {
    Sender arm(n, k, kBase), rt(n, k, kBase + 77);
    Receiver at_rt(n, PCC_CAN_ROLE_RUNTIME, k, kBase - 1), at_plant(n, PCC_CAN_ROLE_PLANT, k, kBase);
    Values rnd(100 + n);
    for (int t = 0; t < 20; ++t) {
      const pcc_can_state_t s = rnd.State(PCC_CAN_FD, n, t);
      ASSERT_EQ(at_rt.Put(arm.State(s)), PCC_CAN_RX_STATE);
      EXPECT_EQ(at_rt.rx.state.seq, t);
      for (int j = 0; j < n; ++j) EXPECT_LE(std::fabs(at_rt.rx.state.q[j] - s.q[j]), Lsb(PCC_CAN_FD, 0) / 2);
      const pcc_can_cmd_t c = rnd.Cmd(PCC_CAN_FD, n, t);
      ASSERT_EQ(at_plant.Put(rt.Cmd(c)), PCC_CAN_RX_CMD);
      EXPECT_EQ(at_plant.rx.cmd.tick, t);
      for (int i = 0; i < 2 * n; ++i) {
        EXPECT_LE(std::fabs(at_plant.rx.cmd.phi[i] - c.phi[i]), Lsb(PCC_CAN_FD, i >= n) / 2);
      }
    }
    EXPECT_EQ(at_rt.rx.fv_last, kBase + 19 * 1000);
    EXPECT_EQ(at_rt.rx.stats.accepted, 20);
    EXPECT_EQ(at_plant.rx.stats.accepted, 20);
    EXPECT_EQ(at_rt.rx.stats.auth_mac + at_rt.rx.stats.auth_fresh + at_rt.rx.stats.hold, 0);
  }
}

// A bit flipped with the checksum made right again, as a forger would: only the MAC tells.
TEST(Secoc, EveryFlippedBitWithAValidChecksumIsRefusedByTheMac) {
  ASSERT_GE(sodium_init(), 0);
  Key k = MakeKey(7);
  Sender arm(3, k, kBase);
  Values rnd(13);
  const pcc_can_frame_t good = arm.State(rnd.State(PCC_CAN_FD, 3, 9));
  int mac = 0, fresh = 0;
  for (int bit = 16; bit < 8 * good.len; ++bit) {
    Receiver r(3, PCC_CAN_ROLE_RUNTIME, k, kBase - 1);
    pcc_can_frame_t f = good;
    f.data[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    pcc_can_e2e_protect(&f, f.data[2]);
    const int got = r.Put(f);
    const bool in_fv = bit >= 8 * (good.len - 12) && bit < 8 * (good.len - 8);
    if (got == PCC_CAN_ERR_MAC) ++mac;
    // a flipped freshness bit may make the value older than the last or jump past the window
    if (got == PCC_CAN_ERR_FRESHNESS) {
      ++fresh;
      EXPECT_TRUE(in_fv) << bit;
    }
    EXPECT_TRUE(got == PCC_CAN_ERR_MAC || got == PCC_CAN_ERR_FRESHNESS) << bit;
    EXPECT_EQ(r.rx.stats.hold, 0) << bit;  // refused, not applied, no HOLD by itself
    EXPECT_EQ(r.rx.stats.accepted, 0);
    EXPECT_EQ(r.rx.fv_last, kBase - 1);
  }
  EXPECT_EQ(mac + fresh, 8 * 48 - 16);
  // kBase's low 32 bits have 7 ones below bit 31 (older when cleared); bit 31 set is 2^31 + 1 ahead
  EXPECT_EQ(fresh, 8);
  // without the checksum made right it is damage: a checksum fault, which holds
  Receiver r(3, PCC_CAN_ROLE_RUNTIME, k, kBase - 1);
  pcc_can_frame_t f = good;
  f.data[20] ^= 0x04;
  EXPECT_EQ(r.Put(f), PCC_CAN_ERR_CRC);
  EXPECT_EQ(r.rx.stats.bad_crc, 1);
  EXPECT_EQ(r.rx.stats.hold, 1);
}

TEST(Secoc, AReplayedFrameIsRefused) {
  ASSERT_GE(sodium_init(), 0);
  Key k = MakeKey(9);
  Sender arm(5, k, kBase);
  Receiver r(5, PCC_CAN_ROLE_RUNTIME, k, kBase - 1);
  Values rnd(17);
  const pcc_can_frame_t a = arm.State(rnd.State(PCC_CAN_FD, 5, 1));
  EXPECT_EQ(r.Put(a), PCC_CAN_RX_STATE);
  EXPECT_EQ(r.Put(a), PCC_CAN_ERR_FRESHNESS);  // the same frame again
  EXPECT_EQ(r.rx.stats.auth_fresh, 1);
  EXPECT_EQ(r.rx.stats.repeated, 0);  // refused before the counter sequence
  EXPECT_EQ(r.rx.stats.hold, 0);
  EXPECT_EQ(r.Put(arm.State(rnd.State(PCC_CAN_FD, 5, 2))), PCC_CAN_RX_STATE);  // the next one is fine
  EXPECT_EQ(r.rx.state.seq, 2);
  EXPECT_EQ(r.rx.stats.lost, 0);
}

TEST(Secoc, AnOldFrameIsRefused) {
  ASSERT_GE(sodium_init(), 0);
  Key k = MakeKey(11);
  Sender arm(3, k, kBase);
  Receiver r(3, PCC_CAN_ROLE_RUNTIME, k, kBase - 1);
  Values rnd(19);
  std::vector<pcc_can_frame_t> f;
  for (int t = 0; t < 5; ++t) f.push_back(arm.State(rnd.State(PCC_CAN_FD, 3, t)));
  EXPECT_EQ(r.Put(f[0]), PCC_CAN_RX_STATE);
  EXPECT_EQ(r.Put(f[3]), PCC_CAN_RX_STATE);  // 1 and 2 lost
  EXPECT_EQ(r.rx.stats.lost, 2);
  EXPECT_EQ(r.Put(f[1]), PCC_CAN_ERR_FRESHNESS);  // delayed, older than the last accepted
  EXPECT_EQ(r.Put(f[2]), PCC_CAN_ERR_FRESHNESS);
  EXPECT_EQ(r.rx.stats.auth_fresh, 2);
  EXPECT_EQ(r.rx.stats.reordered, 0);
  EXPECT_EQ(r.rx.stats.hold, 0);
  EXPECT_EQ(r.Put(f[4]), PCC_CAN_RX_STATE);
  // a frame older than the receiver's start reference is refused too
  Receiver late(3, PCC_CAN_ROLE_RUNTIME, k, kBase + 2500);
  EXPECT_EQ(late.Put(f[2]), PCC_CAN_ERR_FRESHNESS);
  EXPECT_EQ(late.Put(f[3]), PCC_CAN_RX_STATE);
}

TEST(Secoc, AWrongKeyIsRefused) {
  ASSERT_GE(sodium_init(), 0);
  Key k = MakeKey(13), other = MakeKey(14);
  Sender rt(3, other, kBase);
  Receiver plant(3, PCC_CAN_ROLE_PLANT, k, kBase - 1);
  Values rnd(23);
  for (int t = 0; t < 10; ++t) EXPECT_EQ(plant.Put(rt.Cmd(rnd.Cmd(PCC_CAN_FD, 3, t))), PCC_CAN_ERR_MAC);
  EXPECT_EQ(plant.rx.stats.auth_mac, 10);
  EXPECT_EQ(plant.rx.stats.accepted, 0);
  EXPECT_EQ(plant.rx.stats.hold, 0);
  EXPECT_EQ(plant.rx.fv_last, kBase - 1);
  // an unauthenticated FD frame has the wrong length for this layout (20 bytes, not 32)
  pcc_can_frame_t plain[PCC_CAN_MAX_FRAMES];
  const pcc_can_cfg_t c = Cfg(PCC_CAN_FD, 3);
  const pcc_can_cmd_t cmd = rnd.Cmd(PCC_CAN_FD, 3, 11);
  ASSERT_EQ(pcc_can_encode_cmd(&c, &cmd, plain), 1);
  EXPECT_EQ(plant.Put(plain[0]), PCC_CAN_ERR_DLC);
  EXPECT_EQ(plant.rx.stats.bad_dlc, 1);
}

TEST(Secoc, FreshnessIsReconstructedAcrossTheTruncationWrap) {
  // smallest value above last with the given low 32 bits
  EXPECT_EQ(pcc_can_secoc_reconstruct(0x00000005FFFFFFF0ull, 0x00000010u), 0x0000000600000010ull);
  EXPECT_EQ(pcc_can_secoc_reconstruct(0x00000005FFFFFFF0ull, 0xFFFFFFF1u), 0x00000005FFFFFFF1ull);
  EXPECT_EQ(pcc_can_secoc_reconstruct(0x00000005FFFFFFF0ull, 0xFFFFFFF0u), 0x00000006FFFFFFF0ull);
  EXPECT_EQ(pcc_can_secoc_reconstruct(0x00000005FFFFFFF0ull, 0xFFFFFFEFu), 0x00000006FFFFFFEFull);
  ASSERT_GE(sodium_init(), 0);
  Key k = MakeKey(15);
  const uint64_t start = (7ull << 32) - 3500;  // the low 32 bits wrap after 3 frames
  Sender arm(3, k, start);
  Receiver r(3, PCC_CAN_ROLE_RUNTIME, k, start - 1000);
  Values rnd(29);
  for (int t = 0; t < 8; ++t) {
    const pcc_can_frame_t f = arm.State(rnd.State(PCC_CAN_FD, 3, t));
    ASSERT_EQ(r.Put(f), PCC_CAN_RX_STATE) << t;
    EXPECT_EQ(r.rx.fv_last, start + 1000u * static_cast<uint64_t>(t));
  }
  EXPECT_EQ(r.rx.fv_last >> 32, 7u);
  // a step just inside the window is accepted, just beyond it refused
  const uint64_t w = pcc_can_secoc_window_default();
  EXPECT_EQ(w, 1ull << 31);
  arm.fv = r.rx.fv_last + w;
  EXPECT_EQ(r.Put(arm.State(rnd.State(PCC_CAN_FD, 3, 8))), PCC_CAN_RX_STATE);
  arm.fv = r.rx.fv_last + w + 1;
  EXPECT_EQ(r.Put(arm.State(rnd.State(PCC_CAN_FD, 3, 9))), PCC_CAN_ERR_FRESHNESS);
  EXPECT_EQ(r.rx.stats.auth_fresh, 1);
}

// The sender restarts: its counter starts again from its clock, far ahead of where it was, and
// its E2E counter from wherever; the receiver follows without a HOLD. A receiver that restarts
// takes a reference from its own clock: frames before it are refused.
TEST(Secoc, SenderRestartIsFollowed) {
  ASSERT_GE(sodium_init(), 0);
  Key k = MakeKey(17);
  Receiver r(3, PCC_CAN_ROLE_RUNTIME, k, kBase - 1);
  Values rnd(31);
  {
    Sender arm(3, k, kBase);
    for (int t = 0; t < 50; ++t) ASSERT_EQ(r.Put(arm.State(rnd.State(PCC_CAN_FD, 3, t))), PCC_CAN_RX_STATE);
  }
  std::vector<pcc_can_frame_t> recorded;
  {
    Sender arm(3, k, kBase + 50000);
    for (int t = 50; t < 60; ++t) recorded.push_back(arm.State(rnd.State(PCC_CAN_FD, 3, t)));
    for (const auto& f : recorded) ASSERT_EQ(r.Put(f), PCC_CAN_RX_STATE);
  }
  // 20 s later (2e7 us) the sender restarts from its clock, its sample count from 0
  for (int i = 0; i < 200; ++i) pcc_can_rx_process(&r.rx, 1000);  // the silence in between
  Sender again(3, k, kBase + 50000 + 20000000);
  for (int t = 0; t < 5; ++t) {
    ASSERT_EQ(r.Put(again.State(rnd.State(PCC_CAN_FD, 3, t))), PCC_CAN_RX_STATE) << t;
  }
  EXPECT_EQ(r.rx.stats.resync, 1);  // the E2E counter restarted after the silence
  EXPECT_EQ(r.rx.stats.hold, 0);
  // frames recorded before the restart cannot be replayed after it
  for (const auto& f : recorded) EXPECT_EQ(r.Put(f), PCC_CAN_ERR_FRESHNESS);
  EXPECT_EQ(r.rx.stats.auth_fresh, 10);
  EXPECT_EQ(r.rx.stats.hold, 0);
}

TEST(Secoc, BusLoadCountsTheTwelveBytes) {
  pcc_can_bus_t bus;
  pcc_can_bus_default(&bus);
  pcc_can_load_t plain, auth;
  ASSERT_EQ(pcc_can_bus_load(3, 1000, PCC_CAN_FD, &bus, &plain), PCC_CAN_OK);
  bus.auth = 1;
  ASSERT_EQ(pcc_can_bus_load(3, 1000, PCC_CAN_FD, &bus, &auth), PCC_CAN_OK);
  int pn = 0, pd = 0, an = 0, ad = 0;
  // 3R: SYNC 20 -> 32 bytes, STATE 32 -> 48
  ASSERT_EQ(pcc_can_fd_bits(20, &pn, &pd), PCC_CAN_OK);
  ASSERT_EQ(pcc_can_fd_bits(32, &an, &ad), PCC_CAN_OK);
  int pn2 = 0, pd2 = 0, an2 = 0, ad2 = 0;
  ASSERT_EQ(pcc_can_fd_bits(32, &pn2, &pd2), PCC_CAN_OK);
  ASSERT_EQ(pcc_can_fd_bits(48, &an2, &ad2), PCC_CAN_OK);
  const double extra_us = (an + an2 - pn - pn2) + (ad + ad2 - pd - pd2) / 2.0;  // 1 and 2 Mbit/s
  EXPECT_NEAR(auth.bits_per_ms - plain.bits_per_ms, extra_us, 1e-9);
  bus.auth = 1;
  EXPECT_EQ(pcc_can_bus_load(3, 1000, PCC_CAN_CLASSIC, &bus, &auth), PCC_CAN_ERR_ARG);
  EXPECT_EQ(pcc_can_bus_load(7, 1000, PCC_CAN_FD, &bus, &auth), PCC_CAN_ERR_ARG);
}

}  // namespace
