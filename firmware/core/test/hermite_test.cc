// The quintic Hermite interpolant (pcc_hermite.h): exact on polynomials of degree 5, its
// derivatives against central differences, the error bound h^6 max|p^(6)| / 46080 on exp, and
// bad arguments.
#include <gtest/gtest.h>

#include <cmath>

extern "C" {
#include "pcc_hermite.h"
}

namespace {

// p(s) = sum c_k s^k, or its d-th derivative (d <= 2)
double P(const double* c, double s, int d) {
  double v = 0.0, sk = 1.0;
  for (int k = d; k <= 5; ++k) {
    double f = 1.0;
    for (int j = 0; j < d; ++j) f *= k - j;
    v += f * c[k] * sk;
    sk *= s;
  }
  return v;
}

TEST(Hermite5, ReproducesQuinticPolynomials) {
  const double c[2][6] = {{0.3, -1.2, 0.7, 2.5, -0.4, 0.9}, {-2.0, 0.1, 0.0, -3.0, 1.5, -0.25}};
  const double s0 = -0.7, s1 = 1.3;
  double p0[2], v0[2], a0[2], p1[2], v1[2], a1[2];
  for (int i = 0; i < 2; ++i) {
    p0[i] = P(c[i], s0, 0), v0[i] = P(c[i], s0, 1), a0[i] = P(c[i], s0, 2);
    p1[i] = P(c[i], s1, 0), v1[i] = P(c[i], s1, 1), a1[i] = P(c[i], s1, 2);
  }
  for (double s = s0; s <= s1; s += 0.05) {
    double p[2], v[2], a[2];
    ASSERT_EQ(pcc_hermite5(2, s0, p0, v0, a0, s1, p1, v1, a1, s, p, v, a), PCC_OK);
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(p[i], P(c[i], s, 0), 1e-13);
      EXPECT_NEAR(v[i], P(c[i], s, 1), 1e-12);
      EXPECT_NEAR(a[i], P(c[i], s, 2), 1e-11);
    }
  }
}

// On exp(s) over [0, h] the error stays below h^6 e^h / 46080 and falls as h^6; the returned
// derivatives are those of the returned value (central differences, step 1e-5).
TEST(Hermite5, ErrorFallsAsTheSixthPowerAndDerivativesAreConsistent) {
  double prev = 0.0;
  for (double h : {0.4, 0.2, 0.1}) {
    const double p0 = 1.0, p1 = std::exp(h);
    double worst = 0.0;
    for (int k = 1; k < 64; ++k) {
      const double s = h * k / 64.0;
      double p, v, a, pm, pp, vm, vp;
      pcc_hermite5(1, 0.0, &p0, &p0, &p0, h, &p1, &p1, &p1, s, &p, &v, &a);
      worst = std::max(worst, std::abs(p - std::exp(s)));
      const double e = 1e-5;
      pcc_hermite5(1, 0.0, &p0, &p0, &p0, h, &p1, &p1, &p1, s - e, &pm, &vm, nullptr);
      pcc_hermite5(1, 0.0, &p0, &p0, &p0, h, &p1, &p1, &p1, s + e, &pp, &vp, nullptr);
      EXPECT_NEAR(v, (pp - pm) / (2 * e), 1e-9);
      EXPECT_NEAR(a, (vp - vm) / (2 * e), 1e-8);
    }
    EXPECT_LE(worst, std::pow(h, 6) * std::exp(h) / 46080.0);
    if (prev > 0.0) {
      EXPECT_NEAR(prev / worst, 64.0, 8.0) << "h = " << h;
    }
    prev = worst;
  }
}

TEST(Hermite5, RefusesBadArguments) {
  const double z = 0.0;
  double p;
  EXPECT_EQ(pcc_hermite5(1, 1.0, &z, &z, &z, 1.0, &z, &z, &z, 1.0, &p, nullptr, nullptr), PCC_ERR_ARG);
  EXPECT_EQ(pcc_hermite5(1, 0.0, &z, &z, &z, 1.0, &z, &z, &z, 0.5, nullptr, nullptr, nullptr), PCC_ERR_ARG);
  EXPECT_EQ(pcc_hermite5(-1, 0.0, &z, &z, &z, 1.0, &z, &z, &z, 0.5, &p, nullptr, nullptr), PCC_ERR_ARG);
}

}  // namespace
