/* Saturation in the Null Space (thesis sec. 2.1.2) for any positive definite weight W.
 *
 * Solves (2.10): min 1/2 (qd - qd_N)^T W (qd - qd_N)  s.t.  J qd = x_dot + x_corr,
 * qd_min <= qd <= qd_max, with qd_min / qd_max the bounds (2.9). Like the basic algorithm it
 * saturates the most violated joint and re-solves; the reduced problem is solved exactly with the
 * cross terms of W (ERRATA 4) instead of S W^-1/2 (J W^-1/2 S)^#, which is exact only for
 * diagonal W. A saturated joint whose multiplier says the optimum lies inside its bound is
 * released again, so a returned "ok" is the optimum of the QP, not only a feasible point. Where
 * greedy saturation runs out of free joints, the held joint whose bound binds least is exchanged
 * for the new one; where it stalls all the same the QP goes to the dual active-set solver of
 * pcc_qp.h, so "rank deficient" means that no admissible velocity exists.
 *
 * Each greedy step re-solves the equality-constrained problem; the fast path keeps the task rows
 * and the held joints as one factor of A W^-1 A^T (pcc_range_space.h) and appends a joint as it
 * saturates, so no SVD is computed. When the task rows are nearly dependent (J W^-1/2 badly
 * conditioned) the rank-revealing path solves each step by the SVD of J_F W_FF^-1/2 instead.
 * side0 (e.g. the previous tick's result) starts the greedy iteration from that active set.
 *
 * Task scaling (task_scaling = 1): when no admissible velocity realizes the whole task, the
 * solution realizes J qd = x_corr + s x_dot with the largest s in [0, 1] and, at that s, the
 * minimum W-norm: the direction of x_dot is kept, and the correction term (feedback on the task
 * error) is not scaled. If no scale of x_dot makes the correction admissible, x_dot is dropped
 * and the correction is scaled the same way (scale = 0, corr_scale < 1). The largest s is found to
 * PCC_SNS_SCALE_TOL by the dual active-set QP in (qd, s), which pulls s up and answers exactly
 * whether some s above a probe is admissible (pcc_sns.c, scale_task). */
#ifndef PCC_SNS_H
#define PCC_SNS_H

#include "pcc_range_space.h"
#include "pcc_qp.h"
#include "pcc_wpinv.h"

#ifdef __cplusplus
extern "C" {
#endif

/* PCC_SNS_SCALE_PROBES bounds the QPs of one scale search after the first: stepping up from it
 * (at most 12) and bisecting (31 halvings of [0, 1] reach PCC_SNS_SCALE_TOL). */
enum { PCC_SNS_MAX_ITER = 4 * PCC_MAX_Q + 4, PCC_SNS_SCALE_PROBES = 43 };

/* Width of the final bracket of the scale factor, about 2^-31 (the first probe sits half of it
 * above the first answer, far enough from it that rounding in the QP does not pass for
 * admissible). */
#define PCC_SNS_SCALE_TOL 4.7e-10

typedef struct {
  const pcc_mat_t *J;     /* m x n task Jacobian */
  const pcc_mat_t *W;     /* n x n, positive definite */
  const double *x_dot;    /* m, required task velocity */
  const double *qd_pref;  /* n, preferred velocity qd_N, or NULL for 0 */
  const double *qd_min;   /* n, lower velocity bounds (2.9) */
  const double *qd_max;   /* n, upper velocity bounds (2.9) */
  double rcond;           /* singular-value cut-off, 0 for PCC_WPINV_RCOND */
  const double *x_corr;   /* m, correction term added to x_dot and not scaled, or NULL for 0 */
  int task_scaling;       /* 1: scale the task where it is not admissible (see above) */
  const signed char *side0; /* n, active set to start from (-1, 0, +1 as in the result), or NULL */
  int scale_probes;       /* bound on the QPs of a scale search after the first, 0 for
                             PCC_SNS_SCALE_PROBES; fewer bound the time, the scale then admissible
                             but perhaps below the largest (result.scale_settled = 0) */
} pcc_sns_problem_t;

typedef enum {
  PCC_SNS_FREE = 0,           /* no bound active */
  PCC_SNS_SATURATED = 1,      /* some joints saturated, task still met exactly */
  PCC_SNS_RANK_DEFICIENT = 2, /* no admissible velocity realizes the task (J rank deficient, or
                                 the bounds leave none, even scaled); qd is a least-squares best
                                 effort that may leave the bounds */
  PCC_SNS_SCALED = 3          /* task scaled: J qd = corr_scale x_corr + scale x_dot, bounds kept */
} pcc_sns_status_t;

typedef enum {
  PCC_SNS_PATH_RANGE = 0, /* incremental Cholesky of A W^-1 A^T (no SVD) */
  PCC_SNS_PATH_SVD = 1    /* rank-revealing: an SVD per greedy step */
} pcc_sns_path_t;

typedef struct {
  pcc_sns_status_t status;
  int n_saturated;
  signed char side[PCC_MAX_Q]; /* -1 saturated at qd_min, +1 at qd_max, 0 free */
  int iterations;
  int fallback;                /* 1 when the dual active-set solver produced qd */
  pcc_rank_info_t rank;        /* of J_F W_FF^-1/2 in the final reduced problem (range-space path:
                                  rank m; cond, sigma_min / sigma_max from the diagonal of the
                                  Cholesky factor of J W^-1 J^T, lower bounds of the true ones) */
  double scale;                /* s applied to x_dot: 1 unless SCALED */
  double corr_scale;           /* applied to x_corr: 1 unless SCALED with scale = 0 */
  pcc_sns_path_t path;         /* how the last greedy solve was factored */
  int scale_settled;           /* SCALED: 1 when the scale is the largest to PCC_SNS_SCALE_TOL */
  int solves;                  /* greedy solves, scaling probes included */
} pcc_sns_result_t;

typedef struct {
  pcc_rs_t rs;
  pcc_mat_t J_F;
  pcc_mat_t W_F;
  pcc_wpinv_ws_t wp;
  pcc_qp_ws_t qp;
} pcc_sns_ws_t;

/* Returns PCC_OK (see result.status), PCC_ERR_ARG for bad dimensions or qd_min > qd_max,
 * PCC_ERR_NOT_PD, PCC_ERR_NONFINITE, or PCC_ERR_NO_CONVERGE if the iteration bound is hit.
 * Allocates nothing; every loop has a fixed bound. */
int pcc_sns_solve(const pcc_sns_problem_t *p, double *qd, pcc_sns_result_t *res,
                  pcc_sns_ws_t *ws);

#ifdef __cplusplus
}
#endif

#endif /* PCC_SNS_H */
