/* Planar forward kinematics and the geometric Jacobian J_pp with its derivatives.
 * Joint i sits at p_i (p_0 = base origin); link i runs from p_i to p_{i+1}; p_{n_p} is the
 * end-effector reference point. Angles theta_i = q_p1 + ... + q_pi are absolute. */
#ifndef PCC_KINEMATICS_H
#define PCC_KINEMATICS_H

#include "pcc_arm.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  int n_p;
  double p_W[PCC_MAX_JOINTS + 1][2]; /* joint positions, then the end effector, base frame */
  double theta[PCC_MAX_JOINTS];      /* absolute link angles, rad */
  double psi;                        /* end-effector orientation theta_{n_p}, rad (not wrapped) */
} pcc_kin_t;

void pcc_fk(const pcc_arm_t *arm, const double *q_p, pcc_kin_t *kin);

/* Geometric Jacobian (m_p x n_p), planar twists with the end-effector reference point and base
 * orientation: column i = [-(y_e - y_i), x_e - x_i] (m_p = 2), with a third row 1 (m_p = 3),
 * (2.43). */
int pcc_jacobian_pp(const pcc_kin_t *kin, int m_p, pcc_mat_t *J_pp);

/* dJ_pp / dq_pk: column i = -(p_e - p_max(i,k)) in the position rows, 0 in the angle row,
 * (2.44a)-(2.44c) for any n_p. */
int pcc_jacobian_pp_deriv(const pcc_kin_t *kin, int m_p, int k, pcc_mat_t *dJ_pp);

#ifdef __cplusplus
}
#endif

#endif /* PCC_KINEMATICS_H */
