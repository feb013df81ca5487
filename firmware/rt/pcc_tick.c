#include "pcc_tick.h"

#include <math.h>

#include "pcc_actuator.h"
#include "pcc_compliance.h"

static const double kZero[PCC_MAX_Q] = {0};

static double dmax(double a, double b) { return a > b ? a : b; }
static double dmin(double a, double b) { return a < b ? a : b; }

static int all_finite(const double *v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!isfinite(v[i])) return 0;
  }
  return 1;
}

/* Rate limit against prev, then clamp to the range; marks clamped actuators. */
static uint32_t limit_command(const pcc_tick_cfg_t *c, const double *prev, double dt, int n,
                              double *phi) {
  uint32_t mask = 0;
  for (int i = 0; i < n; ++i) {
    double v = phi[i];
    const double step = c->phi_rate[i] * dt;
    if (v > prev[i] + step) v = prev[i] + step;
    if (v < prev[i] - step) v = prev[i] - step;
    if (v > c->phi_max[i]) v = c->phi_max[i];
    if (v < c->phi_min[i]) v = c->phi_min[i];
    if (v != phi[i]) mask |= pcc_rt_bit(i);
    phi[i] = v;
  }
  return mask;
}

/* The actuator target at q (h of docs/architecture.md, with the feedforward and compliance override of the
 * configuration); qd, qdd: the planned motion's velocity and acceleration, NULL for none. */
static int actuator_target(const pcc_tick_t *tk, const double *q, const double *qd,
                           const double *qdd, double *phi) {
  const pcc_tick_cfg_t *c = &tk->cfg;
  const pcc_arm_t *arm = c->arm;
  const int n_p = arm->n_joints;
  double q_act[PCC_MAX_Q];
  for (int i = 0; i < 2 * n_p; ++i) q_act[i] = q[i];
  if (c->min_compliance) {
    for (int i = 0; i < n_p; ++i) q_act[n_p + i] = arm->vsa[i].qc_min;
  }
  int err = pcc_actuator_map(arm, q_act, phi);
  if (err != PCC_OK) return err;
  if (c->feedforward == PCC_TICK_FF_NONE) {
    for (int i = 0; i < n_p; ++i) phi[i] = q_act[i];
  } else if (c->feedforward == PCC_TICK_FF_DYNAMIC && qd != 0 && qdd != 0) {
    double tau[PCC_MAX_JOINTS];
    err = pcc_inverse_dynamics(arm, &c->inertia, q_act, qd, qdd, 0, tau);
    if (err != PCC_OK) return err;
    for (int i = 0; i < n_p; ++i) phi[i] += q_act[n_p + i] * (tau[i] + c->joint_damping * qd[i]);
  }
  return PCC_OK;
}

int pcc_tick_init(pcc_tick_t *tk, const pcc_tick_cfg_t *cfg, const double *q0) {
  if (tk == 0 || cfg == 0 || cfg->arm == 0 || q0 == 0) return PCC_RT_ERR_ARG;
  const int n_p = cfg->arm->n_joints;
  if (n_p < 1 || n_p > PCC_MAX_JOINTS || (cfg->m_p != 2 && cfg->m_p != 3)) return PCC_RT_ERR_ARG;
  if ((cfg->weight != PCC_TICK_W_ACTUATOR && cfg->weight != PCC_TICK_W_JOINT) ||
      !(cfg->gain >= 0.0) || !isfinite(cfg->gain) || !(cfg->null_gain >= 0.0) ||
      !isfinite(cfg->null_gain) || (unsigned)cfg->feedforward > (unsigned)PCC_TICK_FF_NONE ||
      !(cfg->joint_damping >= 0.0) || !isfinite(cfg->joint_damping) ||
      !(cfg->actuator_lag_s >= 0.0) || !isfinite(cfg->actuator_lag_s)) {
    return PCC_RT_ERR_ARG;
  }
  for (int i = 0; i < n_p; ++i) {
    if (!(cfg->inertia.mass[i] >= 0.0) || !(cfg->inertia.inertia[i] >= 0.0) ||
        !isfinite(cfg->inertia.mass[i]) || !isfinite(cfg->inertia.inertia[i])) {
      return PCC_RT_ERR_ARG;
    }
  }
  tk->cfg = *cfg;
  tk->n = 2 * n_p;
  tk->m = pcc_task_m(cfg->m_p);
  for (int i = 0; i < tk->n; ++i) {
    if (!(cfg->qd_max[i] > 0.0) || !isfinite(cfg->phi_min[i]) || !isfinite(cfg->phi_max[i]) ||
        !(cfg->phi_max[i] > cfg->phi_min[i]) || !isfinite(cfg->phi_rate[i]) ||
        !(cfg->phi_rate[i] > 0.0)) {
      return PCC_RT_ERR_ARG;
    }
  }
  if (!all_finite(q0, tk->n)) return PCC_RT_ERR_NONFINITE;
  pcc_arm_q_limits(cfg->arm, tk->q_min, tk->q_max);
  double phi[PCC_MAX_Q];
  const int err = actuator_target(tk, q0, 0, 0, phi);
  if (err != PCC_OK) {
    tk->core_err = err;
    return PCC_RT_ERR_CORE;
  }
  if (!all_finite(phi, tk->n)) return PCC_RT_ERR_NONFINITE;
  for (int i = 0; i < tk->n; ++i) {
    tk->q_cmd[i] = q0[i];
    tk->phi_cmd[i] = tk->phi_des[i] = phi[i];
  }
  /* no rate limit on the first command, only the range */
  for (int i = 0; i < tk->n; ++i) {
    if (tk->phi_cmd[i] > cfg->phi_max[i]) tk->phi_cmd[i] = cfg->phi_max[i];
    if (tk->phi_cmd[i] < cfg->phi_min[i]) tk->phi_cmd[i] = cfg->phi_min[i];
  }
  tk->task_error = 0.0;
  tk->correction = 0.0;
  tk->saturated = 0;
  tk->task_scale = tk->corr_scale = 1.0;
  tk->scaled_ticks = 0;
  for (int i = 0; i < PCC_MAX_Q; ++i) tk->side[i] = 0;
  tk->clamped = 0;
  tk->core_err = PCC_OK;
  tk->sns_status = PCC_SNS_FREE;
  return PCC_RT_OK;
}

