#include "pcc_sns.h"

#include <math.h>

/* Greedy saturation stalled: solve (2.10) exactly; qd keeps the greedy best effort if the QP
 * has no solution. */
static int exact_fallback(const pcc_sns_problem_t *p, const double *wqn, double *qd,
                          pcc_sns_result_t *res, pcc_sns_ws_t *ws) {
  const int n = p->J->cols;
  double g0[PCC_MAX_Q], ce0[PCC_MAX_X], x[PCC_MAX_Q];
  signed char side[PCC_MAX_Q];
  for (int i = 0; i < n; ++i) g0[i] = -wqn[i];
  for (int i = 0; i < p->J->rows; ++i) ce0[i] = -p->x_dot[i];
  pcc_qp_status_t st;
  const int err = pcc_qp_solve(p->W, g0, p->J, ce0, p->qd_min, p->qd_max, x, side, &st, &ws->qp);
  if (err != PCC_OK && err != PCC_ERR_NO_CONVERGE) return err;
  if (err != PCC_OK || st != PCC_QP_OPTIMAL) {
    res->status = PCC_SNS_RANK_DEFICIENT;
    return PCC_OK;
  }
  res->fallback = 1;
  res->n_saturated = 0;
  for (int i = 0; i < n; ++i) {
    /* the active-set solution meets the bounds to rounding; pin them exactly */
    if (side[i] < 0) x[i] = p->qd_min[i];
    if (side[i] > 0) x[i] = p->qd_max[i];
    qd[i] = x[i];
    res->side[i] = side[i];
    res->n_saturated += side[i] != 0;
  }
  res->status = res->n_saturated > 0 ? PCC_SNS_SATURATED : PCC_SNS_FREE;
  return PCC_OK;
}

