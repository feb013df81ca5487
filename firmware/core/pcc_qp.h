/* Dense strictly convex QP by the dual active-set method of Goldfarb and Idnani:
 *   min 1/2 x^T G x + g0^T x   s.t.  CE^T x + ce0 = 0,   lo <= x <= hi.
 * Finite: every iteration adds or drops one constraint and the dual objective increases, with a
 * fixed iteration bound on top. SNS falls back to it when greedy saturation stalls. */
#ifndef PCC_QP_H
#define PCC_QP_H

#include "pcc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { PCC_QP_MAX_INEQ = 2 * PCC_MAX_Q, PCC_QP_MAX_ITER = 8 * PCC_MAX_Q };

typedef struct {
  pcc_mat_t J;                  /* L^-T, rotated as constraints enter */
  pcc_mat_t R;                  /* upper triangular factor of the active constraints */
  double u[PCC_MAX_Q + PCC_MAX_X];
  int active[PCC_MAX_Q + PCC_MAX_X];
} pcc_qp_ws_t;

typedef enum {
  PCC_QP_OPTIMAL = 0,
  PCC_QP_INFEASIBLE = 1,  /* no x meets the constraints */
  PCC_QP_DEPENDENT = 2    /* the equality constraints are linearly dependent */
} pcc_qp_status_t;

/* G: n x n positive definite. CE: m x n (row i is equality i). lo/hi: n (infinite = no bound).
 * On return x holds the solution (optimal) and side[i] is -1 / +1 where a bound is active.
 * Returns PCC_OK, PCC_ERR_NOT_PD, PCC_ERR_ARG or PCC_ERR_NO_CONVERGE; *status says the rest. */
int pcc_qp_solve(const pcc_mat_t *G, const double *g0, const pcc_mat_t *CE, const double *ce0,
                 const double *lo, const double *hi, double *x, signed char *side,
                 pcc_qp_status_t *status, pcc_qp_ws_t *ws);

#ifdef __cplusplus
}
#endif

#endif /* PCC_QP_H */
