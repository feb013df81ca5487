#include <gtest/gtest.h>

#include "pcc_crc32.h"
#include "pcc_linalg.h"
#include "pcc_vsa.h"
#include "pcc_wpinv.h"
#include "test_util.h"

namespace {

using pcc_test::MatX;
using pcc_test::VecX;

TEST(Svd, ReconstructsRandomMatrices) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const int c = 1 + trial % 9, r = c + trial % 8;
    const MatX A = MatX::Random(r, c);
    pcc_mat_t Am = pcc_test::FromEigen(A), U, V;
    double s[PCC_MAT_DIM];
    ASSERT_EQ(pcc_svd(&Am, &U, s, &V), PCC_OK);
    const MatX Ue = pcc_test::ToEigen(U), Ve = pcc_test::ToEigen(V);
    const VecX se = Eigen::Map<VecX>(s, c);
    EXPECT_LT((Ue * se.asDiagonal() * Ve.transpose() - A).norm(), 1e-13);
    EXPECT_LT((Ve.transpose() * Ve - MatX::Identity(c, c)).norm(), 1e-13);
    for (int i = 1; i < c; ++i) EXPECT_GE(s[i - 1], s[i]);
    const VecX ref = Eigen::JacobiSVD<MatX>(A).singularValues();
    EXPECT_LT((se - ref).norm(), 1e-13);
  }
}

TEST(MinNormSolve, MatchesEigenPseudoinverseIncludingRankDeficient) {
  for (int trial = 0; trial < 40; ++trial) {
    const int m = 2 + trial % 7, n = 3 + trial % 11;
    MatX A = MatX::Random(m, n);
    if (trial % 3 == 0) A.row(m - 1) = A.row(0) * 0.5;  // rank deficient
    const VecX b = VecX::Random(m);
    pcc_mat_t Am = pcc_test::FromEigen(A);
    pcc_lstsq_ws_t ws;
    pcc_rank_info_t info;
    VecX x(n), lam(m);
    ASSERT_EQ(pcc_min_norm_solve(&Am, b.data(), 1e-12, x.data(), lam.data(), &info, &ws), PCC_OK);
    const Eigen::CompleteOrthogonalDecomposition<MatX> cod(A);
    const MatX Ap = cod.pseudoInverse();
    EXPECT_LT((x - Ap * b).norm(), 1e-11);
    EXPECT_LT((lam - Ap.transpose() * x).norm(), 1e-10);
    EXPECT_EQ(info.rank, cod.rank());
  }
}

TEST(Cholesky, FactorsAndRejectsIndefinite) {
  const MatX B = MatX::Random(6, 6);
  const MatX W = B * B.transpose() + MatX::Identity(6, 6);
  pcc_mat_t Wm = pcc_test::FromEigen(W), L;
  ASSERT_EQ(pcc_cholesky(&Wm, &L), PCC_OK);
  const MatX Le = pcc_test::ToEigen(L);
  EXPECT_LT((Le * Le.transpose() - W).norm(), 1e-13);
  Wm.a[2][2] = -1.0;
  EXPECT_EQ(pcc_cholesky(&Wm, &L), PCC_ERR_NOT_PD);
}

TEST(WeightedPseudoinverse, EqualsClosedForm26) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    const int m = 2 + trial % 8, n = m + 1 + trial % 5;
    const MatX J = MatX::Random(m, n);
    const MatX B = MatX::Random(n, n);
    const MatX W = B * B.transpose() + 0.1 * MatX::Identity(n, n);
    pcc_mat_t Jm = pcc_test::FromEigen(J), Wm = pcc_test::FromEigen(W), P;
    pcc_wpinv_ws_t ws;
    pcc_rank_info_t info;
    ASSERT_EQ(pcc_wpinv_matrix(&Jm, &Wm, PCC_WPINV_RCOND, &P, &info, &ws), PCC_OK);
    const MatX Wi = W.inverse();
    const MatX closed = Wi * J.transpose() * (J * Wi * J.transpose()).inverse();  // (2.6)
    EXPECT_LT((pcc_test::ToEigen(P) - closed).norm() / closed.norm(), 1e-10);
    // (2.8) with a preferred velocity
    const VecX r = VecX::Random(m), qn = VecX::Random(n);
    VecX qd(n);
    ASSERT_EQ(pcc_wpinv_solve(&Jm, &Wm, qn.data(), r.data(), PCC_WPINV_RCOND, qd.data(), &info, &ws),
              PCC_OK);
    const VecX expect = closed * r + (MatX::Identity(n, n) - closed * J) * qn;
    EXPECT_LT((qd - expect).norm() / (1 + expect.norm()), 1e-10);
    EXPECT_EQ(info.rank, m);
  }
}

TEST(WeightedPseudoinverse, RankDeficientFallsBackToLeastSquaresAndReportsCondition) {
  MatX J(2, 3);
  J << 1, 2, 3, 2, 4, 6;  // rank 1
  const MatX W = MatX::Identity(3, 3);
  pcc_mat_t Jm = pcc_test::FromEigen(J), Wm = pcc_test::FromEigen(W);
  pcc_wpinv_ws_t ws;
  pcc_rank_info_t info;
  const VecX r = (VecX(2) << 1.0, 1.0).finished();
  VecX qd(3);
  ASSERT_EQ(pcc_wpinv_solve(&Jm, &Wm, nullptr, r.data(), PCC_WPINV_RCOND, qd.data(), &info, &ws),
            PCC_OK);
  EXPECT_EQ(info.rank, 1);
  EXPECT_GT(info.cond, 1e12);
  const VecX expect = Eigen::CompleteOrthogonalDecomposition<MatX>(J).pseudoInverse() * r;
  EXPECT_LT((qd - expect).norm(), 1e-12);
}

TEST(Vsa, ExponentialConstantsAndInverse) {
  pcc_vsa_t v = pcc_test::ThesisVsa();
  ASSERT_EQ(pcc_vsa_init(&v), PCC_OK);
  EXPECT_NEAR(v.xi, std::log(1e4) / (M_PI / 2), 1e-15);
  EXPECT_NEAR(v.xi, 5.8635, 5e-5);
  EXPECT_NEAR(v.c0, 0.001, 1e-18);
  for (double qc : {0.001, 0.0676, 1.0, 5.86, 10.0}) {
    double phi, d;
    ASSERT_EQ(pcc_vsa_phi(&v, qc, &phi), PCC_OK);
    EXPECT_NEAR(pcc_vsa_qc(&v, phi), qc, 1e-14 * (1 + qc));
    ASSERT_EQ(pcc_vsa_dphi_dqc(&v, qc, &d), PCC_OK);
    EXPECT_NEAR(d, 1.0 / (v.xi * qc), 1e-12);
  }
  double phi;
  EXPECT_EQ(pcc_vsa_phi(&v, 0.0, &phi), PCC_ERR_DOMAIN);
  EXPECT_EQ(pcc_vsa_phi(&v, NAN, &phi), PCC_ERR_NONFINITE);
  pcc_vsa_t bad = pcc_test::ThesisVsa();
  bad.qc_min = 10.0;
  EXPECT_EQ(pcc_vsa_init(&bad), PCC_ERR_ARG);
}

TEST(Crc32, CheckValue) {
  EXPECT_EQ(pcc_crc32_update(0u, "123456789", 9), 0xCBF43926u);
  // incremental equals one-shot
  const uint32_t a = pcc_crc32_update(pcc_crc32_update(0u, "1234", 4), "56789", 5);
  EXPECT_EQ(a, 0xCBF43926u);
}

}  // namespace
