// The simulator on CAN (docs/can.md, docs/simulator.md): the plant side of the protocol. The
// codec's plant-role receiver assembles the runtime's command frames; each complete command goes
// to Simulator::Command() (q_ref, which CAN does not carry, is taken as [phi_p; q_c(phi_c)]) and
// is answered at once with the state frames of the state sampled then (their counter the
// command's tick, as a drive samples at the SYNC). Heartbeats of the plant's nodes (classic: one
// per joint drive, FD: the arm controller) every 100 ms of simulated time and when their state
// changes (INIT until the first command, then RUN). Contact and probe results go on LCM when an
// LCM instance is given, else probes are only counted. Never blocks: the caller owns the clock.
// With SetAuthKey (CAN FD only) the node accepts only commands whose MAC verifies and sends its
// states with freshness and MAC (docs/can.md, "Security").
#pragma once

#include <lcm/lcm.h>

#include <cstdint>
#include <cstdio>

#include "simulator.h"

extern "C" {
#include "pcc_can_rx.h"
#include "pcc_can_secoc.h"
#include "pcc_can_socket.h"
#include "pcc_msg_auth.h"
}

namespace pcc {

struct SimCanCounters {
  int64_t frames_tx = 0, frames_rx = 0;
  int64_t tx_drop = 0;       // full transmit queue
  int64_t tx_err = 0, rx_err = 0;
  int64_t err_frames = 0;    // controller error frames received
  int64_t other_frames = 0;  // extended, remote or short frames
  int64_t commands = 0;      // complete commands assembled
  int64_t states_tx = 0, heartbeats_tx = 0;
  int64_t encode_err = 0;    // states the codec refused (outside the wire range)
  int64_t auth_refused = 0;  // commands refused by MAC or freshness (rx_stats().auth_*)
};

class SimCanNode {
 public:
  // At most this many frames are read per period; the rest wait for the next one.
  static constexpr int kMaxFramesPerPeriod = 64;
  static constexpr int64_t kHeartbeatPeriodUs = 100000;

  // fd (a CAN socket from pcc_can_socket_open, or a test's socketpair end) and lcm (may be null)
  // stay the caller's. `log` may be null; the header row is written here.
  SimCanNode(Simulator* sim, int fd, pcc_can_mode_t mode, lcm_t* lcm, std::FILE* log);
  SimCanNode(const SimCanNode&) = delete;
  SimCanNode& operator=(const SimCanNode&) = delete;

  // Reads the waiting frames (at most kMaxFramesPerPeriod), hands complete commands to the
  // simulator and answers each with the state. The number read, or -1 if a read failed (a
  // failed write is reported by the next Step()).
  int Receive();
  // Advances one period, sends due heartbeats, contact and probes on LCM, logs. False if a
  // write or publish failed.
  bool Step();
  bool Tick() { return Receive() >= 0 && Step(); }
  // Authenticates the link with the 32-byte shared key (HMAC-SHA256, libsodium); before the
  // first Receive(). Throws InputError on classic CAN (no room for a MAC) or above 6 joints.
  // clock: freshness source in microseconds, default the realtime clock.
  void SetAuthKey(const uint8_t key[PCC_CAN_SECOC_KEY_LEN], uint64_t (*clock)(void*) = nullptr,
                  void* clock_user = nullptr);
  // The contact and probe messages on LCM sealed with auth (pcc_msg_auth.h; stays the caller's).
  void SetLcmAuth(pcc_msg_auth_t* auth) { lcm_auth_ = auth; }
  // A lost link: while muted nothing is sent (the plant still runs and logs).
  void Mute(bool muted = true) { muted_ = muted; }

  const SimCanCounters& counters() const { return c_; }
  const pcc_can_rx_stats_t& rx_stats() const { return rx_.stats; }

 private:
  bool Write(const pcc_can_frame_t* f, int n);
  bool Answer();
  bool Heartbeats();
  Simulator* sim_;
  int fd_;
  lcm_t* lcm_;
  pcc_msg_auth_t* lcm_auth_ = nullptr;
  std::FILE* log_;
  pcc_can_rx_t rx_{};
  pcc_can_rx_cfg_t rx_cfg_{};
  pcc_can_cfg_t cfg_{};
  uint8_t key_[PCC_CAN_SECOC_KEY_LEN] = {};
  uint64_t (*fv_clock_)(void*) = nullptr;
  void* fv_clock_user_ = nullptr;
  uint64_t fv_next_ = 0;
  int64_t period_us_;
  int64_t since_hb_us_ = 0;
  int hb_state_ = -1;
  unsigned hb_counter_[PCC_MAX_JOINTS] = {};
  bool muted_ = false, write_failed_ = false;
  pcc_joint_state_t last_{};
  bool have_last_ = false;
  SimCanCounters c_;
};

}  // namespace pcc
