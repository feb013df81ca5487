#include "export/plan_export.h"

#include <lcm/eventlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "export/time_law.h"
#include "model/errors.h"

extern "C" {
#include "pcc_channels.h"
#include "pcc_crc32.h"
#include "pcc_plan_header_t.h"
#include "pcc_plan_sample_t.h"
}

namespace pcc {
namespace {

void WriteEvent(lcm_eventlog_t* log, const char* channel, int64_t utime, std::vector<uint8_t>& buf) {
  lcm_eventlog_event_t ev{};
  ev.timestamp = utime;
  ev.channellen = static_cast<int32_t>(std::strlen(channel));
  ev.channel = const_cast<char*>(channel);
  ev.datalen = static_cast<int32_t>(buf.size());
  ev.data = buf.data();
  if (lcm_eventlog_write_event(log, &ev) != 0) throw InputError("plan: write failed");
}

// One sample against the joint rate bounds: x_dot and q_dot per second of plan time.
void CheckRates(const Model& model, VelocitySolver* solver, const ExecutionSpec& exec, const VectorXd& q,
                const VectorXd& x_dot, const VectorXd& q_dot, double dt, double tau, double t, RateCheck* rc) {
  const int n = model.n();
  VectorXd lo(n), hi(n), qd;
  for (int i = 0; i < n; ++i) {
    const double bound = i < model.n_p() ? exec.angle_rate : exec.compliance_rate;
    // as the runtime's tick: the rate bound and the joint limits over one tick
    lo(i) = std::max(-bound, std::min(0.0, (model.q_min()(i) - q(i)) / dt));
    hi(i) = std::min(bound, std::max(0.0, (model.q_max()(i) - q(i)) / dt));
    if (std::isfinite(bound)) rc->plan_rate_max = std::max(rc->plan_rate_max, std::abs(q_dot(i)) / bound);
  }
  pcc_sns_result_t res;
  if (solver->SolveScaled(q, x_dot, lo, hi, &qd, &res) != PCC_OK) {
    throw InputError("plan: no joint velocity at t = " + std::to_string(t) + " for the rate check");
  }
  const double s = res.status == PCC_SNS_SCALED ? res.scale : res.status == PCC_SNS_RANK_DEFICIENT ? 0.0 : 1.0;
  if (s >= 1.0) return;
  // a run goes on while the samples before it were scaled too
  if (rc->runs.empty() || rc->runs.back().tau_end < tau - 1.5 * dt) rc->runs.push_back({tau, tau, t, t, s, 0});
  ScaledRun& run = rc->runs.back();
  run.tau_end = tau;
  run.t_end = t;
  run.min_scale = std::min(run.min_scale, s);
  run.samples++;
  rc->scaled_samples++;
  if (s < rc->min_scale) {
    rc->min_scale = s;
    rc->tau_min_scale = tau;
    rc->t_min_scale = t;
  }
}

}  // namespace

VectorXd PlanConfiguration(const Model& model, const TaskPath& task, VelocitySolver* solver,
                           const PathResult& result, double t, double task_tol) {
  VectorXd q = InterpolatePath(result.samples, t);
  q = q.cwiseMax(model.q_min()).cwiseMin(model.q_max());
  // converged to rounding, not only to task_tol: the runtime differences q up to three times,
  // and a projection that stops anywhere within the tolerance leaves steps of up to ~4e-8 rad
  // between neighbouring samples (the slack of task_tol through J#) where the count changes
  if (solver->Correct(task.X(t), task_tol, 20, &q, 1) < 0) {
    throw InputError("plan: resampled configuration at t = " + std::to_string(t) + " does not converge");
  }
  return q;
}

PlanExportInfo WritePlan(const std::string& path, const Model& model, const TaskPath& task,
                         VelocitySolver* solver, const PathResult& result, const ExecutionSpec& exec,
                         double task_tol, int homotopy_class) {
  if (result.status != PathStatus::kCompleted || result.samples.size() < 2) {
    throw InputError("plan: the path did not complete; no plan written");
  }
  PlanExportInfo info;
  info.dt_us = std::lround(1e6 / exec.rate_hz);
  if (info.dt_us < 1) throw InputError("execution.rate_hz: above 1 MHz");
  const TimeLaw law(exec);
  const double T = law.total_s();
  info.duration_s = T;
  info.sample_count = std::lround(T * 1e6 / info.dt_us) + 1;
  const int n = model.n(), m = model.m();

  auto on_task = [&](double t) { return PlanConfiguration(model, task, solver, result, t, task_tol); };
  // Turn j plays q(t) + j w, w = q(1) - q(0): whole turns of the joint angles, nothing else, or
  // every turn after the first would start with a jump.
  VectorXd winding = VectorXd::Zero(n);
  if (law.turns() > 1) {
    const VectorXd d = on_task(1.0) - on_task(0.0);
    for (int i = 0; i < model.n_p(); ++i) winding(i) = 2.0 * M_PI * std::round(d(i) / (2.0 * M_PI));
    const double gap = (d - winding).lpNorm<Eigen::Infinity>();
    if (gap > kPeriodicGap) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.3g", gap);
      throw InputError("plan: " + std::to_string(law.turns()) + " turns need a path with q(1) = q(0), got |q(1) - q(0)| = " +
                       buf + " (the instantaneous mode has no end condition; global and multistart keep boundary: periodic)");
    }
  }
  // task-time advance of one tick at full speed: the step of the velocity bounds (2.9)
  const double dt_task = info.dt_us * 1e-6 / exec.duration_s;
  info.rate.checked = std::isfinite(exec.angle_rate) || std::isfinite(exec.compliance_rate);

