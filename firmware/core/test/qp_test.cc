// The dual active-set QP (pcc_qp.h) on its own: the KKT conditions on random problems up to the
// fixed maximum sizes, an enumeration of every active set on small problems, and the degenerate,
// infeasible and refused cases.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "pcc_qp.h"
#include "test_util.h"

namespace {

using pcc_test::MatX;
using pcc_test::VecX;

constexpr double kInf = std::numeric_limits<double>::infinity();

// min 1/2 x^T G x + g0^T x  s.t.  CE x + ce0 = 0,  lo <= x <= hi.
struct Problem {
  MatX G, CE;
  VecX g0, ce0, lo, hi;
};

struct Result {
  int err = PCC_OK;
  pcc_qp_status_t st = PCC_QP_INFEASIBLE;
  VecX x;
  std::vector<signed char> side;
  std::unique_ptr<pcc_qp_ws_t> ws = std::make_unique<pcc_qp_ws_t>();
};

Result Solve(const Problem& p) {
  Result r;
  const int n = static_cast<int>(p.G.rows()), m = static_cast<int>(p.CE.rows());
  const pcc_mat_t G = pcc_test::FromEigen(p.G), CE = pcc_test::FromEigen(p.CE);
  r.x = VecX::Constant(n, kInf);
  r.side.assign(n, 7);
  r.err = pcc_qp_solve(&G, p.g0.data(), m > 0 ? &CE : nullptr, p.ce0.data(), p.lo.data(),
                       p.hi.data(), r.x.data(), r.side.data(), &r.st, r.ws.get());
  return r;
}

double Cost(const Problem& p, const VecX& x) { return 0.5 * x.dot(p.G * x) + p.g0.dot(x); }

// Random strictly convex problem; G = D (B B^T + 0.05 I) D with D spreading the scales over two
// decades. With feasible set, ce0 puts a point strictly inside the bounds on the equalities.
Problem Random(std::mt19937& rng, int n, int m, bool feasible) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), wide(0.2, 1.5), unit(0.0, 1.0);
  Problem p;
  const MatX B = MatX::NullaryExpr(n, n, [&] { return u(rng); });
  const VecX D = VecX::NullaryExpr(n, [&] { return std::pow(10.0, u(rng)); });
  p.G = D.asDiagonal() * (B * B.transpose() + 0.05 * MatX::Identity(n, n)) * D.asDiagonal();
  p.g0 = p.G * VecX::NullaryExpr(n, [&] { return 2.0 * u(rng); });
  p.CE = MatX::NullaryExpr(m, n, [&] { return u(rng); });
  p.lo = VecX::NullaryExpr(n, [&] { return unit(rng) < 0.15 ? -kInf : -wide(rng); });
  p.hi = VecX::NullaryExpr(n, [&] { return unit(rng) < 0.15 ? kInf : wide(rng); });
  if (feasible) {
    VecX xf(n);
    for (int i = 0; i < n; ++i) {
      const double a = std::isfinite(p.lo(i)) ? p.lo(i) : -2.0;
      const double b = std::isfinite(p.hi(i)) ? p.hi(i) : 2.0;
      xf(i) = a + (0.1 + 0.8 * unit(rng)) * (b - a);
    }
    p.ce0 = -p.CE * xf;
  } else {
    p.ce0 = VecX::NullaryExpr(m, [&] { return 2.0 * u(rng); });
  }
  return p;
}

// Normal of constraint k in the numbering of pcc_qp.h.
VecX Normal(const Problem& p, int k) {
  const int n = static_cast<int>(p.G.rows()), m = static_cast<int>(p.CE.rows());
  if (k < m) return p.CE.row(k).transpose();
  VecX e = VecX::Zero(n);
  e((k - m) / 2) = (k - m) % 2 == 0 ? 1.0 : -1.0;
  return e;
}

// Tolerances of the KKT check, relative to the problem's scale.
constexpr double kFeasTol = 1e-9, kStatTol = 1e-9, kDualTol = 1e-10;

