/* The compliance-extended forward map f(q) = [f_p(q); f_c(q)] and the total Jacobian
 * J = [J_pp 0; J_cp J_cc] (2.13), with the compliance map C_x = J_pp C_q J_pp^T (2.15). */
#ifndef PCC_COMPLIANCE_H
#define PCC_COMPLIANCE_H

#include "pcc_kinematics.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Index into x_c of C_x(a, b), a <= b: upper triangle, row by row (sort^Delta of (2.11)). */
int pcc_sort_index(int m_p, int a, int b);

/* C_x = J_pp diag(q_c) J_pp^T, (2.15). */
int pcc_compliance_matrix(const pcc_mat_t *J_pp, const double *q_c, pcc_mat_t *C_x);

/* Task vector x = f(q), m = m_p + m_p (m_p + 1) / 2 entries, (2.16). */
int pcc_forward(const pcc_arm_t *arm, int m_p, const double *q, double *x);

/* Total Jacobian (m x n), compliance rows by (2.19)-(2.21). */
int pcc_total_jacobian(const pcc_arm_t *arm, int m_p, const double *q, pcc_mat_t *J);

/* Task error e = f(q) - x_ref with the orientation (m_p = 3) wrapped to (-pi, pi]; the squared
 * norm of e is (2.34). */
void pcc_task_error(int m_p, const double *x_actual, const double *x_ref, double *e);

#ifdef __cplusplus
}
#endif

#endif /* PCC_COMPLIANCE_H */
