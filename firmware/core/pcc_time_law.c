#include "pcc_time_law.h"

#include <math.h>

double pcc_smoothstep(double u) { return u * u * u * u * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u))); }

double pcc_smoothstep_integral(double u) {
  return u * u * u * u * u * (7.0 + u * (-14.0 + u * (10.0 - 2.5 * u)));
}

/* The smallest whole number >= x, for 0 <= x <= 2^52 (no libm call: the core's only external
 * symbols are the math functions it needs for the model). */
static double whole_up(double x) {
  const double c = (double)(int64_t)x;
  return c < x ? c + 1.0 : c;
}

/* S'(u) = 140 u^3 (1 - u)^3 */
static double smoothstep_slope(double u) {
  const double w = u * (1.0 - u);
  return 140.0 * w * w * w;
}

int pcc_time_law_init(pcc_time_law_t *tl, double pass_s, double ramp_s, int64_t turns) {
  if (tl == 0 || !(pass_s > 0.0) || !isfinite(pass_s) || !(ramp_s >= 0.0) || !isfinite(ramp_s) ||
      (turns < 1 && turns != PCC_TIME_LAW_FOREVER) || turns > ((int64_t)1 << 40)) {
    return PCC_ERR_ARG;
  }
  if (turns != PCC_TIME_LAW_FOREVER && ramp_s > (double)turns * pass_s) return PCC_ERR_ARG;
  tl->pass_s = pass_s;
  tl->ramp_s = ramp_s;
  tl->turns = turns;
  tl->total_s = turns == PCC_TIME_LAW_FOREVER ? INFINITY : (double)turns * pass_s + ramp_s;
  return PCC_OK;
}

void pcc_time_law_eval(const pcc_time_law_t *tl, double tau, double *s, double *s_tau,
                       double *s_tautau) {
  const double D = tl->pass_s, R = tl->ramp_s, T = tl->total_s;
  double pos, speed, accel;
  if (tau <= 0.0) tau = 0.0;
  if (tau >= T) tau = T;
  if (tau < R) {
    const double u = tau / R;
    pos = R * pcc_smoothstep_integral(u) / D;
    speed = pcc_smoothstep(u);
    accel = smoothstep_slope(u) / R;
  } else if (tau > T - R) {
    const double u = (T - tau) / R;
    pos = (double)tl->turns - R * pcc_smoothstep_integral(u) / D;
    speed = pcc_smoothstep(u);
    accel = -smoothstep_slope(u) / R;
  } else {
    /* the start ramp covered R / 2 seconds' worth of progress */
    pos = (tau - 0.5 * R) / D;
    speed = 1.0;
    accel = 0.0;
  }
  if (tl->turns != PCC_TIME_LAW_FOREVER && tau >= T) {
    pos = (double)tl->turns; /* exactly N at the end */
    speed = accel = 0.0;
    if (R == 0.0) speed = 1.0; /* no ramp: the end is reached at full speed */
  }
  *s = pos;
  if (s_tau != 0) *s_tau = speed / D;
  if (s_tautau != 0) *s_tautau = accel / D;
}

double pcc_time_law_stop(pcc_time_law_t *tl, double tau) {
  const double D = tl->pass_s;
  /* at most the 2^40 passes init allows (a longer run stops there) */
  const double most = (double)((int64_t)1 << 40);
  double n = (tau > 0.0 ? tau : 0.0) / D;
  double n_ramp = tl->ramp_s / D;
  n = n < most ? whole_up(n) : most;
  n_ramp = n_ramp < most ? whole_up(n_ramp) : most;
  if (n < n_ramp) n = n_ramp;
  if (n < 1.0) n = 1.0;
  if (tl->turns == PCC_TIME_LAW_FOREVER || n < (double)tl->turns) tl->turns = (int64_t)n;
  tl->total_s = (double)tl->turns * D + tl->ramp_s;
  return tl->total_s;
}