// The four KKT conditions of an optimal answer, with the multipliers the solver reports.
void ExpectKkt(const Problem& p, const Result& r, const std::string& what) {
  const int n = static_cast<int>(p.G.rows()), m = static_cast<int>(p.CE.rows());
  const pcc_qp_ws_t& ws = *r.ws;
  const VecX& x = r.x;
  ASSERT_TRUE(x.allFinite()) << what;
  // primal feasibility
  if (m > 0) {
    EXPECT_LT((p.CE * x + p.ce0).lpNorm<Eigen::Infinity>(),
              kFeasTol * (1.0 + p.CE.norm() * x.norm() + p.ce0.norm()))
        << what;
  }
  for (int i = 0; i < n; ++i) {
    EXPECT_GE(x(i), p.lo(i) - kFeasTol * (1.0 + std::fabs(p.lo(i)))) << what << " x" << i;
    EXPECT_LE(x(i), p.hi(i) + kFeasTol * (1.0 + std::fabs(p.hi(i)))) << what << " x" << i;
  }
  // the active set: every equality in order, then distinct bounds that side[] reports
  ASSERT_GE(ws.n_active, m) << what;
  ASSERT_LE(ws.n_active, n) << what;
  for (int k = 0; k < m; ++k) EXPECT_EQ(ws.active[k], k) << what;
  std::vector<signed char> side(n, 0);
  VecX Nu = VecX::Zero(n);
  double u_max = 0.0;
  for (int k = 0; k < ws.n_active; ++k) u_max = std::max(u_max, std::fabs(ws.u[k]));
  for (int k = 0; k < ws.n_active; ++k) {
    const int c = ws.active[k];
    Nu += ws.u[k] * Normal(p, c);
    if (k < m) continue;
    ASSERT_GE(c, m) << what;
    ASSERT_LT(c, m + 2 * n) << what;
    const int i = (c - m) / 2;
    EXPECT_EQ(side[i], 0) << what << " bound of x" << i << " active twice";
    side[i] = (c - m) % 2 == 0 ? -1 : 1;
    // dual feasibility
    EXPECT_GE(ws.u[k], -kDualTol * (1.0 + u_max)) << what << " x" << i;
    // complementarity: an active bound holds with equality (inactive ones have u = 0)
    const double b = side[i] < 0 ? p.lo(i) : p.hi(i);
    EXPECT_NEAR(x(i), b, kFeasTol * (1.0 + std::fabs(b))) << what << " x" << i;
  }
  for (int i = 0; i < n; ++i) EXPECT_EQ(r.side[i], side[i]) << what << " x" << i;
  // stationarity: G x + g0 = N u
  const VecX grad = p.G * x + p.g0;
  EXPECT_LT((grad - Nu).norm(), kStatTol * (1.0 + p.G.norm() * x.norm() + p.g0.norm() + u_max))
      << what;
}

TEST(QpDual, RandomProblemsMeetKkt) {
  std::mt19937 rng(31337);
  int active_bounds = 0, dropped = 0, at_max_size = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int n = 1 + trial % PCC_MAX_Q;
    const int m = std::min(trial % (n + 1), std::min(n - 1, static_cast<int>(PCC_MAX_X)));
    const Problem p = Random(rng, n, m, true);
    const Result r = Solve(p);
    const std::string what = "trial " + std::to_string(trial);
    ASSERT_EQ(r.err, PCC_OK) << what;
    ASSERT_EQ(r.st, PCC_QP_OPTIMAL) << what;  // feasible by construction
    ExpectKkt(p, r, what);
    active_bounds += r.ws->n_active - m;
    dropped += r.ws->n_dropped;
    at_max_size += n == PCC_MAX_Q;
  }
  EXPECT_GT(active_bounds, 1000);  // the bounds were really exercised
  EXPECT_GT(dropped, 20);          // and so were the partial steps
  EXPECT_GT(at_max_size, 30);
}

TEST(QpDual, FullSizeWithEveryEquality) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 50; ++trial) {
    const Problem p = Random(rng, PCC_MAX_Q, PCC_MAX_X, true);
    const Result r = Solve(p);
    const std::string what = "trial " + std::to_string(trial);
    ASSERT_EQ(r.err, PCC_OK) << what;
    ASSERT_EQ(r.st, PCC_QP_OPTIMAL) << what;
    ExpectKkt(p, r, what);
  }
}

