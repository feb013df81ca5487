/* Joint space -> actuator space: gravity torque g(q_p), the actuator map
 * h(q) = [q_p + C_q g(q_p); h_c(q_c)] (2.24), (2.28), its Jacobian J_phi (2.29)-(2.30) and the
 * minimum-actuator-velocity weight W = J_phi^T J_phi (2.33). */
#ifndef PCC_ACTUATOR_H
#define PCC_ACTUATOR_H

#include "pcc_kinematics.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Torque each joint's spring must supply to hold the links against gravity, normalized by
 * f_g L: g_j = -sum_{i>=j} w_i (c_i - p_j) x d, c_i the mass centre of link i, d the gravity
 * direction (for d = -y this is (2.45) with ERRATA 3). Zero when gravity is off. */
void pcc_gravity_torque(const pcc_arm_t *arm, const pcc_kin_t *kin, double *g);

/* dg / dq_p (n_p x n_p). */
void pcc_gravity_torque_jacobian(const pcc_arm_t *arm, const pcc_kin_t *kin, pcc_mat_t *dg);

/* phi = h(q), 2 n_p entries. */
int pcc_actuator_map(const pcc_arm_t *arm, const double *q, double *phi);

/* J_phi = dh/dq (2 n_p x 2 n_p); J_phi_cp = 0. */
int pcc_actuator_jacobian(const pcc_arm_t *arm, const double *q, pcc_mat_t *J_phi);

/* Second derivative of h along a and b: out = sum_kl d2h/dq_k dq_l a_k b_l (2 n_p entries);
 * with it d/dq (J_phi v) w = out(v, w), the term analytic NLP gradients need. */
int pcc_actuator_hessian_vec(const pcc_arm_t *arm, const double *q, const double *a,
                             const double *b, double *out);

/* W = J_phi^T J_phi (2.33). */
int pcc_actuator_weight(const pcc_arm_t *arm, const double *q, pcc_mat_t *W);

#ifdef __cplusplus
}
#endif

#endif /* PCC_ACTUATOR_H */
