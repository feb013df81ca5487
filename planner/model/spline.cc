#include "model/spline.h"

#include <cstdlib>

namespace pcc {
namespace {

// The second derivatives M of the cubic spline through (t_i, y_i) (rows): the tridiagonal system
//   h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (d_i - d_{i-1}),  d_i = (y_{i+1} - y_i) / h_i,
// with M = 0 at the ends (natural), or cyclic over the k - 1 distinct knots (periodic, the last
// equal to the first), solved by elimination in O(k) (Sherman-Morrison for the corner terms).
Eigen::MatrixXd Curvature(const std::vector<double>& t, const Eigen::MatrixXd& y, bool periodic) {
  const int k = static_cast<int>(t.size()), dim = static_cast<int>(y.cols());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(k, dim);
  if (k < 3) return M;
  auto h = [&](int i) { return t[i + 1] - t[i]; };
  auto d = [&](int i) -> Eigen::RowVectorXd { return (y.row(i + 1) - y.row(i)) / h(i); };
  // rows of the system over unknowns 0 .. n - 1: sub a, diagonal b, super c, right side r
  const int n = periodic ? k - 1 : k - 2, off = periodic ? 0 : 1;
  std::vector<double> a(n), bd(n), c(n);
  Eigen::MatrixXd r(n, dim);
  for (int j = 0; j < n; ++j) {
    const int i = j + off;  // knot of row j
    const int prev = i == 0 ? k - 2 : i - 1;  // periodic: knot 0's neighbour before is k - 2
    const double h0 = h(prev), h1 = h(i);
    a[j] = h0;
    bd[j] = 2.0 * (h0 + h1);
    c[j] = h1;
    r.row(j) = 6.0 * (d(i) - d(prev));
  }
  // Thomas algorithm on (a, b, c) without the corners; returns the solution for right side rhs
  auto solve = [&](const Eigen::MatrixXd& rhs, const std::vector<double>& b) {
    std::vector<double> cp(n);
    Eigen::MatrixXd x = rhs;
    cp[0] = c[0] / b[0];
    x.row(0) /= b[0];
    for (int j = 1; j < n; ++j) {
      const double den = b[j] - a[j] * cp[j - 1];
      cp[j] = c[j] / den;
      x.row(j) = (x.row(j) - a[j] * x.row(j - 1)) / den;
    }
    for (int j = n - 2; j >= 0; --j) x.row(j) -= cp[j] * x.row(j + 1);
    return x;
  };
  Eigen::MatrixXd x;
  if (!periodic) {
    x = solve(r, bd);
  } else {
    // corners A(0, n-1) = a_0, A(n-1, 0) = c_{n-1}: A = T + u v^T with u = (g, 0.., c_{n-1}),
    // v = (1, 0.., a_0 / g), T's diagonal reduced by g and a_0 c_{n-1} / g at its ends
    const double g = -bd[0];
    std::vector<double> b2 = bd;
    b2[0] -= g;
    b2[n - 1] -= a[0] * c[n - 1] / g;
    Eigen::MatrixXd u = Eigen::MatrixXd::Zero(n, 1);
    u(0, 0) = g;
    u(n - 1, 0) = c[n - 1];
    const Eigen::MatrixXd xr = solve(r, b2), z = solve(u, b2);
    const Eigen::RowVectorXd vx = xr.row(0) + a[0] / g * xr.row(n - 1);
    const double vz = z(0, 0) + a[0] / g * z(n - 1, 0);
    x = xr - z.col(0) * (vx / (1.0 + vz));
  }
  M.middleRows(off, n) = x;
  if (periodic) M.row(k - 1) = M.row(0);
  return M;
}

}  // namespace

CubicSpline::CubicSpline(std::vector<double> t, const Eigen::MatrixXd& values, End end, bool weights)
    : t_(std::move(t)), y_(values), end_(end) {
  const int k = static_cast<int>(t_.size());
  if (k < 2 || values.rows() != k || (end == End::kPeriodic && k < 3)) std::abort();
  for (int i = 1; i < k; ++i)
    if (!(t_[i] > t_[i - 1])) std::abort();
  trend_ = Eigen::VectorXd::Zero(values.cols());
  if (!weights) {
    if (end == End::kPeriodic) {
      trend_ = (values.row(k - 1) - values.row(0)).transpose() / (t_.back() - t_.front());
      for (int i = 0; i < k; ++i) y_.row(i) -= (t_[i] - t_.front()) * trend_.transpose();
    }
    M_ = Curvature(t_, y_, end == End::kPeriodic);
    return;
  }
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
  M_ = S_ * y_;
}

CubicSpline CubicSpline::WithValues(const Eigen::MatrixXd& values) const {
  const int k = knots();
  if (values.rows() != k || S_.size() == 0) std::abort();
  CubicSpline c = *this;
  c.y_ = values;
  c.trend_ = Eigen::VectorXd::Zero(values.cols());
  if (end_ == End::kPeriodic) {
    c.trend_ = (values.row(k - 1) - values.row(0)).transpose() / (t_.back() - t_.front());
    for (int i = 0; i < k; ++i) c.y_.row(i) -= (t_[i] - t_.front()) * c.trend_.transpose();
  }
  c.M_ = S_ * c.y_;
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
  if (S_.size() == 0) std::abort();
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

CubicSpline::Table CubicSpline::MakeTable(const std::vector<double>& t) const {
  Table tb;
  tb.t = t;
  for (double tt : t) {
    const int i = Interval(tt);
    const double h = t_[i + 1] - t_[i];
    const double a = (t_[i + 1] - tt) / h, b = (tt - t_[i]) / h;
    tb.i.push_back(i);
    tb.i1.push_back((end_ == End::kPeriodic && i + 1 == knots() - 1) ? 0 : i + 1);
    tb.a.push_back(a);
    tb.b.push_back(b);
    tb.c.push_back((a * a * a - a) * h * h / 6.0);
    tb.d.push_back((b * b * b - b) * h * h / 6.0);
    tb.h.push_back(h);
    tb.ca.push_back((1.0 - 3.0 * a * a) * h / 6.0);
    tb.cb.push_back((3.0 * b * b - 1.0) * h / 6.0);
  }
  return tb;
}

void CubicSpline::SampleWith(const Eigen::MatrixXd& values, const Table& tb, Eigen::MatrixXd* v,
                             Eigen::MatrixXd* d) const {
  const int k = knots(), ng = static_cast<int>(tb.t.size());
  if (values.rows() != k || S_.size() == 0) std::abort();
  // as WithValues: periodic knot values with the linear trend removed, added back at the end
  Eigen::RowVectorXd trend = Eigen::RowVectorXd::Zero(values.cols());
  Eigen::MatrixXd y = values;
  if (end_ == End::kPeriodic) {
    trend = (values.row(k - 1) - values.row(0)) / (t_.back() - t_.front());
    for (int i = 0; i < k; ++i) y.row(i) -= (t_[i] - t_.front()) * trend;
  }
  const Eigen::MatrixXd M = S_ * y;
  v->resize(ng, values.cols());
  d->resize(ng, values.cols());
  for (int g = 0; g < ng; ++g) {
    const int i = tb.i[g], i1 = tb.i1[g];
    v->row(g) = tb.a[g] * y.row(i) + tb.b[g] * y.row(i1) + tb.c[g] * M.row(i) + tb.d[g] * M.row(i + 1) +
                (tb.t[g] - t_.front()) * trend;
    d->row(g) = (y.row(i1) - y.row(i)) / tb.h[g] + tb.ca[g] * M.row(i) + tb.cb[g] * M.row(i + 1) + trend;
  }
}

void CubicSpline::SampleAdjoint(const Table& tb, const Eigen::MatrixXd& gv, const Eigen::MatrixXd& gd,
                                Eigen::MatrixXd* g) const {
  const int k = knots(), ng = static_cast<int>(tb.t.size());
  if (S_.size() == 0) std::abort();
  // direct terms on y and terms on M = S y, then M's pulled back through S
  Eigen::MatrixXd gy = Eigen::MatrixXd::Zero(k, gv.cols()), gm = Eigen::MatrixXd::Zero(k, gv.cols());
  for (int j = 0; j < ng; ++j) {
    const int i = tb.i[j], i1 = tb.i1[j];
    gy.row(i) += tb.a[j] * gv.row(j) - gd.row(j) / tb.h[j];
    gy.row(i1) += tb.b[j] * gv.row(j) + gd.row(j) / tb.h[j];
    gm.row(i) += tb.c[j] * gv.row(j) + tb.ca[j] * gd.row(j);
    gm.row(i + 1) += tb.d[j] * gv.row(j) + tb.cb[j] * gd.row(j);
  }
  g->noalias() = gy + S_.transpose() * gm;
}

Eigen::VectorXd CubicSpline::Value(double t) const {
  const int i = Interval(t);
  const double h = t_[i + 1] - t_[i];
  const double a = (t_[i + 1] - t) / h, b = (t - t_[i]) / h;
  const double c = (a * a * a - a) * h * h / 6.0, d = (b * b * b - b) * h * h / 6.0;
  // knot i+1 of a periodic spline's last interval repeats knot 0 (y_ has the trend removed)
  const int i1 = (end_ == End::kPeriodic && i + 1 == knots() - 1) ? 0 : i + 1;
  Eigen::VectorXd v = (a * y_.row(i) + b * y_.row(i1) + c * M_.row(i) + d * M_.row(i + 1)).transpose();
  if (end_ == End::kPeriodic) v += (t - t_.front()) * trend_;
  return v;
}

Eigen::VectorXd CubicSpline::Derivative(double t) const {
  const int i = Interval(t);
  const double h = t_[i + 1] - t_[i];
  const double a = (t_[i + 1] - t) / h, b = (t - t_[i]) / h;
  const double ca = (1.0 - 3.0 * a * a) * h / 6.0, cb = (3.0 * b * b - 1.0) * h / 6.0;
  const int i1 = (end_ == End::kPeriodic && i + 1 == knots() - 1) ? 0 : i + 1;
  Eigen::VectorXd v = ((y_.row(i1) - y_.row(i)) / h + ca * M_.row(i) + cb * M_.row(i + 1)).transpose();
  if (end_ == End::kPeriodic) v += trend_;
  return v;
}

}  // namespace pcc
