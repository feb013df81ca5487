#include "pcc_plan_player.h"

#include <math.h>
#include <string.h>

static int64_t last_tick(const pcc_time_law_t *law, int64_t dt_us) {
  if (!isfinite(law->total_s)) return INT64_MAX;
  return (int64_t)llround(law->total_s * 1e6 / (double)dt_us);
}

int pcc_plan_player_init(pcc_plan_player_t *pl, pcc_plan_store_t *plan, int64_t turns) {
  if (pl == 0 || plan == 0 || !plan->have_header) return PCC_RT_ERR_ARG;
  memset(pl, 0, sizeof *pl);
  if (turns == 0) turns = plan->turns;
  if (!plan->periodic && turns != plan->turns) return PCC_RT_ERR_ARG;
  if (pcc_time_law_init(&pl->law, plan->pass_s, plan->ramp_s, turns) != PCC_OK) {
    return PCC_RT_ERR_ARG;
  }
  pl->plan = plan;
  pl->dt_us = plan->dt_us;
  pl->last = last_tick(&pl->law, pl->dt_us);
  return PCC_RT_OK;
}

/* Progress at tick k, and where in the knots it lies; past the last tick, the last, at rest. */
static void progress(const pcc_plan_player_t *pl, int64_t k, double *tau, double *s, double *s_tau,
                     double *s_tautau, double *pass, double *knot_s) {
  *tau = k >= pl->last ? pl->law.total_s : (double)k * (double)pl->dt_us * 1e-6;
  pcc_time_law_eval(&pl->law, *tau, s, s_tau, s_tautau);
  if (k > pl->last) *s_tau = *s_tautau = 0.0; /* held still past the end */
  *pass = 0.0;
  *knot_s = *s;
  if (pl->plan->periodic) {
    /* a whole s inside the plan starts the next pass at t = 0; the end is t = 1 of the last */
    double j = floor(*s);
    if (pl->law.turns != PCC_TIME_LAW_FOREVER && j > (double)pl->law.turns - 1.0) {
      j = (double)pl->law.turns - 1.0;
    }
    *pass = j;
    *knot_s = *s - j;
  }
}

int pcc_plan_player_covers(const pcc_plan_player_t *pl, int64_t k) {
  if (pl == 0 || pl->plan == 0 || k < 0) return 0;
  double tau, s, sd, sdd, pass, ks;
  progress(pl, k, &tau, &s, &sd, &sdd, &pass, &ks);
  return pcc_plan_store_covers(pl->plan, ks);
}

int pcc_plan_player_point(pcc_plan_player_t *pl, int64_t k, pcc_plan_point_t *out) {
  if (pl == 0 || pl->plan == 0 || out == 0 || k < 0) return PCC_RT_ERR_ARG;
  double tau, s, sd, sdd, pass, ks;
  progress(pl, k, &tau, &s, &sd, &sdd, &pass, &ks);
  const pcc_plan_store_t *st = pl->plan;
  const int n = st->n_q, m = st->m_x;
  double v[3 * (PCC_MAX_Q + PCC_MAX_X)];
  const int err = pcc_plan_store_eval(st, ks, &pl->hint, v);
  if (err != PCC_RT_OK) return err;
  pcc_plan_store_release(pl->plan, pl->hint);
  out->index = k < pl->last ? k : pl->last;
  out->tau = tau;
  out->s = s;
  /* a periodic pass has t = ks in [0, 1]; a plan of several passes is at t = 0 of the next pass
   * where s is whole, except at its end */
  out->t = st->periodic ? ks : (ks >= st->s_end ? 1.0 : ks - floor(ks));
  const double *q = v, *q1 = v + n, *q2 = v + 2 * n, *x = v + 3 * n, *x1 = x + m;
  for (int i = 0; i < n; ++i) {
    out->q[i] = q[i] + pass * st->winding[i];
    out->q_dot[i] = q1[i] * sd;
    out->q_ddot[i] = q2[i] * sd * sd + q1[i] * sdd;
  }
  for (int i = 0; i < m; ++i) {
    out->x[i] = x[i];
    out->x_dot[i] = x1[i] * sd;
  }
  return PCC_RT_OK;
}

int64_t pcc_plan_player_stop(pcc_plan_player_t *pl, int64_t k) {
  if (pl == 0 || pl->plan == 0 || k < 0) return -1;
  if (pl->plan->periodic) {
    (void)pcc_time_law_stop(&pl->law, (double)k * (double)pl->dt_us * 1e-6);
    pl->last = last_tick(&pl->law, pl->dt_us);
  }
  return pl->last;
}
