// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "render/segment.h"
#include "render/segment_radiance.h"
#include "render/transfer_function.h"

namespace tet {

/// The emission–absorption integral of one piece of a crossing on which the extinction
/// and the colour are linear in t (docs/conventions.md §5), reduced to three numbers: with optical
/// depths τf = σ(front)·L and τb = σ(back)·L, the piece transmits T = exp(−(τf + τb)/2) and emits
/// C = cf·front + cb·back for any colours cf, cb at its ends (colour linear in between).
struct PieceWeights {
  double front = 0.0;  ///< ∫ (1 − u)·τ'(u)·exp(−τ(u)) du over u ∈ [0, 1]
  double back = 0.0;   ///< ∫ u·τ'(u)·exp(−τ(u)) du; front + back = 1 − T
  double transmittance = 1.0;
};

/// Total depth S = (τf + τb)/2 up to which integrateLinearPiece() uses the centred series
/// (fixed terms, no branch, no division); the closed forms above it.
inline constexpr double kCentredSeriesDepth = 0.4;

/// Weights of a linear piece: τ(u) = τf·u + b·u², b = (τb − τf)/2, J = ∫₀¹ exp(−τ(u)) du;
/// integrating by parts, front = 1 − J and back = J − T (Williams & Max 1992, the closed
/// form; Moreland & Angel 2004's Ψ is J). Inputs must be finite and >= 0.
/// - S <= kCentredSeriesDepth: the series centred on u = ½ (exact_integrator.cpp proves its
///   bound): truncation at most 1.1e-13 relative of front and 5.6e-14 of back, none of
///   T and 1 − T, plus ~10 ulp of rounding; the mpmath test measures <= 2.9e-14.
/// - above: erfcx for b > 0, Dawson's integral for b < 0 (arguments >= 0, no overflow),
///   the constant-extinction form for |b| <= 1e-15·S; <= 5.8e-15 relative (measured).
PieceWeights integrateLinearPiece(double tauFront, double tauBack);

/// Where the previous crossing of a ray left the transfer function: the knot interval that
/// holds its exit scalar. The scalar is continuous across the face two crossings share, so
/// it is also the next crossing's entry interval, checked with two compares instead of a
/// binary search over the knots. One per ray, starting kUnknown; a wrong or stale value
/// (a gap between crossings, another ray's cursor) costs a search, never a wrong result.
struct ExactCursor {
  static constexpr uint32_t kUnknown = 0xffffffffu;
  uint32_t interval = kUnknown;
};

/// Instruction sets with an integrateBatch() kernel: the portable one (SSE2 on x86-64) and,
/// on x86-64 with a compiler that has them, AVX2 and AVX-512 kernels in their own
/// translation units, chosen at run time from what the CPU supports.
enum class BatchIsa { kBaseline, kAvx2, kAvx512 };

/// The reference integrator (`exact`): each crossing is split at every transfer-function
/// knot the scalar passes (TransferFunction::breakpoints()), so that colour and extinction
/// are linear in t on each piece; each piece is integrated in closed form
/// (integrateLinearPiece) and the pieces are composited front to back. Equals the integral
/// of docs/conventions.md §5 to ~1e-14 per channel (1e-12 relative, tested against mpmath).
/// At a knot with a step (duplicate knots) each piece uses the one-sided limit from its own
/// side; a crossing of constant scalar exactly on a knot takes the value above it, as
/// TransferFunction does. Every form neither throws nor allocates.
class ExactIntegrator {
 public:
  /// The per-ray state a Compositor carries from crossing to crossing.
  using Cursor = ExactCursor;
  /// Crossings per integrateBatch() call.
  static constexpr int kBatch = 8;

  /// Colour and extinction on one interval between consecutive breakpoints, in the local
  /// form v(s) = v0 + (s − s0)·slope (s0 = the interval's lower breakpoint, so large scalar
  /// offsets cost no precision). Public only so that the batch kernels, one translation unit
  /// per instruction set, can read the table; plain doubles, no glm, for the same reason.
  struct Interval {
    /// Bounds: the neighbouring breakpoints, ∓DBL_MAX at the ends, so that an infinite
    /// scalar is never inside an interval.
    double lo = 0.0, hi = 0.0;
    double s0 = 0.0;
    double sigma0 = 0.0, sigmaSlope = 0.0;  ///< extinction α/u, per world length
    double color0[3] = {0.0, 0.0, 0.0}, colorSlope[3] = {0.0, 0.0, 0.0};
    bool transparent = false;  ///< σ = 0 throughout: the crossing gives {0, 1}
  };
  /// The interval table as the batch kernels read it: the intervals, and the same numbers
  /// by field (lo, hi, s0, sigma0, sigmaSlope, color0[3], colorSlope[3]: kFields rows of
  /// `stride` doubles, stride = count rounded up to kBatch, zero padded), so that a vector
  /// register can hold one field of kBatch consecutive intervals.
  struct Tables {
    static constexpr int kFields = 11;
    const Interval* intervals = nullptr;
    uint32_t count = 0;
    const double* fields = nullptr;
    uint32_t stride = 0;
  };

