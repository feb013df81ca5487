/* Small dense linear algebra on pcc_mat_t: Cholesky, triangular solves and a one-sided Jacobi
 * SVD. Every loop has a fixed bound; nothing allocates. */
#ifndef PCC_LINALG_H
#define PCC_LINALG_H

#include "pcc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Upper bound on Jacobi sweeps; double precision converges in well under 20 for n <= 16. */
enum { PCC_SVD_MAX_SWEEPS = 40 };

void pcc_mat_set_zero(pcc_mat_t *A, int rows, int cols);
void pcc_mat_set_identity(pcc_mat_t *A, int n);

/* A = L L^T for symmetric positive definite A (n x n); L lower triangular.
 * Returns PCC_ERR_NOT_PD when a pivot is not positive. */
int pcc_cholesky(const pcc_mat_t *A, pcc_mat_t *L);

/* Solve L x = b (lower) and L^T x = b; x may alias b. */
void pcc_solve_lower(const pcc_mat_t *L, const double *b, double *x);
void pcc_solve_lower_transposed(const pcc_mat_t *L, const double *b, double *x);

/* Thin SVD A = U diag(s) V^T of A (rows >= cols): U rows x cols, V cols x cols,
 * s descending. Returns PCC_ERR_ARG when rows < cols, PCC_ERR_NO_CONVERGE if the sweep
 * bound is hit (the factors are then still usable, just less accurate). */
int pcc_svd(const pcc_mat_t *A, pcc_mat_t *U, double *s, pcc_mat_t *V);

/* Workspace of pcc_min_norm_solve. */
typedef struct {
  pcc_mat_t T; /* transposed copy when rows < cols */
  pcc_mat_t U;
  pcc_mat_t V;
  double s[PCC_MAT_DIM];
} pcc_lstsq_ws_t;

/* Rank and conditioning seen by a rank-revealing solve. */
typedef struct {
  int rank;          /* number of singular values above rcond * s_max */
  double cond;       /* s_max / s_min over all min(rows, cols) values (inf if s_min = 0) */
  double sigma_min;  /* smallest singular value */
  double sigma_max;
} pcc_rank_info_t;

/* Minimum-norm least-squares solution x = A^+ b (A rows x cols, any shape), with singular values
 * below rcond * s_max treated as zero. If lambda is not NULL it also returns
 * lambda = (A^T)^+ x, the multiplier of the constraint A x = b (used by SNS). */
int pcc_min_norm_solve(const pcc_mat_t *A, const double *b, double rcond, double *x,
                       double *lambda, pcc_rank_info_t *info, pcc_lstsq_ws_t *ws);

/* Singular-value summary of A (any shape) without solving anything. */
int pcc_rank_info(const pcc_mat_t *A, double rcond, pcc_rank_info_t *info, pcc_lstsq_ws_t *ws);

#ifdef __cplusplus
}
#endif

#endif /* PCC_LINALG_H */
