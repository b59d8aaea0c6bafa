// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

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

/// Closed-form weights of a linear piece (Williams & Max 1992; Moreland & Angel 2004).
/// Integrating by parts, C = cf − cb·T + (cb − cf)·J with J = ∫₀¹ exp(−τ(u)) du,
/// τ(u) = τf·u + b·u², b = (τb − τf)/2. J is erfcx for b > 0 and Dawson's integral for
/// b < 0 (both evaluated at arguments >= 0, so no overflow), exp(−S)-form for b = 0.
/// Where those forms cancel (total depth S = (τf + τb)/2 <= 1/2) the weights come from
/// the power series of exp(−τ(u)), whose coefficients follow q(m+1) = −(τf·q(m) +
/// 2b·q(m−1))/(m+1) and whose terms have no cancellation: relative accuracy ~1e-15 for
/// S from 0 up, absolute ~1e-15 everywhere. Inputs must be finite and >= 0.
PieceWeights integrateLinearPiece(double tauFront, double tauBack);

/// The reference integrator (`exact`): each crossing is split at every transfer-function
/// knot the scalar passes (TransferFunction::breakpoints()), so that colour and extinction
/// are linear in t on each piece; each piece is integrated in closed form
/// (integrateLinearPiece) and the pieces are composited front to back. Equals the integral
/// of docs/conventions.md §5 to ~1e-14 per channel. At a knot with a step (duplicate knots)
/// each piece uses the one-sided limit from its own side; a crossing of constant scalar
/// exactly on a knot takes the value above it, as TransferFunction does.
class ExactIntegrator {
 public:
  /// Throws std::invalid_argument unless unitDistance is positive and finite.
  ExactIntegrator(const TransferFunction& tf, double unitDistance);
  /// Colour and transmittance of one crossing; zero length or a non-finite scalar gives
  /// {0, 1}. Neither throws nor allocates.
  SegmentRadiance integrate(const Segment& seg) const;
  /// ∫ σ dt over the crossing, exactly (trapezoids on the knot pieces): the optical depth,
  /// without the rounding of −log(T).
  double opticalDepth(const Segment& seg) const;

 private:
  // Calls f(interval, sa, sb, pieceLength) for each knot piece of the crossing, in order.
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

}  // namespace tet
