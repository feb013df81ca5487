// SNS task scaling, warm starts and the choice of factorization, against brute force
// (qp_brute_force.h): the largest admissible scale by vertex enumeration, then the cheapest
// solution at that scale.
#include <gtest/gtest.h>

#include "pcc_sns.h"
#include "qp_brute_force.h"
#include "test_util.h"

namespace {

using pcc_test::BruteForce;
using pcc_test::BruteForceMaxScale;
using pcc_test::Cost;
using pcc_test::MatX;
using pcc_test::Qp;
using pcc_test::VecX;

struct Solved {
  VecX qd;
  pcc_sns_result_t res;
};

Solved Solve(const Qp& p, const VecX& x_dot, const VecX& x_corr, int scaling, const signed char* side0 = nullptr) {
  const pcc_mat_t Jm = pcc_test::FromEigen(p.J), Wm = pcc_test::FromEigen(p.W);
  const pcc_sns_problem_t prob{&Jm,  &Wm, x_dot.data(), p.qn.data(), p.lo.data(), p.hi.data(), 0.0, x_corr.data(),
                               scaling, side0, 0};
  pcc_sns_ws_t ws;
  Solved s;
  s.qd.resize(p.W.rows());
  EXPECT_EQ(pcc_sns_solve(&prob, s.qd.data(), &s.res, &ws), PCC_OK);
  return s;
}

Qp RandomQp(std::mt19937& rng, int n, int m) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), wide(0.2, 1.5);
  Qp p;
  p.J = MatX::NullaryExpr(m, n, [&] { return u(rng); });
  const MatX B = MatX::NullaryExpr(n, n, [&] { return u(rng); });
  p.W = B * B.transpose() + 0.05 * MatX::Identity(n, n);  // full, not diagonal
  p.qn = VecX::NullaryExpr(n, [&] { return u(rng); });
  p.lo = VecX::NullaryExpr(n, [&] { return -wide(rng); });
  p.hi = VecX::NullaryExpr(n, [&] { return wide(rng); });
  return p;
}

TEST(SnsScaling, LargestScaleThenLeastCostAgainstBruteForce) {
  std::mt19937 rng(4242);
  std::uniform_real_distribution<double> u(-1.0, 1.0), frac(0.0, 1.0);
  int full = 0, scaled = 0, corr_scaled = 0, none = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int n = 4 + trial % 3, m = 1 + trial % (n - 1);
    Qp p = RandomQp(rng, n, m);
    if (trial % 10 == 5) {  // a narrow box away from 0: often nothing admissible at any scale
      p.lo = VecX::Constant(n, 0.5);
      p.hi = VecX::Constant(n, 0.6);
    }
    // the correction: admissible on its own in two trials of three
    VecX ok(n);
    for (int i = 0; i < n; ++i) ok(i) = p.lo(i) + frac(rng) * (p.hi(i) - p.lo(i));
    const VecX c = trial % 3 ? VecX(0.5 * (p.J * ok)) : VecX(VecX::NullaryExpr(m, [&] { return 3.0 * u(rng); }));
    const VecX d = VecX::NullaryExpr(m, [&] { return 4.0 * u(rng); });
    const Solved s = Solve(p, d, c, 1);
    const double s1 = BruteForceMaxScale(p.J, c, d, p.lo, p.hi);
    double expect_scale = 1.0, expect_corr = 1.0;
    if (s1 >= 1.0 - 1e-12) {
      ASSERT_TRUE(s.res.status == PCC_SNS_FREE || s.res.status == PCC_SNS_SATURATED) << "trial " << trial;
      ++full;
    } else if (s1 >= 0.0) {
      expect_scale = s1;
      ++scaled;
    } else {
      const double s2 = BruteForceMaxScale(p.J, VecX::Zero(m), c, p.lo, p.hi);
      if (s2 < 0.0) {
        EXPECT_EQ(s.res.status, PCC_SNS_RANK_DEFICIENT) << "trial " << trial;
        ++none;
        continue;
      }
      expect_scale = 0.0;
      expect_corr = s2;
      ++corr_scaled;
    }
    if (expect_scale < 1.0) {
      ASSERT_EQ(s.res.status, PCC_SNS_SCALED) << "trial " << trial;
      EXPECT_NEAR(s.res.scale, expect_scale, 1e-9) << "trial " << trial;
      EXPECT_NEAR(s.res.corr_scale, expect_corr, 1e-9) << "trial " << trial;
      EXPECT_LE(s.res.scale, expect_scale + 1e-12);  // admissible: not above the largest
    }
    // the scaled task is met inside the bounds, at the least cost of that scale
    Qp at = p;
    at.xd = s.res.corr_scale * c + s.res.scale * d;
    EXPECT_LT((p.J * s.qd - at.xd).norm(), 1e-9) << "trial " << trial;
    for (int i = 0; i < n; ++i) {
      EXPECT_GE(s.qd(i), p.lo(i) - 1e-12);
      EXPECT_LE(s.qd(i), p.hi(i) + 1e-12);
    }
    // the least cost at the scale found (within 1e-9 of the largest, where the cost can be steep)
    VecX ref(n);
    const double ref_cost = BruteForce(at, &ref);
    ASSERT_TRUE(std::isfinite(ref_cost)) << "trial " << trial;
    EXPECT_NEAR(Cost(p, s.qd), ref_cost, 1e-6 * (1 + ref_cost)) << "trial " << trial;
    EXPECT_LT((s.qd - ref).norm(), 1e-5 * (1 + ref.norm())) << "trial " << trial;
  }
  EXPECT_GT(full, 50);
  EXPECT_GT(scaled, 100);
  EXPECT_GT(corr_scaled, 20);
  EXPECT_GT(none, 5);
}

