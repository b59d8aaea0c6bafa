// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/exact_integrator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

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
// Error bound (proof). Keep the terms of degree 2j + l <= D in S (|b| <= S). The rest,
// R_D(S) = Σ_{2j+l > D} A(j,l)·S^{2j}·|b|^l <= Σ_{2j+l > D} A(j,l)·S^{2j+l}, is a sum of
// positive terms of degree >= D + 1 in S, so R_D(S) <= R_D(S₀)·(S/S₀)^{D+1} for S <= S₀; the
// R_D(S₀) below are the convergent positive series summed in exact rationals (mpmath, 40
// digits). Bounds on the true values, with τ(u) <= S and τ' >= 0 on [0, 1]:
//   back = ∫ u·τ'·e^{−τ} du >= e^{−S}·∫ u·τ' du = e^{−S}·(S/2 + b/6) >= e^{−S}·S/3;
//   front >= back/2: the absorption density τ'(u)·e^{−τ(u)} is u·g(u) with g = (τf/u + 2b)
//   ·e^{−τ} >= 0 and non-increasing (τ' = τf + 2b·u >= 0 on [0, 1], τf >= 0), so with
//   h(u) = (1 − u)·u − u²/2 and W(x) = ∫₀ˣ h = x²(1 − x)/2 >= 0, integrating by parts,
//   front − back/2 = ∫ h·g du = [W·g]₀¹ + ∫ W·(−dg) >= 0 (W(1) = 0, W(x)·g(x) → 0 at 0).
// The truncation changes back by H·R_D(S), so relative to back by at most
// 3·e^{S/2}·R_D(S)/S <= 3·e^{S₀/2}·R_D(S₀)/S₀; front = (1 − T) − back by the same absolute
// amount, at most twice that relative; 1 − T and T not at all. Two tiers:
//   thin:  S <= 1/16, D = 6 (15 coefficients): R = 1.12e-15, back 5.5e-14, front 1.1e-13;
//   thick: S <= 0.4,  D = 9 (29 coefficients): R = 6.13e-15, back 5.6e-14, front 1.1e-13.
// expm1(r)/r, r = −S/2, by its Taylor polynomial to r^8 (thin, |r| <= 1/32: remainder
// < 3e-18 relative) or r^12 (thick, |r| <= 0.2: < 1e-18). Rounding adds a few ulp per step:
// each term is computed without cancellation, Σ|terms of Î − 1| <= S/6 + O(S²), and
// (Î − 1) − p >= S/3, so ~10 ulp in all. The bound is nearly attained where |b| = S (τf or τb
// zero): the mpmath test measures 1.4e-14 for front at S = 0.05, τf = 0 (bound there
// 2.9e-14), and <= 2.9e-14 of any colour channel over its whole grid.
constexpr double kThinDepth = 1.0 / 16.0;

// Σ c[k]·y^k by Estrin's scheme (pairs, then pairs of pairs in y², y⁴ …): a dependency
// chain of log₂ N multiply–adds instead of Horner's N.
template <size_t N>
inline double estrin(const std::array<double, N>& c, double y) {
  if constexpr (N == 1) {
    return c[0];
  } else {
    std::array<double, (N + 1) / 2> h;
    for (size_t i = 0; i < N / 2; ++i) h[i] = c[2 * i] + y * c[2 * i + 1];
    if constexpr (N % 2 == 1) h[N / 2] = c[N - 1];
    return estrin(h, y * y);
  }
}