// Reference by enumeration: each x_i free, at lo_i or at hi_i; the equality-constrained QP of
// each choice solved through its KKT system. The answer is the choice whose x meets every bound
// and whose multipliers have the right sign; the cheapest choice that meets the bounds must give
// the same x (a check of the reference itself). Returns false if no choice meets the bounds.
bool Enumerate(const Problem& p, VecX* x_kkt) {
  const int n = static_cast<int>(p.G.rows()), m = static_cast<int>(p.CE.rows());
  int total = 1;
  for (int i = 0; i < n; ++i) total *= 3;
  bool found_kkt = false, found_feasible = false;
  double best = kInf;
  VecX x_best;
  for (int code = 0; code < total; ++code) {
    std::vector<int> side(n);
    int c = code, ns = 0;
    bool ok = true;
    for (int i = 0; i < n; ++i) {
      side[i] = c % 3 - 1;
      c /= 3;
      if (side[i] < 0 && !std::isfinite(p.lo(i))) ok = false;
      if (side[i] > 0 && !std::isfinite(p.hi(i))) ok = false;
      ns += side[i] != 0;
    }
    if (!ok || m + ns > n) continue;
    MatX A = MatX::Zero(m + ns, n);
    VecX b(m + ns);
    A.topRows(m) = p.CE;
    b.head(m) = -p.ce0;
    for (int i = 0, row = m; i < n; ++i) {
      if (side[i] == 0) continue;
      A(row, i) = 1.0;
      b(row++) = side[i] < 0 ? p.lo(i) : p.hi(i);
    }
    MatX K = MatX::Zero(n + m + ns, n + m + ns);
    K.topLeftCorner(n, n) = p.G;
    K.topRightCorner(n, m + ns) = A.transpose();
    K.bottomLeftCorner(m + ns, n) = A;
    VecX rhs(n + m + ns);
    rhs.head(n) = -p.g0;
    rhs.tail(m + ns) = b;
    Eigen::FullPivLU<MatX> lu(K);
    if (lu.rank() < K.rows()) continue;
    const VecX sol = lu.solve(rhs);
    const VecX x = sol.head(n);
    bool feasible = true;
    for (int i = 0; i < n; ++i) feasible = feasible && x(i) >= p.lo(i) - 1e-9 && x(i) <= p.hi(i) + 1e-9;
    if (!feasible) continue;
    found_feasible = true;
    if (Cost(p, x) < best) {
      best = Cost(p, x);
      x_best = x;
    }
    // G x + g0 + A^T lambda = 0: the multiplier of x_i >= lo_i is -lambda, of x_i <= hi_i +lambda
    bool dual = true;
    for (int i = 0, row = m; i < n; ++i) {
      if (side[i] == 0) continue;
      const double lambda = sol(n + row++);
      dual = dual && (side[i] < 0 ? -lambda : lambda) >= -1e-9;
    }
    if (dual) {
      found_kkt = true;
      *x_kkt = x;
    }
  }
  if (found_feasible) {
    EXPECT_TRUE(found_kkt);
    if (found_kkt) {
      EXPECT_LT((*x_kkt - x_best).norm(), 1e-8 * (1.0 + x_best.norm()));
    }
  }
  return found_feasible;
}

TEST(QpDual, MatchesActiveSetEnumeration) {
  std::mt19937 rng(4242);
  int optimal = 0, infeasible = 0, dropped = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const int n = 1 + trial % 6, m = (trial / 6) % n;
    const Problem p = Random(rng, n, m, trial % 3 == 0);
    VecX ref(n);
    const bool feasible = Enumerate(p, &ref);
    const Result r = Solve(p);
    const std::string what = "trial " + std::to_string(trial);
    ASSERT_EQ(r.err, PCC_OK) << what;
    if (!feasible) {
      EXPECT_EQ(r.st, PCC_QP_INFEASIBLE) << what;
      ++infeasible;
      continue;
    }
    ASSERT_EQ(r.st, PCC_QP_OPTIMAL) << what;
    EXPECT_LT((r.x - ref).norm(), 1e-8 * (1.0 + ref.norm())) << what;
    ExpectKkt(p, r, what);
    dropped += r.ws->n_dropped;
    ++optimal;
  }
  EXPECT_GT(optimal, 250);
  EXPECT_GT(infeasible, 40);
  EXPECT_GT(dropped, 10);
}

