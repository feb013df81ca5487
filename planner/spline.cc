#include "spline.h"

#include <cstdlib>

namespace pcc {

CubicSpline::CubicSpline(std::vector<double> t, const Eigen::MatrixXd& values, End end)
    : t_(std::move(t)), y_(values), end_(end) {
  const int k = static_cast<int>(t_.size());
  if (k < 2 || values.rows() != k || (end == End::kPeriodic && k < 3)) std::abort();
  for (int i = 1; i < k; ++i)
    if (!(t_[i] > t_[i - 1])) std::abort();
  trend_ = Eigen::VectorXd::Zero(values.cols());
  S_ = Eigen::MatrixXd::Zero(k, k);
  if (end == End::kNatural) {
    if (k > 2) {
      // rows 1..k-2: h0 M_{i-1} + 2(h0 + h1) M_i + h1 M_{i+1} = 6 ((y_{i+1} - y_i)/h1 - (y_i - y_{i-1})/h0)
      const int n = k - 2;
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, k);
      for (int i = 1; i <= n; ++i) {
        const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
        A(i - 1, i - 1) = 2.0 * (h0 + h1);
        if (i > 1) A(i - 1, i - 2) = h0;
        if (i < n) A(i - 1, i) = h1;
        B(i - 1, i - 1) = 6.0 / h0;
        B(i - 1, i) = -6.0 / h0 - 6.0 / h1;
        B(i - 1, i + 1) = 6.0 / h1;
      }
      S_.middleRows(1, n) = A.partialPivLu().solve(B);
    }
  } else {
    const double T = t_.back() - t_.front();
    trend_ = (values.row(k - 1) - values.row(0)).transpose() / T;
    for (int i = 0; i < k; ++i) y_.row(i) -= (t_[i] - t_.front()) * trend_.transpose();
    // unknowns M_0..M_{k-2}, M_{k-1} = M_0; knot values y_{k-1} = y_0 after the trend
    const int n = k - 1;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, k);
    for (int i = 0; i < n; ++i) {
      const int im = (i + n - 1) % n, ip = (i + 1) % n;
      const double h0 = (i == 0) ? t_[k - 1] - t_[k - 2] : t_[i] - t_[i - 1];
      const double h1 = t_[i + 1] - t_[i];
      A(i, i) += 2.0 * (h0 + h1);
      A(i, im) += h0;
      A(i, ip) += h1;
      // 6 ((y_{i+1} - y_i)/h1 - (y_i - y_{i-1})/h0) with y indices taken modulo n
      B(i, ip) += 6.0 / h1;
      B(i, i) += -6.0 / h1 - 6.0 / h0;
      B(i, im) += 6.0 / h0;
    }
    const Eigen::MatrixXd Sn = A.partialPivLu().solve(B);
    // B acts on y_0..y_{n-1} (column k-1 stays zero: the last knot repeats the first)
    S_.topRows(n) = Sn;
    S_.row(k - 1) = Sn.row(0);
  }
}

CubicSpline CubicSpline::WithValues(const Eigen::MatrixXd& values) const {
  const int k = knots();
  if (values.rows() != k) std::abort();
  CubicSpline c = *this;
  c.y_ = values;
  c.trend_ = Eigen::VectorXd::Zero(values.cols());
  if (end_ == End::kPeriodic) {
    c.trend_ = (values.row(k - 1) - values.row(0)).transpose() / (t_.back() - t_.front());
    for (int i = 0; i < k; ++i) c.y_.row(i) -= (t_[i] - t_.front()) * c.trend_.transpose();
  }
  return c;
}

int CubicSpline::Interval(double t) const {
  const int last = static_cast<int>(t_.size()) - 2;
  int lo = 0, hi = last;
  if (t <= t_[1]) return 0;
  if (t >= t_[last]) return last;
  while (lo < hi) {  // largest i with t_i <= t
    const int mid = (lo + hi + 1) / 2;
    if (t_[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

void CubicSpline::Weights(double t, Eigen::VectorXd* wv, Eigen::VectorXd* wd) const {
  const int k = knots();
  const int i = Interval(t);
  const double h = t_[i + 1] - t_[i];
  const double a = (t_[i + 1] - t) / h, b = (t - t_[i]) / h;
  const double c = (a * a * a - a) * h * h / 6.0, d = (b * b * b - b) * h * h / 6.0;
  const double ca = (1.0 - 3.0 * a * a) * h / 6.0, cb = (3.0 * b * b - 1.0) * h / 6.0;
  // knot i+1 of a periodic spline's last interval is knot k-1, which repeats knot 0
  const int i1 = (end_ == End::kPeriodic && i + 1 == k - 1) ? 0 : i + 1;
  if (wv) {
    *wv = c * S_.row(i).transpose() + d * S_.row(i + 1).transpose();
    (*wv)(i) += a;
    (*wv)(i1) += b;
  }
  if (wd) {
    *wd = ca * S_.row(i).transpose() + cb * S_.row(i + 1).transpose();
    (*wd)(i) -= 1.0 / h;
    (*wd)(i1) += 1.0 / h;
  }
}

Eigen::VectorXd CubicSpline::Value(double t) const {
  Eigen::VectorXd w;
  Weights(t, &w, nullptr);
  Eigen::VectorXd v = y_.transpose() * w;
  if (end_ == End::kPeriodic) v += (t - t_.front()) * trend_;
  return v;
}

Eigen::VectorXd CubicSpline::Derivative(double t) const {
  Eigen::VectorXd w;
  Weights(t, nullptr, &w);
  Eigen::VectorXd v = y_.transpose() * w;
  if (end_ == End::kPeriodic) v += trend_;
  return v;
}

}  // namespace pcc