// A(j, l) for 2j + l <= D, zero elsewhere and at (0, 0) (the 1 of Î is taken out). The
// products are exact in double (odd numbers up to 19!! over powers of 2), so each
// coefficient is rounded once, by the division.
template <int D>
constexpr std::array<std::array<double, D + 1>, D / 2 + 1> kCentred = [] {
  std::array<std::array<double, D + 1>, D / 2 + 1> a{};
  for (int j = 0; j <= D / 2; ++j) {
    for (int l = 0; l + 2 * j <= D; ++l) {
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

// P_l(x) = Σ_j A(j, l)·x^j over the j with 2j + l <= D only (no zero terms).
template <int D, int L>
inline double centredColumn(double x) {
  constexpr int n = (D - L) / 2 + 1;
  constexpr std::array<double, n> c = [] {
    std::array<double, n> v{};
    for (int j = 0; j < n; ++j) v[j] = kCentred<D>[j][L];
    return v;
  }();
  return estrin(c, x);
}

// Î − 1 = Σ_l b^l·P_l(S²).
template <int D, size_t... L>
inline double centredSum(double x, double b, std::index_sequence<L...>) {
  const std::array<double, D + 1> columns{centredColumn<D, int(L)>(x)...};
  return estrin(columns, b);
}

// 1/(k+1)!, k = 0 … N − 1: the Taylor coefficients of expm1(r)/r.
template <size_t N>
constexpr std::array<double, N> kExpm1OverR = [] {
  std::array<double, N> c{};
  double factorial = 1.0;  // exact: 13! < 2⁵³
  for (size_t k = 0; k < N; ++k) c[k] = 1.0 / (factorial *= double(k + 1));
  return c;
}();

// The weights by the centred series of degree D, for 0 <= S <= S₀ of its tier and |b| <= S,
// with expm1(r)/r to r^(E−1). No branch and a fixed number of operations, so that it
// vectorises across lanes; S = 0 gives {0, 0, 1} exactly.
template <int D, size_t E>
inline PieceWeights centredWeights(double depth, double b) {
  const double r = -0.5 * depth;
  const double p = r * estrin(kExpm1OverR<E>, r);  // H − 1
  const double h = 1.0 + p;
  const double sum = centredSum<D>(depth * depth, b, std::make_index_sequence<D + 1>());
  const double back = h * (sum - p);
  const double opacity = -p * (2.0 + p);
  return {opacity - back, back, h * h};
}
inline PieceWeights thinWeights(double depth, double b) { return centredWeights<6, 9>(depth, b); }
inline PieceWeights thickWeights(double depth, double b) { return centredWeights<9, 13>(depth, b); }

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
  // 1 − J = front >= (1 − T)/3 > 0.1 and J − T = back >= T·S/3, so the subtractions lose at
  // most a factor ~10 of J's precision (measured against mpmath: <= 5.8e-15).
  return {std::max(0.0, 1.0 - j), std::max(0.0, j - t), t};
}

// The three forms by total depth S: two branches, well predicted on real data (the crossings
// of a fine mesh are nearly all thin).
inline PieceWeights pieceWeights(double tauFront, double tauBack) {
  const double depth = 0.5 * (tauFront + tauBack);  // τ(1), exactly: σ linear in t
  const double b = 0.5 * (tauBack - tauFront);
  if (depth <= kThinDepth) return thinWeights(depth, b);
  if (depth <= kCentredSeriesDepth) return thickWeights(depth, b);
  return closedFormWeights(tauFront, tauBack, depth);
}

}  // namespace

PieceWeights integrateLinearPiece(double tauFront, double tauBack) {
  return pieceWeights(tauFront, tauBack);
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

// A crossing that contributes something: positive length and finite scalars (no
// short-circuit: three compares, one branch).
bool integrable(const Segment& seg) {
  return (seg.length() > 0.0) & std::isfinite(seg.sEnter) & std::isfinite(seg.sExit);
}

}  // namespace

inline SegmentRadiance ExactIntegrator::onePiece(const Interval& in, double sa, double sb,
                                                 double pieceLength) {
  const double sigmaA = std::max(0.0, in.sigma0 + (sa - in.s0) * in.sigmaSlope);
  const double sigmaB = std::max(0.0, in.sigma0 + (sb - in.s0) * in.sigmaSlope);
  if (sigmaA == 0.0 && sigmaB == 0.0) return {};  // transparent: T = 1, C = 0
  const PieceWeights w = pieceWeights(sigmaA * pieceLength, sigmaB * pieceLength);
  const glm::dvec3 ca = in.color0 + (sa - in.s0) * in.colorSlope;
  const glm::dvec3 cb = in.color0 + (sb - in.s0) * in.colorSlope;
  return {w.front * ca + w.back * cb, w.transmittance};
}

SegmentRadiance ExactIntegrator::integrate(const Segment& seg) const {
  ExactCursor unknown;
  return integrate(seg, unknown);
}

SegmentRadiance ExactIntegrator::integrate(const Segment& seg, ExactCursor& cursor) const {
  if (!integrable(seg)) return {};
  uint32_t k = cursor.interval;
  if (!(k < m_intervals.size() && holds(k, seg.sEnter, seg.sExit < seg.sEnter)))
    k = entryInterval(seg.sEnter, seg.sExit < seg.sEnter);
  // The exit in the entry interval (either way: going down the exit is below the entry,
  // so <= hi, going up above it, so >= lo): one piece, the common case.
  const Interval& first = m_intervals[k];
  if ((first.lo <= seg.sExit) & (seg.sExit <= first.hi)) {
    cursor.interval = k;
    return onePiece(first, seg.sEnter, seg.sExit, seg.length());
  }
  SegmentRadiance out;
  cursor.interval =
      forEachPiece(seg, k, [&](const Interval& in, double sa, double sb, double pieceLength) {
        const SegmentRadiance r = onePiece(in, sa, sb, pieceLength);
        out.color += out.transmittance * r.color;
        out.transmittance *= r.transmittance;
      });
  return out;
}

void ExactIntegrator::integrateBatch(const Segment* seg, ExactCursor* cursor,
                                     SegmentRadiance* out) const {
  // Lane arrays, gathered first (the only per-lane branches: the knot interval), then
  // computed on in loops over the lanes without branches: the scalar offsets from the
  // interval's base, the length, the interval's extinction and colour in local form.
  alignas(64) double sa[kBatch], sb[kBatch], len[kBatch], sigma0[kBatch], sigmaSlope[kBatch];
  alignas(64) double color0[3][kBatch], colorSlope[3][kBatch];
  alignas(64) double depth[kBatch], halfB[kBatch], front[kBatch], back[kBatch], trans[kBatch];
  alignas(64) double color[3][kBatch];
  bool simple[kBatch];
  auto clearLane = [&](int i) {
    simple[i] = false;
    sa[i] = sb[i] = len[i] = sigma0[i] = sigmaSlope[i] = 0.0;
    for (int c = 0; c < 3; ++c) color0[c][i] = colorSlope[c][i] = 0.0;
  };
  for (int i = 0; i < kBatch; ++i) {
    const Segment& s = seg[i];
    if (!integrable(s)) {
      clearLane(i);
      out[i] = {};
      continue;
    }
    uint32_t k = cursor[i].interval;
    if (!(k < m_intervals.size() && holds(k, s.sEnter, s.sExit < s.sEnter)))
      k = entryInterval(s.sEnter, s.sExit < s.sEnter);
    cursor[i].interval = k;
    const Interval& in = m_intervals[k];
    if (!((in.lo <= s.sExit) & (s.sExit <= in.hi))) {  // crosses a knot: the scalar path
      clearLane(i);
      out[i] = integrate(s, cursor[i]);
      continue;
    }
    simple[i] = true;
    sa[i] = s.sEnter - in.s0, sb[i] = s.sExit - in.s0, len[i] = s.length();
    sigma0[i] = in.sigma0, sigmaSlope[i] = in.sigmaSlope;
    for (int c = 0; c < 3; ++c) color0[c][i] = in.color0[c], colorSlope[c][i] = in.colorSlope[c];
  }
  // The lane loops: the same operations as onePiece(), in the same order (so the same
  // bits), no branches; a lane left empty above has zero depth and gives {0, 0, 1}. When a
  // lane is thicker than the thin tier, every lane is computed with both tiers and each
  // keeps the one onePiece() would use. Lanes too deep for the series (depth >
  // kCentredSeriesDepth) compute garbage here and are redone below.
  bool allThin = true;
  for (int i = 0; i < kBatch; ++i) {
    const double tauA = std::max(0.0, sigma0[i] + sa[i] * sigmaSlope[i]) * len[i];
    const double tauB = std::max(0.0, sigma0[i] + sb[i] * sigmaSlope[i]) * len[i];
    depth[i] = 0.5 * (tauA + tauB);
    halfB[i] = 0.5 * (tauB - tauA);
    allThin &= depth[i] <= kThinDepth;
  }
  for (int i = 0; i < kBatch; ++i) {
    const PieceWeights w = thinWeights(depth[i], halfB[i]);
    front[i] = w.front, back[i] = w.back, trans[i] = w.transmittance;
  }
  if (!allThin) {
    alignas(64) double thickFront[kBatch], thickBack[kBatch], thickTrans[kBatch];
    for (int i = 0; i < kBatch; ++i) {
      const PieceWeights w = thickWeights(depth[i], halfB[i]);
      thickFront[i] = w.front, thickBack[i] = w.back, thickTrans[i] = w.transmittance;
    }
    for (int i = 0; i < kBatch; ++i) {
      const bool thin = depth[i] <= kThinDepth;
      front[i] = thin ? front[i] : thickFront[i];
      back[i] = thin ? back[i] : thickBack[i];
      trans[i] = thin ? trans[i] : thickTrans[i];
    }
  }
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < kBatch; ++i)
      color[c][i] = front[i] * (color0[c][i] + sa[i] * colorSlope[c][i]) +
                    back[i] * (color0[c][i] + sb[i] * colorSlope[c][i]);
  for (int i = 0; i < kBatch; ++i) {
    if (!simple[i]) continue;
    if (depth[i] > kCentredSeriesDepth) {
      out[i] = integrate(seg[i], cursor[i]);
      continue;
    }
    out[i] = {{color[0][i], color[1][i], color[2][i]}, trans[i]};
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