int pcc_sns_solve(const pcc_sns_problem_t *p, double *qd, pcc_sns_result_t *res,
                  pcc_sns_ws_t *ws) {
  if (p == 0 || p->J == 0 || p->W == 0 || p->x_dot == 0 || p->qd_min == 0 || p->qd_max == 0 ||
      qd == 0 || res == 0 || ws == 0) {
    return PCC_ERR_ARG;
  }
  const pcc_mat_t *J = p->J, *W = p->W;
  const int m = J->rows, n = J->cols;
  if (m < 1 || m > PCC_MAX_X || n < 1 || n > PCC_MAX_Q || W->rows != n || W->cols != n) {
    return PCC_ERR_ARG;
  }
  for (int i = 0; i < n; ++i) {
    if (isnan(p->qd_min[i]) || isnan(p->qd_max[i])) return PCC_ERR_NONFINITE;
    if (p->qd_min[i] > p->qd_max[i]) return PCC_ERR_ARG;
    if (p->qd_pref != 0 && !isfinite(p->qd_pref[i])) return PCC_ERR_NONFINITE;
  }
  for (int i = 0; i < m; ++i) {
    if (!isfinite(p->x_dot[i])) return PCC_ERR_NONFINITE;
  }
  const double rcond = p->rcond > 0.0 ? p->rcond : PCC_WPINV_RCOND;

  double qn[PCC_MAX_Q], wqn[PCC_MAX_Q];
  for (int i = 0; i < n; ++i) qn[i] = p->qd_pref ? p->qd_pref[i] : 0.0;
  for (int a = 0; a < n; ++a) {
    double v = 0.0;
    for (int b = 0; b < n; ++b) v += W->a[a][b] * qn[b];
    wqn[a] = v;
  }
  for (int i = 0; i < n; ++i) res->side[i] = 0;
  res->status = PCC_SNS_FREE;
  res->n_saturated = 0;
  res->fallback = 0;

  for (int iter = 1; iter <= PCC_SNS_MAX_ITER; ++iter) {
    res->iterations = iter;
    int F[PCC_MAX_Q], nf = 0;
    double v[PCC_MAX_Q]; /* saturated velocities, 0 on free joints */
    for (int i = 0; i < n; ++i) {
      v[i] = res->side[i] > 0 ? p->qd_max[i] : (res->side[i] < 0 ? p->qd_min[i] : 0.0);
      if (res->side[i] == 0) F[nf++] = i;
      else if (!isfinite(v[i])) return PCC_ERR_ARG; /* cannot saturate at an infinite bound */
    }
    res->n_saturated = n - nf;
    if (nf == 0) { /* everything saturated: no freedom left for the task */
      for (int i = 0; i < n; ++i) qd[i] = v[i];
      res->rank.rank = 0;
      return exact_fallback(p, wqn, qd, res, ws);
    }
    /* reduced problem over the free joints, saturated ones held at v (ERRATA 4):
     * min 1/2 z^T W_FF z - g_F^T z, g_F = [W qd_N]_F - W_FS v_S, s.t. J_F z = x_dot - J_S v_S */
    double g[PCC_MAX_Q], r[PCC_MAX_X], z[PCC_MAX_Q], lambda[PCC_MAX_X];
    ws->J_F.rows = m;
    ws->J_F.cols = nf;
    ws->W_F.rows = nf;
    ws->W_F.cols = nf;
    for (int a = 0; a < nf; ++a) {
      double gv = wqn[F[a]];
      for (int b = 0; b < n; ++b) gv -= W->a[F[a]][b] * v[b];
      g[a] = gv;
      for (int b = 0; b < nf; ++b) ws->W_F.a[a][b] = W->a[F[a]][F[b]];
    }
    for (int i = 0; i < m; ++i) {
      double rv = p->x_dot[i];
      for (int b = 0; b < n; ++b) rv -= J->a[i][b] * v[b];
      r[i] = rv;
      for (int a = 0; a < nf; ++a) ws->J_F.a[i][a] = J->a[i][F[a]];
    }
    const int err =
        pcc_wpinv_solve_linear(&ws->J_F, &ws->W_F, g, r, rcond, z, lambda, &res->rank, &ws->wp);
    if (err != PCC_OK) return err;
    for (int i = 0; i < n; ++i) qd[i] = v[i];
    for (int a = 0; a < nf; ++a) qd[F[a]] = z[a];
    if (res->rank.rank < m) {
      if (res->n_saturated == 0) { /* J itself is rank deficient */
        res->status = PCC_SNS_RANK_DEFICIENT;
        return PCC_OK;
      }
      return exact_fallback(p, wqn, qd, res, ws);
    }

    /* most violated free joint (2.9) */
    int worst = -1;
    double worst_amount = 0.0;
    for (int a = 0; a < nf; ++a) {
      const int i = F[a];
      const double lo = p->qd_min[i] - qd[i], hi = qd[i] - p->qd_max[i];
      const double tol = 1e-12 * (1.0 + fabs(qd[i]));
      const double amount = lo > hi ? lo : hi;
      if (amount > tol && amount > worst_amount) {
        worst = i;
        worst_amount = amount;
      }
    }
    if (worst >= 0) {
      res->side[worst] = (p->qd_min[worst] - qd[worst] > qd[worst] - p->qd_max[worst]) ? -1 : 1;
      continue;
    }

    /* feasible: release a saturated joint whose bound does not hold the optimum back.
     * grad = W (qd - qd_N) - J^T lambda; at an upper bound the optimum needs grad <= 0. */
    int release = -1;
    double release_amount = 0.0, grad_scale = 0.0;
    double grad[PCC_MAX_Q];
    for (int i = 0; i < n; ++i) {
      double gv = 0.0;
      for (int b = 0; b < n; ++b) gv += W->a[i][b] * (qd[b] - qn[b]);
      for (int k = 0; k < m; ++k) gv -= J->a[k][i] * lambda[k];
      grad[i] = gv;
      if (fabs(gv) > grad_scale) grad_scale = fabs(gv);
    }
    for (int i = 0; i < n; ++i) {
      const double wrong = res->side[i] > 0 ? grad[i] : (res->side[i] < 0 ? -grad[i] : 0.0);
      if (wrong > 1e-9 * (1.0 + grad_scale) && wrong > release_amount) {
        release = i;
        release_amount = wrong;
      }
    }
    if (release >= 0) {
      res->side[release] = 0;
      continue;
    }
    res->status = res->n_saturated > 0 ? PCC_SNS_SATURATED : PCC_SNS_FREE;
    return PCC_OK;
  }
  return exact_fallback(p, wqn, qd, res, ws);
}
