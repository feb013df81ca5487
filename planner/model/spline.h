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
  // weights false: Value and Derivative only, the second derivatives by O(k) elimination and no
  // k x k weight matrix (a spline through thousands of samples); WithValues, Weights,
  // SampleWith and SampleAdjoint then abort.
  CubicSpline(std::vector<double> t, const Eigen::MatrixXd& values, End end = End::kNatural, bool weights = true);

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
  // The local form of the spline at fixed times t_g: Value(t_g) = a y_i + b y_i1 + c M_i + d M_i+1
  // with M = S y the knot second derivatives, Derivative(t_g) = (y_i1 - y_i) / h + ca M_i + cb M_i+1.
  // One table serves every set of knot values on these knots (path deformation samples the same
  // Gauss points at every NLP evaluation).
  struct Table {
    std::vector<double> t;
    std::vector<int> i, i1;
    std::vector<double> a, b, c, d, h, ca, cb;
  };
  Table MakeTable(const std::vector<double>& t) const;
  // Values and derivatives at the table's times for knot values `values` (as WithValues(values)):
  // row g of *v is Value(t_g), of *d Derivative(t_g). O(k^2 dim + G dim).
  void SampleWith(const Eigen::MatrixXd& values, const Table& table, Eigen::MatrixXd* v, Eigen::MatrixXd* d) const;
  // The adjoint: for G = sum_g gv_g . Value(t_g) + gd_g . Derivative(t_g), dG/dvalues (one row per
  // knot). Periodic splines: with the offset between last and first knot values held (the
  // last row of the result is zero).
  void SampleAdjoint(const Table& table, const Eigen::MatrixXd& gv, const Eigen::MatrixXd& gd, Eigen::MatrixXd* g) const;

 private:
  int Interval(double t) const;
  std::vector<double> t_;
  Eigen::MatrixXd y_;       // knot values (periodic: with the linear trend removed)
  Eigen::VectorXd trend_;   // periodic: offset / (t_max - t_min) per coordinate
  Eigen::MatrixXd S_;       // second derivatives at the knots = S_ * y_ (empty without weights)
  Eigen::MatrixXd M_;       // S_ * y_, so Value and Derivative cost O(1) in the number of knots
  End end_ = End::kNatural;
};

}  // namespace pcc
