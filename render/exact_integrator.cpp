// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/exact_integrator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "render/special_functions.h"

namespace tet {
namespace {

constexpr double kSqrtPi = 1.7724538509055160273;

// The centred series. With u = ½ + v, τ(½ + v) = τ(½) + S·v + b·v² (τ'(½) = τf + b = S, the
// mean rate) and τ(½) = S/2 − b/4, so J = e^{−S/2}·Î with
//   Î = e^{b/4}·∫_{−½}^{½} e^{−S·v − b·v²} dv = ∫_{−½}^{½} cosh(S·v)·e^{b·(¼ − v²)} dv
// (the odd part of e^{−S·v} integrates to zero). Expanding both exponentials,
//   Î = Σ_{j,l >= 0} A(j,l)·S^{2j}·b^l,  A(j,l) = ∫ v^{2j}·(¼ − v²)^l dv / ((2j)!·l!)
//     = 2^{−(2j+2l+1)} / ((2j)!·Π_{i=0}^{l} (j + ½ + i))           (a Beta integral),
// every A(j,l) > 0 and A(0,0) = 1. With H = e^{−S/2} and p = H − 1 = expm1(−S/2):
//   T = H², 1 − T = −p·(2 + p), back = J − T = H·(Î − H) = H·((Î − 1) − p),
//   front = (1 − T) − back.
// No step cancels: Î − 1 = b/6 + S²/24 + … and −p = S/2 − …, so (Î − 1) − p = S/2 + b/6 + …
// >= S/3 (|b| <= S) while its parts are <= S/2 + S/6 in size; and front >= back/2 (below),
// so front >= (1 − T)/3.
//
// Error bound (proof). Keep the terms of degree 2j + l <= kCentredDegree = 9 in S (|b| <= S):
// 29 coefficients. The rest, R(S) = Σ_{2j+l >= 10} A(j,l)·S^{2j}·|b|^l <= Σ A(j,l)·S^{2j+l},
// is a sum of positive terms of degree >= 10 in S, so R(S) <= R(S₀)·(S/S₀)^10 for S <= S₀ =
// kCentredSeriesDepth = 0.4, and R(0.4) = 6.13e-15 (the convergent positive series summed
// in exact rationals, mpmath, 40 digits). Bounds on the true values, with τ(u) <= S and
// τ' >= 0 on [0, 1]:
//   back = ∫ u·τ'·e^{−τ} du >= e^{−S}·∫ u·τ' du = e^{−S}·(S/2 + b/6) >= e^{−S}·S/3;
//   front >= back/2: the absorption density τ'(u)·e^{−τ(u)} is u·g(u) with g = (τf/u + 2b)
//   ·e^{−τ} non-increasing, and ∫ ((1 − u)·u − u²/2)·g du >= 0 for every such g >= 0
//   because the weight's integral from 0 to x, x²(1 − x)/2, is >= 0 (second mean value
//   theorem).
// The truncation changes back by H·R(S), so relative to back by at most
//   3·e^{S/2}·R(S)/S <= 3·e^{0.2}·R(0.4)/0.4 = 5.6e-14,
// front = (1 − T) − back by the same absolute amount, at most 2·5.6e-14 = 1.1e-13 relative,
// 1 − T and T not at all. Rounding adds a few ulp per step: each term is computed without
// cancellation, Σ|terms of Î − 1| <= S/6 + O(S²), and (Î − 1) − p >= S/3, so ~10 ulp in all
// (the mpmath test measures it: <= 1e-15 of each weight).
constexpr int kCentredDegree = 9;
constexpr int kMaxJ = kCentredDegree / 2;  // powers S^{2j}, j = 0 … 4
constexpr int kMaxL = kCentredDegree;      // powers b^l, l = 0 … 9

// A(j,l) for 2j + l <= 9, zero elsewhere and at (0, 0) (the 1 of Î is taken out). The
// products are exact in double (odd numbers up to 19!! over powers of 2), so each
// coefficient is rounded once, by the division.
constexpr std::array<std::array<double, kMaxL + 1>, kMaxJ + 1> kCentred = [] {
  std::array<std::array<double, kMaxL + 1>, kMaxJ + 1> a{};
  for (int j = 0; j <= kMaxJ; ++j) {
    for (int l = 0; l + 2 * j <= kCentredDegree; ++l) {
      if (j == 0 && l == 0) continue;
      double denominator = 1.0;
      for (int k = 2; k <= 2 * j; ++k) denominator *= k;
      for (int i = 0; i <= l; ++i) denominator *= j + 0.5 + i;
      double power = 1.0;
      for (int k = 0; k < 2 * j + 2 * l + 1; ++k) power *= 0.5;
      a[j][l] = power / denominator;
    }
  }
  return a;
}();

// The weights by the centred series, for 0 <= S <= kCentredSeriesDepth and |b| <= S. No
// branch and a fixed number of operations, so that it vectorises across lanes; S = 0 gives
// {0, 0, 1} exactly.
inline PieceWeights centredWeights(double depth, double b) {
  const double r = -0.5 * depth;
  const double p = r * expm1OverR(r);  // H − 1
  const double h = 1.0 + p;
  const double x = depth * depth;
  std::array<double, kMaxJ + 1> xp;
  xp[0] = 1.0;
  for (int j = 1; j <= kMaxJ; ++j) xp[j] = xp[j - 1] * x;
  // Î − 1 = Σ_l b^l·P_l(S²), the P_l as dot products and the b^l by Horner from the top.
  double sum = 0.0;
  for (int l = kMaxL; l >= 0; --l) {
    double pl = 0.0;
    for (int j = 0; j <= kMaxJ; ++j) pl += kCentred[j][l] * xp[j];
    sum = sum * b + pl;
  }
  const double back = h * (sum - p);
  const double opacity = -p * (2.0 + p);
  return {opacity - back, back, h * h};
}

// Williams & Max's closed form, for S > kCentredSeriesDepth.
PieceWeights closedFormWeights(double tauFront, double tauBack, double depth) {
  const double t = std::exp(-depth);
  const double b = 0.5 * (tauBack - tauFront);
  double j;  // J = ∫₀¹ exp(−τ(u)) du
  if (std::abs(b) <= 1e-15 * depth) {
    // Constant extinction to 1e-15 relative: ∂J/∂b = ∫ (u − u²)·e^{−τ} du <= J/4·e^{|b|/4}.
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
  // C = cf·(1 − J) + cb·(J − T): integration by parts of ∫ c·τ'·exp(−τ) du. At S > 0.4,
  // 1 − J >= 0.15 and J − T >= T·S/3, so the subtractions lose at most a factor ~5.
  return {std::max(0.0, 1.0 - j), std::max(0.0, j - t), t};
}

}  // namespace

PieceWeights integrateLinearPiece(double tauFront, double tauBack) {
  const double depth = 0.5 * (tauFront + tauBack);  // τ(1), exactly: σ linear in t
  if (!(depth > 0.0)) return {};
  if (depth <= kCentredSeriesDepth) return centredWeights(depth, 0.5 * (tauBack - tauFront));
  return closedFormWeights(tauFront, tauBack, depth);
}

ExactIntegrator::ExactIntegrator(const TransferFunction& tf, double unitDistance) {
  if (!(unitDistance > 0.0) || !std::isfinite(unitDistance)) {
    std::ostringstream msg;
    msg << "unit distance " << unitDistance << " must be positive";
    throw std::invalid_argument(msg.str());
  }
  const double invUnit = 1.0 / unitDistance;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  m_breaks = tf.breakpoints();
  const auto& ck = tf.colorKnots();
  const auto& ok = tf.opacityKnots();
  m_intervals.resize(m_breaks.size() + 1);
  for (size_t k = 0; k < m_intervals.size(); ++k) {
    Interval& in = m_intervals[k];
    in.lo = k == 0 ? -kInf : m_breaks[k - 1];
    in.hi = k == m_breaks.size() ? kInf : m_breaks[k];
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

uint32_t ExactIntegrator::entryInterval(double s, bool down) const {
  const auto at = down ? std::lower_bound(m_breaks.begin(), m_breaks.end(), s)
                       : std::upper_bound(m_breaks.begin(), m_breaks.end(), s);
  return uint32_t(at - m_breaks.begin());
}

template <class F>
uint32_t ExactIntegrator::forEachPiece(const Segment& seg, uint32_t k, F&& f) const {
  const double length = seg.length();
  const double sEnter = seg.sEnter, sExit = seg.sExit;
  // The common case: the exit in the entry interval (closed at the exit's side), one piece.
  const Interval& first = m_intervals[k];
  if (sExit < sEnter ? !(sExit < first.lo) : !(sExit > first.hi)) {
    f(first, sEnter, sExit, length);
    return k;
  }
  // Walk the knot intervals the scalar passes, in the ray's direction; t is linear in s.
  const double tPerS = length / (sExit - sEnter);
  double s = sEnter, t = 0.0;
  if (sExit > sEnter) {
    for (;; ++k) {
      const bool last = k >= m_breaks.size() || !(m_breaks[k] < sExit);
      const double sNext = last ? sExit : m_breaks[k];
      const double tNext = last ? length : (sNext - sEnter) * tPerS;
      f(m_intervals[k], s, sNext, tNext - t);
      if (last) return k;
      s = sNext, t = tNext;
    }
  }
  for (;; --k) {
    const bool last = k == 0 || !(m_breaks[k - 1] > sExit);
    const double sNext = last ? sExit : m_breaks[k - 1];
    const double tNext = last ? length : (sNext - sEnter) * tPerS;
    f(m_intervals[k], s, sNext, tNext - t);
    if (last) return k;
    s = sNext, t = tNext;
  }
}

namespace {

// A crossing that contributes something: positive length and finite scalars.
bool integrable(const Segment& seg) {
  return seg.length() > 0.0 && std::isfinite(seg.sEnter) && std::isfinite(seg.sExit);
}

}  // namespace

SegmentRadiance ExactIntegrator::integrate(const Segment& seg) const {
  ExactCursor unknown;
  return integrate(seg, unknown);
}

SegmentRadiance ExactIntegrator::integrate(const Segment& seg, ExactCursor& cursor) const {
  SegmentRadiance out;
  if (!integrable(seg)) return out;
  const bool down = seg.sExit < seg.sEnter;
  uint32_t k = cursor.interval;
  if (!(k < m_intervals.size() && holds(k, seg.sEnter, down))) k = entryInterval(seg.sEnter, down);
  cursor.interval =
      forEachPiece(seg, k, [&](const Interval& in, double sa, double sb, double pieceLength) {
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

void ExactIntegrator::integrateBatch(const Segment* seg, ExactCursor* cursor,
                                     SegmentRadiance* out) const {
  // Lane arrays: the optical depths and end colours of the lanes that are one piece.
  alignas(64) double tauA[kBatch], tauB[kBatch];
  alignas(64) double colorA[3][kBatch], colorB[3][kBatch];
  alignas(64) double front[kBatch], back[kBatch], trans[kBatch], depth[kBatch];
  bool simple[kBatch];
  for (int i = 0; i < kBatch; ++i) {
    simple[i] = false;
    tauA[i] = tauB[i] = 0.0;
    for (int c = 0; c < 3; ++c) colorA[c][i] = colorB[c][i] = 0.0;
    const Segment& s = seg[i];
    if (!integrable(s)) {
      out[i] = {};
      continue;
    }
    const bool down = s.sExit < s.sEnter;
    uint32_t k = cursor[i].interval;
    if (!(k < m_intervals.size() && holds(k, s.sEnter, down))) k = entryInterval(s.sEnter, down);
    const Interval& in = m_intervals[k];
    if (down ? s.sExit < in.lo : s.sExit > in.hi) {  // crosses a knot: the scalar path
      cursor[i].interval = k;
      out[i] = integrate(s, cursor[i]);
      continue;
    }
    cursor[i].interval = k;
    simple[i] = true;
    const double length = s.length();
    const double sa = s.sEnter - in.s0, sb = s.sExit - in.s0;
    tauA[i] = std::max(0.0, in.sigma0 + sa * in.sigmaSlope) * length;
    tauB[i] = std::max(0.0, in.sigma0 + sb * in.sigmaSlope) * length;
    for (int c = 0; c < 3; ++c) {
      colorA[c][i] = in.color0[c] + sa * in.colorSlope[c];
      colorB[c][i] = in.color0[c] + sb * in.colorSlope[c];
    }
  }
  // The lane loop: the same operations as integrate() on one piece, no branches. Lanes
  // too deep for the series (depth > kCentredSeriesDepth) compute garbage here and are
  // redone below.
  for (int i = 0; i < kBatch; ++i) {
    depth[i] = 0.5 * (tauA[i] + tauB[i]);
    const PieceWeights w = centredWeights(depth[i], 0.5 * (tauB[i] - tauA[i]));
    front[i] = w.front, back[i] = w.back, trans[i] = w.transmittance;
  }
  for (int i = 0; i < kBatch; ++i) {
    if (!simple[i]) continue;
    if (depth[i] > kCentredSeriesDepth) {
      out[i] = integrate(seg[i], cursor[i]);
      continue;
    }
    for (int c = 0; c < 3; ++c) out[i].color[c] = front[i] * colorA[c][i] + back[i] * colorB[c][i];
    out[i].transmittance = trans[i];
  }
}

double ExactIntegrator::opticalDepth(const Segment& seg) const {
  double depth = 0.0;
  if (!integrable(seg)) return depth;
  const bool down = seg.sExit < seg.sEnter;
  forEachPiece(seg, entryInterval(seg.sEnter, down),
               [&](const Interval& in, double sa, double sb, double pieceLength) {
                 const double sigmaA = std::max(0.0, in.sigma0 + (sa - in.s0) * in.sigmaSlope);
                 const double sigmaB = std::max(0.0, in.sigma0 + (sb - in.s0) * in.sigmaSlope);
                 depth += 0.5 * (sigmaA + sigmaB) * pieceLength;
               });
  return depth;
}

}  // namespace tet
