// SPDX-License-Identifier: AGPL-3.0-or-later
// The per-piece arithmetic of ExactIntegrator (render/exact_integrator.h): the centred series
// of the weights, one knot piece's colour and transmittance, and the 8-lane batch body. Internal
// to render/exact_integrator*.cpp. Everything here has internal linkage (an anonymous
// namespace) on purpose: the batch body is compiled once per instruction set
// (exact_integrator_avx2.cpp, exact_integrator_avx512.cpp), and an inline function with
// external linkage compiled for AVX-512 in one unit could be the copy the linker keeps for all
// of them. For the same reason nothing here calls an inline function of another library
// (glm, <algorithm>): only builtins and what is defined here.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "render/exact_integrator.h"

namespace tet {
namespace {

constexpr double kThinDepth = 1.0 / 16.0;

// Scalar max without std::max (see the top of the file); max(0, NaN) is 0, as std::max(0.0, x).
inline double maxOf(double a, double b) { return a < b ? b : a; }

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
// with expm1(r)/r to r^(E−1) (exact_integrator.cpp proves the bound). No branch and a fixed
// number of operations, so that it vectorises across lanes; S = 0 gives {0, 0, 1} exactly.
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
inline PieceWeights thinWeights(double depth, double b) { return centredWeights<6, 8>(depth, b); }
inline PieceWeights thickWeights(double depth, double b) { return centredWeights<9, 13>(depth, b); }

// One knot piece's optical depths at its ends, from the scalar offsets da, db from the
// interval's base s0 (σ linear in s, clamped at 0 against rounding where it reaches 0 at a
// knot), and what the series wants: the total depth S = (τa + τb)/2 and b = (τb − τa)/2.
struct PieceDepths {
  double tauA, tauB, depth, halfB;
};
inline PieceDepths pieceDepths(double sigma0, double sigmaSlope, double da, double db,
                               double length) {
  const double tauA = maxOf(0.0, sigma0 + da * sigmaSlope) * length;
  const double tauB = maxOf(0.0, sigma0 + db * sigmaSlope) * length;
  return {tauA, tauB, 0.5 * (tauA + tauB), 0.5 * (tauB - tauA)};
}

// A piece's colour channel from its weights: with c(s) = c0 + (s − s0)·m on the interval,
// C = front·c(sa) + back·c(sb) = (front + back)·c0 + (front·da + back·db)·m, so one scalar
// `along` per piece instead of both end colours. front·da and back·db have the sign of the
// offsets, >= 0 (s0 is the interval's lower knot) except below the first knot, where m = 0:
// `along` is a sum without cancellation.
inline double pieceAlong(double front, double back, double da, double db) {
  return front * da + back * db;
}
inline double pieceChannel(double opacity, double along, double c0, double m) {
  return opacity * c0 + along * m;
}

// The batch's per-lane inputs, in lanes: the scalar offsets from the interval's base, the
// length, the interval's extinction and colour in local form. A lane the loops are not to
// compute has da = db = len = 0: it then gives {0, 0, 1}, an empty lane's result, bit for bit.
struct LaneInputs {
  static constexpr int n = ExactIntegrator::kBatch;
  alignas(64) double da[n], db[n], len[n], sigma0[n], sigmaSlope[n];
  alignas(64) double color0[3][n], slope[3][n];
};

// A lane's piece inputs from interval `in`: the offsets of the piece's ends from its base
// s0, its length, the interval's extinction and colour.
inline void setLane(LaneInputs& lanes, int i, const ExactIntegrator::Interval& in, double da,
                    double db, double length) {
  lanes.da[i] = da;
  lanes.db[i] = db;
  lanes.len[i] = length;
  lanes.sigma0[i] = in.sigma0;
  lanes.sigmaSlope[i] = in.sigmaSlope;
  for (int c = 0; c < 3; ++c) {
    lanes.color0[c][i] = in.color0[c];
    lanes.slope[c][i] = in.colorSlope[c];
  }
}

// The gather, portable: each lane's cursor interval, and whether the crossing is empty, one
// piece in it (a hit), or two pieces, its exit in the next interval the way the scalar goes
// (one knot crossed: ExactIntegrator::forEachPiece's two pieces, cut where it cuts them).
// `first` gets a hit's piece or the first of two, `second` the second of two (zero inputs
// elsewhere), `twoPieces` those lanes, whose cursors move to their exit interval. Returns
// the lanes that are none of these (for the scalar path).
inline uint32_t gatherLanes(const ExactIntegrator::Tables& t, const Segment* seg,
                            ExactCursor* cursor, LaneInputs& first, LaneInputs& second,
                            uint32_t& twoPieces) {
  uint32_t scalar = 0;
  twoPieces = 0;
  for (int i = 0; i < LaneInputs::n; ++i) {
    const Segment& s = seg[i];
    const uint32_t k = cursor[i].interval;
    const bool known = k < t.count;
    const ExactIntegrator::Interval& in = t.intervals[known ? k : 0];
    const double length = s.tExit - s.tEnter;
    const bool finite = (s.sEnter - s.sEnter == 0.0) & (s.sExit - s.sExit == 0.0);
    const bool empty = !(length > 0.0) | !finite;
    const bool inside = known & (in.lo < s.sEnter) & (s.sEnter < in.hi) & (length > 0.0);
    const bool exitIn = (in.lo <= s.sExit) & (s.sExit <= in.hi);
    const bool hit = inside & exitIn;
    // Up when the exit is above the interval, else down; the next interval exists when the
    // exit is finite (the outer intervals reach ±DBL_MAX), checked all the same.
    const bool up = s.sExit > in.hi;
    const bool nextKnown = up ? k + 1 < t.count : k >= 1;
    const uint32_t k2 = up ? k + 1 : k - 1;
    const bool maybeTwo = inside & !exitIn & finite & nextKnown;
    const ExactIntegrator::Interval& next = t.intervals[maybeTwo ? k2 : 0];
    const bool two = maybeTwo & (up ? s.sExit <= next.hi : s.sExit >= next.lo);
    scalar |= uint32_t(!(hit | two | empty)) << i;
    twoPieces |= uint32_t(two) << i;
    if (two) cursor[i].interval = k2;
    // forEachPiece's cut: t is linear in s, the knot at (knot − sEnter)·(length / Δs).
    const double knot = up ? in.hi : in.lo;
    const double tKnot = (knot - s.sEnter) * (length / (s.sExit - s.sEnter));
    setLane(first, i, in, hit | two ? s.sEnter - in.s0 : 0.0,
            hit ? s.sExit - in.s0 : two ? knot - in.s0 : 0.0, hit ? length : two ? tKnot : 0.0);
    setLane(second, i, next, two ? knot - next.s0 : 0.0, two ? s.sExit - next.s0 : 0.0,
            two ? length - tKnot : 0.0);
  }
  return scalar;
}

// The lanes' colour and transmittance: the same operations as the scalar one-piece path of
// ExactIntegrator::integrate(seg, cursor) in the same order (so the same bits), as loops over
// plain arrays that the compiler turns into vector instructions of the unit's instruction
// set. Returns the lanes too deep for the series (their results here are garbage, for the
// scalar path to redo). Always inlined, so that the lanes stay in registers from the gather
// to the results (the walk's packets trace wave_64 ~4% faster than with a call).
[[gnu::always_inline]] inline uint32_t computeLanes(const LaneInputs& lanes, double* red, double* green, double* blue,
                             double* transmittance) {
  constexpr int n = LaneInputs::n;
  alignas(64) double depth[n], halfB[n], front[n], back[n], trans[n];
  for (int i = 0; i < n; ++i) {
    const PieceDepths d =
        pieceDepths(lanes.sigma0[i], lanes.sigmaSlope[i], lanes.da[i], lanes.db[i], lanes.len[i]);
    depth[i] = d.depth;
    halfB[i] = d.halfB;
  }
  // Integer or-reductions of the compares, in loops of their own: they vectorise, where
  // bool and-reductions in the loop above kept it scalar.
  int notThin = 0, deepLanes = 0;
  for (int i = 0; i < n; ++i) notThin |= int(!(depth[i] <= kThinDepth));
  for (int i = 0; i < n; ++i) deepLanes |= int(!(depth[i] <= kCentredSeriesDepth));
  const bool allThin = notThin == 0, anyDeep = deepLanes != 0;
  for (int i = 0; i < n; ++i) {
    const PieceWeights w = thinWeights(depth[i], halfB[i]);
    front[i] = w.front, back[i] = w.back, trans[i] = w.transmittance;
  }
  // When a lane is thicker than the thin tier, every lane is computed with both tiers and
  // each keeps the one the scalar path would use.
  if (!allThin) {
    alignas(64) double thickFront[n], thickBack[n], thickTrans[n];
    for (int i = 0; i < n; ++i) {
      const PieceWeights w = thickWeights(depth[i], halfB[i]);
      thickFront[i] = w.front, thickBack[i] = w.back, thickTrans[i] = w.transmittance;
    }
    for (int i = 0; i < n; ++i) {
      const bool thin = depth[i] <= kThinDepth;
      front[i] = thin ? front[i] : thickFront[i];
      back[i] = thin ? back[i] : thickBack[i];
      trans[i] = thin ? trans[i] : thickTrans[i];
    }
  }
  alignas(64) double color[3][n];
  for (int i = 0; i < n; ++i) {
    const double opacity = front[i] + back[i];
    const double along = pieceAlong(front[i], back[i], lanes.da[i], lanes.db[i]);
    for (int c = 0; c < 3; ++c)
      color[c][i] = pieceChannel(opacity, along, lanes.color0[c][i], lanes.slope[c][i]);
  }
  for (int i = 0; i < n; ++i) {
    red[i] = color[0][i];
    green[i] = color[1][i];
    blue[i] = color[2][i];
    transmittance[i] = trans[i];
  }
  uint32_t deep = 0;
  if (anyDeep)
    for (int i = 0; i < n; ++i) deep |= uint32_t(!(depth[i] <= kCentredSeriesDepth)) << i;
  return deep;
}

// Both pieces of the `twoPieces` lanes composited as the scalar path composites a
// crossing's pieces (ExactIntegrator::integrateSearching: from {0, 1}, C += T·c, T *= t, in
// that order), the other lanes' one piece as computeLanes() gives it. Returns the lanes with
// a piece too deep for the series.
[[gnu::always_inline]] inline uint32_t computePieces(const LaneInputs& first,
                                                     const LaneInputs& second, uint32_t twoPieces,
                                                     double* red, double* green, double* blue,
                                                     double* transmittance) {
  constexpr int n = LaneInputs::n;
  uint32_t deep = computeLanes(first, red, green, blue, transmittance);
  if (twoPieces == 0) return deep;
  alignas(64) double red2[n], green2[n], blue2[n], transmittance2[n];
  deep |= computeLanes(second, red2, green2, blue2, transmittance2) & twoPieces;
  for (int i = 0; i < n; ++i) {
    const bool two = (twoPieces >> i) & 1u;
    const double t1 = 1.0 * transmittance[i];
    red[i] = two ? (0.0 + 1.0 * red[i]) + t1 * red2[i] : red[i];
    green[i] = two ? (0.0 + 1.0 * green[i]) + t1 * green2[i] : green[i];
    blue[i] = two ? (0.0 + 1.0 * blue[i]) + t1 * blue2[i] : blue[i];
    transmittance[i] = two ? t1 * transmittance2[i] : transmittance[i];
  }
  return deep;
}

// The same into radiance records.
inline uint32_t computePieces(const LaneInputs& first, const LaneInputs& second,
                              uint32_t twoPieces, SegmentRadiance* out) {
  constexpr int n = LaneInputs::n;
  alignas(64) double red[n], green[n], blue[n], transmittance[n];
  const uint32_t deep = computePieces(first, second, twoPieces, red, green, blue, transmittance);
  for (int i = 0; i < n; ++i) {
    out[i].color.r = red[i];
    out[i].color.g = green[i];
    out[i].color.b = blue[i];
    out[i].transmittance = transmittance[i];
  }
  return deep;
}

// The portable batch body. Returns the lanes left to the scalar path: neither empty nor one
// or two pieces from their cursor's interval, or too deep for the series.
inline uint32_t batchBody(const ExactIntegrator::Tables& t, const Segment* seg,
                          ExactCursor* cursor, SegmentRadiance* out) {
  LaneInputs first, second;
  uint32_t twoPieces = 0;
  const uint32_t scalar = gatherLanes(t, seg, cursor, first, second, twoPieces);
  return scalar | computePieces(first, second, twoPieces, out);
}

}  // namespace

/// The batch kernels for AVX2 and for AVX-512 (exact_integrator_avx2.cpp,
/// exact_integrator_avx512.cpp; only where CMake builds them: TET_EXACT_AVX2, TET_EXACT_AVX512).
namespace exact_batch {
uint32_t avx2(const ExactIntegrator::Tables& t, const Segment* seg, ExactCursor* cursor,
              SegmentRadiance* out);
uint32_t avx512(const ExactIntegrator::Tables& t, const Segment* seg, ExactCursor* cursor,
                SegmentRadiance* out);
uint32_t avx2(const ExactIntegrator::Tables& t, const ExactIntegrator::BatchLanes& in,
              ExactCursor* cursor, ExactIntegrator::BatchResult& out);
uint32_t avx512(const ExactIntegrator::Tables& t, const ExactIntegrator::BatchLanes& in,
                ExactCursor* cursor, ExactIntegrator::BatchResult& out);
}  // namespace exact_batch
}  // namespace tet