Problem Small(const MatX& G, const VecX& g0, const MatX& CE, const VecX& ce0, const VecX& lo,
              const VecX& hi) {
  return Problem{G, CE, g0, ce0, lo, hi};
}

TEST(QpDual, UnconstrainedMinimumWhenItIsFeasible) {
  const MatX G = (MatX(3, 3) << 4, 1, 0, 1, 3, 1, 0, 1, 2).finished();
  const VecX g0 = (VecX(3) << 1, -2, 0.5).finished();
  const Problem p = Small(G, g0, MatX(0, 3), VecX(0), VecX::Constant(3, -10), VecX::Constant(3, kInf));
  const Result r = Solve(p);
  ASSERT_EQ(r.err, PCC_OK);
  ASSERT_EQ(r.st, PCC_QP_OPTIMAL);
  EXPECT_LT((r.x + G.ldlt().solve(g0)).norm(), 1e-14);
  EXPECT_EQ(r.ws->n_active, 0);
  EXPECT_EQ(r.ws->n_added, 0);
  ExpectKkt(p, r, "unconstrained");
}

TEST(QpDual, DependentEqualities) {
  const MatX G = MatX::Identity(3, 3);
  const VecX g0 = VecX::Zero(3), lo = VecX::Constant(3, -5), hi = VecX::Constant(3, 5);
  const MatX rows = (MatX(2, 3) << 1, 2, 0, 0, 1, -1).finished();
  struct Case {
    const char* name;
    MatX CE;
    VecX ce0;
  } cases[] = {
      {"repeated row, consistent", (MatX(2, 3) << rows.row(0), rows.row(0)).finished(),
       (VecX(2) << 1, 1).finished()},
      {"repeated row, inconsistent", (MatX(2, 3) << rows.row(0), rows.row(0)).finished(),
       (VecX(2) << 1, 2).finished()},
      {"sum of the rows before", (MatX(3, 3) << rows, rows.row(0) + 2 * rows.row(1)).finished(),
       (VecX(3) << 1, 0, 1).finished()},
      {"zero row", MatX::Zero(1, 3), VecX::Zero(1)},
      {"more rows than variables", MatX::Identity(4, 3), VecX::Zero(4)},
  };
  for (const Case& c : cases) {
    const Result r = Solve(Small(G, g0, c.CE, c.ce0, lo, hi));
    EXPECT_EQ(r.err, PCC_OK) << c.name;
    EXPECT_EQ(r.st, PCC_QP_DEPENDENT) << c.name;
  }
  // the same rows, independent, are fine
  const Problem p = Small(G, g0, rows, (VecX(2) << 1, 0).finished(), lo, hi);
  const Result r = Solve(p);
  ASSERT_EQ(r.st, PCC_QP_OPTIMAL);
  ExpectKkt(p, r, "independent rows");
}

// Dependent rows under a full random G: J^T n+ then has a rounding-level part beyond the active
// normals instead of an exact zero.
TEST(QpDual, DependentEqualitiesUnderRandomMetric) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 3 + trial % 6, m = 2 + trial % 2;
    Problem p = Random(rng, n, m, true);
    const VecX a = VecX::NullaryExpr(m, [&] { return u(rng); });
    MatX CE(m + 1, n);
    CE << p.CE, a.transpose() * p.CE;
    VecX ce0(m + 1);
    ce0 << p.ce0, a.dot(p.ce0) + (trial % 2 ? 0.5 : 0.0);  // consistent or not
    p.CE = CE;
    p.ce0 = ce0;
    const Result r = Solve(p);
    EXPECT_EQ(r.err, PCC_OK) << "trial " << trial;
    EXPECT_EQ(r.st, PCC_QP_DEPENDENT) << "trial " << trial;
  }
}