int pcc_tick_process(pcc_tick_t *tk, const pcc_tick_ref_t *ref, int64_t dt_us) {
  if (tk == 0 || ref == 0 || ref->q == 0 || ref->q_dot == 0 || ref->x == 0 || ref->x_dot == 0 ||
      dt_us < 1) {
    return PCC_RT_ERR_ARG;
  }
  const double *q_plan = ref->q, *qd_plan = ref->q_dot, *x_ref = ref->x, *xd_ref = ref->x_dot;
  const double *dx = ref->dx;
  const int n = tk->n, m = tk->m, m_p = tk->cfg.m_p;
  const pcc_arm_t *arm = tk->cfg.arm;
  const double dt = (double)dt_us * 1e-6;
  if (!all_finite(q_plan, n) || !all_finite(qd_plan, n) || !all_finite(x_ref, m) ||
      !all_finite(xd_ref, m) || (dx != 0 && !all_finite(dx, m)) ||
      (ref->q_next != 0 && !all_finite(ref->q_next, n)) ||
      (ref->q_dot_next != 0 && !all_finite(ref->q_dot_next, n)) ||
      (ref->q_ddot_next != 0 && !all_finite(ref->q_ddot_next, n))) {
    return PCC_RT_ERR_NONFINITE;
  }
  double x_goal[PCC_MAX_X], f[PCC_MAX_X], e[PCC_MAX_X], r_corr[PCC_MAX_X];
  for (int i = 0; i < m; ++i) x_goal[i] = x_ref[i] + (dx ? dx[i] : 0.0);
  int err = pcc_forward(arm, m_p, tk->q_cmd, f);
  if (err == PCC_OK) err = pcc_total_jacobian(arm, m_p, tk->q_cmd, &tk->J);
  if (err == PCC_OK) {
    if (tk->cfg.weight == PCC_TICK_W_ACTUATOR) {
      err = pcc_actuator_weight(arm, tk->q_cmd, &tk->W);
    } else {
      tk->W.rows = tk->W.cols = n;
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) tk->W.a[a][b] = a == b ? 1.0 : 0.0;
      }
    }
  }
  if (err != PCC_OK) {
    tk->core_err = err;
    return PCC_RT_ERR_CORE;
  }
  pcc_task_error(m_p, f, x_goal, e);
  double e2 = 0.0;
  for (int i = 0; i < m; ++i) {
    r_corr[i] = -tk->cfg.gain * e[i];
    e2 += e[i] * e[i];
  }

  double pref[PCC_MAX_Q], lo[PCC_MAX_Q], hi[PCC_MAX_Q], qd[PCC_MAX_Q];
  double step[PCC_MAX_Q];
  for (int i = 0; i < n; ++i) {
    pref[i] = qd_plan[i] + tk->cfg.null_gain * (q_plan[i] - tk->q_cmd[i]);
    step[i] = ref->q_next ? ref->q_next[i] - q_plan[i] : qd_plan[i] * dt;
    /* (2.9) with the rate limit, for the step q_cmd takes: qd dt plus the plan's own step
     * beyond q_dot_plan dt; a joint already past a bound may not move further out */
    const double v = tk->cfg.qd_max[i], bias = step[i] / dt - qd_plan[i];
    lo[i] = dmax(-v, dmin(0.0, (tk->q_min[i] - tk->q_cmd[i]) / dt)) - bias;
    hi[i] = dmin(v, dmax(0.0, (tk->q_max[i] - tk->q_cmd[i]) / dt)) - bias;
  }
  const pcc_sns_problem_t p = {.J = &tk->J, .W = &tk->W, .x_dot = xd_ref, .qd_pref = pref,
                               .qd_min = lo, .qd_max = hi, .rcond = 0.0, .x_corr = r_corr,
                               .task_scaling = 1, .side0 = tk->side,
                               .scale_probes = PCC_TICK_SCALE_PROBES};
  pcc_sns_result_t res;
  err = pcc_sns_solve(&p, qd, &res, &tk->ws);
  if (err != PCC_OK) {
    tk->core_err = err;
    return err == PCC_ERR_NONFINITE ? PCC_RT_ERR_NONFINITE : PCC_RT_ERR_CORE;
  }
  double q_new[PCC_MAX_Q], phi[PCC_MAX_Q];
  double corr = 0.0;
  if (res.status == PCC_SNS_RANK_DEFICIENT) {
    /* no admissible velocity even scaled: SNS's least-squares best effort ignores the bounds;
     * keep the step inside them (the joint rate and limit bounds hold on every tick; the task
     * error grows) */
    for (int i = 0; i < n; ++i) qd[i] = dmin(hi[i], dmax(lo[i], qd[i]));
  }
  for (int i = 0; i < n; ++i) {
    q_new[i] = tk->q_cmd[i] + step[i] + (qd[i] - qd_plan[i]) * dt;
    /* a least-squares best effort (SNS rank deficient) may leave the range: never emit that */
    if (q_new[i] < tk->q_min[i]) q_new[i] = tk->q_min[i];
    if (q_new[i] > tk->q_max[i]) q_new[i] = tk->q_max[i];
    corr = dmax(corr, fabs(qd[i] - qd_plan[i]));
  }
  if (!all_finite(q_new, n)) return PCC_RT_ERR_NONFINITE;
  double phi_des[PCC_MAX_Q];
  err = actuator_target(tk, q_new, ref->q_dot_next ? ref->q_dot_next : qd_plan,
                        ref->q_ddot_next ? ref->q_ddot_next : kZero, phi_des);
  if (err != PCC_OK) {
    tk->core_err = err;
    return PCC_RT_ERR_CORE;
  }
  for (int i = 0; i < n; ++i) {
    phi[i] = phi_des[i];
    if (tk->cfg.feedforward == PCC_TICK_FF_DYNAMIC) {
      phi[i] = 0.5 * (tk->phi_des[i] + phi_des[i]) +
               tk->cfg.actuator_lag_s * (phi_des[i] - tk->phi_des[i]) / dt;
    }
  }
  if (!all_finite(phi, n) || !all_finite(phi_des, n)) return PCC_RT_ERR_NONFINITE;
  const uint32_t clamped = limit_command(&tk->cfg, tk->phi_cmd, dt, n, phi);

  uint32_t sat = 0;
  for (int i = 0; i < n; ++i) {
    tk->side[i] = res.status == PCC_SNS_RANK_DEFICIENT ? 0 : res.side[i];
    if (res.side[i] != 0) sat |= pcc_rt_bit(i);
    tk->q_cmd[i] = q_new[i];
    tk->phi_cmd[i] = phi[i];
    tk->phi_des[i] = phi_des[i];
  }
  tk->saturated = sat;
  tk->clamped = clamped;
  tk->task_error = sqrt(e2);
  tk->correction = corr;
  tk->sns_status = res.status;
  tk->task_scale = res.scale;
  tk->corr_scale = res.corr_scale;
  if (res.status == PCC_SNS_SCALED) tk->scaled_ticks++;
  tk->core_err = PCC_OK;
  return PCC_RT_OK;
}

int pcc_tick_hold(pcc_tick_t *tk, int64_t dt_us) {
  if (tk == 0 || tk->cfg.arm == 0 || dt_us < 1) return PCC_RT_ERR_ARG;
  double phi[PCC_MAX_Q];
  const int err = actuator_target(tk, tk->q_cmd, 0, 0, phi);
  if (err != PCC_OK) {
    tk->core_err = err;
    return PCC_RT_ERR_CORE;
  }
  const int n = tk->n;
  double target[PCC_MAX_Q];
  for (int i = 0; i < n; ++i) target[i] = phi[i];
  const uint32_t clamped = limit_command(&tk->cfg, tk->phi_cmd, (double)dt_us * 1e-6, n, phi);
  if (!all_finite(phi, n)) return PCC_RT_ERR_NONFINITE;
  for (int i = 0; i < n; ++i) {
    tk->phi_cmd[i] = phi[i];
    tk->phi_des[i] = target[i];
  }
  tk->clamped = clamped;
  return PCC_RT_OK;
}
