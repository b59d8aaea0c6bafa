// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "render/exact_integrator.h"
#include "render/segment.h"
#include "render/segment_radiance.h"
#include "render/transfer_function.h"

namespace tet {

/// Largest error of a PreintegratedIntegrator against ExactIntegrator, per crossing.
struct PreintegrationError {
  double color = 0.0;          ///< max |C − C_exact| over the channels
  double transmittance = 0.0;  ///< max |T − T_exact|
};

/// Pre-integrated classification (Röttger, Kraus & Ertl 2000; Engel, Kraus & Ertl 2001):
/// the integral of a crossing is looked up in tables indexed by the scalar at entry and
/// exit, built once per transfer function and unit distance with ExactIntegrator.
///
/// Length. A crossing's optical depth is exactly proportional to its length L for fixed
/// entry and exit scalars, so a 2D table holds the mean extinction τ̄(s_f, s_b) and
/// T = exp(−L·τ̄) (exact but for the bilinear interpolation in s_f, s_b). The colour is
/// stored as R = C/(1 − T), the opacity-weighted mean colour of the crossing, in a 3D table
/// over (s_f, s_b, v) with v = 1 − 1/√(1 + L/u) ∈ [0, 1) (u the unit distance) at
/// kLengthLevels evenly spaced v: R moves smoothly from the thin limit ∫cσ/∫σ (v = 0) to
/// the thick limit (v → 1), which it approaches like 1/L or 1/√L — both smooth in v — and
/// v covers every length without a clamp. C = R·(1 − T).
///
/// Scalars outside the transfer function's knots see a constant colour and extinction:
/// those parts of a crossing are integrated in closed form, the table covers the knot
/// range with `tableSize` evenly spaced scalar nodes.
///
/// Error bound. The stated bound is errorBound(maxLength): twice the largest error over
/// the centres of every table cell (where multilinear interpolation errs most in a smooth
/// cell) up to the length cell holding maxLength, measured against ExactIntegrator. It
/// holds for crossings up to maxLength (a mesh's longest tet edge bounds its crossings);
/// the tests check random crossings against it. The error is first order in the scalar
/// spacing where a knot of the transfer function falls inside a cell, second order
/// elsewhere.
class PreintegratedIntegrator {
 public:
  static constexpr int kLengthLevels = 24;
  /// Largest table size: 512² × 24 colour entries (75 MB), a few seconds to build.
  static constexpr int kMaxTableSize = 512;

  /// Builds the tables (this is the integrator's "prepare" time). Throws
  /// std::invalid_argument unless 2 <= tableSize <= kMaxTableSize and unitDistance > 0.
  PreintegratedIntegrator(const TransferFunction& tf, double unitDistance, int tableSize);
  /// Colour and transmittance of one crossing from the tables; zero length or a
  /// non-finite scalar gives {0, 1}. Neither throws nor allocates.
  SegmentRadiance integrate(const Segment& seg) const;

  /// Scalar nodes per table axis.
  int tableSize() const { return m_size; }
  /// The bound described above for crossings up to maxLength (world units); costs about
  /// as much as building the tables.
  PreintegrationError errorBound(double maxLength) const;

 private:
  SegmentRadiance lookup(double sFront, double sBack, double length) const;
  double scalarAt(int node) const { return m_sMin + node * m_step; }

  ExactIntegrator m_exact;
  int m_size = 0;
  double m_sMin = 0.0, m_sMax = 0.0, m_step = 1.0, m_invStep = 1.0;
  double m_unit = 1.0;
  glm::dvec3 m_colorBelow{0.0}, m_colorAbove{0.0};  // constant outside the knots
  double m_sigmaBelow = 0.0, m_sigmaAbove = 0.0;
  std::vector<double> m_meanSigma;  // [i·size + j]: mean extinction from s_i to s_j
  std::vector<float> m_ratio;       // [((i·size + j)·kLengthLevels + m)·3 + c]: R
};

}  // namespace tet