// x_a + x_b + x_c = c with the three in [-1, 1] among free variables and a full random G: for
// |c| > 3 the last bound to enter is a combination of the equality and the other two while fewer
// than n constraints are active; for |c| < 3 the same combinations make dual-only steps.
TEST(QpDual, BoundsAgainstAnEqualityUnderRandomMetric) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int infeasible = 0, optimal = 0, dropped = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 4 + trial % 5;
    Problem p = Random(rng, n, 1, true);
    p.g0 *= 3.0;
    p.CE = MatX::Zero(1, n);
    p.lo = VecX::Constant(n, -kInf);
    p.hi = VecX::Constant(n, kInf);
    for (int k = 0; k < 3; ++k) {
      const int i = (trial + k) % n;
      p.CE(0, i) = 1.0;
      p.lo(i) = -1.0;
      p.hi(i) = 1.0;
    }
    const double c = trial % 2 ? 3.1 + std::fabs(u(rng)) : 2.9 * u(rng);
    p.ce0 = VecX::Constant(1, trial % 4 < 2 ? -c : c);
    const Result r = Solve(p);
    const std::string what = "trial " + std::to_string(trial);
    ASSERT_EQ(r.err, PCC_OK) << what;
    if (trial % 2) {
      EXPECT_EQ(r.st, PCC_QP_INFEASIBLE) << what;
      ++infeasible;
    } else {
      ASSERT_EQ(r.st, PCC_QP_OPTIMAL) << what;
      ExpectKkt(p, r, what);
      dropped += r.ws->n_dropped;
      ++optimal;
    }
  }
  EXPECT_EQ(infeasible, 100);
  EXPECT_EQ(optimal, 100);
  EXPECT_GT(dropped, 5);
}

TEST(QpDual, InfeasibleProblems) {
  const MatX G = (MatX(2, 2) << 2, 0.5, 0.5, 1).finished();
  const VecX g0 = (VecX(2) << -1, 1).finished(), box = VecX::Constant(2, 1);
  const MatX sum = (MatX(1, 2) << 1, 1).finished();
  struct Case {
    const char* name;
    MatX CE;
    VecX ce0, lo, hi;
  } cases[] = {
      // x1 + x2 = 3 with |x_i| <= 1: found by a step with no direction, 2(c)(i)
      {"equality outside the box", sum, (VecX(1) << -3).finished(), -box, box},
      // x1 = 2 with x1 <= 1: the bound's normal is the equality's
      {"equality fixes x beyond a bound", (MatX(1, 2) << 1, 0).finished(),
       (VecX(1) << -2).finished(), -box, box},
      // x1 + x2 = 0, x1 >= 1 and x2 >= -0.5: three constraints, each pair consistent
      {"bounds against an equality", sum, VecX::Zero(1), (VecX(2) << 1, -0.5).finished(),
       VecX::Constant(2, kInf)},
      {"lo > hi", MatX(0, 2), VecX(0), (VecX(2) << 0, 1).finished(), (VecX(2) << 1, 0.5).finished()},
      {"lo = +inf", MatX(0, 2), VecX(0), (VecX(2) << 0, kInf).finished(), VecX::Constant(2, kInf)},
      {"hi = -inf", MatX(0, 2), VecX(0), -box, (VecX(2) << -kInf, 1).finished()},
  };
  for (const Case& c : cases) {
    const Result r = Solve(Small(G, g0, c.CE, c.ce0, c.lo, c.hi));
    EXPECT_EQ(r.err, PCC_OK) << c.name;
    EXPECT_EQ(r.st, PCC_QP_INFEASIBLE) << c.name;
  }
}

TEST(QpDual, DegenerateButSolvable) {
  const MatX G = MatX::Identity(3, 3);
  // x fixed by lo = hi; and a bound that holds with equality at the unconstrained minimum
  // (x3 = 0 there, hi3 = 0), so its multiplier is zero whether or not it is active
  const VecX g0 = (VecX(3) << -2, 1, 0).finished();
  const VecX lo = (VecX(3) << 0.5, -kInf, -1).finished(), hi = (VecX(3) << 0.5, 0.25, 0).finished();
  const Problem p = Small(G, g0, MatX(0, 3), VecX(0), lo, hi);
  const Result r = Solve(p);
  ASSERT_EQ(r.err, PCC_OK);
  ASSERT_EQ(r.st, PCC_QP_OPTIMAL);
  EXPECT_EQ(r.x(0), 0.5);
  EXPECT_NEAR(r.x(1), -1.0, 1e-15);
  EXPECT_NEAR(r.x(2), 0.0, 1e-15);
  ExpectKkt(p, r, "fixed variable");
  // the same with an equality through the fixed value: x1 + x2 = 0.5 + x2
  const Problem q = Small(G, g0, (MatX(1, 3) << 1, 0, 0).finished(), (VecX(1) << -0.5).finished(),
                          lo, hi);
  const Result rq = Solve(q);
  ASSERT_EQ(rq.st, PCC_QP_OPTIMAL);
  EXPECT_NEAR(rq.x(0), 0.5, 1e-15);
  ExpectKkt(q, rq, "fixed variable and equality");
  // a bound missed by 1e-9 at the unconstrained minimum still enters
  const Problem t = Small(MatX::Identity(1, 1), VecX::Constant(1, -(1.0 + 1e-9)), MatX(0, 1),
                          VecX(0), VecX::Constant(1, -kInf), VecX::Ones(1));
  const Result rt = Solve(t);
  ASSERT_EQ(rt.st, PCC_QP_OPTIMAL);
  EXPECT_EQ(rt.x(0), 1.0);
  EXPECT_EQ(rt.side[0], 1);
  EXPECT_NEAR(rt.ws->u[0], 1e-9, 1e-15);
}

