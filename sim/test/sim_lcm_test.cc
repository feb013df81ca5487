// The closed loop in process: the runtime (firmware/rt) and the simulator on one memq:// LCM
// instance, ticked in lock step (one simulator period, then the runtime's tick), playing the
// shipped block task's 10 s plan made by pcc-plan at test time (fixture sim.make_plan).
#include "sim_lcm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "../../firmware/rt/test/rt_test_util.h"
#include "model/initial_config.h"
#include "pcc_vsa.h"
#include "model/task_file.h"

extern "C" {
#include "pcc_transport.h"
#include "pcc_transport_lcm.h"
}

namespace pcc {
namespace {

void OnProbe(const lcm_recv_buf_t* rbuf, const char*, void* user) {
  pcc_probe_result_t r;
  if (pcc_probe_result_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &r) > 0) {
    static_cast<std::vector<pcc_probe_result_t>*>(user)->push_back(r);
  }
}

void OnContact(const lcm_recv_buf_t* rbuf, const char*, void* user) {
  pcc_sim_contact_t m;
  if (pcc_sim_contact_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &m) > 0) {
    static_cast<std::vector<pcc_sim_contact_t>*>(user)->push_back(m);
  }
}

struct LoopResult {
  double max_lag = 0.0;         // max |p - f(q_ref)|, the runtime's reference of the tick
  double max_plan_error = 0.0;  // max |p - x_plan|
  double rms_plan_error = 0.0;  // over the plan's ticks
  double end_error = 0.0;       // |p - x(1)| after the hold
  double max_penetration = 0.0;  // deepest into any wall
  Eigen::Vector2d force_end = Eigen::Vector2d::Zero();  // the environment's force at the end
  SimCounters counters;
  int64_t rt_bad_frames = 0;
  int rt_state = -1;
  std::vector<pcc_probe_result_t> probes;
  std::vector<double> probe_vs_own;  // each probe against (2.15) at the plant's configuration then
  std::vector<pcc_sim_contact_t> contacts;
};

// |c_x - C| / |C| over the upper triangle, C = J(q) C_q J(q)^T (2.15) at the plant's own
// configuration (q_c of the VSAs' positions): what the probe should find but gravity's stiffness.
double ProbeVsOwnConfiguration(const Model& model, const PlantState& s, const pcc_probe_result_t& r) {
  const int n = model.n_p();
  VectorXd q(2 * n);
  for (int i = 0; i < n; ++i) q(i) = s.q(i), q(n + i) = pcc_vsa_qc(&model.arm().vsa[i], s.phi_c(i));
  const MatrixXd J = model.Jacobian(q).topLeftCorner(2, n);
  const Eigen::Matrix2d C = J * q.tail(n).asDiagonal() * J.transpose();
  const double own[3] = {C(0, 0), C(0, 1), C(1, 1)};
  double num = 0.0, den = 0.0;
  for (int i = 0; i < 3; ++i) num += (r.c_x[i] - own[i]) * (r.c_x[i] - own[i]), den += own[i] * own[i];
  return std::sqrt(num / den);
}

// The 10 s block plan played by the runtime against the plant in `env`, and 0.5 s of holding
// its end.
void RunBlockPlan(const Environment& env, LoopResult* out) {
  RtFixture fx;
  ASSERT_TRUE(fx.Load());
  const TaskSpec spec = LoadTaskFile(PCC_RT_TASK);
  const Model model = MakeModel(spec);
  SimOptions opt;
  opt.probe_times = {1.0, 3.0, 5.0, 7.0, 9.0, 10.0};
  Simulator sim(model, StartConfiguration(spec, model).q, env, PlantParams{}, opt);

  pcc_transport_lcm_t lcm{};
  ASSERT_EQ(pcc_transport_lcm_ops.open(&lcm, "memq://"), PCC_RT_OK);
  lcm_subscribe(lcm.lcm, PCC_CH_PROBE_RESULT, OnProbe, &out->probes);
  lcm_subscribe(lcm.lcm, PCC_CH_SIM_CONTACT, OnContact, &out->contacts);
  // the static feedforward: this plan starts and ends moving (no --ramp), the plant at rest
  // (the dynamic one: feedforward_test.cc)
  fx.cfg.tick.feedforward = PCC_TICK_FF_STATIC;
  pcc_sup_cfg_t sup;
  pcc_sup_cfg_default(&sup);
  pcc_runtime_t rt;
  ASSERT_EQ(pcc_runtime_init(&rt, &fx.player, &fx.cfg.tick, &sup, &pcc_transport_lcm_ops, &lcm), PCC_RT_OK);
  {
    SimLcmNode node(&sim, lcm.lcm, nullptr);
    double sum_sq = 0.0;
    int count = 0;
    std::vector<PlantState> own_states;  // the plant at each probe
    const int ticks = 10501;  // the plan's 10,001 ticks and 0.5 s of holding the end
    for (int k = 0; k < ticks; ++k) {
      const int64_t probes_before = sim.counters().probes;
      ASSERT_TRUE(node.Step());
      if (sim.counters().probes > probes_before) own_states.push_back(sim.state());
      ASSERT_GE(pcc_runtime_process(&rt, 1000), 0);
      ASSERT_GE(node.Receive(), 0);
      for (const HalfPlane& w : env.walls) out->max_penetration = std::max(out->max_penetration, Penetration(w, sim.EndEffector()));
      if (k < 10) continue;
      out->max_lag = std::max(out->max_lag, (sim.EndEffector() - sim.ReferencePosition()).norm());
      const int64_t j = std::min<int64_t>(rt.plan_index - 1, fx.player.last);
      pcc_plan_point_t pt;
      pt = fx.At(j);
      const double e = (sim.EndEffector() - Eigen::Vector2d(pt.x[0], pt.x[1])).norm();
      out->max_plan_error = std::max(out->max_plan_error, e);
      if (k < (fx.player.last + 1)) sum_sq += e * e, ++count;
    }
    out->rms_plan_error = std::sqrt(sum_sq / count);
    out->end_error = (sim.EndEffector() - spec.path->X(1.0).head(2)).norm();
    out->force_end = sim.ContactForce();
    out->counters = sim.counters();
    out->rt_bad_frames = rt.bad_frames;
    out->rt_state = rt.sup.state;
    ASSERT_EQ(own_states.size(), out->probes.size());
    for (size_t i = 0; i < own_states.size(); ++i) {
      out->probe_vs_own.push_back(ProbeVsOwnConfiguration(model, own_states[i], out->probes[i]));
    }
  }
  pcc_transport_lcm_ops.close(&lcm);
  std::printf("end effector (reach units): max |p - f(q_ref)| %.2e, max |p - x_plan| %.2e, rms %.2e, at the end %.2e; "
              "deepest in a wall %.2e, force at the end [%.3g, %.3g]\n",
              out->max_lag, out->max_plan_error, out->rms_plan_error, out->end_error, out->max_penetration,
              out->force_end.x(), out->force_end.y());
  for (const pcc_probe_result_t& r : out->probes) {
    const size_t i = static_cast<size_t>(&r - out->probes.data());
    std::printf("probe t = %.3f s: relative Frobenius error %.2e against the command, %.2e against (2.15) at the "
                "plant's configuration\n",
                1e-6 * static_cast<double>(r.utime), r.error_rel, out->probe_vs_own[i]);
  }
}