  /// Throws std::invalid_argument unless unitDistance is positive and finite. Builds the
  /// per-interval tables (bounds, colour and extinction in local linear form) once, and picks
  /// the widest batch kernel the CPU supports.
  ExactIntegrator(const TransferFunction& tf, double unitDistance);
  /// Colour and transmittance of one crossing; zero length or a non-finite scalar gives
  /// {0, 1}. Searches the knots.
  SegmentRadiance integrate(const Segment& seg) const;
  /// The same, starting from the ray's cursor and leaving it at the crossing's exit
  /// interval: bit-identical to integrate(seg) whatever the cursor holds. The common case —
  /// the entry strictly inside the cursor's interval, the exit in it — costs two compares
  /// each and one piece.
  SegmentRadiance integrate(const Segment& seg, ExactCursor& cursor) const;
  /// kBatch crossings, lane i with cursor[i] (a ray packet: one ray per lane): out[i] and
  /// cursor[i] are bit for bit those of integrate(seg[i], cursor[i]). Lanes whose crossing
  /// is empty, or one piece in the cursor's interval with S <= kCentredSeriesDepth, go
  /// through branch-free loops over the lanes (vectorised: one AVX-512 register holds all
  /// eight); the others take the scalar path. Uses batchIsa()'s kernel.
  void integrateBatch(const Segment* seg, ExactCursor* cursor, SegmentRadiance* out) const;
  /// kBatch crossings by field, lane i entering at tEnter[i] with scalar sEnter[i] and so
  /// on, for a caller that holds its lanes that way (the walk's packet kernel); a lane with
  /// tExit <= tEnter is empty. Its results, likewise.
  struct BatchLanes {
    alignas(64) double tEnter[kBatch], tExit[kBatch], sEnter[kBatch], sExit[kBatch];
  };
  struct BatchResult {
    alignas(64) double red[kBatch], green[kBatch], blue[kBatch], transmittance[kBatch];
  };
  /// integrateBatch() on lanes by field: out's lane i is bit for bit integrate(crossing i,
  /// cursor[i]) (colour and transmittance).
  void integrateBatch(const BatchLanes& in, ExactCursor* cursor, BatchResult& out) const;
  /// The same with a given kernel (tests, benchmarks, the walk's AVX2 packets on an AVX-512
  /// CPU); it must be batchIsaSupported().
  void integrateBatch(BatchIsa isa, const Segment* seg, ExactCursor* cursor,
                      SegmentRadiance* out) const;
  void integrateBatch(BatchIsa isa, const BatchLanes& in, ExactCursor* cursor,
                      BatchResult& out) const;
  /// The kernel integrateBatch() uses: the widest supported one.
  BatchIsa batchIsa() const { return m_batchIsa; }
  /// Whether this build has the kernel and this CPU (and OS) can run it.
  static bool batchIsaSupported(BatchIsa isa);
  /// ∫ σ dt over the crossing, exactly (trapezoids on the knot pieces): the optical depth,
  /// without the rounding of −log(T).
  double opticalDepth(const Segment& seg) const;

 private:
  // The interval a crossing entering at s, going down (sExit < s) or not, starts in:
  // [lo, hi) going up or staying, (lo, hi] going down.
  uint32_t entryInterval(double s, bool down) const;
  bool holds(uint32_t k, double s, bool down) const {
    const Interval& in = m_intervals[k];
    // Strictly inside holds either way (no branch on the direction, which is a coin toss
    // from crossing to crossing); only a scalar exactly on a knot asks which way it goes.
    if ((in.lo < s) & (s < in.hi)) return true;
    return down ? (in.lo < s && s <= in.hi) : (in.lo <= s && s < in.hi);
  }
  // The cursor missed (or the crossing is empty, or crosses a knot): search, split, integrate.
  SegmentRadiance integrateSearching(const Segment& seg, ExactCursor& cursor) const;
  // Calls f(interval, sa, sb, pieceLength) for each knot piece of a finite crossing of
  // positive length, in order, from interval k (entryInterval); returns the last interval.
  template <class F>
  uint32_t forEachPiece(const Segment& seg, uint32_t k, F&& f) const;

  std::vector<double> m_breaks;       // sorted distinct knot values
  std::vector<Interval> m_intervals;  // m_breaks.size() + 1, interval k below m_breaks[k]
  uint32_t m_intervalCount = 0;       // m_intervals.size()
  std::vector<double> m_fields;       // Tables::fields
  BatchIsa m_batchIsa = BatchIsa::kBaseline;
};

}  // namespace tet