// x1 + x2 + x3 = 0 from x = (2, 2, 2): the equality gives 0; x2 <= -2 and x3 >= 2 enter, then
// x1 >= 1 is violated with a normal in the span of the active ones (e1 = n_eq + n_x2 - n_x3), so
// only the dual step is taken, x2 <= -2 leaves (its multiplier would turn negative), and x1 >= 1
// enters in its place.
TEST(QpDual, DualOnlyStepDropsABound) {
  const Problem p = Small(MatX::Identity(3, 3), VecX::Constant(3, -2), MatX::Ones(1, 3),
                          VecX::Zero(1), (VecX(3) << 1, -kInf, 2).finished(),
                          (VecX(3) << kInf, -2, kInf).finished());
  const Result r = Solve(p);
  ASSERT_EQ(r.err, PCC_OK);
  ASSERT_EQ(r.st, PCC_QP_OPTIMAL);
  EXPECT_LT((r.x - (VecX(3) << 1, -3, 2).finished()).norm(), 1e-14);
  EXPECT_EQ(r.side, (std::vector<signed char>{-1, 0, -1}));
  EXPECT_EQ(r.ws->n_dropped, 1);
  ExpectKkt(p, r, "dual-only step");
}

TEST(QpDual, ScalingTheObjectiveKeepsTheSolution) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    const Problem p = Random(rng, 2 + trial % 7, trial % 2, true);
    Problem s = p;
    s.G *= 1e4;
    s.g0 *= 1e4;
    const Result a = Solve(p), b = Solve(s);
    ASSERT_EQ(a.st, PCC_QP_OPTIMAL);
    ASSERT_EQ(b.st, PCC_QP_OPTIMAL);
    EXPECT_LT((a.x - b.x).norm(), 1e-10 * (1.0 + a.x.norm())) << "trial " << trial;
    EXPECT_EQ(a.side, b.side) << "trial " << trial;
  }
}

