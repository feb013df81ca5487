#include "sim_can.h"

#include <sodium.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "model/errors.h"
#include "sim_lcm.h"

namespace pcc {

namespace {

uint64_t RealtimeUs(void*) {
  const auto t = std::chrono::system_clock::now().time_since_epoch();
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(t).count());
}

void Hmac(void* user, const uint8_t* msg, int len, uint8_t* out) {
  crypto_auth_hmacsha256(out, msg, static_cast<unsigned long long>(len), static_cast<const uint8_t*>(user));
}

}  // namespace

SimCanNode::SimCanNode(Simulator* sim, int fd, pcc_can_mode_t mode, lcm_t* lcm, std::FILE* log)
    : sim_(sim), fd_(fd), lcm_(lcm), log_(log), period_us_(std::lround(1e6 / sim->rate_hz())) {
  const pcc_arm_t& arm = sim_->plant().arm();
  pcc_can_rx_cfg_t rc{};
  rc.can = {mode, arm.n_joints, 0};
  rc.role = PCC_CAN_ROLE_PLANT;
  rc.period_us = period_us_;
  rc.hb_timeout_us = 250000;
  for (int j = 0; j < arm.n_joints; ++j) rc.vsa[j] = arm.vsa[j];
  if (pcc_can_rx_init(&rx_, &rc) != PCC_CAN_OK) throw InputError("the arm does not fit the CAN protocol");
  cfg_ = rc.can;
  rx_cfg_ = rc;
  if (log_ != nullptr) WriteStateLogHeader(log_, arm.n_joints);
}

void SimCanNode::SetAuthKey(const uint8_t key[PCC_CAN_SECOC_KEY_LEN], uint64_t (*clock)(void*), void* clock_user) {
  if (key == nullptr) throw InputError("no key");
  if (cfg_.mode != PCC_CAN_FD) {
    throw InputError("classic CAN frames (8 bytes) have no room for a MAC: authentication needs CAN FD");
  }
  if (cfg_.n_p > PCC_CAN_SECOC_MAX_JOINTS) {
    throw InputError("more than 6 joints leave no room for freshness and MAC in a 64-byte FD frame");
  }
  if (sodium_init() < 0) throw InputError("libsodium did not initialise");
  std::memcpy(key_, key, sizeof key_);
  fv_clock_ = clock != nullptr ? clock : RealtimeUs;
  fv_clock_user_ = clock_user;
  // Freshness only grows: from the clock, so a restart of this node repeats no value; the
  // runtime's values are accepted from the clock minus the skew on.
  const uint64_t now = fv_clock_(fv_clock_user_);
  const uint64_t skew = pcc_can_secoc_window_default() / 2;
  pcc_can_rx_cfg_t rc = rx_cfg_;
  rc.can.auth = 1;
  rc.secoc = {Hmac, key_};
  rc.fv_start = now > skew ? now - skew : 0;
  if (pcc_can_rx_init(&rx_, &rc) != PCC_CAN_OK) throw InputError("the arm does not fit the CAN protocol");
  rx_cfg_ = rc;
  cfg_ = rc.can;
  fv_next_ = now;
}

bool SimCanNode::Write(const pcc_can_frame_t* f, int n) {
  if (muted_) return true;
  for (int i = 0; i < n; ++i) {
    const int r = pcc_can_socket_write(fd_, &f[i]);
    if (r == 0) {
      ++c_.frames_tx;
    } else if (r == -EAGAIN || r == -EWOULDBLOCK || r == -ENOBUFS) {
      ++c_.tx_drop;
    } else {
      ++c_.tx_err;
      return false;
    }
  }
  return true;
}

