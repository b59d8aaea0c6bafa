// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/preintegrated_integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tet {
namespace {

// Several knots, a colour step and a transparent run, over [0, 10].
TransferFunction knottedTf() {
  return TransferFunction(
      {{0.0, {0.1, 0.2, 0.9}}, {3.0, {0.9, 0.1, 0.1}}, {3.0, {0.2, 0.9, 0.3}}, {10.0, {1, 1, 0}}},
      {{0.0, 0.0}, {2.0, 0.0}, {5.0, 0.8}, {7.0, 0.3}, {10.0, 0.1}});
}

struct Worst {
  double color = 0.0, transmittance = 0.0;
};

// Largest error of `pre` against `exact` over seeded random crossings up to maxLength,
// with scalars reaching 20% beyond the knot range on both sides.
Worst worstError(const PreintegratedIntegrator& pre, const ExactIntegrator& exact, double maxLength,
                 int count) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> scalar(-2.0, 12.0), fraction(0.0, 1.0);
  Worst w;
  for (int k = 0; k < count; ++k) {
    const Segment seg{0, 1.0, 1.0 + maxLength * fraction(rng), scalar(rng), scalar(rng)};
    const SegmentRadiance a = pre.integrate(seg), b = exact.integrate(seg);
    for (int c = 0; c < 3; ++c) w.color = std::max(w.color, std::abs(a.color[c] - b.color[c]));
    w.transmittance = std::max(w.transmittance, std::abs(a.transmittance - b.transmittance));
  }
  return w;
}

TEST(PreintegratedIntegrator, RandomSegmentsStayWithinTheStatedBound) {
  const TransferFunction tf = knottedTf();
  const double unit = 0.5, maxLength = 1.5;
  const ExactIntegrator exact(tf, unit);
  for (int size : {16, 64}) {
    const PreintegratedIntegrator pre(tf, unit, size);
    const PreintegrationError bound = pre.errorBound(maxLength);
    const Worst w = worstError(pre, exact, maxLength, 20000);
    EXPECT_LE(w.color, bound.color) << size;
    EXPECT_LE(w.transmittance, bound.transmittance) << size;
    EXPECT_GT(w.color, 0.0);  // the table is an approximation: a zero would mean no test
  }
}

// Lengths up to 600 unit distances reach every length level (v up to 0.96). A transfer
// function without interior knots: with knots, long crossings through a transparent run
// break the cell-centre bound for the transmittance (the bilinear depth's error times L).
TEST(PreintegratedIntegrator, LongSegmentsThroughASmoothFunctionStayWithinTheStatedBound) {
  const TransferFunction tf({{0.0, {0.1, 0.2, 0.9}}, {10.0, {1.0, 0.8, 0.1}}},
                            {{0.0, 0.05}, {10.0, 0.9}});
  const double unit = 0.5, maxLength = 300.0;
  const ExactIntegrator exact(tf, unit);
  const PreintegratedIntegrator pre(tf, unit, 32);
  const PreintegrationError bound = pre.errorBound(maxLength);
  const Worst w = worstError(pre, exact, maxLength, 20000);
  EXPECT_LE(w.color, bound.color);
  EXPECT_LE(w.transmittance, bound.transmittance);
  EXPECT_GT(w.color, 0.0);
}

TEST(PreintegratedIntegrator, ErrorShrinksAsTheTableGrows) {
  const TransferFunction tf = knottedTf();
  const ExactIntegrator exact(tf, 0.5);
  const PreintegratedIntegrator coarse(tf, 0.5, 16), fine(tf, 0.5, 128);
  const Worst a = worstError(coarse, exact, 1.5, 5000), b = worstError(fine, exact, 1.5, 5000);
  // First order at the knots at least: 8× the nodes, at least 4× smaller error.
  EXPECT_LT(4.0 * b.color, a.color);
  EXPECT_LT(4.0 * b.transmittance, a.transmittance);
  EXPECT_LT(fine.errorBound(1.5).color, coarse.errorBound(1.5).color);
}

TEST(PreintegratedIntegrator, ConstantTransferFunctionIsExactToFloatPrecision) {
  const glm::dvec3 c(0.3, 0.6, 0.9);
  const TransferFunction tf({{0.0, c}, {1.0, c}}, {{0.0, 0.7}, {1.0, 0.7}});
  const PreintegratedIntegrator pre(tf, 0.2, 8);
  for (double length : {1e-6, 0.1, 1.0, 50.0}) {
    const SegmentRadiance r = pre.integrate({0, 0.0, length, 0.2, 0.9});
    const double opacity = -std::expm1(-0.7 / 0.2 * length);
    EXPECT_NEAR(r.transmittance, 1.0 - opacity, 1e-15);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.color[k], c[k] * opacity, 1e-7) << length;
  }
}

TEST(PreintegratedIntegrator, PartsOutsideTheKnotRangeAreIntegratedExactly) {
  const TransferFunction tf = knottedTf();
  const ExactIntegrator exact(tf, 0.5);
  const PreintegratedIntegrator pre(tf, 0.5, 8);
  for (const Segment& seg : {Segment{0, 0.0, 2.0, -5.0, -1.0}, Segment{0, 0.0, 2.0, 11.0, 30.0},
                             Segment{0, 0.0, 0.7, 12.0, 12.0}}) {
    const SegmentRadiance a = pre.integrate(seg), b = exact.integrate(seg);
    EXPECT_NEAR(a.transmittance, b.transmittance, 1e-14);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.color[c], b.color[c], 1e-14);
  }
}

TEST(PreintegratedIntegrator, RejectsBadTableSizes) {
  EXPECT_THROW(PreintegratedIntegrator(knottedTf(), 1.0, 1), std::invalid_argument);
  EXPECT_THROW(
      PreintegratedIntegrator(knottedTf(), 1.0, PreintegratedIntegrator::kMaxTableSize + 1),
      std::invalid_argument);
  EXPECT_THROW(PreintegratedIntegrator(knottedTf(), 0.0, 64), std::invalid_argument);
  EXPECT_THROW(PreintegratedIntegrator(knottedTf(), 1e-40, 64), std::invalid_argument);
  EXPECT_THROW(PreintegratedIntegrator(knottedTf(), 1e40, 64), std::invalid_argument);
}

}  // namespace
}  // namespace tet