TEST(QpDual, RefusesBadArguments) {
  const MatX G = MatX::Identity(2, 2);
  const VecX g0 = VecX::Zero(2), lo = VecX::Constant(2, -1), hi = VecX::Constant(2, 1);
  pcc_mat_t Gm = pcc_test::FromEigen(G);
  pcc_mat_t CE = pcc_test::FromEigen((MatX(1, 2) << 1, 1).finished());
  const double ce0[1] = {0.0};
  double x[2];
  signed char side[2];
  pcc_qp_status_t st = PCC_QP_OPTIMAL;
  auto ws = std::make_unique<pcc_qp_ws_t>();
  auto solve = [&](const pcc_mat_t* g, const double* gv, const pcc_mat_t* ce, const double* c0,
                   const double* l, const double* h) {
    return pcc_qp_solve(g, gv, ce, c0, l, h, x, side, &st, ws.get());
  };
  EXPECT_EQ(solve(&Gm, g0.data(), &CE, ce0, lo.data(), hi.data()), PCC_OK);
  EXPECT_EQ(st, PCC_QP_OPTIMAL);
  EXPECT_EQ(solve(nullptr, g0.data(), &CE, ce0, lo.data(), hi.data()), PCC_ERR_ARG);
  EXPECT_EQ(st, PCC_QP_INFEASIBLE);  // no solution delivered
  EXPECT_EQ(solve(&Gm, nullptr, &CE, ce0, lo.data(), hi.data()), PCC_ERR_ARG);
  EXPECT_EQ(solve(&Gm, g0.data(), &CE, nullptr, lo.data(), hi.data()), PCC_ERR_ARG);
  EXPECT_EQ(solve(&Gm, g0.data(), &CE, ce0, nullptr, hi.data()), PCC_ERR_ARG);
  EXPECT_EQ(pcc_qp_solve(&Gm, g0.data(), &CE, ce0, lo.data(), hi.data(), x, side, &st, nullptr),
            PCC_ERR_ARG);
  EXPECT_EQ(pcc_qp_solve(&Gm, g0.data(), &CE, ce0, lo.data(), hi.data(), x, side, nullptr,
                         ws.get()),
            PCC_ERR_ARG);
  pcc_mat_t bad = Gm;
  bad.cols = 3;
  EXPECT_EQ(solve(&bad, g0.data(), nullptr, nullptr, lo.data(), hi.data()), PCC_ERR_ARG);
  bad = Gm;
  bad.rows = bad.cols = 0;
  EXPECT_EQ(solve(&bad, g0.data(), nullptr, nullptr, lo.data(), hi.data()), PCC_ERR_ARG);
  bad.rows = bad.cols = PCC_MAX_QP_N + 1;
  EXPECT_EQ(solve(&bad, g0.data(), nullptr, nullptr, lo.data(), hi.data()), PCC_ERR_ARG);
  pcc_mat_t ce_bad = CE;
  ce_bad.cols = 3;
  EXPECT_EQ(solve(&Gm, g0.data(), &ce_bad, ce0, lo.data(), hi.data()), PCC_ERR_ARG);
  ce_bad = CE;
  ce_bad.rows = PCC_MAX_X + 1;
  EXPECT_EQ(solve(&Gm, g0.data(), &ce_bad, ce0, lo.data(), hi.data()), PCC_ERR_ARG);
  // NaN anywhere, or an infinite entry outside the bounds
  const VecX nan_v = (VecX(2) << 0, NAN).finished(), inf_v = (VecX(2) << kInf, 0).finished();
  EXPECT_EQ(solve(&Gm, nan_v.data(), &CE, ce0, lo.data(), hi.data()), PCC_ERR_NONFINITE);
  EXPECT_EQ(st, PCC_QP_INFEASIBLE);
  EXPECT_EQ(solve(&Gm, inf_v.data(), &CE, ce0, lo.data(), hi.data()), PCC_ERR_NONFINITE);
  EXPECT_EQ(solve(&Gm, g0.data(), &CE, ce0, nan_v.data(), hi.data()), PCC_ERR_NONFINITE);
  EXPECT_EQ(solve(&Gm, g0.data(), &CE, ce0, lo.data(), nan_v.data()), PCC_ERR_NONFINITE);
  const double ce0_nan[1] = {NAN};
  EXPECT_EQ(solve(&Gm, g0.data(), &CE, ce0_nan, lo.data(), hi.data()), PCC_ERR_NONFINITE);
  pcc_mat_t ce_inf = CE;
  ce_inf.a[0][1] = kInf;
  EXPECT_EQ(solve(&Gm, g0.data(), &ce_inf, ce0, lo.data(), hi.data()), PCC_ERR_NONFINITE);
  pcc_mat_t g_nan = Gm;
  g_nan.a[0][1] = NAN;
  EXPECT_EQ(solve(&g_nan, g0.data(), &CE, ce0, lo.data(), hi.data()), PCC_ERR_NONFINITE);
  // not positive definite
  pcc_mat_t g_ind = Gm;
  g_ind.a[1][1] = -1.0;
  EXPECT_EQ(solve(&g_ind, g0.data(), &CE, ce0, lo.data(), hi.data()), PCC_ERR_NOT_PD);
  g_ind.a[1][1] = 0.0;
  EXPECT_EQ(solve(&g_ind, g0.data(), &CE, ce0, lo.data(), hi.data()), PCC_ERR_NOT_PD);
  EXPECT_EQ(st, PCC_QP_INFEASIBLE);
}

}  // namespace
