// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/exact_integrator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "render/exact_kernel.h"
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
// expm1(r)/r, r = −S/2, by its Taylor polynomial to r^7 (thin, |r| <= 1/32: remainder
// <= |r|^8/9!·(1 + |r|) < 2.5e-18 relative) or r^12 (thick, |r| <= 0.2: < 1e-18). Rounding
// adds a few ulp per step: each term is computed without cancellation, Σ|terms of Î − 1| <=
// S/6 + O(S²), and (Î − 1) − p >= S/3, so ~10 ulp in all. The bound is nearly attained where
// |b| = S (τf or τb zero): the mpmath test measures 1.4e-14 for front at S = 0.05, τf = 0
// (bound there 2.9e-14), and <= 2.9e-14 of any colour channel over its whole grid. A colour
// channel, front·c(sa) + back·c(sb), is computed rearranged as (front + back)·c0 +
// (front·da + back·db)·m (c = c0 + (s − s0)·m on the interval, da, db >= 0 where m ≠ 0): the
// same positive weights, rounded like evaluating c at the ends, a few ulp of c0 and |da·m|.
// The code is centredWeights, thinWeights and thickWeights in render/exact_kernel.h (shared
// with the batch kernels).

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
// of a fine mesh are nearly all thin). A third tier below S = 1/64 (degree 5, 3.4e-14) was
// slower on wave_64: it changes between consecutive crossings of a ray 11% of the time, and
// the mispredictions cost more than its 4 fewer coefficients save.
inline PieceWeights pieceWeights(const PieceDepths& d) {
  if (d.depth <= kThinDepth) return thinWeights(d.depth, d.halfB);
  if (d.depth <= kCentredSeriesDepth) return thickWeights(d.depth, d.halfB);
  return closedFormWeights(d.tauA, d.tauB, d.depth);
}

// Colour and transmittance of one knot piece [sa, sb] of the interval. The batch body
// (exact_kernel.h) does the same operations in the same order. Inlined into the cursor's hit
// path (GCC would otherwise call it: a second call per crossing).
[[gnu::always_inline]] inline SegmentRadiance onePiece(const ExactIntegrator::Interval& in,
                                                       double sa, double sb, double pieceLength) {
  if (in.transparent) return {};
  const double da = sa - in.s0, db = sb - in.s0;
  const PieceWeights w = pieceWeights(pieceDepths(in.sigma0, in.sigmaSlope, da, db, pieceLength));
  const double opacity = w.front + w.back;
  const double along = pieceAlong(w.front, w.back, da, db);
  return {{pieceChannel(opacity, along, in.color0[0], in.colorSlope[0]),
           pieceChannel(opacity, along, in.color0[1], in.colorSlope[1]),
           pieceChannel(opacity, along, in.color0[2], in.colorSlope[2])},
          w.transmittance};
}

// A crossing that contributes something: positive length and finite scalars (no
// short-circuit: three compares, one branch).
bool integrable(const Segment& seg) {
  return (seg.length() > 0.0) & std::isfinite(seg.sEnter) & std::isfinite(seg.sExit);
}

}  // namespace

PieceWeights integrateLinearPiece(double tauFront, double tauBack) {
  return pieceWeights({tauFront, tauBack, 0.5 * (tauFront + tauBack), 0.5 * (tauBack - tauFront)});
}

