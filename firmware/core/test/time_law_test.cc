// The time law of plans (pcc_time_law.h): closed form against the integral of its speed, the
// smoothstep's vanishing derivatives, a law without end and where a stop ends it.
#include <gtest/gtest.h>

#include <cmath>

extern "C" {
#include "pcc_time_law.h"
}

namespace {

double S(const pcc_time_law_t& law, double tau, double* rate = nullptr, double* accel = nullptr) {
  double s;
  pcc_time_law_eval(&law, tau, &s, rate, accel);
  return s;
}

TEST(TimeLaw, ClosedFormIsTheIntegralOfTheSpeed) {
  pcc_time_law_t law;
  ASSERT_EQ(pcc_time_law_init(&law, 4.0, 2.0, 3), PCC_OK);
  ASSERT_EQ(law.total_s, 14.0);  // N D + R
  double rate, accel;
  EXPECT_EQ(S(law, 0.0, &rate), 0.0);
  EXPECT_EQ(rate, 0.0);
  EXPECT_EQ(S(law, 14.0, &rate), 3.0);
  EXPECT_EQ(rate, 0.0);
  S(law, 7.0, &rate, &accel);
  EXPECT_EQ(rate, 0.25);
  EXPECT_EQ(accel, 0.0);
  // s(tau) = integral of sigma / D, by Simpson's rule on a grid that has the joins as nodes
  // (truncation ~1e-19 per panel; the running sum of 7e4 panels rounds to ~2e-12); and
  // d^2s/dtau^2 against the central difference of ds/dtau
  const int steps = 140000;
  const double h = law.total_s / steps;
  double s = 0.0, worst = 0.0, worst_accel = 0.0;
  for (int k = 0; k < steps; k += 2) {
    const double a = k * h;
    double r0, r1, r2;
    S(law, a, &r0);
    S(law, a + h, &r1, &accel);
    S(law, a + 2.0 * h, &r2);
    s += h / 3.0 * (r0 + 4.0 * r1 + r2);
    worst = std::max(worst, std::abs(s - S(law, a + 2.0 * h)));
    worst_accel = std::max(worst_accel, std::abs((r2 - r0) / (2.0 * h) - accel));
  }
  EXPECT_LT(worst, 1e-11);
  EXPECT_LT(worst_accel, 1e-7);  // (h^2 / 6) sigma''' / D: 1e-8 s^-2 here
}

// S rises from 0 to 1 with S', S'' and S''' zero at both ends: S(u) = 35 u^4 + O(u^5) near 0
// and, by the symmetry S(1 - u) = 1 - S(u), the same near 1. Its integral over [0, 1] is 1/2.
TEST(TimeLaw, SmoothstepStartsAndEndsWithThreeVanishingDerivatives) {
  EXPECT_EQ(pcc_smoothstep(0.0), 0.0);
  EXPECT_EQ(pcc_smoothstep(1.0), 1.0);
  EXPECT_EQ(pcc_smoothstep_integral(1.0), 0.5);
  for (double u = 0.0; u <= 1.0; u += 1.0 / 64) EXPECT_NEAR(pcc_smoothstep(u) + pcc_smoothstep(1.0 - u), 1.0, 1e-15);
  for (double u : {1e-3, 1e-4}) EXPECT_NEAR(pcc_smoothstep(u) / std::pow(u, 4), 35.0, 84.0 * u * 1.01);
}

// Without a ramp the law is tau / D at full speed from the first tick to the last.
TEST(TimeLaw, NoRampIsFullSpeedThroughout) {
  pcc_time_law_t law;
  ASSERT_EQ(pcc_time_law_init(&law, 2.0, 0.0, 1), PCC_OK);
  for (long k = 0; k <= 1000; ++k) {
    const double tau = static_cast<double>(k) * 2000 * 1e-6;
    double rate;
    EXPECT_EQ(S(law, tau, &rate), std::min(1.0, tau / 2.0));
    EXPECT_EQ(rate, 0.5);
  }
}

// Without end the law runs at full speed after its start; a stop ends it at rest where a pass
// ends, with the whole ramp, never earlier than the start ramp allows.
TEST(TimeLaw, ForeverRunsUntilAStopEndsItOnAWholePass) {
  pcc_time_law_t law;
  ASSERT_EQ(pcc_time_law_init(&law, 4.0, 2.0, PCC_TIME_LAW_FOREVER), PCC_OK);
  EXPECT_TRUE(std::isinf(law.total_s));
  double rate;
  EXPECT_NEAR(S(law, 1e6, &rate), (1e6 - 1.0) / 4.0, 1e-9);
  EXPECT_EQ(rate, 0.25);
  // a stop at 37.3 s: the ramp starts at the next whole pass, 10 D = 40 s, and ends at 42 s
  EXPECT_EQ(pcc_time_law_stop(&law, 37.3), 42.0);
  EXPECT_EQ(law.turns, 10);
  EXPECT_EQ(S(law, 42.0, &rate), 10.0);
  EXPECT_EQ(rate, 0.0);
  EXPECT_NEAR(S(law, 37.3), (37.3 - 1.0) / 4.0, 1e-15);  // unchanged before the stop ramp
  // a second stop never makes the plan longer
  EXPECT_EQ(pcc_time_law_stop(&law, 100.0), 42.0);
  // a stop during the start: after the start ramp, which must not overlap the stop's
  ASSERT_EQ(pcc_time_law_init(&law, 1.0, 3.0, PCC_TIME_LAW_FOREVER), PCC_OK);
  EXPECT_EQ(pcc_time_law_stop(&law, 0.5), 6.0);
  EXPECT_EQ(law.turns, 3);
}

TEST(TimeLaw, RefusesBadArguments) {
  pcc_time_law_t law;
  EXPECT_EQ(pcc_time_law_init(&law, 0.0, 0.0, 1), PCC_ERR_ARG);
  EXPECT_EQ(pcc_time_law_init(&law, NAN, 0.0, 1), PCC_ERR_ARG);
  EXPECT_EQ(pcc_time_law_init(&law, 1.0, -1.0, 1), PCC_ERR_ARG);
  EXPECT_EQ(pcc_time_law_init(&law, 1.0, 2.0, 1), PCC_ERR_ARG);  // ramps would overlap
  EXPECT_EQ(pcc_time_law_init(&law, 1.0, 0.0, 0), PCC_ERR_ARG);
  EXPECT_EQ(pcc_time_law_init(nullptr, 1.0, 0.0, 1), PCC_ERR_ARG);
}

}  // namespace
