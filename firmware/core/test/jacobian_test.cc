// Every analytic derivative of the core against central finite differences.
#include <gtest/gtest.h>

#include "pcc_actuator.h"
#include "pcc_compliance.h"
#include "test_util.h"

namespace {

using pcc_test::MatX;
using pcc_test::VecX;

constexpr double kStep = 1e-6;
// Central differences with h = 1e-6 on O(1) quantities: truncation ~1e-12, rounding ~1e-10.
constexpr double kTol = 2e-8;

template <typename F>
MatX CentralDiff(F f, const VecX& q, int rows) {
  MatX D(rows, q.size());
  for (int k = 0; k < q.size(); ++k) {
    VecX qp = q, qm = q;
    qp(k) += kStep;
    qm(k) -= kStep;
    D.col(k) = (f(qp) - f(qm)) / (2 * kStep);
  }
  return D;
}

double RelErr(const MatX& a, const MatX& b) { return (a - b).norm() / (1.0 + b.norm()); }

class JacobianTest : public ::testing::TestWithParam<std::tuple<int, int, bool>> {};

TEST_P(JacobianTest, TotalJacobianMatchesFiniteDifferences) {
  const auto [n_p, m_p, gravity] = GetParam();
  std::mt19937 rng(1234 + 17 * n_p + m_p);
  for (int trial = 0; trial < 20; ++trial) {
    pcc_arm_t arm = pcc_test::RandomArm(rng, n_p, gravity);
    const VecX q = pcc_test::RandomQ(rng, n_p);
    const int m = pcc_task_m(m_p);
    auto f = [&](const VecX& qq) {
      VecX x(m);
      EXPECT_EQ(pcc_forward(&arm, m_p, qq.data(), x.data()), PCC_OK);
      return x;
    };
    pcc_mat_t J;
    ASSERT_EQ(pcc_total_jacobian(&arm, m_p, q.data(), &J), PCC_OK);
    EXPECT_LT(RelErr(pcc_test::ToEigen(J), CentralDiff(f, q, m)), kTol) << "trial " << trial;
  }
}

TEST_P(JacobianTest, GeometricJacobianDerivativeMatchesFiniteDifferences) {
  const auto [n_p, m_p, gravity] = GetParam();
  (void)gravity;
  std::mt19937 rng(99 + n_p);
  pcc_arm_t arm = pcc_test::RandomArm(rng, n_p, false);
  const VecX q = pcc_test::RandomQ(rng, n_p).head(n_p);
  pcc_kin_t kin;
  pcc_fk(&arm, q.data(), &kin);
  for (int k = 0; k < n_p; ++k) {
    pcc_mat_t dJ, Jp, Jm;
    ASSERT_EQ(pcc_jacobian_pp_deriv(&kin, m_p, k, &dJ), PCC_OK);
    VecX qp = q, qm = q;
    qp(k) += kStep;
    qm(k) -= kStep;
    pcc_kin_t kp, km;
    pcc_fk(&arm, qp.data(), &kp);
    pcc_fk(&arm, qm.data(), &km);
    pcc_jacobian_pp(&kp, m_p, &Jp);
    pcc_jacobian_pp(&km, m_p, &Jm);
    const MatX fd = (pcc_test::ToEigen(Jp) - pcc_test::ToEigen(Jm)) / (2 * kStep);
    EXPECT_LT(RelErr(pcc_test::ToEigen(dJ), fd), kTol) << "k = " << k;
  }
}

TEST_P(JacobianTest, ActuatorJacobianMatchesFiniteDifferences) {
  const auto [n_p, m_p, gravity] = GetParam();
  (void)m_p;
  std::mt19937 rng(4321 + n_p);
  for (int trial = 0; trial < 20; ++trial) {
    pcc_arm_t arm = pcc_test::RandomArm(rng, n_p, gravity);
    const VecX q = pcc_test::RandomQ(rng, n_p);
    auto h = [&](const VecX& qq) {
      VecX phi(2 * n_p);
      EXPECT_EQ(pcc_actuator_map(&arm, qq.data(), phi.data()), PCC_OK);
      return phi;
    };
    pcc_mat_t Jphi, W;
    ASSERT_EQ(pcc_actuator_jacobian(&arm, q.data(), &Jphi), PCC_OK);
    const MatX fd = CentralDiff(h, q, 2 * n_p);
    EXPECT_LT(RelErr(pcc_test::ToEigen(Jphi), fd), kTol) << "trial " << trial;
    ASSERT_EQ(pcc_actuator_weight(&arm, q.data(), &W), PCC_OK);
    const MatX Je = pcc_test::ToEigen(Jphi);
    EXPECT_LT(RelErr(pcc_test::ToEigen(W), Je.transpose() * Je), 1e-14);
    // J_phi_cp = 0 (2.30)
    EXPECT_EQ(Je.bottomLeftCorner(n_p, n_p).norm(), 0.0);
  }
}

TEST_P(JacobianTest, ActuatorHessianMatchesFiniteDifferencesOfTheJacobian) {
  const auto [n_p, m_p, gravity] = GetParam();
  (void)m_p;
  std::mt19937 rng(555 + n_p);
  for (int trial = 0; trial < 10; ++trial) {
    pcc_arm_t arm = pcc_test::RandomArm(rng, n_p, gravity);
    const VecX q = pcc_test::RandomQ(rng, n_p);
    const VecX a = VecX::Random(2 * n_p), b = VecX::Random(2 * n_p);
    VecX out(2 * n_p);
    ASSERT_EQ(pcc_actuator_hessian_vec(&arm, q.data(), a.data(), b.data(), out.data()), PCC_OK);
    // d/ds [J_phi(q + s b) a] at s = 0
    pcc_mat_t Jp, Jm;
    const VecX qp = q + kStep * b, qm = q - kStep * b;
    ASSERT_EQ(pcc_actuator_jacobian(&arm, qp.data(), &Jp), PCC_OK);
    ASSERT_EQ(pcc_actuator_jacobian(&arm, qm.data(), &Jm), PCC_OK);
    const VecX fd = (pcc_test::ToEigen(Jp) - pcc_test::ToEigen(Jm)) * a / (2 * kStep);
    EXPECT_LT((out - fd).norm() / (1.0 + fd.norm()), kTol) << "trial " << trial;
    // symmetric in a and b
    VecX out2(2 * n_p);
    pcc_actuator_hessian_vec(&arm, q.data(), b.data(), a.data(), out2.data());
    EXPECT_LT((out - out2).norm(), 1e-12 * (1.0 + out.norm()));
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, JacobianTest,
                         ::testing::Values(std::make_tuple(3, 2, true), std::make_tuple(3, 3, false),
                                           std::make_tuple(5, 2, false), std::make_tuple(5, 3, true),
                                           std::make_tuple(8, 3, true), std::make_tuple(1, 2, true)));

// The 3R block arm of sec. 2.5: gravity torque equals (2.45) with ERRATA 3.
TEST(GravityTorque, MatchesThesisFormulaForTheBlockArm) {
  pcc_arm_t arm{};
  arm.n_joints = 3;
  const double l[3] = {0.46, 0.43, 0.11};
  for (int i = 0; i < 3; ++i) {
    arm.link_length[i] = l[i];
    arm.link_weight[i] = l[i];
    arm.com_fraction[i] = 0.5;
    arm.qp_min[i] = -INFINITY;
    arm.qp_max[i] = INFINITY;
    arm.vsa[i] = pcc_test::ThesisVsa();
  }
  arm.gravity_on = 1;
  arm.gravity_dir_W[0] = 0.0;
  arm.gravity_dir_W[1] = -1.0;
  ASSERT_EQ(pcc_arm_init(&arm, nullptr), PCC_OK);
  const double q[3] = {1.85, -2.6, 0.75};
  pcc_kin_t kin;
  pcc_fk(&arm, q, &kin);
  double px[3];
  for (int i = 0; i < 3; ++i) px[i] = kin.p_W[i + 1][0] - kin.p_W[i][0];
  const double g1 = px[0] / 2 * l[0] + (px[0] + px[1] / 2) * l[1] + (px[0] + px[1] + px[2] / 2) * l[2];
  const double g2 = px[1] / 2 * l[1] + (px[1] + px[2] / 2) * l[2];
  const double g3 = px[2] / 2 * l[2];
  double g[3];
  pcc_gravity_torque(&arm, &kin, g);
  EXPECT_NEAR(g[0], g1, 1e-15);
  EXPECT_NEAR(g[1], g2, 1e-15);
  EXPECT_NEAR(g[2], g3, 1e-15);
}

TEST(ComplianceMap, SumOfTwistOuterProducts) {
  std::mt19937 rng(7);
  pcc_arm_t arm = pcc_test::RandomArm(rng, 4, false);
  const VecX q = pcc_test::RandomQ(rng, 4);
  pcc_kin_t kin;
  pcc_fk(&arm, q.data(), &kin);
  pcc_mat_t Jpp, Cx;
  pcc_jacobian_pp(&kin, 3, &Jpp);
  pcc_compliance_matrix(&Jpp, q.data() + 4, &Cx);
  const MatX J = pcc_test::ToEigen(Jpp);
  MatX expect = MatX::Zero(3, 3);
  for (int i = 0; i < 4; ++i) expect += q(4 + i) * J.col(i) * J.col(i).transpose();  // (2.14)
  EXPECT_LT((pcc_test::ToEigen(Cx) - expect).norm(), 1e-14);
  EXPECT_EQ(pcc_sort_index(3, 1, 2), 4);
  EXPECT_EQ(pcc_sort_index(3, 2, 1), 4);
  EXPECT_EQ(pcc_sort_index(2, 1, 1), 2);
}

}  // namespace
