#include "pcc_input_limits.h"

#include <math.h>

void pcc_input_limits_default(pcc_input_limits_t *lim, double phi_rate_max) {
  if (lim == 0) return;
  lim->offset_position = 0.01;
  lim->offset_position_step = 0.0005;
  lim->offset_compliance = 0.2;
  lim->offset_compliance_step = 0.01;
  lim->state_margin_angle = 0.1;
  lim->state_margin_compliance = 0.1;
  lim->state_angle_rate = 50.0;
  lim->state_actuator_rate = phi_rate_max > 0.0 ? 5.0 * phi_rate_max : INFINITY;
  lim->refusals_hold = 10;
  lim->refusals_window = 100;
}

static int positive(double v) { return v > 0.0; } /* false for NaN */

int pcc_input_limits_check(const pcc_input_limits_t *lim) {
  if (lim == 0) return PCC_RT_ERR_ARG;
  const double v[] = {lim->offset_position,    lim->offset_position_step, lim->offset_compliance,
                      lim->offset_compliance_step, lim->state_margin_angle, lim->state_margin_compliance,
                      lim->state_angle_rate,   lim->state_actuator_rate};
  for (int i = 0; i < (int)(sizeof v / sizeof v[0]); ++i) {
    if (!positive(v[i])) return PCC_RT_ERR_ARG;
  }
  return lim->refusals_hold >= 1 && lim->refusals_window >= 1 ? PCC_RT_OK : PCC_RT_ERR_ARG;
}

static double norm(const double *v, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += v[i] * v[i];
  return sqrt(s);
}

static double dist(const double *a, const double *b, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return sqrt(s);
}

int pcc_input_limits_offset_ok(const pcc_input_limits_t *lim, int m_p, int m_x, const double *dx,
                               const double *dx_now, const double *x_c, int64_t ticks) {
  if (lim == 0 || dx == 0 || dx_now == 0 || x_c == 0 || m_p < 1 || m_x < m_p || m_x > PCC_MAX_X || ticks < 1) {
    return 0;
  }
  const int m_c = m_x - m_p;
  const double k = (double)(ticks < PCC_OFFSET_STEP_TICKS_MAX ? ticks : PCC_OFFSET_STEP_TICKS_MAX), c = norm(x_c, m_c);
  /* written so that NaN compares false */
  return norm(dx, m_p) <= lim->offset_position &&
         dist(dx, dx_now, m_p) <= lim->offset_position_step * k &&
         norm(dx + m_p, m_c) <= lim->offset_compliance * c &&
         dist(dx + m_p, dx_now + m_p, m_c) <= lim->offset_compliance_step * c * k;
}

int pcc_input_limits_state_ok(const pcc_input_limits_t *lim, const pcc_arm_t *arm, const double *q,
                              const double *phi, const double *q_last, const double *phi_last,
                              int64_t ticks, int64_t dt_us) {
  if (lim == 0 || arm == 0 || q == 0 || phi == 0 || arm->n_joints < 1 || arm->n_joints > PCC_MAX_JOINTS) return 0;
  const int n = arm->n_joints;
  for (int i = 0; i < n; ++i) {
    const double qc = q[n + i];
    if (!(q[i] >= arm->qp_min[i] - lim->state_margin_angle && q[i] <= arm->qp_max[i] + lim->state_margin_angle &&
          qc >= arm->vsa[i].qc_min / (1.0 + lim->state_margin_compliance) &&
          qc <= arm->vsa[i].qc_max * (1.0 + lim->state_margin_compliance))) {
      return 0;
    }
  }
  if (q_last == 0 || phi_last == 0) return 1;
  if (ticks < 1 || dt_us < 1) return 0;
  /* one tick more than elapsed: the plant samples on its own clock */
  const double t = (double)(ticks + 1) * (double)dt_us * 1e-6;
  for (int i = 0; i < n; ++i) {
    if (!(fabs(q[i] - q_last[i]) <= lim->state_angle_rate * t)) return 0;
  }
  for (int i = 0; i < 2 * n; ++i) {
    if (!(fabs(phi[i] - phi_last[i]) <= lim->state_actuator_rate * t)) return 0;
  }
  return 1;
}
