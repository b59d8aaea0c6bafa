// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/special_functions.h"

#include <array>
#include <cmath>

namespace tet {
namespace {

constexpr double kSqrtPi = 1.7724538509055160273;
constexpr int kNodesPerUnit = 32;
constexpr double kDawsonTableEnd = 12.0;
constexpr int kDawsonNodes = int(kDawsonTableEnd) * kNodesPerUnit + 1;

// 1/k for k = 0 … 31 (entry 0 unused): the series below multiply by these instead of
// dividing per term.
constexpr std::array<double, 32> kReciprocal = [] {
  std::array<double, 32> r{};
  for (int k = 1; k < 32; ++k) r[k] = 1.0 / k;
  return r;
}();

// Asymptotic series Σ_{n=0}^{terms} (−1)ⁿ·(2n−1)!!/(2x²)ⁿ (sign = −1, erfcx) or Σ (2n−1)!!/(2x²)ⁿ
// (sign = +1, Dawson), a fixed number of terms (no data-dependent exit). The terms fall
// until n ≈ x², so the remainder is below the first term left out: for erfcx at x >= 26,
// 8 terms leave 17!!/1352⁹ < 3e-21; for Dawson at x >= 12, 12 terms leave 25!!/288¹³ < 1e-19.
template <int kTerms>
double asymptoticSum(double x, double sign) {
  const double inv = 1.0 / (2.0 * x * x);
  double term = 1.0, sum = 1.0;
  for (int n = 1; n <= kTerms; ++n) {
    term *= sign * (2 * n - 1) * inv;
    sum += term;
  }
  return sum;
}

// D at x = i/32, i = 0 … 384: Taylor steps of the ODE D' = 1 − 2xD in long double, 40
// terms per step (the step 1/32 is far inside the radius where the terms fall below
// long double's epsilon).
struct DawsonTable {
  std::array<double, kDawsonNodes> value{};
  DawsonTable() {
    const long double h = 1.0L / kNodesPerUnit;
    long double y = 0.0L;
    value[0] = 0.0;
    for (int i = 1; i < kDawsonNodes; ++i) {
      const long double x0 = (long double)(i - 1) / kNodesPerUnit;
      // Taylor coefficients at x0: a1 = 1 − 2x0·a0, a(k+1) = −2(x0·a(k) + a(k−1))/(k+1).
      long double prev = y, cur = 1.0L - 2.0L * x0 * y, sum = y + cur * h, hk = h;
      for (int k = 1; k < 40; ++k) {
        const long double next = -2.0L * (x0 * cur + prev) / (k + 1);
        hk *= h;
        sum += next * hk;
        prev = cur;
        cur = next;
      }
      y = sum;
      value[i] = double(y);
    }
  }
};

const DawsonTable& dawsonTable() {
  static const DawsonTable table;
  return table;
}

constexpr double kErfcxTableEnd = 26.0;
constexpr int kErfcxNodes = int(kErfcxTableEnd) * kNodesPerUnit + 1;

// erfcx at x = i/32, i = 0 … 832, from long double exp(x²)·erfc(x) (64-bit mantissa: the
// product is good to a few double ulp even at x = 26, where exp(x²) ~ 1e293).
struct ErfcxTable {
  std::array<double, kErfcxNodes> value{};
  ErfcxTable() {
    for (int i = 0; i < kErfcxNodes; ++i) {
      const long double x = (long double)i / kNodesPerUnit;
      value[i] = double(std::exp(x * x) * std::erfc(x));
    }
  }
};

const ErfcxTable& erfcxTable() {
  static const ErfcxTable table;
  return table;
}

}  // namespace

double erfcx(double x) {
  if (x < kErfcxTableEnd) {
    // Taylor expansion about the nearest node, coefficients from the ODE
    // y' = 2xy − 2/√π: a1 = 2x0·a0 − 2/√π, a(k+1) = 2(x0·a(k) + a(k−1))/(k+1). erfcx is
    // smooth on the scale of max(1, x0), so with |h| <= 1/64 ten terms reach 1e-17.
    const int i = int(x * kNodesPerUnit + 0.5);
    const double x0 = double(i) / kNodesPerUnit;
    const double h = x - x0;
    double prev = erfcxTable().value[i];
    double cur = 2.0 * x0 * prev - 2.0 / kSqrtPi;
    double sum = prev + cur * h, hk = h;
    for (int k = 1; k < 10; ++k) {
      const double next = 2.0 * (x0 * cur + prev) * kReciprocal[k + 1];
      hk *= h;
      sum += next * hk;
      prev = cur;
      cur = next;
    }
    return sum;
  }
  return asymptoticSum<8>(x, -1.0) / (x * kSqrtPi);
}

double dawson(double x) {
  if (x < 0.0) return -dawson(-x);
  if (x < 0.5) {
    // D(x) = Σ (−1)ⁿ·2ⁿ·x^(2n+1)/(2n+1)!!: at x < 0.5 the terms fall by 2x²/(2n+3) < 1/6,
    // and the first one left out, 2¹³·x²⁷/27!! < 0.5¹⁴/27!! < 3e-19, is below 1e-18·D(x).
    // A fixed 13 terms, reciprocals from the table.
    const double x2 = x * x;
    double term = x, sum = x;
    for (int n = 1; n <= 12; ++n) {
      term *= -2.0 * x2 * kReciprocal[2 * n + 1];
      sum += term;
    }
    return sum;
  }
  if (x < kDawsonTableEnd) {
    const int i = int(x * kNodesPerUnit + 0.5);
    const double x0 = double(i) / kNodesPerUnit;
    const double h = x - x0;  // |h| <= 1/64
    double prev = dawsonTable().value[i];
    double cur = 1.0 - 2.0 * x0 * prev;
    double sum = prev + cur * h, hk = h;
    for (int k = 1; k < 10; ++k) {  // as for erfcx: ten terms reach 1e-17 at |h| <= 1/64
      const double next = -2.0 * (x0 * cur + prev) * kReciprocal[k + 1];
      hk *= h;
      sum += next * hk;
      prev = cur;
      cur = next;
    }
    return sum;
  }
  return asymptoticSum<12>(x, 1.0) / (2.0 * x);
}

}  // namespace tet
