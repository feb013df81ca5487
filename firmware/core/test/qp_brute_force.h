// Brute-force references for the SNS and QP tests: every assignment of each joint to free /
// lower bound / upper bound is tried, its equality-constrained problem solved with Eigen.
#pragma once

#include <limits>
#include <vector>

#include "test_util.h"

namespace pcc_test {

// min 1/2 (qd - qn)^T W (qd - qn)  s.t.  J qd = xd,  lo <= qd <= hi
struct Qp {
  MatX J, W;
  VecX xd, qn, lo, hi;
};

inline double Cost(const Qp& p, const VecX& qd) { return 0.5 * (qd - p.qn).dot(p.W * (qd - p.qn)); }

// Returns +inf cost if no assignment is feasible.
inline double BruteForce(const Qp& p, VecX* best) {
  const int n = static_cast<int>(p.W.rows()), m = static_cast<int>(p.J.rows());
  double best_cost = std::numeric_limits<double>::infinity();
  int total = 1;
  for (int i = 0; i < n; ++i) total *= 3;
  for (int code = 0; code < total; ++code) {
    std::vector<int> side(n);
    int c = code, nf = 0;
    for (int i = 0; i < n; ++i) {
      side[i] = c % 3 - 1;
      c /= 3;
      nf += side[i] == 0;
    }
    if (nf < m) continue;
    // KKT: [W E^T... ] solved as min over qd with J qd = xd and qd_i = bound for saturated i
    const int ns = n - nf;
    MatX A = MatX::Zero(m + ns, n);
    VecX b(m + ns);
    A.topRows(m) = p.J;
    b.head(m) = p.xd;
    int r = m;
    for (int i = 0; i < n; ++i) {
      if (side[i] == 0) continue;
      A(r, i) = 1.0;
      b(r) = side[i] < 0 ? p.lo(i) : p.hi(i);
      ++r;
    }
    MatX K = MatX::Zero(n + m + ns, n + m + ns);
    K.topLeftCorner(n, n) = p.W;
    K.topRightCorner(n, m + ns) = A.transpose();
    K.bottomLeftCorner(m + ns, n) = A;
    VecX rhs(n + m + ns);
    rhs.head(n) = p.W * p.qn;
    rhs.tail(m + ns) = b;
    Eigen::FullPivLU<MatX> lu(K);
    if (lu.rank() < K.rows()) continue;
    const VecX qd = lu.solve(rhs).head(n);
    bool ok = true;
    for (int i = 0; i < n; ++i) ok = ok && qd(i) >= p.lo(i) - 1e-9 && qd(i) <= p.hi(i) + 1e-9;
    if (!ok) continue;
    const double cost = Cost(p, qd);
    if (cost < best_cost) {
      best_cost = cost;
      *best = qd;
    }
  }
  return best_cost;
}

// The largest s in [0, 1] with J qd = c + s d for some qd in [lo, hi], by enumerating the
// vertices of that polytope in (qd, s): m of the n + 1 unknowns free, the others on a bound.
// Returns -1 if no s is admissible. Bounds must be finite.
inline double BruteForceMaxScale(const MatX& J, const VecX& c, const VecX& d, const VecX& lo, const VecX& hi) {
  const int n = static_cast<int>(J.cols()), m = static_cast<int>(J.rows());
  double best = -1.0;
  int total = 1;
  for (int i = 0; i < n; ++i) total *= 3;
  for (int code = 0; code < total; ++code) {
    std::vector<int> side(n), F;
    int cc = code;
    VecX v = VecX::Zero(n);
    for (int i = 0; i < n; ++i) {
      side[i] = cc % 3 - 1;
      cc /= 3;
      if (side[i] == 0) F.push_back(i);
      else v(i) = side[i] < 0 ? lo(i) : hi(i);
    }
    const int nf = static_cast<int>(F.size());
    const VecX rhs0 = c - J * v;
    // s on a bound (0 or 1) with m free joints, or s free with m - 1
    for (int s_case = 0; s_case < 3; ++s_case) {
      const bool s_free = s_case == 2;
      if (nf + (s_free ? 1 : 0) != m) continue;
      MatX A(m, m);
      for (int a = 0; a < nf; ++a) A.col(a) = J.col(F[a]);
      VecX rhs = rhs0;
      if (s_free) A.col(m - 1) = -d;
      else rhs += (s_case == 1 ? 1.0 : 0.0) * d;
      Eigen::FullPivLU<MatX> lu(A);
      if (lu.rank() < m) continue;
      const VecX z = lu.solve(rhs);
      const double s = s_free ? z(m - 1) : (s_case == 1 ? 1.0 : 0.0);
      bool ok = s >= -1e-12 && s <= 1.0 + 1e-12;
      for (int a = 0; a < nf && ok; ++a) ok = z(a) >= lo(F[a]) - 1e-9 && z(a) <= hi(F[a]) + 1e-9;
      if (ok && s > best) best = s;
    }
  }
  return best;
}

}  // namespace pcc_test
