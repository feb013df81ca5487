/* Saturation in the Null Space (thesis sec. 2.1.2) for any positive definite weight W.
 *
 * Solves (2.10): min 1/2 (qd - qd_N)^T W (qd - qd_N)  s.t.  J qd = x_dot,  qd_min <= qd <= qd_max,
 * with qd_min / qd_max the bounds (2.9). Like the basic algorithm it saturates the most violated
 * joint and re-solves; the reduced problem is solved exactly with the cross terms of W
 * (ERRATA 4) instead of S W^-1/2 (J W^-1/2 S)^#, which is exact only for diagonal W. A saturated
 * joint whose multiplier says the optimum lies inside its bound is released again, so a
 * returned "ok" is the optimum of the QP, not only a feasible point. Where greedy saturation
 * stalls (the free joints lose rank although a feasible velocity exists) the QP is handed to the
 * dual active-set solver of pcc_qp.h, so "rank deficient" means that no admissible velocity
 * exists. */
#ifndef PCC_SNS_H
#define PCC_SNS_H

#include "pcc_qp.h"
#include "pcc_wpinv.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { PCC_SNS_MAX_ITER = 4 * PCC_MAX_Q + 4 };

typedef struct {
  const pcc_mat_t *J;     /* m x n task Jacobian */
  const pcc_mat_t *W;     /* n x n, positive definite */
  const double *x_dot;    /* m, required task velocity */
  const double *qd_pref;  /* n, preferred velocity qd_N, or NULL for 0 */
  const double *qd_min;   /* n, lower velocity bounds (2.9) */
  const double *qd_max;   /* n, upper velocity bounds (2.9) */
  double rcond;           /* singular-value cut-off, 0 for PCC_WPINV_RCOND */
} pcc_sns_problem_t;

typedef enum {
  PCC_SNS_FREE = 0,           /* no bound active */
  PCC_SNS_SATURATED = 1,      /* some joints saturated, task still met exactly */
  PCC_SNS_RANK_DEFICIENT = 2  /* no admissible velocity realizes x_dot (J rank deficient, or
                                 the bounds leave none); qd is a least-squares best effort */
} pcc_sns_status_t;

typedef struct {
  pcc_sns_status_t status;
  int n_saturated;
  signed char side[PCC_MAX_Q]; /* -1 saturated at qd_min, +1 at qd_max, 0 free */
  int iterations;
  int fallback;                /* 1 when the dual active-set solver produced qd */
  pcc_rank_info_t rank;        /* of J_F W_FF^-1/2 in the final reduced problem */
} pcc_sns_result_t;

typedef struct {
  pcc_mat_t J_F;
  pcc_mat_t W_F;
  pcc_wpinv_ws_t wp;
  pcc_qp_ws_t qp;
} pcc_sns_ws_t;

/* Returns PCC_OK (see result.status), PCC_ERR_ARG for bad dimensions or qd_min > qd_max,
 * PCC_ERR_NOT_PD, PCC_ERR_NONFINITE, or PCC_ERR_NO_CONVERGE if the iteration bound is hit. */
int pcc_sns_solve(const pcc_sns_problem_t *p, double *qd, pcc_sns_result_t *res,
                  pcc_sns_ws_t *ws);

#ifdef __cplusplus
}
#endif

#endif /* PCC_SNS_H */
