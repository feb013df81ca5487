// Vector-valued cubic spline through knots (t_j, y_j). A spline is linear in its values, so it
// also gives the weight of each knot value at any t (used for analytic NLP gradients).
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace pcc {

class CubicSpline {
 public:
  enum class End {
    kNatural,   // zero second derivative at both ends
    kPeriodic,  // y(t_last) = y(t_0) + offset, equal first and second derivatives at the ends
  };

  CubicSpline() = default;
  // Knots strictly increasing, at least 2 (3 for periodic). `values` has one row per knot. For
  // kPeriodic the last row must equal the first plus a constant offset (e.g. 2 pi windings).
  CubicSpline(std::vector<double> t, const Eigen::MatrixXd& values, End end = End::kNatural);

  // The same knots and end conditions with other values: no refactorization (the second
  // derivatives depend on the knots only).
  CubicSpline WithValues(const Eigen::MatrixXd& values) const;

  int knots() const { return static_cast<int>(t_.size()); }
  int dim() const { return static_cast<int>(y_.cols()); }
  const std::vector<double>& t() const { return t_; }
  double t_min() const { return t_.front(); }
  double t_max() const { return t_.back(); }

  Eigen::VectorXd Value(double t) const;
  Eigen::VectorXd Derivative(double t) const;
  // Weights w with Value(t) = sum_j w_j y_j (+ trend for periodic) and Derivative likewise.
  void Weights(double t, Eigen::VectorXd* w_value, Eigen::VectorXd* w_derivative) const;

 private:
  int Interval(double t) const;
  std::vector<double> t_;
  Eigen::MatrixXd y_;       // knot values (periodic: with the linear trend removed)
  Eigen::VectorXd trend_;   // periodic: offset / (t_max - t_min) per coordinate
  Eigen::MatrixXd S_;       // second derivatives at the knots = S_ * y_
  End end_ = End::kNatural;
};

}  // namespace pcc