  std::vector<std::vector<uint8_t>> encoded;
  encoded.reserve(info.sample_count);
  uint32_t crc = 0;
  for (long k = 0; k < info.sample_count; ++k) {
    const double tau = std::min(static_cast<double>(k) * info.dt_us * 1e-6, T);
    // progress s in turns; the last sample is the end of the last turn, a whole s inside the
    // plan starts the next turn at t = 0 (q(0) = q(1) - w there)
    const bool last = k == info.sample_count - 1;
    const double s_turns = last ? law.turns() : law.Progress(tau);
    const double turn = std::min(std::floor(s_turns), law.turns() - 1.0);
    const double t = s_turns - turn;
    VectorXd q = on_task(t);
    if (turn > 0) q += turn * winding;
    const VectorXd x = task.X(t), xd = task.XDot(t);
    // dq/dt of the exported path: the interpolant's slope q'_H on the task tangent,
    //   q' = q'_H + J#_W (x' - J q'_H),
    // the linearization of the Newton projection above (same W); J q' = x' to rounding wherever
    // J has full rank (SNS saturates a joint on a limit instead)
    const VectorXd slope_h = InterpolatePathSlope(result.samples, t);
    VectorXd slope;
    pcc_sns_result_t res;
    if (solver->Solve(q, xd, dt_task, &slope_h, &slope, &res) != PCC_OK || !slope.allFinite()) {
      throw InputError("plan: no path velocity at t = " + std::to_string(t));
    }
    // d/dtau = (ds/dtau) d/dt, ds/dtau = sigma / D
    const double sigma = law.Speed(tau);
    if (info.rate.checked) CheckRates(model, solver, exec, q, sigma * xd / exec.duration_s, sigma * slope / exec.duration_s,
                                      info.dt_us * 1e-6, tau, t, &info.rate);
    const VectorXd phi = model.Actuator(q);
    info.max_task_error = std::max(info.max_task_error, model.TaskError(q, x).norm());

    pcc_plan_sample_t s{};
    s.index = k;
    s.utime = k * info.dt_us;
    s.t = t;
    for (int i = 0; i < n; ++i) {
      s.q[i] = q(i);
      s.q_dot[i] = sigma * slope(i) / exec.duration_s;
      s.phi[i] = phi(i);
    }
    for (int i = 0; i < m; ++i) {
      s.x[i] = x(i);
      s.x_dot[i] = sigma * xd(i) / exec.duration_s;
    }
    std::vector<uint8_t> buf(pcc_plan_sample_t_encoded_size(&s));
    pcc_plan_sample_t_encode(buf.data(), 0, static_cast<int>(buf.size()), &s);
    crc = pcc_crc32_update(crc, buf.data(), buf.size());
    encoded.push_back(std::move(buf));
  }
  info.samples_crc32 = crc;

  pcc_plan_header_t h{};
  h.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                std::chrono::system_clock::now().time_since_epoch()).count();
  h.format_version = PCC_PLAN_HEADER_T_FORMAT_VERSION;
  std::strncpy(reinterpret_cast<char*>(h.arm_name), model.arm_name().c_str(), sizeof h.arm_name - 1);
  h.arm_crc32 = static_cast<int32_t>(pcc_arm_crc32(&model.arm()));
  h.n_joints = model.n_p();
  h.m_p = model.m_p();
  h.n_q = n;
  h.m_x = m;
  h.dt_us = info.dt_us;
  h.sample_count = info.sample_count;
  h.duration_s = T;
  h.cost = result.cost;
  h.homotopy_class = homotopy_class;
  h.samples_crc32 = static_cast<int32_t>(crc);
  std::vector<uint8_t> hb(pcc_plan_header_t_encoded_size(&h));
  pcc_plan_header_t_encode(hb.data(), 0, static_cast<int>(hb.size()), &h);

  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  if (!log) throw InputError(path + ": cannot create plan log");
  try {
    WriteEvent(log, PCC_CH_PLAN_HEADER, 0, hb);
    for (long k = 0; k < info.sample_count; ++k) WriteEvent(log, PCC_CH_PLAN_SAMPLE, k * info.dt_us, encoded[k]);
  } catch (...) {
    lcm_eventlog_destroy(log);
    throw;
  }
  lcm_eventlog_destroy(log);
  return info;
}

}  // namespace pcc
