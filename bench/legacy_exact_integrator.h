// SPDX-License-Identifier: AGPL-3.0-or-later
// The exact integrator as it was before issue 18 (series about u = 0 with a data-dependent
// exit, a binary search per segment), kept as the
// baseline the benchmarks time the new one against (the old one in the same run).
// Header-only, namespace tet::legacy; it uses today's erfcx and dawson.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "render/exact_integrator.h"
#include "render/special_functions.h"

namespace tet::legacy {

class ExactIntegrator {
 public:
  /// Throws std::invalid_argument unless unitDistance is positive and finite.
  ExactIntegrator(const TransferFunction& tf, double unitDistance);
  /// Colour and transmittance of one segment; zero length or a non-finite scalar gives
  /// {0, 1}. Neither throws nor allocates.
  SegmentRadiance integrate(const Segment& seg) const;
  /// ∫ σ dt over the segment, exactly (trapezoids on the knot pieces): the optical depth,
  /// without the rounding of −log(T).
  double opticalDepth(const Segment& seg) const;

 private:
  // Calls f(interval, sa, sb, pieceLength) for each knot piece of the segment, in order.
  template <class F>
  void forEachPiece(const Segment& seg, F&& f) const;

  // Colour and extinction on one open interval between consecutive breakpoints, in the
  // local form v(s) = v0 + (s − s0)·slope (s0 = the interval's lower breakpoint, so large
  // scalar offsets cost no precision).
  struct Interval {
    double s0 = 0.0;
    glm::dvec3 color0{0.0}, colorSlope{0.0};
    double sigma0 = 0.0, sigmaSlope = 0.0;  // extinction α/u, per world length
  };
  size_t intervalAbove(double s) const;  // the interval [b(k−1), b(k)) holding s
  size_t intervalBelow(double s) const;  // the interval (b(k−1), b(k)] holding s

