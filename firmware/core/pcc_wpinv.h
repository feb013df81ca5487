/* Weighted pseudoinverse (2.6) computed through W = L L^T and the SVD of A = J L^-T, so a
 * rank-deficient J falls back to the minimum-weighted-norm least-squares solution and the
 * conditioning is reported. */
#ifndef PCC_WPINV_H
#define PCC_WPINV_H

#include "pcc_linalg.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Default relative cut-off for singular values of J L^-T. */
#define PCC_WPINV_RCOND 1e-12

typedef struct {
  pcc_mat_t L;  /* Cholesky factor of W */
  pcc_mat_t A;  /* J L^-T */
  pcc_lstsq_ws_t lsq;
} pcc_wpinv_ws_t;

/* min 1/2 qd^T W qd - g^T qd  s.t.  J qd = r  (least squares in r if J is rank deficient).
 * J is m x n, W n x n positive definite, g may be NULL (= 0). If lambda is not NULL it gets the
 * constraint multiplier: W qd - g = J^T lambda. */
int pcc_wpinv_solve_linear(const pcc_mat_t *J, const pcc_mat_t *W, const double *g,
                           const double *r, double rcond, double *qd, double *lambda,
                           pcc_rank_info_t *info, pcc_wpinv_ws_t *ws);

/* (2.8): qd = J^# r + (I - J^# J) qd_pref, the solution of (2.7); qd_pref may be NULL. */
int pcc_wpinv_solve(const pcc_mat_t *J, const pcc_mat_t *W, const double *qd_pref,
                    const double *r, double rcond, double *qd, pcc_rank_info_t *info,
                    pcc_wpinv_ws_t *ws);

/* The matrix J^# = W^-1 J^T (J W^-1 J^T)^-1 (n x m), column by column. */
int pcc_wpinv_matrix(const pcc_mat_t *J, const pcc_mat_t *W, double rcond, pcc_mat_t *J_pinv,
                     pcc_rank_info_t *info, pcc_wpinv_ws_t *ws);

#ifdef __cplusplus
}
#endif

#endif /* PCC_WPINV_H */
