// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/special_functions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace tet {
namespace {

// D(x) = ∫₀ˣ exp(t² − x²) dt = ∫₀ˣ exp(−v·(2x − v)) dv (v = x − t) by composite Simpson
// in long double, over the part of v where the integrand exceeds e^−60: an independent path.
long double dawsonBySimpson(long double x) {
  const long double vMax = std::min(x, x - std::sqrt(std::max(0.0L, x * x - 60.0L)));
  const int n = 200000;
  const long double h = vMax / n;
  long double sum = 0.0L;
  for (int k = 0; k <= n; ++k) {
    const long double v = k * h;
    const long double w = (k == 0 || k == n) ? 1.0L : (k % 2 ? 4.0L : 2.0L);
    sum += w * std::exp(-v * (2.0L * x - v));
  }
  return sum * h / 3.0L;
}

TEST(Dawson, MatchesTabulatedValues) {
  // Abramowitz & Stegun table 7.5; the maximum of D is 0.5410442246 at x = 0.9241388730.
  EXPECT_NEAR(dawson(1.0), 0.5380795069127684, 1e-15);
  EXPECT_NEAR(dawson(0.9241388730), 0.5410442246, 1e-10);
  EXPECT_EQ(dawson(0.0), 0.0);
  EXPECT_DOUBLE_EQ(dawson(-1.3), -dawson(1.3));
}

TEST(Dawson, AgreesWithQuadratureAcrossEveryBranch) {
  for (double x :
       {0.01, 0.3, 0.4999, 0.5, 0.77, 1.5, 2.0, 3.3, 5.0, 7.25, 9.99, 11.99, 12.0, 15.0, 40.0}) {
    const double want = double(dawsonBySimpson(x));
    EXPECT_NEAR(dawson(x), want, 2e-15 * want) << "x = " << x;
  }
}

TEST(Dawson, AgreesWithQuadratureBetweenTheNodes) {
  // 40 points off the nodes (spacing 1/32) over the whole Taylor range [0.5, 12).
  for (int k = 0; k < 40; ++k) {
    const double x = 0.5 + 11.5 * (k + 0.29) / 40;
    const double want = double(dawsonBySimpson(x));
    EXPECT_NEAR(dawson(x), want, 2e-15 * want) << "x = " << x;
  }
}

TEST(Dawson, HasItsAsymptoticTailForHugeArguments) {
  // D(x)·2x = 1 + 1/(2x²) + 3/(4x⁴) + …
  for (double x : {1e5, 1e8, 1e150})
    EXPECT_NEAR(dawson(x) * 2.0 * x, 1.0 + 0.5 / (x * x), 1e-15) << x;
}

TEST(Erfcx, AgreesWithLongDoubleProductBelowOverflow) {
  for (double x : {0.0, 1e-9, 0.01, 0.5, 0.77, 1.0, 1.0155, 3.0, 7.3, 10.0, 17.49, 25.9, 25.99,
                   26.0, 50.0, 100.0}) {
    const long double lx = x;
    const double want = double(std::exp(lx * lx) * std::erfc(lx));
    EXPECT_NEAR(erfcx(x), want, 4e-15 * want) << "x = " << x;
  }
}

TEST(Erfcx, AgreesWithLongDoubleProductBetweenEveryNode) {
  // 2 000 points between the tabulated nodes, spread over the whole Taylor range.
  for (int k = 0; k < 2000; ++k) {
    const double x = 26.0 * (k + 0.37) / 2000;
    const long double lx = x;
    const double want = double(std::exp(lx * lx) * std::erfc(lx));
    ASSERT_NEAR(erfcx(x), want, 4e-15 * want) << "x = " << x;
  }
}

TEST(Erfcx, HasItsAsymptoticTailForHugeArguments) {
  const double sqrtPi = std::sqrt(M_PI);
  // erfcx(x)·x√π = 1 − 1/(2x²) + 3/(4x⁴) − …
  for (double x : {1e4, 1e10, 1e150})
    EXPECT_NEAR(erfcx(x) * x * sqrtPi, 1.0 - 0.5 / (x * x), 1e-15) << x;
}

// Against long double libm (an independent path): both outputs to a few ulp relative,
// over depths from 1e-300 (where 1 − T must not round to 0) to 708, densely around the
// reduction's boundaries (τ = (k + ½)·ln 2).
TEST(ExpDecay, AgreesWithLongDoubleExpAndExpm1) {
  std::vector<double> taus;
  for (double t = 1e-300; t < 708.0; t *= 1.0137) taus.push_back(t);
  for (int k = 0; k < 1021; ++k) {
    const double edge = (k + 0.5) * 0.6931471805599453;
    for (double d : {-1e-13, 0.0, 1e-13}) taus.push_back(edge + d * edge);
  }
  for (double tau : taus) {
    const ExpDecay e = expDecay(tau);
    const long double t = std::exp(-(long double)tau), o = -std::expm1(-(long double)tau);
    ASSERT_NEAR(e.transmittance, double(t), 1e-15 * double(t)) << tau;
    ASSERT_NEAR(e.opacity, double(o), 1e-15 * double(o)) << tau;
  }
}

TEST(ExpDecay, EndsAreExact) {
  EXPECT_EQ(expDecay(0.0).transmittance, 1.0);
  EXPECT_EQ(expDecay(0.0).opacity, 0.0);
  EXPECT_EQ(expDecay(1e-300).opacity, 1e-300);
  for (double tau : {708.0, 1000.0, 1e300}) {
    EXPECT_LT(expDecay(tau).transmittance, 4e-308) << tau;
    EXPECT_EQ(expDecay(tau).opacity, 1.0) << tau;
  }
}

}  // namespace
}  // namespace tet