  std::vector<double> m_breaks;       // sorted distinct knot values
  std::vector<Interval> m_intervals;  // m_breaks.size() + 1, interval k below m_breaks[k]
};

namespace detail {

constexpr double kSqrtPi = 1.7724538509055160273;
// Below this total optical depth the weights come from the power series (no cancellation);
// above it from the closed forms, whose subtractions then lose at most a factor ~5.
constexpr double kSeriesDepth = 0.5;
constexpr int kSeriesTerms = 28;

// 1/(m+1)!, m/(m+1)! and 1/m!, indexed by the power m of u.
struct SeriesConstants {
  std::array<double, kSeriesTerms + 2> front{}, back{}, invFactorial{};
  SeriesConstants() {
    double f = 1.0;  // m!
    for (int m = 0; m < kSeriesTerms + 2; ++m) {
      if (m > 0) f *= m;
      invFactorial[m] = 1.0 / f;
      front[m] = 1.0 / (f * (m + 1));
      back[m] = m / (f * (m + 1));
    }
  }
};
inline const SeriesConstants kSeries;

// exp(−τ(u)) = Σ q(m)·uᵐ with τ(u) = τf·u + b·u², from f' = −τ'·f:
// (m+1)·q(m+1) = −(τf·q(m) + 2b·q(m−1)), q(0) = 1. Then, with J = Σ q(m)/(m+1) and
// T = Σ q(m), the weights are
//   front = 1 − J = −Σ_{m>=1} q(m)/(m+1),   back = J − T = −Σ_{m>=1} q(m)·m/(m+1),
// sums without the leading 1, so nothing cancels: their first-order terms τf/3 + τb/6 and
// τf/6 + τb/3 are >= S/3 and the rest is O(S²) with S <= 1/2. The recurrence runs on
// p(m) = m!·q(m), p(m+1) = −(τf·p(m) + 2b·m·p(m−1)), which keeps the division out of its
// dependency chain. Summed until the terms fall below 1e-16·S.
inline PieceWeights seriesWeights(double tauFront, double tauBack, double depth) {
  const double twoB = tauBack - tauFront;
  const double tauFront2 = tauFront * tauFront;
  const double tolerance = 1e-16 * depth;
  double pPrev = 1.0, p = -tauFront;  // p(m−1), p(m) at m = 1
  double front = 0.0, back = 0.0;
  // Two steps at a time, both from (p(m), p(m−1)), so that the dependency chain is one
  // multiply-add per two terms: p(m+2) = (τf² − 2b·(m+1))·p(m) + 2b·m·τf·p(m−1).
  for (int m = 1; m <= kSeriesTerms; m += 2) {
    const double twoBm = twoB * m;
    const double p1 = -tauFront * p - twoBm * pPrev;
    const double p2 = (tauFront2 - twoBm - twoB) * p + twoBm * tauFront * pPrev;
    front -= p * kSeries.front[m] + p1 * kSeries.front[m + 1];
    back -= p * kSeries.back[m] + p1 * kSeries.back[m + 1];
    if (std::abs(p1) * kSeries.invFactorial[m + 1] + std::abs(p2) * kSeries.invFactorial[m + 2] <
        tolerance)
      break;
    pPrev = p1;
    p = p2;
  }
  // T = 1 − (front + back): both sums are accurate and T >= e^−1/2 here, so this costs
  // no exponential and loses nothing.
  return {front, back, 1.0 - (front + back)};
}

}  // namespace detail
using detail::kSeries;
using detail::kSeriesDepth;
using detail::kSqrtPi;
using detail::seriesWeights;

inline PieceWeights integrateLinearPiece(double tauFront, double tauBack) {
  const double depth = 0.5 * (tauFront + tauBack);  // τ(1), exactly: σ linear in t
  if (!(depth > 0.0)) return {};
  if (depth <= kSeriesDepth) return seriesWeights(tauFront, tauBack, depth);
  const double t = std::exp(-depth);
  const double b = 0.5 * (tauBack - tauFront);
  double j;  // J = ∫₀¹ exp(−τ(u)) du
  if (std::abs(b) <= 1e-12 * depth) {
    // Constant extinction to 1e-12 relative: J's change with b is <= |b|/S² · S/(1 − e^−S).
    j = -std::expm1(-depth) / depth;
  } else if (b > 0.0) {
    // Completing the square, v = (τf + 2b·u)/(2√b): J = √π/(2√b)·[erfcx(vf) − T·erfcx(vb)]
    // (Williams & Max 1992, eq. 8 in erfcx form; both arguments >= 0).
    const double r = std::sqrt(b);
    j = kSqrtPi / (2.0 * r) * (erfcx(tauFront / (2.0 * r)) - t * erfcx(tauBack / (2.0 * r)));
  } else {
    // Extinction falling: J = [D(τf/(2√−b)) − T·D(τb/(2√−b))]/√−b with Dawson's D
    // (Moreland & Angel 2004).
    const double r = std::sqrt(-b);
    j = (dawson(tauFront / (2.0 * r)) - t * dawson(tauBack / (2.0 * r))) / r;
  }
  // C = cf·(1 − J) + cb·(J − T): integration by parts of ∫ c·τ'·exp(−τ) du.
  return {std::max(0.0, 1.0 - j), std::max(0.0, j - t), t};
}

inline ExactIntegrator::ExactIntegrator(const TransferFunction& tf, double unitDistance) {
  if (!(unitDistance > 0.0) || !std::isfinite(unitDistance)) {
    std::ostringstream msg;
    msg << "unit distance " << unitDistance << " must be positive";
    throw std::invalid_argument(msg.str());
  }
  const double invUnit = 1.0 / unitDistance;
  m_breaks = tf.breakpoints();
  const auto& ck = tf.colorKnots();
  const auto& ok = tf.opacityKnots();
  m_intervals.resize(m_breaks.size() + 1);
  for (size_t k = 0; k < m_intervals.size(); ++k) {
    Interval& in = m_intervals[k];
    in.s0 = k == 0 ? m_breaks.front() : m_breaks[k - 1];
    // The knot segment of each list that covers the open interval above s0: the last knot
    // at or below s0 and the next one (no knot lies strictly inside the interval).
    const bool below = k == 0;
    auto linear = [&](const auto& knots, auto value, auto& v0, auto& slope) {
      using Knot = std::decay_t<decltype(knots[0])>;
      if (below || in.s0 < knots.front().s) {
        v0 = knots.front().*value;
        slope = {};
        return;
      }
      auto hi = std::upper_bound(knots.begin(), knots.end(), in.s0,
                                 [](double v, const Knot& kn) { return v < kn.s; });
      if (hi == knots.end()) {
        v0 = knots.back().*value;
        slope = {};
        return;
      }
      const auto lo = hi - 1;
      slope = ((*hi).*value - (*lo).*value) / (hi->s - lo->s);
      v0 = (*lo).*value + (in.s0 - lo->s) * slope;
    };
    linear(ck, &ColorKnot::rgb, in.color0, in.colorSlope);
    linear(ok, &OpacityKnot::alpha, in.sigma0, in.sigmaSlope);
    in.sigma0 *= invUnit;
    in.sigmaSlope *= invUnit;
  }
}

inline size_t ExactIntegrator::intervalAbove(double s) const {
  return size_t(std::upper_bound(m_breaks.begin(), m_breaks.end(), s) - m_breaks.begin());
}

inline size_t ExactIntegrator::intervalBelow(double s) const {
  return size_t(std::lower_bound(m_breaks.begin(), m_breaks.end(), s) - m_breaks.begin());
}

template <class F>
void ExactIntegrator::forEachPiece(const Segment& seg, F&& f) const {
  const double length = seg.length();
  const double sEnter = seg.sEnter, sExit = seg.sExit;
  if (!(length > 0.0) || !std::isfinite(sEnter) || !std::isfinite(sExit)) return;
  if (sExit == sEnter) {
    f(m_intervals[intervalAbove(sEnter)], sEnter, sEnter, length);
    return;
  }
  // Walk the knot intervals the scalar passes, in the ray's direction; t is linear in s,
  // so only the first interval needs a search.
  const double tPerS = length / (sExit - sEnter);
  double s = sEnter, t = 0.0;
  if (sExit > sEnter) {
    for (size_t k = intervalAbove(sEnter);; ++k) {
      const bool last = k >= m_breaks.size() || !(m_breaks[k] < sExit);
      const double sNext = last ? sExit : m_breaks[k];
      const double tNext = last ? length : (sNext - sEnter) * tPerS;
      f(m_intervals[k], s, sNext, tNext - t);
      if (last) break;
      s = sNext, t = tNext;
    }
  } else {
    for (size_t k = intervalBelow(sEnter);; --k) {
      const bool last = k == 0 || !(m_breaks[k - 1] > sExit);
      const double sNext = last ? sExit : m_breaks[k - 1];
      const double tNext = last ? length : (sNext - sEnter) * tPerS;
      f(m_intervals[k], s, sNext, tNext - t);
      if (last) break;
      s = sNext, t = tNext;
    }
  }
}

inline SegmentRadiance ExactIntegrator::integrate(const Segment& seg) const {
  SegmentRadiance out;
  forEachPiece(seg, [&](const Interval& in, double sa, double sb, double pieceLength) {
    const double sigmaA = std::max(0.0, in.sigma0 + (sa - in.s0) * in.sigmaSlope);
    const double sigmaB = std::max(0.0, in.sigma0 + (sb - in.s0) * in.sigmaSlope);
    if (sigmaA == 0.0 && sigmaB == 0.0) return;  // transparent: T = 1, C = 0
    const PieceWeights w = integrateLinearPiece(sigmaA * pieceLength, sigmaB * pieceLength);
    const glm::dvec3 ca = in.color0 + (sa - in.s0) * in.colorSlope;
    const glm::dvec3 cb = in.color0 + (sb - in.s0) * in.colorSlope;
    out.color += out.transmittance * (w.front * ca + w.back * cb);
    out.transmittance *= w.transmittance;
  });
  return out;
}

inline double ExactIntegrator::opticalDepth(const Segment& seg) const {
  double depth = 0.0;
  forEachPiece(seg, [&](const Interval& in, double sa, double sb, double pieceLength) {
    const double sigmaA = std::max(0.0, in.sigma0 + (sa - in.s0) * in.sigmaSlope);
    const double sigmaB = std::max(0.0, in.sigma0 + (sb - in.s0) * in.sigmaSlope);
    depth += 0.5 * (sigmaA + sigmaB) * pieceLength;
  });
  return depth;
}

}  // namespace tet::legacy