TEST(SnsScaling, OffByDefaultAndForAFeasibleTask) {
  std::mt19937 rng(9);
  const Qp p = RandomQp(rng, 5, 3);
  const VecX zero = VecX::Zero(3), big = VecX::Constant(3, 50.0);
  const Solved off = Solve(p, big, zero, 0);
  EXPECT_EQ(off.res.status, PCC_SNS_RANK_DEFICIENT);  // the old answer when scaling is not asked for
  EXPECT_EQ(off.res.scale, 1.0);
  const Solved on = Solve(p, big, zero, 1);
  EXPECT_EQ(on.res.status, PCC_SNS_SCALED);
  EXPECT_GT(on.res.scale, 0.0);
  EXPECT_LT(on.res.scale, 0.1);
  const VecX small = VecX::Constant(3, 0.01);
  const Solved feasible = Solve(p, small, zero, 1);
  EXPECT_NE(feasible.res.status, PCC_SNS_SCALED);
  EXPECT_EQ(feasible.res.scale, 1.0);
  EXPECT_EQ(feasible.res.corr_scale, 1.0);
}

TEST(SnsScaling, WarmStartGivesTheColdSolution) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> side(-1, 1);
  int warm_fewer = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 4 + trial % 3, m = 1 + trial % (n - 1);
    const Qp p = RandomQp(rng, n, m);
    const VecX xd = VecX::NullaryExpr(m, [&] { return 2.0 * u(rng); }), zero = VecX::Zero(m);
    const Solved cold = Solve(p, xd, zero, 1);
    signed char guess[PCC_MAX_Q], right[PCC_MAX_Q];
    for (int i = 0; i < n; ++i) {
      guess[i] = static_cast<signed char>(side(rng));
      right[i] = cold.res.side[i];
    }
    for (const signed char* s0 : {guess, right}) {
      const Solved warm = Solve(p, xd, zero, 1, s0);
      ASSERT_EQ(warm.res.status, cold.res.status) << "trial " << trial;
      EXPECT_LT((warm.qd - cold.qd).norm(), 1e-8 * (1 + cold.qd.norm())) << "trial " << trial;
      EXPECT_NEAR(warm.res.scale, cold.res.scale, 1e-9);
      if (s0 == right && cold.res.n_saturated > 0 && cold.res.fallback == 0 && cold.res.status != PCC_SNS_SCALED)
        warm_fewer += warm.res.iterations < cold.res.iterations;
    }
  }
  EXPECT_GT(warm_fewer, 50);  // the right active set saves greedy steps
}

TEST(SnsScaling, NearSingularTaskRowsTakeTheRankRevealingPath) {
  MatX J(2, 4);
  J << 1, 0.5, 0.2, 0, 1, 0.5, 0.2, 1e-10;  // rows 1e-10 apart
  Qp p;
  p.J = J;
  p.W = MatX::Identity(4, 4);
  p.qn = VecX::Zero(4);
  p.lo = VecX::Constant(4, -10);
  p.hi = VecX::Constant(4, 10);
  const VecX xd = (VecX(2) << 0.1, 0.1).finished(), zero = VecX::Zero(2);
  const Solved s = Solve(p, xd, zero, 1);
  EXPECT_EQ(s.res.path, PCC_SNS_PATH_SVD);
  EXPECT_LT((J * s.qd - xd).norm(), 1e-12);
  p.J(1, 3) = 1.0;  // well conditioned
  const Solved q = Solve(p, xd, zero, 1);
  EXPECT_EQ(q.res.path, PCC_SNS_PATH_RANGE);
  EXPECT_EQ(q.res.rank.rank, 2);
}

TEST(SnsScaling, RejectsBadScalingArguments) {
  std::mt19937 rng(3);
  const Qp p = RandomQp(rng, 4, 2);
  const pcc_mat_t Jm = pcc_test::FromEigen(p.J), Wm = pcc_test::FromEigen(p.W);
  VecX xd = VecX::Zero(2), corr = VecX::Zero(2);
  corr(1) = NAN;
  signed char side0[4] = {0, 2, 0, 0};
  pcc_sns_problem_t prob{&Jm, &Wm, xd.data(), nullptr, p.lo.data(), p.hi.data(), 0.0, corr.data(), 1, nullptr, 0};
  pcc_sns_result_t res;
  pcc_sns_ws_t ws;
  VecX qd(4);
  EXPECT_EQ(pcc_sns_solve(&prob, qd.data(), &res, &ws), PCC_ERR_NONFINITE);
  corr(1) = 0.0;
  prob.side0 = side0;
  EXPECT_EQ(pcc_sns_solve(&prob, qd.data(), &res, &ws), PCC_ERR_ARG);
}

}  // namespace
