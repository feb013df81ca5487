#include "sim_lcm.h"

#include <vector>

extern "C" {
#include "pcc_transport.h"
}

namespace pcc {

SimLcmNode::SimLcmNode(Simulator* sim, lcm_t* lcm, std::FILE* log, pcc_msg_auth_t* auth)
    : sim_(sim), lcm_(lcm), log_(log), auth_(auth) {
  sub_ = lcm_subscribe(lcm_, PCC_CH_ACTUATOR_CMD, &SimLcmNode::OnCommand, this);
  if (log_ != nullptr) WriteStateLogHeader(log_, sim_->plant().n());
}

void WriteStateLogHeader(std::FILE* log, int n) {
  std::fprintf(log, "t,cmd_tick");
  for (int i = 1; i <= n; ++i) std::fprintf(log, ",q_p%d", i);
  for (int i = 1; i <= n; ++i) std::fprintf(log, ",q_c%d", i);
  for (int i = 1; i <= n; ++i) std::fprintf(log, ",phi_p%d", i);
  for (int i = 1; i <= n; ++i) std::fprintf(log, ",phi_c%d", i);
  std::fprintf(log, ",x,y,x_ref,y_ref,f_x,f_y\n");
}

SimLcmNode::~SimLcmNode() {
  if (sub_ != nullptr) lcm_unsubscribe(lcm_, sub_);
}

void SimLcmNode::OnCommand(const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
  auto* self = static_cast<SimLcmNode*>(user);
  int len = static_cast<int>(rbuf->data_size);
  if (self->auth_ != nullptr) {
    len = pcc_msg_auth_open(self->auth_, channel, rbuf->data, len, pcc_msg_auth_now_us());
    if (len < 0) return;  // counted in auth_
  }
  pcc_actuator_cmd_t cmd;
  if (pcc_actuator_cmd_t_decode(rbuf->data, 0, len, &cmd) < 0) {
    self->sim_->CountUndecodable();
    return;
  }
  self->sim_->Command(cmd);
}

int SimLcmNode::Receive() {
  int handled = 0;
  while (handled < kMaxFramesPerPeriod) {  // LCM hands one message per call
    const int r = lcm_handle_timeout(lcm_, 0);
    if (r < 0) return -1;
    if (r == 0) break;
    ++handled;
  }
  return handled;
}

namespace {

template <typename T, typename Size, typename Enc>
bool Publish(lcm_t* lcm, const char* channel, const T& msg, Size size, Enc encode, pcc_msg_auth_t* auth) {
  std::vector<uint8_t> buf(static_cast<size_t>(size(&msg)) + PCC_AUTH_TRAILER_LEN);
  int len = encode(buf.data(), 0, static_cast<int>(buf.size()), &msg);
  if (len > 0 && auth != nullptr) {
    len = pcc_msg_auth_seal(auth, channel, buf.data(), len, pcc_msg_auth_now_us(), buf.data(), static_cast<int>(buf.size()));
  }
  return len > 0 && lcm_publish(lcm, channel, buf.data(), static_cast<unsigned>(len)) == 0;
}

}  // namespace

bool PublishContactAndProbes(Simulator* sim, lcm_t* lcm, pcc_msg_auth_t* auth) {
  bool ok = lcm == nullptr ||
            Publish(lcm, PCC_CH_SIM_CONTACT, sim->Contact(), pcc_sim_contact_t_encoded_size, pcc_sim_contact_t_encode, auth);
  pcc_probe_result_t pr;
  while (sim->DueProbe(&pr)) {
    if (lcm != nullptr) ok = Publish(lcm, PCC_CH_PROBE_RESULT, pr, pcc_probe_result_t_encoded_size, pcc_probe_result_t_encode, auth) && ok;
  }
  return ok;
}

bool SimLcmNode::Step() {
  sim_->Advance();
  const pcc_joint_state_t js = sim_->JointState();
  bool ok = true;
  if (!muted_) ok = Publish(lcm_, PCC_CH_JOINT_STATE, js, pcc_joint_state_t_encoded_size, pcc_joint_state_t_encode, auth_);
  ok = PublishContactAndProbes(sim_, muted_ ? nullptr : lcm_, auth_) && ok;
  if (log_ != nullptr) WriteStateLogRow(log_, *sim_, js);
  return ok;
}

void WriteStateLogRow(std::FILE* log, const Simulator& sim, const pcc_joint_state_t& js) {
  std::fprintf(log, "%.6f,%lld", sim.time(), static_cast<long long>(sim.applied_tick()));
  for (int i = 0; i < js.n_q; ++i) std::fprintf(log, ",%.10g", js.q[i]);
  for (int i = 0; i < js.n_q; ++i) std::fprintf(log, ",%.10g", js.phi[i]);
  const Eigen::Vector2d p = sim.EndEffector(), r = sim.ReferencePosition(), f = sim.ContactForce();
  std::fprintf(log, ",%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", p.x(), p.y(), r.x(), r.y(), f.x(), f.y());
}

}  // namespace pcc
