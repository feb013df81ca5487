/* Fixed sizes, the error enum and the small dense matrix shared by the whole model core.
 *
 * Conventions (docs/conventions.md):
 *   q = [q_p; q_c]   joint angles (rad, relative to the previous link), then joint compliances
 *                    (normalized by the arm's weight and reach, see the thesis sec. 2.5).
 *   x = [x_p; x_c]   task coordinates [x, y] (particle planar, m_p = 2) or [x, y, psi] (general
 *                    planar, m_p = 3), then the upper-triangular entries of C_x row by row:
 *                    m_p = 2: [C11, C12, C22];  m_p = 3: [C11, C12, C13, C22, C23, C33].
 *   phi = [phi_p; phi_c]  primary actuator positions (rad), then VSA actuator positions (rad).
 */
#ifndef PCC_TYPES_H
#define PCC_TYPES_H

#ifdef __cplusplus
extern "C" {
#endif

enum {
  PCC_MAX_JOINTS = 8,                  /* n_p max */
  PCC_MAX_Q = 2 * PCC_MAX_JOINTS,      /* n = 2 n_p max */
  PCC_MAX_TASK_P = 3,                  /* m_p max (general planar) */
  PCC_MAX_TASK_C = 6,                  /* m_c = m_p (m_p + 1) / 2 max */
  PCC_MAX_X = PCC_MAX_TASK_P + PCC_MAX_TASK_C,
  PCC_MAX_QP_N = PCC_MAX_Q + 1,        /* QP variables: the joints and a task scale (pcc_sns.h) */
  PCC_MAT_DIM = PCC_MAX_QP_N           /* storage of every pcc_mat_t */
};

/* One error enum for the core: 0 is success, a negative value says why not. */
typedef enum {
  PCC_OK = 0,
  PCC_ERR_ARG = -1,        /* argument out of its documented range (dimension, NULL, limits) */
  PCC_ERR_RANK = -2,       /* matrix is rank deficient where full rank is required */
  PCC_ERR_NOT_PD = -3,     /* matrix is not positive definite */
  PCC_ERR_DOMAIN = -4,     /* value outside a map's domain, e.g. q_c <= 0 for the exponential VSA */
  PCC_ERR_NONFINITE = -5,  /* NaN or inf in an input */
  PCC_ERR_NO_CONVERGE = -6 /* an iteration hit its fixed bound */
} pcc_err_t;

/* Dense row-major matrix with fixed storage; only the leading rows x cols block is meaningful. */
typedef struct {
  int rows;
  int cols;
  double a[PCC_MAT_DIM][PCC_MAT_DIM];
} pcc_mat_t;

/* Number of compliance coordinates for m_p task coordinates, (2.11). */
static inline int pcc_task_mc(int m_p) { return m_p * (m_p + 1) / 2; }
static inline int pcc_task_m(int m_p) { return m_p + pcc_task_mc(m_p); }

#ifdef __cplusplus
}
#endif

#endif /* PCC_TYPES_H */