ExactIntegrator::ExactIntegrator(const TransferFunction& tf, double unitDistance) {
  if (!(unitDistance > 0.0) || !std::isfinite(unitDistance)) {
    std::ostringstream msg;
    msg << "unit distance " << unitDistance << " must be positive";
    throw std::invalid_argument(msg.str());
  }
  const double invUnit = 1.0 / unitDistance;
  constexpr double kMax = std::numeric_limits<double>::max();
  m_breaks = tf.breakpoints();
  const auto& ck = tf.colorKnots();
  const auto& ok = tf.opacityKnots();
  m_intervals.resize(m_breaks.size() + 1);
  m_intervalCount = uint32_t(m_intervals.size());
  for (size_t k = 0; k < m_intervals.size(); ++k) {
    Interval& in = m_intervals[k];
    in.lo = k == 0 ? -kMax : m_breaks[k - 1];
    in.hi = k == m_breaks.size() ? kMax : m_breaks[k];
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
    glm::dvec3 color0, colorSlope;
    linear(ck, &ColorKnot::rgb, color0, colorSlope);
    for (int c = 0; c < 3; ++c) in.color0[c] = color0[c], in.colorSlope[c] = colorSlope[c];
    linear(ok, &OpacityKnot::alpha, in.sigma0, in.sigmaSlope);
    in.sigma0 *= invUnit;
    in.sigmaSlope *= invUnit;
    in.transparent = in.sigma0 == 0.0 && in.sigmaSlope == 0.0;
  }
  const uint32_t stride = (m_intervalCount + kBatch - 1) / kBatch * kBatch;
  m_fields.assign(size_t(Tables::kFields) * stride, 0.0);
  for (uint32_t k = 0; k < m_intervalCount; ++k) {
    const Interval& in = m_intervals[k];
    const double row[Tables::kFields] = {
        in.lo,           in.hi,        in.s0,        in.sigma0,        in.sigmaSlope,
        in.color0[0],    in.color0[1], in.color0[2], in.colorSlope[0], in.colorSlope[1],
        in.colorSlope[2]};
    for (int f = 0; f < Tables::kFields; ++f) m_fields[size_t(f) * stride + k] = row[f];
  }
  for (const BatchIsa isa : {BatchIsa::kAvx2, BatchIsa::kAvx512})
    if (batchIsaSupported(isa)) m_batchIsa = isa;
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

SegmentRadiance ExactIntegrator::integrate(const Segment& seg) const {
  ExactCursor unknown;
  return integrateSearching(seg, unknown);
}

SegmentRadiance ExactIntegrator::integrate(const Segment& seg, ExactCursor& cursor) const {
  // The common case, first and with nothing else in the way: entry strictly inside the
  // cursor's interval (so it is the entry interval whichever way the scalar goes), exit in
  // it (closed), positive length. The bounds are finite, so an infinite or NaN scalar fails.
  const uint32_t k = cursor.interval;
  if (k < m_intervalCount) {
    const Interval& in = m_intervals[k];
    const double length = seg.tExit - seg.tEnter;
    if ((in.lo < seg.sEnter) & (seg.sEnter < in.hi) & (in.lo <= seg.sExit) & (seg.sExit <= in.hi) &
        (length > 0.0))
      return onePiece(in, seg.sEnter, seg.sExit, length);
  }
  return integrateSearching(seg, cursor);
}

SegmentRadiance ExactIntegrator::integrateSearching(const Segment& seg, ExactCursor& cursor) const {
  if (!integrable(seg)) return {};
  uint32_t k = cursor.interval;
  if (!(k < m_intervalCount && holds(k, seg.sEnter, seg.sExit < seg.sEnter)))
    k = entryInterval(seg.sEnter, seg.sExit < seg.sEnter);
  // The exit in the entry interval (either way: going down the exit is below the entry,
  // so <= hi, going up above it, so >= lo): one piece.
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
  integrateBatch(m_batchIsa, seg, cursor, out);
}

void ExactIntegrator::integrateBatch(BatchIsa isa, const Segment* seg, ExactCursor* cursor,
                                     SegmentRadiance* out) const {
  const uint32_t stride = uint32_t(m_fields.size() / Tables::kFields);
  const Tables tables{m_intervals.data(), m_intervalCount, m_fields.data(), stride};
  uint32_t scalar;
  switch (isa) {
#ifdef TET_EXACT_AVX512
    case BatchIsa::kAvx512:
      scalar = exact_batch::avx512(tables, seg, cursor, out);
      break;
#endif
#ifdef TET_EXACT_AVX2
    case BatchIsa::kAvx2:
      scalar = exact_batch::avx2(tables, seg, cursor, out);
      break;
#endif
    default:
      scalar = batchBody(tables, seg, cursor, out);
      break;
  }
  // The lanes the kernel left: a cursor miss, a knot crossed, or too deep for the series.
  for (; scalar != 0; scalar &= scalar - 1) {
    const int i = __builtin_ctz(scalar);
    out[i] = integrateSearching(seg[i], cursor[i]);
  }
}

void ExactIntegrator::integrateBatch(const BatchLanes& in, ExactCursor* cursor,
                                     BatchResult& out) const {
  integrateBatch(m_batchIsa, in, cursor, out);
}

void ExactIntegrator::integrateBatch(BatchIsa isa, const BatchLanes& in, ExactCursor* cursor,
                                     BatchResult& out) const {
  const auto crossing = [&](int i) {
    return Segment{0, in.tEnter[i], in.tExit[i], in.sEnter[i], in.sExit[i]};
  };
  const auto put = [&](int i, const SegmentRadiance& r) {
    out.red[i] = r.color.r, out.green[i] = r.color.g, out.blue[i] = r.color.b;
    out.transmittance[i] = r.transmittance;
  };
  uint32_t scalar = 0;
  const uint32_t stride = uint32_t(m_fields.size() / Tables::kFields);
  [[maybe_unused]] const Tables tables{m_intervals.data(), m_intervalCount, m_fields.data(),
                                       stride};
#ifdef TET_EXACT_AVX512
  if (isa == BatchIsa::kAvx512) {
    scalar = exact_batch::avx512(tables, in, cursor, out);
  } else
#endif
#ifdef TET_EXACT_AVX2
  if (isa == BatchIsa::kAvx2) {
    scalar = exact_batch::avx2(tables, in, cursor, out);
  } else
#endif
  {
    Segment seg[kBatch];
    SegmentRadiance radiance[kBatch];
    for (int i = 0; i < kBatch; ++i) seg[i] = crossing(i);
    integrateBatch(isa, seg, cursor, radiance);
    for (int i = 0; i < kBatch; ++i) put(i, radiance[i]);
  }
  for (; scalar != 0; scalar &= scalar - 1) {
    const int i = __builtin_ctz(scalar);
    put(i, integrateSearching(crossing(i), cursor[i]));
  }
}

bool ExactIntegrator::batchIsaSupported(BatchIsa isa) {
#if defined(TET_EXACT_AVX2) || defined(TET_EXACT_AVX512)
  // Idempotent; needed if this runs before libgcc's own initialiser (a static integrator).
  __builtin_cpu_init();
#endif
  switch (isa) {
    case BatchIsa::kBaseline:
      return true;
    case BatchIsa::kAvx2:
#ifdef TET_EXACT_AVX2
      return __builtin_cpu_supports("avx2");
#else
      return false;
#endif
    case BatchIsa::kAvx512:
#ifdef TET_EXACT_AVX512
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512vl");
#else
      return false;
#endif
  }
  return false;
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
