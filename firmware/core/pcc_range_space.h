/* Range-space factorization of the equality constraints A qd = b of
 *   min 1/2 qd^T W qd - g^T qd   s.t.  A qd = b,        W = M M^T positive definite,
 * the fast path of SNS (pcc_sns.h). With B = A M^-T (row k: M^-1 a_k) the multipliers solve
 *   (B B^T) lambda = b - B u,   u = M^-1 g,     and   qd = M^-T (u + B^T lambda),
 * W qd - g = A^T lambda. M = L D^1/2 from W = L D L^T (L unit lower), and B B^T = A W^-1 A^T is
 * kept as C D_G C^T (C unit lower), which grows by one row when a constraint (a task row, or a
 * joint held on a bound) is appended, O(p n), and shrinks in O(1) when the last ones are
 * dropped. Both are root-free LDL^T factorizations: the chain from one pivot to the next holds
 * one division and no square root. One step of iterative refinement on A qd = b
 * (pcc_rs_refine) keeps the constraint residual from growing with cond(B)^2. The factorization
 * is not rank revealing: a constraint whose part outside the span of the earlier ones is tiny is
 * refused (PCC_ERR_RANK), and the caller takes a rank-revealing path. */
#ifndef PCC_RANGE_SPACE_H
#define PCC_RANGE_SPACE_H

#include "pcc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PCC_RS_RESIDUAL_TOL 1e-12
#define PCC_RS_ACCEPT_TOL 1e-10

typedef struct {
  int n;                   /* number of variables */
  int p;                   /* constraints factored, p <= n */
  int diagonal;            /* 1: W is diagonal, L = I */
  double l[PCC_MAX_Q];     /* sqrt(D) */
  double il[PCC_MAX_Q];    /* 1 / l: the solves multiply rather than divide */
  pcc_mat_t L;             /* unit lower factor of W, strictly lower part (full W only) */
  pcc_mat_t B;             /* row k: M^-1 a_k */
  pcc_mat_t C;             /* unit lower factor of B B^T, strictly lower part, p x p */
  double gd[PCC_MAX_Q];    /* D_G */
  double igd[PCC_MAX_Q];   /* 1 / D_G */
  double y[PCC_MAX_Q];     /* L^T qd of the last solve */
  double lambda[PCC_MAX_Q];
} pcc_rs_t;

/* Factors W (n x n, symmetric positive definite; only its lower triangle is read)
 * and empties the constraint set. PCC_ERR_ARG for sizes, PCC_ERR_NOT_PD. */
int pcc_rs_init(pcc_rs_t *f, const pcc_mat_t *W);

/* Appends the constraint a^T qd = b_p (a: n values). PCC_ERR_RANK, and nothing appended, when
 * the part of L^-1 a outside the span of the earlier rows is below dep_tol |L^-1 a| (or p = n). */
int pcc_rs_append(pcc_rs_t *f, const double *a, double dep_tol);

/* The same for a = e_i (joint i held). */
int pcc_rs_append_unit(pcc_rs_t *f, int i, double dep_tol);

/* Keeps the first p constraints (0 <= p <= f->p). */
void pcc_rs_truncate(pcc_rs_t *f, int p);

/* Square roots of the smallest and largest pivot in D_G: cond(A W^-1/2) is at least their
 * ratio. */
void pcc_rs_pivots(const pcc_rs_t *f, double *c_min, double *c_max);

/* Solves for g = W qd_pref (qd_pref: n values or NULL for 0) and right-hand side b (p values):
 * qd (n) and, if lambda is not NULL, the multipliers (p). */
void pcc_rs_solve(pcc_rs_t *f, const double *qd_pref, const double *b, double *qd,
                  double *lambda);

/* One refinement step of the last solve (same b) if its residual |b - A qd|_inf exceeds
 * PCC_RS_RESIDUAL_TOL (1 + |b|_inf). Returns 0 if none was needed; 1 if it took one (qd and
 * lambda updated) and the residual is now within PCC_RS_ACCEPT_TOL (1 + |b|_inf); -1 if it is
 * not: the factorization is too ill-conditioned for these constraints. */
int pcc_rs_refine(pcc_rs_t *f, const double *b, double *qd, double *lambda);

#ifdef __cplusplus
}
#endif

#endif /* PCC_RANGE_SPACE_H */
