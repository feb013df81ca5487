// Cost per tick of the message authentication (docs/security.md): what pcc-rt does per tick with
// --auth-key on LCM, one pcc.joint_state_t opened and one pcc.actuator_cmd_t and one
// pcc.rt_status_t sealed (HMAC-SHA256, libsodium; the messages have fixed-size arrays, so their
// size is that of any arm); and with --auth-key on CAN FD, one HMAC over the bytes the MAC covers
// of the SYNC and one of the STATE (the frame length less 3, docs/can.md "Security").
//   pcc-bench-auth [--ticks N] [--json]
#include <sodium.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "pcc_actuator_cmd_t.h"
#include "pcc_channels.h"
#include "pcc_joint_state_t.h"
#include "pcc_msg_auth.h"
#include "pcc_rt_status_t.h"
}

namespace {

using Clock = std::chrono::steady_clock;

struct Stats {
  double median_us, p99_us, max_us;
};

Stats Of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v[static_cast<size_t>(0.99 * static_cast<double>(v.size() - 1))], v.back()};
}

// The state, command and status of a tick, encoded as the runtime encodes them (n_joints: 3R)
Stats LcmTick(int ticks, int* sizes) {
  const int n_joints = 3;
  uint8_t key[PCC_KEY_LEN];
  randombytes_buf(key, sizeof key);
  pcc_msg_auth_t plant, rt;
  pcc_msg_auth_init(&plant, key, 1, PCC_AUTH_WINDOW_US_DEFAULT);
  pcc_msg_auth_init(&rt, key, 2, PCC_AUTH_WINDOW_US_DEFAULT);
  pcc_joint_state_t s{};
  s.n_q = 2 * n_joints;
  pcc_actuator_cmd_t c{};
  c.n_q = 2 * n_joints;
  pcc_rt_status_t st{};
  std::vector<uint8_t> sb(2048), cb(2048), tb(2048), out(2048);
  std::vector<double> t;
  t.reserve(static_cast<size_t>(ticks));
  int64_t now = pcc_msg_auth_now_us();
  for (int k = 0; k < ticks; ++k, now += 1000) {
    s.seq = k;
    s.q[0] = 1e-3 * k;
    c.tick = k;
    st.tick = k;
    const int sl = pcc_joint_state_t_encode(sb.data(), 0, 1024, &s);
    const int sealed = pcc_msg_auth_seal(&plant, PCC_CH_JOINT_STATE, sb.data(), sl, now, sb.data(), static_cast<int>(sb.size()));
    const int cl = pcc_actuator_cmd_t_encode(cb.data(), 0, 1024, &c);
    const int tl = pcc_rt_status_t_encode(tb.data(), 0, 1024, &st);
    const auto t0 = Clock::now();
    // the runtime's part of a tick
    const int opened = pcc_msg_auth_open(&rt, PCC_CH_JOINT_STATE, sb.data(), sealed, now);
    const int a = pcc_msg_auth_seal(&rt, PCC_CH_ACTUATOR_CMD, cb.data(), cl, now, out.data(), static_cast<int>(out.size()));
    const int b = pcc_msg_auth_seal(&rt, PCC_CH_RT_STATUS, tb.data(), tl, now, out.data(), static_cast<int>(out.size()));
    const auto t1 = Clock::now();
    if (opened != sl || a < 0 || b < 0) {
      std::fprintf(stderr, "pcc-bench-auth: authentication failed at tick %d\n", k);
      std::exit(1);
    }
    t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    sizes[0] = sealed, sizes[1] = a, sizes[2] = b;
  }
  return Of(t);
}

// CAN FD: an HMAC-SHA256 over each of the tick's two authenticated frames (id, freshness, payload)
Stats CanTick(int sync_bytes, int state_bytes, int ticks) {
  uint8_t key[32], mac[32];
  randombytes_buf(key, sizeof key);
  std::vector<uint8_t> a(static_cast<size_t>(sync_bytes), 1), b(static_cast<size_t>(state_bytes), 2);
  std::vector<double> t;
  for (int k = 0; k < ticks; ++k) {
    a[0] = b[0] = static_cast<uint8_t>(k);
    const auto t0 = Clock::now();
    crypto_auth_hmacsha256(mac, a.data(), a.size(), key);
    crypto_auth_hmacsha256(mac, b.data(), b.size(), key);
    const auto t1 = Clock::now();
    t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  return Of(t);
}

}  // namespace

int main(int argc, char** argv) {
  int ticks = 100000;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json = true;
    } else if (a == "--ticks" && i + 1 < argc) {
      ticks = std::max(100, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: pcc-bench-auth [--ticks N] [--json]\n");
      return 2;
    }
  }
  if (sodium_init() < 0) return 1;
  int sz[3] = {0, 0, 0};
  const Stats l = LcmTick(ticks, sz);
  // authenticated FD frames: 3R SYNC 32 and STATE 48 bytes, 5R 48 and 64
  const Stats c3 = CanTick(32 - 3, 48 - 3, ticks), c5 = CanTick(48 - 3, 64 - 3, ticks);
  auto row = [&](const char* name, const Stats& s, const char* what) {
    if (json) {
      std::printf("{\"case\": \"%s\", \"what\": \"%s\", \"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f, \"ticks\": %d}",
                  name, what, s.median_us, s.p99_us, s.max_us, ticks);
    } else {
      std::printf("%-10s %-58s median %.2f us  p99 %.2f us  max %.1f us\n", name, what, s.median_us, s.p99_us, s.max_us);
    }
  };
  char w[96];
  std::snprintf(w, sizeof w, "open state %d B, seal command %d B and status %d B", sz[0], sz[1], sz[2]);
  if (json) std::printf("[");
  row("lcm", l, w);
  if (json) std::printf(", ");
  row("can_fd_3r", c3, "HMAC over SYNC and STATE");
  if (json) std::printf(", ");
  row("can_fd_5r", c5, "HMAC over SYNC and STATE");
  if (json) std::printf("]\n");
  return 0;
}
