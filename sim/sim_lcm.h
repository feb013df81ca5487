// The simulator on LCM: subscribes the runtime's actuator commands (PCC_ACTUATOR_CMD), and per
// period hands every waiting command to the simulator, advances it and publishes the joint state
// (PCC_JOINT_STATE), the end effector's contact (PCC_SIM_CONTACT) and any due probe result
// (PCC_PROBE_RESULT). Optionally one CSV row of the
// state per period. Never blocks: the caller owns the clock.
#pragma once

#include <lcm/lcm.h>

#include <cstdio>
#include <string>

#include "pcc_channels.h"
#include "simulator.h"

extern "C" {
#include "pcc_msg_auth.h"
}

namespace pcc {

// The --log-state CSV: the header row, and one row per period (shared by the LCM and CAN nodes).
void WriteStateLogHeader(std::FILE* log, int n);
void WriteStateLogRow(std::FILE* log, const Simulator& sim, const pcc_joint_state_t& js);
// Publishes the end effector's contact and every due probe result on LCM (lcm may be null:
// due probes are then only taken off), sealed when auth is given. False if a publish failed.
bool PublishContactAndProbes(Simulator* sim, lcm_t* lcm, pcc_msg_auth_t* auth = nullptr);

class SimLcmNode {
 public:
  // At most this many frames are handled per period; the rest wait for the next one.
  static constexpr int kMaxFramesPerPeriod = 64;

  // lcm and auth stay the caller's. `log` may be null; the header row is written here. With
  // auth (docs/security.md) every message published is sealed and a command that does not open
  // is refused, counted in auth, and never applied.
  SimLcmNode(Simulator* sim, lcm_t* lcm, std::FILE* log, pcc_msg_auth_t* auth = nullptr);
  ~SimLcmNode();
  SimLcmNode(const SimLcmNode&) = delete;
  SimLcmNode& operator=(const SimLcmNode&) = delete;

  // Handles the waiting frames, at most kMaxFramesPerPeriod; the number handled (commands
  // accepted or not, and frames on other channels), or -1 if LCM failed.
  int Receive();
  // Advances one period, publishes the state and due probes, logs. False if a publish failed.
  bool Step();
  // Receive() then Step().
  bool Tick() { return Receive() >= 0 && Step(); }
  // A lost link: while muted nothing is published (the plant still runs and logs).
  void Mute(bool muted = true) { muted_ = muted; }

 private:
  static void OnCommand(const lcm_recv_buf_t* rbuf, const char* channel, void* user);
  Simulator* sim_;
  lcm_t* lcm_;
  std::FILE* log_;
  pcc_msg_auth_t* auth_;
  lcm_subscription_t* sub_ = nullptr;
  bool muted_ = false;
};

}  // namespace pcc
