// SNS against a brute-force solution of the same small QP (qp_brute_force.h).
#include <gtest/gtest.h>

#include <limits>

#include "pcc_sns.h"
#include "qp_brute_force.h"
#include "test_util.h"

namespace {

using pcc_test::BruteForce;
using pcc_test::Cost;
using pcc_test::MatX;
using pcc_test::Qp;
using pcc_test::VecX;

TEST(Sns, OptimalAndFeasibleAgainstBruteForce) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0), wide(0.2, 1.5);
  int checked = 0, saturated = 0, greedy_dead_end = 0, fallbacks = 0, infeasible = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 4 + trial % 3;            // 4..6 joints
    const int m = 1 + trial % (n - 1);      // at least one degree of redundancy
    Qp p;
    p.J = MatX::NullaryExpr(m, n, [&] { return u(rng); });
    const MatX B = MatX::NullaryExpr(n, n, [&] { return u(rng); });
    p.W = B * B.transpose() + 0.05 * MatX::Identity(n, n);  // full, not diagonal
    p.xd = VecX::NullaryExpr(m, [&] { return 2.0 * u(rng); });
    p.qn = VecX::Zero(n);
    if (trial % 2) p.qn = VecX::NullaryExpr(n, [&] { return u(rng); });
    p.lo = VecX::NullaryExpr(n, [&] { return -wide(rng); });
    p.hi = VecX::NullaryExpr(n, [&] { return wide(rng); });
    VecX ref(n);
    const double ref_cost = BruteForce(p, &ref);
    pcc_mat_t Jm = pcc_test::FromEigen(p.J), Wm = pcc_test::FromEigen(p.W);
    pcc_sns_problem_t prob{&Jm, &Wm, p.xd.data(), p.qn.data(), p.lo.data(), p.hi.data(), 0.0, nullptr, 0, nullptr, 0};
    pcc_sns_result_t res;
    pcc_sns_ws_t ws;
    VecX qd(n);
    if (!std::isfinite(ref_cost)) {  // infeasible QP: must say so
      ASSERT_EQ(pcc_sns_solve(&prob, qd.data(), &res, &ws), PCC_OK);
      EXPECT_EQ(res.status, PCC_SNS_RANK_DEFICIENT) << "trial " << trial;
      EXPECT_TRUE(qd.allFinite());
      ++infeasible;
      continue;
    }

    ASSERT_EQ(pcc_sns_solve(&prob, qd.data(), &res, &ws), PCC_OK) << "trial " << trial;
    if (res.status == PCC_SNS_RANK_DEFICIENT) {
      ++greedy_dead_end;
      continue;
    }
    // feasibility: task equation and bounds
    EXPECT_LT((p.J * qd - p.xd).norm(), 1e-10) << "trial " << trial;
    for (int i = 0; i < n; ++i) {
      EXPECT_GE(qd(i), p.lo(i) - 1e-12);
      EXPECT_LE(qd(i), p.hi(i) + 1e-12);
    }
    // optimality: same cost as brute force
    EXPECT_NEAR(Cost(p, qd), ref_cost, 1e-9 * (1 + ref_cost)) << "trial " << trial;
    ++checked;
    saturated += res.status == PCC_SNS_SATURATED;
    fallbacks += res.fallback;
  }
  // a feasible QP is never reported rank deficient (greedy stalls go to the exact fallback)
  EXPECT_EQ(greedy_dead_end, 0);
  EXPECT_GE(fallbacks, 1);  // and the fallback was exercised
  EXPECT_GT(checked, 200);
  EXPECT_GT(infeasible, 20);
  EXPECT_GT(saturated, 50);  // the bounds were really exercised
}

TEST(Sns, FreeSolutionEqualsWeightedPseudoinverse) {
  MatX J(2, 4);
  J << 1, 0.5, 0.2, 0, 0, 1, 0.3, 1;
  const MatX W = VecX::LinSpaced(4, 1, 4).asDiagonal();
  const VecX xd = (VecX(2) << 0.1, -0.2).finished();
  const VecX lo = VecX::Constant(4, -10), hi = VecX::Constant(4, 10);
  pcc_mat_t Jm = pcc_test::FromEigen(J), Wm = pcc_test::FromEigen(W);
  pcc_sns_problem_t prob{&Jm, &Wm, xd.data(), nullptr, lo.data(), hi.data(), 0.0, nullptr, 0, nullptr, 0};
  pcc_sns_result_t res;
  pcc_sns_ws_t ws;
  VecX qd(4);
  ASSERT_EQ(pcc_sns_solve(&prob, qd.data(), &res, &ws), PCC_OK);
  EXPECT_EQ(res.status, PCC_SNS_FREE);
  const MatX Wi = W.inverse();
  const VecX expect = Wi * J.transpose() * MatX(J * Wi * J.transpose()).ldlt().solve(xd);
  EXPECT_LT((qd - expect).norm(), 1e-13);
}

