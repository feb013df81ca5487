// Shared helpers of the core tests: random arms with fixed seeds and Eigen views of pcc_mat_t.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "pcc_arm.h"
#include "pcc_types.h"

namespace pcc_test {

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;

inline MatX ToEigen(const pcc_mat_t& m) {
  MatX out(m.rows, m.cols);
  for (int i = 0; i < m.rows; ++i)
    for (int j = 0; j < m.cols; ++j) out(i, j) = m.a[i][j];
  return out;
}

inline pcc_mat_t FromEigen(const MatX& e) {
  pcc_mat_t m;
  m.rows = static_cast<int>(e.rows());
  m.cols = static_cast<int>(e.cols());
  for (int i = 0; i < m.rows; ++i)
    for (int j = 0; j < m.cols; ++j) m.a[i][j] = e(i, j);
  return m;
}

inline pcc_vsa_t ThesisVsa(pcc_vsa_kind_t kind = PCC_VSA_EXPONENTIAL) {
  pcc_vsa_t v{};
  v.kind = kind;
  v.phi_min = 0.0;
  v.phi_max = M_PI / 2;
  v.qc_min = 0.001;
  v.qc_max = 10.0;
  return v;
}

// An arm with n joints, random lengths/weights/mass centres, gravity in a random direction.
inline pcc_arm_t RandomArm(std::mt19937& rng, int n, bool gravity) {
  std::uniform_real_distribution<double> len(0.1, 0.6), frac(0.2, 0.8), ang(-M_PI, M_PI);
  pcc_arm_t arm{};
  arm.n_joints = n;
  for (int i = 0; i < n; ++i) {
    arm.link_length[i] = len(rng);
    arm.link_weight[i] = len(rng);
    arm.com_fraction[i] = frac(rng);
    arm.qp_min[i] = -INFINITY;
    arm.qp_max[i] = INFINITY;
    arm.vsa[i] = ThesisVsa(i % 2 ? PCC_VSA_LINEAR : PCC_VSA_EXPONENTIAL);
  }
  arm.gravity_on = gravity ? 1 : 0;
  const double a = ang(rng);
  arm.gravity_dir_W[0] = std::cos(a);
  arm.gravity_dir_W[1] = std::sin(a);
  if (pcc_arm_init(&arm, nullptr) != PCC_OK) std::abort();
  return arm;
}

// Random q = [q_p; q_c] with compliances inside (0.01, 5).
inline VecX RandomQ(std::mt19937& rng, int n_p) {
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), qc(0.01, 5.0);
  VecX q(2 * n_p);
  for (int i = 0; i < n_p; ++i) {
    q(i) = ang(rng);
    q(n_p + i) = qc(rng);
  }
  return q;
}

}  // namespace pcc_test
