#include "pcc_actuator.h"

#include "pcc_linalg.h"

/* Mass centre of link i. */
static void com_W(const pcc_arm_t *arm, const pcc_kin_t *kin, int i, double c[2]) {
  const double r = arm->com_fraction[i];
  c[0] = kin->p_W[i][0] + r * (kin->p_W[i + 1][0] - kin->p_W[i][0]);
  c[1] = kin->p_W[i][1] + r * (kin->p_W[i + 1][1] - kin->p_W[i][1]);
}

void pcc_gravity_torque(const pcc_arm_t *arm, const pcc_kin_t *kin, double *g) {
  const int n = arm->n_joints;
  const double dx = arm->gravity_dir_W[0], dy = arm->gravity_dir_W[1];
  for (int j = 0; j < n; ++j) {
    double tau = 0.0;
    if (arm->gravity_on) {
      for (int i = j; i < n; ++i) {
        double c[2];
        com_W(arm, kin, i, c);
        const double ax = c[0] - kin->p_W[j][0], ay = c[1] - kin->p_W[j][1];
        tau -= arm->link_weight[i] * (ax * dy - ay * dx);
      }
    }
    g[j] = tau;
  }
}

void pcc_gravity_torque_jacobian(const pcc_arm_t *arm, const pcc_kin_t *kin, pcc_mat_t *dg) {
  const int n = arm->n_joints;
  const double dx = arm->gravity_dir_W[0], dy = arm->gravity_dir_W[1];
  pcc_mat_set_zero(dg, n, n);
  if (!arm->gravity_on) return;
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < n; ++k) {
      double v = 0.0;
      /* d(c_i - p_j)/dq_k = R90 (c_i - p_max(j,k)) for k <= i, else 0 */
      const int base = j > k ? j : k;
      for (int i = (j > k ? j : k); i < n; ++i) {
        double c[2];
        com_W(arm, kin, i, c);
        const double ax = c[0] - kin->p_W[base][0], ay = c[1] - kin->p_W[base][1];
        const double rx = -ay, ry = ax; /* R90 a */
        v -= arm->link_weight[i] * (rx * dy - ry * dx);
      }
      dg->a[j][k] = v;
    }
  }
}

int pcc_actuator_map(const pcc_arm_t *arm, const double *q, double *phi) {
  const int n = arm->n_joints;
  pcc_kin_t kin;
  double g[PCC_MAX_JOINTS];
  pcc_fk(arm, q, &kin);
  pcc_gravity_torque(arm, &kin, g);
  for (int i = 0; i < n; ++i) {
    phi[i] = q[i] + q[n + i] * g[i]; /* (2.24) */
    const int err = pcc_vsa_phi(&arm->vsa[i], q[n + i], &phi[n + i]);
    if (err != PCC_OK) return err;
  }
  return PCC_OK;
}

int pcc_actuator_jacobian(const pcc_arm_t *arm, const double *q, pcc_mat_t *J_phi) {
  const int n = arm->n_joints;
  pcc_kin_t kin;
  pcc_mat_t dg;
  double g[PCC_MAX_JOINTS];
  pcc_fk(arm, q, &kin);
  pcc_gravity_torque(arm, &kin, g);
  pcc_gravity_torque_jacobian(arm, &kin, &dg);
  pcc_mat_set_zero(J_phi, 2 * n, 2 * n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) J_phi->a[i][k] = (i == k ? 1.0 : 0.0) + q[n + i] * dg.a[i][k];
    J_phi->a[i][n + i] = g[i];
    const int err = pcc_vsa_dphi_dqc(&arm->vsa[i], q[n + i], &J_phi->a[n + i][n + i]);
    if (err != PCC_OK) return err;
  }
  return PCC_OK;
}

int pcc_actuator_hessian_vec(const pcc_arm_t *arm, const double *q, const double *a,
                             const double *b, double *out) {
  const int n = arm->n_joints;
  pcc_kin_t kin;
  pcc_mat_t dg;
  pcc_fk(arm, q, &kin);
  pcc_gravity_torque_jacobian(arm, &kin, &dg);
  const double dx = arm->gravity_dir_W[0], dy = arm->gravity_dir_W[1];
  for (int j = 0; j < n; ++j) {
    /* h_pj = q_pj + q_cj g_j(q_p): q_cj g_j'' (a_p, b_p) + a_cj g_j' b_p + b_cj g_j' a_p */
    double hab = 0.0;
    if (arm->gravity_on) {
      /* d2 g_j / dq_k dq_l = sum_{i >= M} w_i (c_i - p_M) x d, M = max(j, k, l) */
      for (int k = 0; k < n; ++k) {
        for (int l = 0; l < n; ++l) {
          const double w = a[k] * b[l];
          if (w == 0.0) continue;
          int M = j > k ? j : k;
          if (l > M) M = l;
          double v = 0.0;
          for (int i = M; i < n; ++i) {
            double c[2];
            com_W(arm, &kin, i, c);
            const double ax = c[0] - kin.p_W[M][0], ay = c[1] - kin.p_W[M][1];
            v += arm->link_weight[i] * (ax * dy - ay * dx);
          }
          hab += w * v;
        }
      }
    }
    double ga = 0.0, gb = 0.0;
    for (int k = 0; k < n; ++k) {
      ga += dg.a[j][k] * a[k];
      gb += dg.a[j][k] * b[k];
    }
    out[j] = q[n + j] * hab + a[n + j] * gb + b[n + j] * ga;
    double d2 = 0.0;
    const int err = pcc_vsa_d2phi_dqc2(&arm->vsa[j], q[n + j], &d2);
    if (err != PCC_OK) return err;
    out[n + j] = d2 * a[n + j] * b[n + j];
  }
  return PCC_OK;
}

int pcc_actuator_weight(const pcc_arm_t *arm, const double *q, pcc_mat_t *W) {
  pcc_mat_t J_phi;
  const int err = pcc_actuator_jacobian(arm, q, &J_phi);
  if (err != PCC_OK) return err;
  const int n = J_phi.rows;
  pcc_mat_set_zero(W, n, n);
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) {
      double v = 0.0;
      for (int r = 0; r < n; ++r) v += J_phi.a[r][a] * J_phi.a[r][b];
      W->a[a][b] = v;
      W->a[b][a] = v;
    }
  }
  return PCC_OK;
}