TEST(Sns, ReportsRankDeficiencyWhenTooManyJointsSaturate) {
  MatX J(2, 3);
  J << 1, 1, 1, 1, -1, 0.5;
  const MatX W = MatX::Identity(3, 3);
  const VecX xd = (VecX(2) << 3.0, 0.0).finished();
  const VecX lo = VecX::Constant(3, -0.1), hi = VecX::Constant(3, 0.1);
  pcc_mat_t Jm = pcc_test::FromEigen(J), Wm = pcc_test::FromEigen(W);
  pcc_sns_problem_t prob{&Jm, &Wm, xd.data(), nullptr, lo.data(), hi.data(), 0.0, nullptr, 0, nullptr, 0};
  pcc_sns_result_t res;
  pcc_sns_ws_t ws;
  VecX qd(3);
  ASSERT_EQ(pcc_sns_solve(&prob, qd.data(), &res, &ws), PCC_OK);
  EXPECT_EQ(res.status, PCC_SNS_RANK_DEFICIENT);
  EXPECT_TRUE(qd.allFinite());
}

TEST(Sns, RejectsBadArguments) {
  MatX J = MatX::Identity(2, 3);
  const MatX W = MatX::Identity(3, 3);
  VecX xd = VecX::Zero(2), lo = VecX::Constant(3, -1), hi = VecX::Constant(3, 1);
  pcc_mat_t Jm = pcc_test::FromEigen(J), Wm = pcc_test::FromEigen(W);
  pcc_sns_result_t res;
  pcc_sns_ws_t ws;
  VecX qd(3);
  lo(1) = 2.0;  // lo > hi
  pcc_sns_problem_t prob{&Jm, &Wm, xd.data(), nullptr, lo.data(), hi.data(), 0.0, nullptr, 0, nullptr, 0};
  EXPECT_EQ(pcc_sns_solve(&prob, qd.data(), &res, &ws), PCC_ERR_ARG);
  lo(1) = -1.0;
  xd(0) = NAN;
  EXPECT_EQ(pcc_sns_solve(&prob, qd.data(), &res, &ws), PCC_ERR_NONFINITE);
  xd(0) = 0.0;
  Wm.a[0][0] = -1.0;
  EXPECT_EQ(pcc_sns_solve(&prob, qd.data(), &res, &ws), PCC_ERR_NOT_PD);
}

}  // namespace

namespace {

// The dual active-set QP on its own: same brute-force reference, every problem.
TEST(Qp, DualActiveSetMatchesBruteForce) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0), wide(0.2, 1.5);
  int optimal = 0, infeasible = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 3 + trial % 4, m = trial % n;  // m = 0 (bounds only) included
    Qp p;
    p.J = MatX::NullaryExpr(m, n, [&] { return u(rng); });
    const MatX B = MatX::NullaryExpr(n, n, [&] { return u(rng); });
    p.W = B * B.transpose() + 0.05 * MatX::Identity(n, n);
    p.xd = VecX::NullaryExpr(m, [&] { return 2.0 * u(rng); });
    p.qn = VecX::NullaryExpr(n, [&] { return 2.0 * u(rng); });
    p.lo = VecX::NullaryExpr(n, [&] { return -wide(rng); });
    p.hi = VecX::NullaryExpr(n, [&] { return wide(rng); });
    if (trial % 5 == 0) p.hi(0) = INFINITY;  // one-sided bound
    VecX ref(n);
    const double ref_cost = BruteForce(p, &ref);
    pcc_mat_t G = pcc_test::FromEigen(p.W), CE = pcc_test::FromEigen(p.J);
    const VecX g0 = -p.W * p.qn, ce0 = -p.xd;
    VecX x(n);
    signed char side[PCC_MAX_Q];
    pcc_qp_status_t st;
    pcc_qp_ws_t ws;
    ASSERT_EQ(pcc_qp_solve(&G, g0.data(), m ? &CE : nullptr, ce0.data(), p.lo.data(), p.hi.data(), x.data(),
                           side, &st, &ws),
              PCC_OK);
    if (!std::isfinite(ref_cost)) {
      EXPECT_EQ(st, PCC_QP_INFEASIBLE) << "trial " << trial;
      ++infeasible;
      continue;
    }
    ASSERT_EQ(st, PCC_QP_OPTIMAL) << "trial " << trial;
    EXPECT_LT((p.J * x - p.xd).norm(), 1e-9);
    for (int i = 0; i < n; ++i) {
      EXPECT_GE(x(i), p.lo(i) - 1e-9);
      EXPECT_LE(x(i), p.hi(i) + 1e-9);
    }
    EXPECT_NEAR(Cost(p, x), ref_cost, 1e-8 * (1 + ref_cost)) << "trial " << trial;
    ++optimal;
  }
  EXPECT_GT(optimal, 150);
  EXPECT_GT(infeasible, 10);
}

}  // namespace