// The command just assembled into the simulator, and the state sampled now back to the runtime.
bool SimCanNode::Answer() {
  ++c_.commands;
  const int n = cfg_.n_p;
  const pcc_arm_t& arm = sim_->plant().arm();
  pcc_actuator_cmd_t cmd{};
  cmd.tick = rx_.cmd.tick;
  cmd.n_q = 2 * n;
  cmd.state = 1;  // RUN: CAN carries no state with the command
  for (int i = 0; i < 2 * n; ++i) cmd.phi[i] = rx_.cmd.phi[i];
  for (int j = 0; j < n; ++j) {
    cmd.q_ref[j] = rx_.cmd.phi[j];
    cmd.q_ref[n + j] = pcc_vsa_qc(&arm.vsa[j], rx_.cmd.phi[n + j]);
  }
  sim_->Command(cmd);
  last_ = sim_->JointState();
  have_last_ = true;
  pcc_can_state_t s{};
  s.seq = rx_.cmd.tick;
  s.n_q = 2 * n;
  std::memcpy(s.q, last_.q, sizeof s.q);
  std::memcpy(s.phi, last_.phi, sizeof s.phi);
  pcc_can_frame_t f[PCC_CAN_MAX_FRAMES];
  const int k = pcc_can_encode_state(&cfg_, &s, f);
  if (k < 0) return ++c_.encode_err, true;
  if (cfg_.auth) {
    const uint64_t now = fv_clock_(fv_clock_user_);
    const uint64_t fv = now > fv_next_ ? now : fv_next_;
    for (int i = 0; i < k; ++i) {
      if (pcc_can_secoc_protect(&rx_cfg_.secoc, fv, &f[i]) != PCC_CAN_OK) return ++c_.encode_err, true;
    }
    fv_next_ = fv + 1;
  }
  ++c_.states_tx;
  return Write(f, k);
}

int SimCanNode::Receive() {
  int handled = 0;
  bool ok = true;
  for (; handled < kMaxFramesPerPeriod; ++handled) {
    pcc_can_frame_t f;
    pcc_can_errframe_t e;
    const int r = pcc_can_socket_read(fd_, &f, &e);
    if (r == PCC_CAN_IO_NONE) break;
    if (r < 0) return ++c_.rx_err, -1;
    if (r == PCC_CAN_IO_ERROR) {
      ++c_.err_frames;
    } else if (r == PCC_CAN_IO_OTHER) {
      ++c_.other_frames;
    } else {
      ++c_.frames_rx;
      if (pcc_can_rx_frame(&rx_, &f) == PCC_CAN_RX_CMD) ok = Answer() && ok;
    }
  }
  if (!ok) write_failed_ = true;  // reported by Step()
  return handled;
}

bool SimCanNode::Heartbeats() {
  const int state = c_.commands > 0 ? 1 : 0;  // INIT until the first command, then RUN
  since_hb_us_ += period_us_;
  if (state == hb_state_ && since_hb_us_ < kHeartbeatPeriodUs) return true;
  hb_state_ = state;
  since_hb_us_ = 0;
  const int nodes = cfg_.mode == PCC_CAN_FD ? 1 : cfg_.n_p;
  bool ok = true;
  for (int j = 0; j < nodes; ++j) {
    const pcc_can_heartbeat_t hb = {static_cast<uint8_t>(j + 1), PCC_CAN_NMT_OPERATIONAL,
                                    static_cast<uint8_t>(state), 0};
    pcc_can_frame_t f;
    if (pcc_can_encode_heartbeat(&hb, hb_counter_[j]++, &f) != 1) return false;
    if (!muted_) ++c_.heartbeats_tx;
    ok = Write(&f, 1) && ok;
  }
  return ok;
}

bool SimCanNode::Step() {
  sim_->Advance();
  pcc_can_rx_process(&rx_, period_us_);
  c_.auth_refused = rx_.stats.auth_mac + rx_.stats.auth_fresh;
  bool ok = Heartbeats() && !write_failed_;
  write_failed_ = false;
  ok = PublishContactAndProbes(sim_, muted_ ? nullptr : lcm_, lcm_auth_) && ok;
  if (log_ != nullptr && have_last_) WriteStateLogRow(log_, *sim_, last_);
  return ok;
}

}  // namespace pcc
