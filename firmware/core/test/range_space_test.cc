// The range-space factorization against the KKT system of the same equality-constrained QP.
#include <gtest/gtest.h>

#include <set>

#include "pcc_range_space.h"
#include "test_util.h"

namespace {

using pcc_test::MatX;
using pcc_test::VecX;

// min 1/2 (qd - qn)^T W (qd - qn) s.t. A qd = b: KKT [W A^T; A 0] [qd; -lambda] = [W qn; b]
void Kkt(const MatX& W, const MatX& A, const VecX& qn, const VecX& b, VecX* qd, VecX* lambda) {
  const int n = static_cast<int>(W.rows()), p = static_cast<int>(A.rows());
  MatX K = MatX::Zero(n + p, n + p);
  K.topLeftCorner(n, n) = W;
  K.topRightCorner(n, p) = A.transpose();
  K.bottomLeftCorner(p, n) = A;
  VecX rhs(n + p);
  rhs << W * qn, b;
  const VecX x = K.fullPivLu().solve(rhs);
  *qd = x.head(n);
  *lambda = -x.tail(p);
}

TEST(RangeSpace, SolvesTheKktSystemWhileColumnsComeAndGo) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 15, p = 1 + trial % n;
    const MatX B = MatX::NullaryExpr(n, n, [&] { return u(rng); });
    MatX W = B * B.transpose() + 0.1 * MatX::Identity(n, n);
    if (trial % 3 == 0) W = VecX::NullaryExpr(n, [&] { return 0.2 + std::abs(u(rng)); }).asDiagonal();
    // task rows, then unit rows (joints held)
    const int units = std::min(p - 1, trial % 3);
    MatX A = MatX::NullaryExpr(p, n, [&] { return u(rng); });
    std::vector<int> held;
    for (int k = 0; k < units; ++k) {
      held.push_back((3 * k + trial) % n);
      A.row(p - units + k) = VecX::Unit(n, held.back()).transpose();
    }
    if (std::set<int>(held.begin(), held.end()).size() != held.size()) continue;
    const VecX qn = VecX::NullaryExpr(n, [&] { return u(rng); }), b = VecX::NullaryExpr(p, [&] { return u(rng); });
    const pcc_mat_t Wm = pcc_test::FromEigen(W);
    pcc_rs_t f;
    ASSERT_EQ(pcc_rs_init(&f, &Wm), PCC_OK);
    EXPECT_EQ(f.diagonal, trial % 3 == 0 ? 1 : 0);
    auto fill = [&](int from) {
      for (int k = from; k < p; ++k) {
        const int err = k < p - units ? pcc_rs_append(&f, VecX(A.row(k).transpose()).data(), 1e-7)
                                      : pcc_rs_append_unit(&f, held[k - (p - units)], 1e-7);
        ASSERT_EQ(err, PCC_OK) << "trial " << trial << " row " << k;
      }
    };
    fill(0);
    VecX ref_qd, ref_lambda;
    Kkt(W, A, qn, b, &ref_qd, &ref_lambda);
    VecX qd(n), lambda(p);
    pcc_rs_solve(&f, qn.data(), b.data(), qd.data(), lambda.data());
    EXPECT_LT((qd - ref_qd).norm(), 1e-9 * (1 + ref_qd.norm())) << "trial " << trial;
    EXPECT_LT((lambda - ref_lambda).norm(), 1e-8 * (1 + ref_lambda.norm())) << "trial " << trial;
    EXPECT_LT((A * qd - b).norm(), 1e-11 * (1 + b.norm()));
    // drop the last half and put it back: the same solution
    pcc_rs_truncate(&f, p / 2);
    EXPECT_EQ(f.p, p / 2);
    fill(p / 2);
    VecX qd2(n);
    pcc_rs_solve(&f, qn.data(), b.data(), qd2.data(), nullptr);
    EXPECT_LT((qd2 - qd).norm(), 1e-12 * (1 + qd.norm()));
  }
}

TEST(RangeSpace, RefusesADependentColumn) {
  const MatX W = MatX::Identity(4, 4);
  const pcc_mat_t Wm = pcc_test::FromEigen(W);
  pcc_rs_t f;
  ASSERT_EQ(pcc_rs_init(&f, &Wm), PCC_OK);
  const double a0[4] = {1, 2, 0, 1}, a1[4] = {0, 1, 1, 0}, dep[4] = {1, 3, 1, 1 + 1e-12};
  ASSERT_EQ(pcc_rs_append(&f, a0, 1e-7), PCC_OK);
  ASSERT_EQ(pcc_rs_append(&f, a1, 1e-7), PCC_OK);
  EXPECT_EQ(pcc_rs_append(&f, dep, 1e-7), PCC_ERR_RANK);
  EXPECT_EQ(f.p, 2);
  ASSERT_EQ(pcc_rs_append_unit(&f, 2, 1e-7), PCC_OK);
  ASSERT_EQ(pcc_rs_append_unit(&f, 0, 1e-7), PCC_OK);
  EXPECT_EQ(pcc_rs_append_unit(&f, 3, 1e-7), PCC_ERR_RANK);  // p = n
  MatX Wbad = MatX::Identity(3, 3);
  Wbad(1, 1) = -1.0;
  const pcc_mat_t Wb = pcc_test::FromEigen(Wbad);
  EXPECT_EQ(pcc_rs_init(&f, &Wb), PCC_ERR_NOT_PD);
  Wbad(1, 1) = 1.0;
  Wbad(0, 1) = Wbad(1, 0) = 2.0;  // full, indefinite
  const pcc_mat_t Wc = pcc_test::FromEigen(Wbad);
  EXPECT_EQ(pcc_rs_init(&f, &Wc), PCC_ERR_NOT_PD);
}

}  // namespace
