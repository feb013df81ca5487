#include "pcc_wpinv.h"

int pcc_wpinv_solve_linear(const pcc_mat_t *J, const pcc_mat_t *W, const double *g,
                           const double *r, double rcond, double *qd, double *lambda,
                           pcc_rank_info_t *info, pcc_wpinv_ws_t *ws) {
  const int m = J->rows, n = J->cols;
  if (m < 1 || n < 1 || m > PCC_MAX_X || n > PCC_MAX_Q || W->rows != n || W->cols != n) {
    return PCC_ERR_ARG;
  }
  int err = pcc_cholesky(W, &ws->L);
  if (err != PCC_OK) return err;
  /* A^T = L^-1 J^T, one row of J at a time */
  ws->A.rows = m;
  ws->A.cols = n;
  for (int i = 0; i < m; ++i) {
    pcc_solve_lower(&ws->L, J->a[i], ws->A.a[i]);
  }
  /* with qd = L^-T y: min 1/2 |y|^2 - u^T y, u = L^-1 g; y = u + A^+ (r - A u) */
  double u[PCC_MAX_Q], rr[PCC_MAX_X], y[PCC_MAX_Q];
  if (g != 0) {
    pcc_solve_lower(&ws->L, g, u);
  } else {
    for (int j = 0; j < n; ++j) u[j] = 0.0;
  }
  for (int i = 0; i < m; ++i) {
    double v = r[i];
    for (int j = 0; j < n; ++j) v -= ws->A.a[i][j] * u[j];
    rr[i] = v;
  }
  err = pcc_min_norm_solve(&ws->A, rr, rcond, y, lambda, info, &ws->lsq);
  if (err != PCC_OK) return err;
  for (int j = 0; j < n; ++j) y[j] += u[j];
  pcc_solve_lower_transposed(&ws->L, y, qd);
  return PCC_OK;
}

int pcc_wpinv_solve(const pcc_mat_t *J, const pcc_mat_t *W, const double *qd_pref,
                    const double *r, double rcond, double *qd, pcc_rank_info_t *info,
                    pcc_wpinv_ws_t *ws) {
  const int n = J->cols;
  if (qd_pref == 0) return pcc_wpinv_solve_linear(J, W, 0, r, rcond, qd, 0, info, ws);
  if (n < 1 || n > PCC_MAX_Q || W->rows != n) return PCC_ERR_ARG;
  double g[PCC_MAX_Q];
  for (int a = 0; a < n; ++a) {
    double v = 0.0;
    for (int b = 0; b < n; ++b) v += W->a[a][b] * qd_pref[b];
    g[a] = v;
  }
  return pcc_wpinv_solve_linear(J, W, g, r, rcond, qd, 0, info, ws);
}

int pcc_wpinv_matrix(const pcc_mat_t *J, const pcc_mat_t *W, double rcond, pcc_mat_t *J_pinv,
                     pcc_rank_info_t *info, pcc_wpinv_ws_t *ws) {
  const int m = J->rows, n = J->cols;
  if (m < 1 || m > PCC_MAX_X || n < 1 || n > PCC_MAX_Q) return PCC_ERR_ARG;
  pcc_mat_set_zero(J_pinv, n, m);
  for (int c = 0; c < m; ++c) {
    double e[PCC_MAX_X] = {0}, col[PCC_MAX_Q];
    e[c] = 1.0;
    const int err = pcc_wpinv_solve_linear(J, W, 0, e, rcond, col, 0, info, ws);
    if (err != PCC_OK) return err;
    for (int j = 0; j < n; ++j) J_pinv->a[j][c] = col[j];
  }
  return PCC_OK;
}
