#include "model/spline.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pcc {
namespace {

TEST(CubicSpline, NaturalInterpolatesAndHasZeroEndCurvature) {
  std::vector<double> t = {0.0, 0.1, 0.35, 0.6, 1.0};
  Eigen::MatrixXd y(5, 2);
  y << 0, 1, 1, 0.5, 0.2, -1, 2, 3, 1, 1;
  const CubicSpline s(t, y);
  for (int i = 0; i < 5; ++i) EXPECT_LT((s.Value(t[i]) - y.row(i).transpose()).norm(), 1e-14);
  // central differences of a cubic err by h^2 y'''/6 exactly (plus rounding ~1e-16 / h)
  const double h = 1e-6;
  for (double tt : {0.0 + h, 0.2, 0.5, 0.99}) {
    const Eigen::VectorXd fd = (s.Value(tt + h) - s.Value(tt - h)) / (2 * h);
    EXPECT_LT((s.Derivative(tt) - fd).norm(), 1e-8);
  }
  // second derivative at the ends is zero
  const Eigen::VectorXd d2 = (s.Derivative(1e-8) - s.Derivative(0.0)) / 1e-8;
  EXPECT_LT(d2.norm(), 1e-4);
}

TEST(CubicSpline, PeriodicMatchesSlopesAcrossTheSeamWithAnOffset) {
  const int k = 9;
  std::vector<double> t(k);
  Eigen::MatrixXd y(k, 2);
  for (int i = 0; i < k; ++i) {
    t[i] = static_cast<double>(i) / (k - 1);
    y(i, 0) = std::sin(2 * M_PI * t[i]);
    y(i, 1) = std::cos(2 * M_PI * t[i]) + 2 * M_PI * t[i];  // one winding
  }
  const CubicSpline s(t, y, CubicSpline::End::kPeriodic);
  EXPECT_LT((s.Derivative(0.0) - s.Derivative(1.0)).norm(), 1e-12);
  EXPECT_NEAR(s.Value(1.0)(1) - s.Value(0.0)(1), 2 * M_PI, 1e-12);
  for (int i = 0; i < k; ++i) EXPECT_LT((s.Value(t[i]) - y.row(i).transpose()).norm(), 1e-13);
  // a periodic spline of sin is close to sin
  EXPECT_NEAR(s.Derivative(0.0)(0), 2 * M_PI, 0.05);
}

TEST(CubicSpline, WithValuesEqualsAFreshSpline) {
  for (auto end : {CubicSpline::End::kNatural, CubicSpline::End::kPeriodic}) {
    std::vector<double> t = {0.0, 0.15, 0.4, 0.8, 1.0};
    Eigen::MatrixXd a = Eigen::MatrixXd::Random(5, 2), b = Eigen::MatrixXd::Random(5, 2);
    b.row(4) = b.row(0) + Eigen::RowVector2d(2 * M_PI, 0.0);
    const CubicSpline shape(t, a, end), fresh(t, b, end);
    const CubicSpline reused = shape.WithValues(b);
    for (double tt : {0.0, 0.1, 0.5, 0.9, 1.0}) {
      EXPECT_LT((reused.Value(tt) - fresh.Value(tt)).norm(), 1e-13);
      EXPECT_LT((reused.Derivative(tt) - fresh.Derivative(tt)).norm(), 1e-12);
    }
  }
}

// Without weights the second derivatives come from O(k) elimination instead of the weight
// matrix: the same spline, natural and periodic (with an offset), on uneven knots.
TEST(CubicSpline, ValueOnlySplineEqualsTheWeightedOne) {
  for (auto end : {CubicSpline::End::kNatural, CubicSpline::End::kPeriodic}) {
    const int k = 23;
    std::vector<double> t(k);
    Eigen::MatrixXd y(k, 3);
    for (int i = 0; i < k; ++i) {
      t[i] = static_cast<double>(i) / (k - 1) + (i > 0 && i < k - 1 ? 0.01 * std::sin(7.0 * i) : 0.0);
      y.row(i) << std::sin(2 * M_PI * t[i]), std::cos(4 * M_PI * t[i]) + 2 * M_PI * t[i], std::exp(std::sin(6.0 * t[i]));
    }
    if (end == CubicSpline::End::kPeriodic) y.row(k - 1) = y.row(0) + Eigen::RowVector3d(0.0, 2 * M_PI, 0.0);
    const CubicSpline weighted(t, y, end), value_only(t, y, end, false);
    for (double tt = 0.0; tt <= 1.0; tt += 1.0 / 97) {
      EXPECT_LT((value_only.Value(tt) - weighted.Value(tt)).norm(), 1e-13);
      EXPECT_LT((value_only.Derivative(tt) - weighted.Derivative(tt)).norm(), 1e-11);
    }
  }
}

TEST(CubicSpline, WeightsReproduceValuesAndDerivatives) {
  for (auto end : {CubicSpline::End::kNatural, CubicSpline::End::kPeriodic}) {
    std::vector<double> t = {0.0, 0.2, 0.3, 0.7, 1.0};
    Eigen::MatrixXd y = Eigen::MatrixXd::Random(5, 3);
    y.row(4) = y.row(0);
    const CubicSpline s(t, y, end);
    for (double tt : {0.05, 0.25, 0.5, 0.95}) {
      Eigen::VectorXd wv, wd;
      s.Weights(tt, &wv, &wd);
      EXPECT_LT((y.transpose() * wv - s.Value(tt)).norm(), 1e-13);
      EXPECT_LT((y.transpose() * wd - s.Derivative(tt)).norm(), 1e-12);
    }
  }
}

// One table sampled with other knot values is the spline of those values at the table's times
// (periodic: with a winding offset, i.e. a trend); its adjoint is the transpose of the knot
// weights (Weights), with the periodic offset held.
TEST(CubicSpline, TableSamplesAndItsAdjoint) {
  for (auto end : {CubicSpline::End::kNatural, CubicSpline::End::kPeriodic}) {
    const std::vector<double> t = {0.0, 0.2, 0.3, 0.7, 1.0}, tg = {0.0, 0.05, 0.25, 0.5, 0.95, 1.0};
    const CubicSpline shape(t, Eigen::MatrixXd::Zero(5, 2), end);
    Eigen::MatrixXd y = Eigen::MatrixXd::Random(5, 2);
    y.row(4) = y.row(0) + Eigen::RowVector2d(2 * M_PI, -2 * M_PI);
    const CubicSpline::Table table = shape.MakeTable(tg);
    Eigen::MatrixXd v, d;
    shape.SampleWith(y, table, &v, &d);
    const CubicSpline fresh(t, y, end);
    const Eigen::MatrixXd gv = Eigen::MatrixXd::Random(6, 2), gd = Eigen::MatrixXd::Random(6, 2);
    Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(5, 2);
    for (size_t g = 0; g < tg.size(); ++g) {
      EXPECT_LT((v.row(g).transpose() - fresh.Value(tg[g])).norm(), 1e-13);
      EXPECT_LT((d.row(g).transpose() - fresh.Derivative(tg[g])).norm(), 1e-12);
      Eigen::VectorXd wv, wd;
      shape.Weights(tg[g], &wv, &wd);
      expected += wv * gv.row(g) + wd * gd.row(g);
    }
    Eigen::MatrixXd adj;
    shape.SampleAdjoint(table, gv, gd, &adj);
    EXPECT_LT((adj - expected).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace pcc