void ExpectAllCommandsTaken(const LoopResult& r) {
  EXPECT_EQ(r.rt_state, PCC_SUP_RUN);
  EXPECT_EQ(r.rt_bad_frames, 0);
  EXPECT_EQ(r.counters.ignored(), 0);
  EXPECT_GE(r.counters.commands, 10500);
}

TEST(SimLcm, RuntimeAndPlantFollowTheBlockPlan) {
  LoopResult r;
  RunBlockPlan(Environment{}, &r);
  ExpectAllCommandsTaken(r);
  // The runtime plays the plan open loop (passive compliance: no feedback of the measured
  // state), so the end effector shows the plant's dynamics: the arm, made very compliant by the
  // block task (the wrist reaches q_c = 8), sways in a lightly damped mode of about 1.2 Hz
  // (measured: max 2.4e-2, rms 8e-3, 5e-3 half a second after the end).
  EXPECT_LT(r.max_lag, 3e-2);
  EXPECT_LT(r.max_plan_error, 3e-2);
  EXPECT_LT(r.rms_plan_error, 1e-2);
  EXPECT_LT(r.end_error, 1e-2);
  ASSERT_EQ(r.probes.size(), 6u);
  for (size_t i = 0; i < r.probes.size(); ++i) {
    const pcc_probe_result_t& p = r.probes[i];
    // The probe measures the stiffness of the springs and of gravity about the configuration the
    // arm has; (2.15) C_x = J C_q J^T there leaves gravity's part out, which grows with the joint
    // compliance (measured: 1.0 % at 1 s, 3.2 % at 10 s where q_c3 = 8; in a horizontal plane
    // they agree to 1e-6, plant_test).
    EXPECT_LT(r.probe_vs_own[i], 0.04) << p.utime;
    // Against the command it also shows the sway: up to 2.5 % along the path; at 10 s, where the
    // plan stops and the soft wrist swings on, 18.5 %.
    EXPECT_LT(p.error_rel, p.utime < 10000000 ? 0.03 : 0.25) << p.utime;
  }
}

// The block task's surroundings (sim/env/block_wall.yaml): the surface under the path and the
// wall past its end stop the swaying arm.
TEST(SimLcm, SurfaceAndWallStopTheArm) {
  const Environment env = LoadEnvironmentFile(PCC_SOURCE_DIR "/sim/env/block_wall.yaml");
  LoopResult r;
  RunBlockPlan(env, &r);
  ExpectAllCommandsTaken(r);
  // measured: it touches (2.5e-4 deep at most, k = 2000) and sways less: max 1.3e-2, rms 5e-3
  EXPECT_GT(r.max_penetration, 0.0);
  EXPECT_LT(r.max_penetration, 1e-3);
  EXPECT_LT(r.max_plan_error, 2e-2);
  EXPECT_LT(r.rms_plan_error, 7e-3);
  // the contact messages say the same, one per joint state
  ASSERT_EQ(static_cast<int64_t>(r.contacts.size()), r.counters.states);
  double deepest = 0.0, largest_force = 0.0;
  for (size_t i = 0; i < r.contacts.size(); ++i) {
    const pcc_sim_contact_t& c = r.contacts[i];
    EXPECT_EQ(c.seq, static_cast<int64_t>(i) + 1);
    deepest = std::max(deepest, c.penetration);
    largest_force = std::max(largest_force, std::hypot(c.force[0], c.force[1]));
    if (c.penetration <= 0.0) {
      EXPECT_EQ(std::hypot(c.force[0], c.force[1]), 0.0) << "free at t = " << c.utime;
    }
  }
  EXPECT_EQ(deepest, r.max_penetration);
  EXPECT_GT(largest_force, 0.0);
  std::printf("largest contact force %.3g arm weights\n", largest_force);
}

}  // namespace
}  // namespace pcc
