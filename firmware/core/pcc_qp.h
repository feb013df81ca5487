/* Dense strictly convex QP by the dual active-set method of Goldfarb and Idnani (Math.
 * Programming 27, 1983, 1-33):
 *   min 1/2 x^T G x + g0^T x   s.t.  CE x + ce0 = 0,   lo <= x <= hi.
 * Starts from the unconstrained minimum and adds one violated constraint at a time, dropping
 * active bounds whose multipliers would turn negative; the dual objective increases with every
 * step, and a fixed bound on the additions sits on top. SNS falls back to it when greedy
 * saturation stalls. */
#ifndef PCC_QP_H
#define PCC_QP_H

#include "pcc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Bound on the constraints added (equalities not counted). */
enum { PCC_QP_MAX_ITER = 8 * PCC_MAX_QP_N };

/* Workspace. After PCC_OK, n_added and n_dropped count the steps taken. After PCC_QP_OPTIMAL
 * it holds the active set and its multipliers: constraint active[k] (k < n_active) is equality
 * row active[k] if that is < m, else, with b = active[k] - m, the bound x_i >= lo_i (b = 2 i) or
 * x_i <= hi_i (b = 2 i + 1); u[k] is its multiplier in G x + g0 = sum_k u[k] n_k, with n_k =
 * CE[row], +e_i or -e_i, and u[k] >= 0 for the bounds. */
typedef struct {
  pcc_mat_t J;                  /* L^-T Q, G = L L^T, L^-1 [active normals] = Q [R; 0] */
  pcc_mat_t R;                  /* upper triangular, n_active x n_active */
  double u[PCC_MAX_QP_N + PCC_MAX_X];
  int active[PCC_MAX_QP_N + PCC_MAX_X];
  int n_active;
  int n_added;                  /* constraints added, equalities included */
  int n_dropped;                /* bounds dropped (partial or dual-only steps) */
} pcc_qp_ws_t;

typedef enum {
  PCC_QP_OPTIMAL = 0,
  PCC_QP_INFEASIBLE = 1,  /* no x meets the constraints */
  PCC_QP_DEPENDENT = 2    /* the equality constraints are linearly dependent */
} pcc_qp_status_t;

/* G: n x n positive definite (n <= PCC_MAX_QP_N; its lower triangle is read). CE: m x n, row i is
 * equality i (m <= PCC_MAX_X; CE may be NULL for m = 0, then ce0 is not read). lo/hi: n
 * (infinite = no bound; lo_i > hi_i is infeasible).
 * Returns PCC_OK, PCC_ERR_ARG (sizes, NULL), PCC_ERR_NONFINITE (NaN anywhere, inf outside the
 * bounds), PCC_ERR_NOT_PD or PCC_ERR_NO_CONVERGE (PCC_QP_MAX_ITER reached). With PCC_OK,
 * *status says whether x is the solution (PCC_QP_OPTIMAL; side[i] is then -1 / +1 where a bound
 * is active, else 0); after an error return (status not NULL) it is PCC_QP_INFEASIBLE. */
int pcc_qp_solve(const pcc_mat_t *G, const double *g0, const pcc_mat_t *CE, const double *ce0,
                 const double *lo, const double *hi, double *x, signed char *side,
                 pcc_qp_status_t *status, pcc_qp_ws_t *ws);

#ifdef __cplusplus
}
#endif

#endif /* PCC_QP_H */
