#include "pcc_kinematics.h"

#include "pcc_linalg.h"

#include <math.h>

void pcc_fk(const pcc_arm_t *arm, const double *q_p, pcc_kin_t *kin) {
  const int n = arm->n_joints;
  kin->n_p = n;
  kin->p_W[0][0] = 0.0;
  kin->p_W[0][1] = 0.0;
  double th = 0.0;
  for (int i = 0; i < n; ++i) {
    th += q_p[i];
    kin->theta[i] = th;
    kin->p_W[i + 1][0] = kin->p_W[i][0] + arm->link_length[i] * cos(th);
    kin->p_W[i + 1][1] = kin->p_W[i][1] + arm->link_length[i] * sin(th);
  }
  kin->psi = th;
}

int pcc_jacobian_pp(const pcc_kin_t *kin, int m_p, pcc_mat_t *J_pp) {
  if (m_p != 2 && m_p != 3) return PCC_ERR_ARG;
  const int n = kin->n_p;
  const double *pe = kin->p_W[n];
  pcc_mat_set_zero(J_pp, m_p, n);
  for (int i = 0; i < n; ++i) {
    J_pp->a[0][i] = -(pe[1] - kin->p_W[i][1]);
    J_pp->a[1][i] = pe[0] - kin->p_W[i][0];
    if (m_p == 3) J_pp->a[2][i] = 1.0;
  }
  return PCC_OK;
}

int pcc_jacobian_pp_deriv(const pcc_kin_t *kin, int m_p, int k, pcc_mat_t *dJ_pp) {
  const int n = kin->n_p;
  if ((m_p != 2 && m_p != 3) || k < 0 || k >= n) return PCC_ERR_ARG;
  const double *pe = kin->p_W[n];
  pcc_mat_set_zero(dJ_pp, m_p, n);
  for (int i = 0; i < n; ++i) {
    const int j = i > k ? i : k;
    dJ_pp->a[0][i] = -(pe[0] - kin->p_W[j][0]);
    dJ_pp->a[1][i] = -(pe[1] - kin->p_W[j][1]);
  }
  return PCC_OK;
}
