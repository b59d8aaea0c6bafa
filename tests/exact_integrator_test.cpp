// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/exact_integrator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <vector>

#include "render/compositor.h"

namespace tet {
namespace {

// The docs/conventions.md §5 integral by a midpoint Riemann sum in long double: n steps, colour and
// extinction taken at each step's midpoint from TransferFunction's own lookups.
SegmentRadiance riemann(const TransferFunction& tf, double unit, const Segment& seg,
                        int n = 100000) {
  const long double length = seg.length(), h = length / n;
  long double c[3] = {0, 0, 0}, t = 1.0L;
  for (int k = 0; k < n; ++k) {
    const long double u = (k + 0.5L) / n;
    const double s = double(seg.sEnter + u * (seg.sExit - seg.sEnter));
    const long double sigma = tf.opacity(s) / (long double)unit;
    const long double step = std::exp(-sigma * h);
    const glm::dvec3 col = tf.color(s);
    for (int i = 0; i < 3; ++i) c[i] += t * (1.0L - step) * col[i];
    t *= step;
  }
  return {glm::dvec3(double(c[0]), double(c[1]), double(c[2])), double(t)};
}

TransferFunction constantTf(glm::dvec3 color, double alpha) {
  return TransferFunction({{0.0, color}, {1.0, color}}, {{0.0, alpha}, {1.0, alpha}});
}

TEST(ExactIntegrator, ConstantColourAndExtinctionGiveTheSlabFormula) {
  const glm::dvec3 color(0.2, 0.5, 0.9);
  const ExactIntegrator exact(constantTf(color, 0.5), 2.0);  // σ = 0.25
  for (double length : {1e-12, 1e-6, 0.01, 1.0, 2.0, 3.7, 100.0, 4e4}) {
    const SegmentRadiance r = exact.integrate({0, 0.0, length, 0.3, 0.6});
    const double opacity = -std::expm1(-0.25 * length);
    EXPECT_NEAR(r.transmittance, std::exp(-0.25 * length), 1e-15);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(r.color[c], color[c] * opacity, 1e-14 * color[c] * opacity) << length;
  }
}

TEST(ExactIntegrator, LinearExtinctionGivesTheMeanDepthTransmittance) {
  const TransferFunction tf({{0.0, {1, 1, 1}}, {1.0, {1, 1, 1}}}, {{0.0, 0.0}, {1.0, 1.0}});
  const ExactIntegrator exact(tf, 0.5);
  for (auto [s0, s1, length] : {std::tuple{0.1, 0.9, 1.0},
                                {0.9, 0.1, 1.0},
                                {0.0, 1.0, 30.0},
                                {0.5, 0.5 + 1e-13, 2.0},
                                {0.8, 0.3, 1e-9}}) {
    const SegmentRadiance r = exact.integrate({0, 0.0, length, s0, s1});
    const double depth = (s0 + s1) / 0.5 * length / 2.0;
    EXPECT_NEAR(r.transmittance, std::exp(-depth), 1e-15);
    // White light: C = 1 − T exactly.
    EXPECT_NEAR(r.color.g, -std::expm1(-depth), 1e-14);
  }
}

// A transfer function with several knots, a step (duplicate colour knot) and a zero run.
TransferFunction knottedTf() {
  return TransferFunction(
      {{0.0, {0.1, 0.2, 0.9}}, {0.3, {0.9, 0.1, 0.1}}, {0.3, {0.2, 0.9, 0.3}}, {1.0, {1, 1, 0}}},
      {{0.0, 0.0}, {0.2, 0.0}, {0.5, 0.8}, {0.7, 0.3}, {0.7, 0.6}, {1.0, 0.1}});
}

TEST(ExactIntegrator, SegmentOverSeveralKnotsEqualsItsPiecesComposited) {
  const TransferFunction tf = knottedTf();
  const ExactIntegrator exact(tf, 0.3);
  const Segment whole{0, 2.0, 4.0, -0.1, 1.1};
  // Cut at knots (0.3, 0.7) and at points between knots: the composite must not change.
  for (double cut : {0.3, 0.7, 0.45, 0.05, 0.999}) {
    const double u = (cut - whole.sEnter) / (whole.sExit - whole.sEnter);
    const double tCut = whole.tEnter + u * whole.length();
    const SegmentRadiance a = exact.integrate({0, whole.tEnter, tCut, whole.sEnter, cut});
    const SegmentRadiance b = exact.integrate({0, tCut, whole.tExit, cut, whole.sExit});
    const SegmentRadiance r = exact.integrate(whole);
    EXPECT_NEAR(r.transmittance, a.transmittance * b.transmittance, 1e-14) << cut;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(r.color[c], a.color[c] + a.transmittance * b.color[c], 1e-14) << cut;
  }
}

TEST(ExactIntegrator, AgreesWithLongDoubleRiemannSumOnRandomCases) {
  std::mt19937_64 rng(20261212);
  std::uniform_real_distribution<double> unit01(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<ColorKnot> ck;
    std::vector<OpacityKnot> ok;
    const int nc = 2 + int(rng() % 5), no = 2 + int(rng() % 5);
    double s = 0.0;
    for (int k = 0; k < nc; ++k) {
      if (k > 0 && rng() % 4 != 0) s += unit01(rng);  // one in four: a step
      ck.push_back({s, {unit01(rng), unit01(rng), unit01(rng)}});
    }
    s = 0.0;
    for (int k = 0; k < no; ++k) {
      if (k > 0 && rng() % 4 != 0) s += unit01(rng);
      ok.push_back({s, rng() % 5 == 0 ? 0.0 : unit01(rng)});
    }
    const TransferFunction tf(ck, ok);
    const double unitDistance = 0.05 + 2.0 * unit01(rng);
    const ExactIntegrator exact(tf, unitDistance);
    const double hi = std::max(ck.back().s, ok.back().s) + 0.3;
    const Segment seg{0, 1.0, 1.0 + 4.0 * unit01(rng), -0.3 + (hi + 0.3) * unit01(rng),
                      -0.3 + (hi + 0.3) * unit01(rng)};
    const SegmentRadiance want = riemann(tf, unitDistance, seg), got = exact.integrate(seg);
    EXPECT_NEAR(got.transmittance, want.transmittance, 1e-5) << trial;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got.color[c], want.color[c], 1e-5) << trial;
  }
}

TEST(ExactIntegrator, StepInTheTransferFunctionUsesOneSidedLimits) {
  // Colour jumps from red to green at 0.5; opacity constant.
  const TransferFunction tf(
      {{0.0, {1, 0, 0}}, {0.5, {1, 0, 0}}, {0.5, {0, 1, 0}}, {1.0, {0, 1, 0}}},
      {{0.0, 0.4}, {1.0, 0.4}});
  const ExactIntegrator exact(tf, 1.0);
  const double sigma = 0.4, half = 1.5;
  const SegmentRadiance r = exact.integrate({0, 0.0, 2 * half, 0.2, 0.8});
  const double o = -std::expm1(-sigma * half), t = std::exp(-sigma * half);
  EXPECT_NEAR(r.color.r, o, 1e-15);  // the red front half, unattenuated
  EXPECT_NEAR(r.color.g, t * o, 1e-15);
  // Backwards: green first.
  const SegmentRadiance back = exact.integrate({0, 0.0, 2 * half, 0.8, 0.2});
  EXPECT_NEAR(back.color.g, o, 1e-15);
  EXPECT_NEAR(back.color.r, t * o, 1e-15);
  // Starting exactly on the step: each direction sees its own side only.
  const SegmentRadiance up = exact.integrate({0, 0.0, 1.0, 0.5, 0.9});
  EXPECT_EQ(up.color.r, 0.0);
  const SegmentRadiance down = exact.integrate({0, 0.0, 1.0, 0.5, 0.1});
  EXPECT_EQ(down.color.g, 0.0);
  // Constant scalar on the knot: the value above the step, as TransferFunction::color.
  const SegmentRadiance on = exact.integrate({0, 0.0, 1.0, 0.5, 0.5});
  EXPECT_EQ(on.color.r, 0.0);
  EXPECT_NEAR(on.color.g, -std::expm1(-sigma), 1e-15);
}

TEST(ExactIntegrator, OpacityStepOnKnotMatchesTransferFunctionLookup) {
  const TransferFunction tf({{0.0, {1, 1, 1}}, {1.0, {1, 1, 1}}},
                            {{0.0, 0.1}, {0.4, 0.1}, {0.4, 0.9}, {1.0, 0.9}});
  const ExactIntegrator exact(tf, 1.0);
  EXPECT_NEAR(exact.integrate({0, 0.0, 1.0, 0.4, 0.4}).transmittance, std::exp(-tf.opacity(0.4)),
              1e-15);
  EXPECT_NEAR(exact.integrate({0, 0.0, 2.0, 0.3, 0.5}).transmittance, std::exp(-(0.1 + 0.9)),
              1e-15);
}

TEST(ExactIntegrator, ZeroLengthAndNonFiniteSegmentsContributeNothing) {
  const ExactIntegrator exact(knottedTf(), 0.1);
  for (const Segment& seg : {Segment{0, 1.0, 1.0, 0.1, 0.9}, Segment{0, 2.0, 1.0, 0.5, 0.5},
                             Segment{0, 0.0, 1.0, NAN, 0.5}, Segment{0, 0.0, 1.0, 0.5, INFINITY}}) {
    const SegmentRadiance r = exact.integrate(seg);
    EXPECT_EQ(r.transmittance, 1.0);
    EXPECT_EQ(r.color, glm::dvec3(0.0));
  }
  // Knots crossed within a few ulp of each other: pieces of (nearly) zero length.
  const TransferFunction tight(
      {{0.0, {1, 0, 0}}, {0.5, {0, 1, 0}}, {std::nextafter(0.5, 1.0), {0, 0, 1}}, {1.0, {1, 1, 1}}},
      {{0.0, 0.5}, {1.0, 0.5}});
  const SegmentRadiance r = ExactIntegrator(tight, 1.0).integrate({0, 0.0, 1.0, 0.0, 1.0});
  EXPECT_TRUE(std::isfinite(r.color.r) && std::isfinite(r.color.b));
  EXPECT_NEAR(r.transmittance, std::exp(-0.5), 1e-15);
}

// Weights of a piece by the midpoint rule in long double on a grid fine in optical depth
// (each step <= 1e-3 deep, at least 4000 steps), stopping once T < 1e-30: reference for
// depths from 1e-12 to 1e4.
PieceWeights referenceWeights(double tauFront, double tauBack) {
  const long double tf = tauFront, tb = tauBack;
  const long double maxRate = std::max(tf, tb);
  const long double h = std::min(1.0L / 4000, 1e-3L / std::max(maxRate, 1e-30L));
  long double front = 0, back = 0, t = 1.0L;
  for (long double u = 0; u < 1.0L && t > 1e-30L; u += h) {
    const long double step = std::min(h, 1.0L - u), um = u + 0.5L * step;
    const long double depth = (tf + (tb - tf) * um) * step;
    const long double o = -std::expm1(-depth);
    front += t * o * (1 - um), back += t * o * um;
    t *= std::exp(-depth);
  }
  return {double(front), double(back), double(t)};
}

TEST(ExactIntegrator, PieceIsStableFromTinyToHugeOpticalDepths) {
  for (double depth = 1e-12; depth <= 1e4; depth *= 10.0) {
    for (double ratio : {0.0, 0.3, 1.0 - 1e-15, 1.0, 1.0 + 1e-15, 1.7, 1e3}) {
      for (bool flip : {false, true}) {
        // τf + τb = 2·depth with τb/τf = ratio (or flipped).
        double tf = 2.0 * depth / (1.0 + ratio), tb = tf * ratio;
        if (flip) std::swap(tf, tb);
        const PieceWeights got = integrateLinearPiece(tf, tb);
        ASSERT_TRUE(std::isfinite(got.front) && std::isfinite(got.back));
        const PieceWeights want = referenceWeights(tf, tb);
        // Absolute 1e-6 (docs/conventions.md §5) and, for thin pieces, relative 1e-5 of the
        // weights.
        const double scale = std::min(1.0, 2.0 * depth);
        EXPECT_NEAR(got.front, want.front, 1e-6 * scale) << tf << " " << tb;
        EXPECT_NEAR(got.back, want.back, 1e-6 * scale) << tf << " " << tb;
        const double t = std::exp(-0.5 * (tf + tb));
        EXPECT_NEAR(got.transmittance, t, 1e-15 * t);
      }
    }
  }
}

TEST(ExactIntegrator, ThinPieceWeightsHaveTheirFirstOrderLimit) {
  // τ → 0: front = τf/3 + τb/6, back = τf/6 + τb/3, relative error O(τ).
  for (auto [tf, tb] : {std::pair{1e-12, 3e-12}, {4e-10, 0.0}, {0.0, 2e-11}}) {
    const PieceWeights w = integrateLinearPiece(tf, tb);
    EXPECT_NEAR(w.front, tf / 3 + tb / 6, 1e-9 * (tf / 3 + tb / 6));
    EXPECT_NEAR(w.back, tf / 6 + tb / 3, 1e-9 * (tf / 6 + tb / 3));
  }
}

TEST(ExactIntegrator, SeriesAndClosedFormsAgreeWhereTheyMeet) {
  // The switch at total depth kCentredSeriesDepth, for rising, falling and constant
  // extinction.
  for (double r : {0.0, 0.5, 1.0, 2.0, 1e6}) {
    const double below = 2.0 * std::nextafter(kCentredSeriesDepth, 0.0);
    const double above = 2.0 * std::nextafter(kCentredSeriesDepth, 1.0);
    const PieceWeights a = integrateLinearPiece(below / (1 + r), below * r / (1 + r));
    const PieceWeights b = integrateLinearPiece(above / (1 + r), above * r / (1 + r));
    EXPECT_NEAR(a.front, b.front, 1e-14) << r;
    EXPECT_NEAR(a.back, b.back, 1e-14) << r;
  }
}

TEST(ExactIntegrator, SeriesTiersAgreeWhereTheyMeet) {
  // The centred series' tiers switch at S = 1/16 (degree 6 to 9, render/exact_kernel.h);
  // each side is within its proven bound (<= 1.1e-13 relative), and 1/64 lies inside a tier.
  for (double edge : {1.0 / 64.0, 1.0 / 16.0}) {
    for (double r : {0.0, 0.5, 1.0, 2.0, 1e6}) {
      const double below = 2.0 * edge, above = 2.0 * std::nextafter(edge, 1.0);
      const PieceWeights a = integrateLinearPiece(below / (1 + r), below * r / (1 + r));
      const PieceWeights b = integrateLinearPiece(above / (1 + r), above * r / (1 + r));
      EXPECT_NEAR(a.front, b.front, 2.5e-13 * a.front) << edge << " " << r;
      EXPECT_NEAR(a.back, b.back, 2.5e-13 * a.back) << edge << " " << r;
      EXPECT_NEAR(a.transmittance, b.transmittance, 1e-15) << edge << " " << r;
    }
  }
}

TEST(ExactIntegrator, NearlyEqualExtinctionMatchesTheConstantForm) {
  for (double tau : {1e-6, 0.3, 0.7, 1.0, 10.0, 1e3}) {
    // In long double, so that 1 − J and J − T keep their digits for small τ.
    const long double lt = tau, lj = -std::expm1(-lt) / lt;
    const double j1 = double(1.0L - lj), jt = double(lj - std::exp(-lt));
    for (double rel : {1e-15, -1e-15, 1e-11, -1e-11}) {
      const PieceWeights w = integrateLinearPiece(tau, tau * (1 + rel));
      EXPECT_NEAR(w.front, j1, 1e-10 * j1) << tau << " " << rel;
      EXPECT_NEAR(w.back, jt, 1e-10 * jt) << tau << " " << rel;
    }
  }
}

// The weights by the power series of exp(−τ(u)) about u = 0 in long double, 80 terms:
// exp(−τ(u)) = Σ q(m)·uᵐ, (m+1)·q(m+1) = −(τf·q(m) + 2b·q(m−1)), front = −Σ_{m>=1} q(m)/(m+1),
// back = −Σ_{m>=1} q(m)·m/(m+1) (no cancellation: the first-order terms are >= S/3). A
// reference for depths up to ~1, to ~1e-18.
PieceWeights seriesAboutZero(double tauFront, double tauBack) {
  const long double tf = tauFront, twoB = (long double)tauBack - tf;
  long double prev = 1.0L, q = -tf, front = 0.0L, back = 0.0L;
  for (int m = 1; m < 80; ++m) {
    front -= q / (m + 1);
    back -= q * m / (m + 1);
    const long double next = -(tf * q + twoB * prev) / (m + 1);
    prev = q;
    q = next;
  }
  return {double(front), double(back), double(1.0L - front - back)};
}

// The proven bound of the centred series (exact_integrator.cpp): front and back within
// 1.1e-13 relative of the true weights, plus rounding, in both tiers.
TEST(ExactIntegrator, CentredSeriesMeetsItsBound) {
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> unit01(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    // Depths up to the series' limit, the shape from τb = 0 to τf = 0, some tiny.
    const double depth =
        kCentredSeriesDepth * (trial % 4 == 0 ? std::pow(unit01(rng), 8.0) : unit01(rng));
    const double share = trial % 7 == 0 ? double(trial % 2) : unit01(rng);
    const double tf = 2.0 * depth * share, tb = 2.0 * depth * (1.0 - share);
    const PieceWeights got = integrateLinearPiece(tf, tb);
    const PieceWeights want = seriesAboutZero(tf, tb);
    if (want.front + want.back == 0.0) continue;
    const double ef = std::abs(got.front - want.front) / want.front;
    const double eb = std::abs(got.back - want.back) / want.back;
    worst = std::max({worst, ef, eb});
    ASSERT_LE(ef, 2e-13) << tf << " " << tb;
    ASSERT_LE(eb, 2e-13) << tf << " " << tb;
    ASSERT_NEAR(got.transmittance, std::exp(-depth), 4e-16);
  }
  EXPECT_GT(worst, 0.0);  // the two series are different computations
}

TEST(ExactIntegrator, PieceWeightsAreFiniteAndOrderedFromZeroToHugeDepths) {
  // front >= back/2 (the lemma of the centred series' proof) and front + back = 1 − T.
  for (double depth = 0.0; depth <= 1e3; depth = depth == 0.0 ? 1e-300 : depth * 3.7) {
    for (double share : {0.0, 1e-9, 0.25, 0.5, 0.9, 1.0}) {
      const PieceWeights w = integrateLinearPiece(2 * depth * share, 2 * depth * (1 - share));
      ASSERT_TRUE(std::isfinite(w.front) && std::isfinite(w.back)) << depth << " " << share;
      EXPECT_GE(w.front, 0.5 * w.back * (1 - 1e-12)) << depth << " " << share;
      EXPECT_NEAR(w.front + w.back, -std::expm1(-depth), 1e-15 * (1 + depth)) << depth;
    }
  }
}

// A random transfer function with steps and zero runs, and a ray's chain of crossings:
// each enters with the scalar the last one left with (a shared face), now and then a gap.
struct RayChain {
  TransferFunction tf;
  std::vector<Segment> segs;
};
RayChain randomChain(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit01(0.0, 1.0);
  std::vector<ColorKnot> ck;
  std::vector<OpacityKnot> ok;
  double s = 0.0;
  for (int k = 0; k < 6; ++k) {
    if (k > 0 && rng() % 4 != 0) s += unit01(rng);
    ck.push_back({s, {unit01(rng), unit01(rng), unit01(rng)}});
  }
  s = 0.0;
  for (int k = 0; k < 7; ++k) {
    if (k > 0 && rng() % 4 != 0) s += unit01(rng);
    ok.push_back({s, rng() % 5 == 0 ? 0.0 : unit01(rng)});
  }
  RayChain chain{TransferFunction(ck, ok), {}};
  const auto& knots = chain.tf.breakpoints();
  double scalar = -0.2 + 3.5 * unit01(rng), t = 0.0;
  for (int i = 0; i < 200; ++i) {
    // A short step, sometimes exactly onto a knot, sometimes constant, sometimes a gap.
    double next = scalar + 0.3 * (unit01(rng) - 0.5);
    if (rng() % 8 == 0) next = knots[rng() % knots.size()];
    if (rng() % 16 == 0) next = scalar;
    if (rng() % 16 == 0) scalar = -0.2 + 3.5 * unit01(rng);
    const double length = rng() % 10 == 0 ? 3.0 * unit01(rng) : 0.2 * unit01(rng);
    chain.segs.push_back({uint32_t(i), t, t + length, scalar, next});
    t += length, scalar = next;
  }
  return chain;
}

bool sameBits(const SegmentRadiance& a, const SegmentRadiance& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(ExactIntegrator, CursorGivesBitIdenticalResultsToTheSearch) {
  std::mt19937_64 rng(1812);
  for (int trial = 0; trial < 50; ++trial) {
    const RayChain chain = randomChain(rng);
    const ExactIntegrator exact(chain.tf, 0.3);
    ExactCursor cursor, stale;
    for (const Segment& seg : chain.segs) {
      const SegmentRadiance want = exact.integrate(seg);
      ASSERT_TRUE(sameBits(exact.integrate(seg, cursor), want)) << trial << " " << seg.tet;
      // Any cursor at all (a stale or foreign one) gives the same bits.
      stale.interval = uint32_t(rng() % 12);
      ASSERT_TRUE(sameBits(exact.integrate(seg, stale), want)) << trial << " " << seg.tet;
    }
  }
}

TEST(ExactIntegrator, CursorLeavesTheExitInterval) {
  // Knots at 0.2 and 0.6: intervals 0 (below 0.2), 1, 2 (above 0.6).
  const TransferFunction tf({{0.2, {1, 1, 1}}, {0.6, {1, 1, 1}}}, {{0.2, 0.1}, {0.6, 0.9}});
  const ExactIntegrator exact(tf, 1.0);
  ExactCursor cursor;
  exact.integrate({0, 0.0, 1.0, 0.1, 0.4}, cursor);
  EXPECT_EQ(cursor.interval, 1u);
  exact.integrate({0, 1.0, 2.0, 0.4, 0.9}, cursor);
  EXPECT_EQ(cursor.interval, 2u);
  exact.integrate({0, 2.0, 3.0, 0.9, 0.05}, cursor);
  EXPECT_EQ(cursor.interval, 0u);
}

// Every batch kernel this build has and this CPU runs (the portable one always).
std::vector<BatchIsa> supportedBatchIsas() {
  std::vector<BatchIsa> isas;
  for (BatchIsa isa : {BatchIsa::kBaseline, BatchIsa::kAvx2, BatchIsa::kAvx512})
    if (ExactIntegrator::batchIsaSupported(isa)) isas.push_back(isa);
  return isas;
}

// A transfer function with `knots` knots in each list, spread over [0, 3] (a ray chain's
// range), a step now and then: 2·knots + 1 intervals at most.
TransferFunction manyKnotTf(std::mt19937_64& rng, int knots) {
  std::uniform_real_distribution<double> unit01(0.0, 1.0);
  std::vector<ColorKnot> ck;
  std::vector<OpacityKnot> ok;
  for (int k = 0; k < knots; ++k) {
    const double s = 3.0 * (k + (k % 5 == 4 ? 0.0 : unit01(rng))) / knots;
    ck.push_back({s, {unit01(rng), unit01(rng), unit01(rng)}});
    ok.push_back({s + 0.5 / knots, rng() % 5 == 0 ? 0.0 : unit01(rng)});
  }
  std::sort(ck.begin(), ck.end(), [](auto& a, auto& b) { return a.s < b.s; });
  std::sort(ok.begin(), ok.end(), [](auto& a, auto& b) { return a.s < b.s; });
  return TransferFunction(ck, ok);
}

TEST(ExactIntegrator, BatchEqualsScalarBitForBitInEveryKernel) {
  const std::vector<BatchIsa> isas = supportedBatchIsas();
  ASSERT_EQ(isas.front(), BatchIsa::kBaseline);
  std::mt19937_64 rng(88);
  int lanesInKernel = 0, lanesScalar = 0, lanesOneKnot = 0;
  std::set<uint32_t> intervalCounts;
  for (int trial = 0; trial < 75; ++trial) {
    // Eight rays (lanes), each with its chain and cursor, stepped together, through the first
    // ray's transfer function or one with 3 intervals (the AVX2 kernel's one register), 7
    // (two; the AVX-512 kernel's one), 15 (four; two) or 25 (both kernels' memory gathers).
    std::vector<RayChain> rays;
    for (int i = 0; i < ExactIntegrator::kBatch; ++i) rays.push_back(randomChain(rng));
    const int knots[] = {0, 1, 3, 7, 12};
    const TransferFunction tf =
        trial % 5 == 0 ? rays[0].tf : manyKnotTf(rng, knots[trial % 5]);
    intervalCounts.insert(uint32_t(tf.breakpoints().size() + 1));
    const ExactIntegrator exact(tf, trial % 2 == 0 ? 0.4 : 0.05);
    const size_t kinds = isas.size();
    std::vector<std::array<ExactCursor, ExactIntegrator::kBatch>> batchCursor(kinds);
    std::vector<std::array<ExactCursor, ExactIntegrator::kBatch>> laneCursor(kinds + 1);
    std::array<ExactCursor, ExactIntegrator::kBatch> scalarCursor;
    for (size_t step = 0; step < rays[0].segs.size(); ++step) {
      Segment segs[ExactIntegrator::kBatch];
      for (int i = 0; i < ExactIntegrator::kBatch; ++i) segs[i] = rays[i].segs[step];
      if (step % 13 == 0) segs[step % 8].tExit = segs[step % 8].tEnter;  // an empty lane
      if (step % 17 == 0) segs[(step + 3) % 8].sExit = NAN;
      if (step % 19 == 0) segs[(step + 5) % 8].sEnter = -INFINITY;
      if (step % 23 == 0) batchCursor[step % kinds][(step + 1) % 8].interval = 1000;  // stale
      SegmentRadiance want[ExactIntegrator::kBatch];
      for (int i = 0; i < ExactIntegrator::kBatch; ++i) {
        const ExactCursor before = scalarCursor[i];
        want[i] = exact.integrate(segs[i], scalarCursor[i]);
        // The cursor kept (mostly one piece in its interval: the kernels' own lanes) or moved;
        // moved by one from a known interval (mostly one knot crossed: two pieces, also the
        // kernels' own).
        (before.interval == scalarCursor[i].interval ? lanesInKernel : lanesScalar) += 1;
        lanesOneKnot += before.interval < 1000 &&
                        (scalarCursor[i].interval == before.interval + 1 ||
                         scalarCursor[i].interval + 1 == before.interval);
      }
      // The form by field (the walk's packets), with every kernel and with the widest
      // (v = kinds: the call without one).
      ExactIntegrator::BatchLanes lanes;
      for (int i = 0; i < ExactIntegrator::kBatch; ++i) {
        lanes.tEnter[i] = segs[i].tEnter, lanes.tExit[i] = segs[i].tExit;
        lanes.sEnter[i] = segs[i].sEnter, lanes.sExit[i] = segs[i].sExit;
      }
      for (size_t v = 0; v <= kinds; ++v) {
        ExactIntegrator::BatchResult byField;
        if (v < kinds)
          exact.integrateBatch(isas[v], lanes, laneCursor[v].data(), byField);
        else
          exact.integrateBatch(lanes, laneCursor[v].data(), byField);
        for (int i = 0; i < ExactIntegrator::kBatch; ++i) {
          const SegmentRadiance got{{byField.red[i], byField.green[i], byField.blue[i]},
                                    byField.transmittance[i]};
          ASSERT_TRUE(sameBits(got, want[i])) << "by field, kernel " << v << " trial " << trial
                                              << " step " << step << " lane " << i;
          if (std::isfinite(segs[i].sEnter) && std::isfinite(segs[i].sExit) &&
              segs[i].length() > 0.0) {
            ASSERT_EQ(laneCursor[v][i].interval, scalarCursor[i].interval);
          }
        }
      }
      for (size_t v = 0; v < kinds; ++v) {
        SegmentRadiance out[ExactIntegrator::kBatch];
        exact.integrateBatch(isas[v], segs, batchCursor[v].data(), out);
        for (int i = 0; i < ExactIntegrator::kBatch; ++i) {
          ASSERT_TRUE(sameBits(out[i], want[i]))
              << "kernel " << int(isas[v]) << " trial " << trial << " step " << step << " lane "
              << i << ": " << out[i].color.r << " " << out[i].transmittance << " against "
              << want[i].color.r << " " << want[i].transmittance;
          if (std::isfinite(segs[i].sEnter) && std::isfinite(segs[i].sExit) &&
              segs[i].length() > 0.0) {
            ASSERT_EQ(batchCursor[v][i].interval, scalarCursor[i].interval);
          }
        }
      }
    }
  }
  // Every table size, and every kind of lane, many times.
  for (const uint32_t n : {3u, 7u, 15u, 25u}) EXPECT_EQ(intervalCounts.count(n), 1u) << n;
  EXPECT_GT(lanesInKernel, 10000);
  EXPECT_GT(lanesScalar, 10000);
  EXPECT_GT(lanesOneKnot, 5000);
}

TEST(ExactIntegrator, BatchUsesTheWidestSupportedKernel) {
  const ExactIntegrator exact(knottedTf(), 1.0);
  EXPECT_EQ(exact.batchIsa(), supportedBatchIsas().back());
}

TEST(ExactIntegrator, CompositorCarriesTheCursor) {
  std::mt19937_64 rng(5);
  const RayChain chain = randomChain(rng);
  const ExactIntegrator exact(chain.tf, 0.5);
  Compositor compositor(exact, 0.0);
  glm::dvec3 color(0.0);
  double trans = 1.0;
  for (const Segment& seg : chain.segs) {
    compositor.add(seg);
    const SegmentRadiance r = exact.integrate(seg);
    color += trans * r.color;
    trans *= r.transmittance;
  }
  EXPECT_EQ(compositor.color(), color);
  EXPECT_EQ(compositor.transmittance(), trans);
  EXPECT_EQ(compositor.integrated(), chain.segs.size());
}

TEST(ExactIntegrator, RejectsNonPositiveUnitDistance) {
  EXPECT_THROW(ExactIntegrator(knottedTf(), 0.0), std::invalid_argument);
  EXPECT_THROW(ExactIntegrator(knottedTf(), -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace tet
