// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/glm.hpp>
#include <vector>

#include "render/exact_integrator.h"
#include "render/segment.h"
#include "render/segment_radiance.h"
#include "render/special_functions.h"
#include "render/transfer_function.h"

namespace tet {

/// Largest error of a PreintegratedIntegrator against ExactIntegrator, per segment.
struct PreintegrationError {
  double color = 0.0;          ///< max |C − C_exact| over the channels
  double transmittance = 0.0;  ///< max |T − T_exact|
};

/// Pre-integrated classification (Röttger, Kraus & Ertl 2000; Engel, Kraus & Ertl 2001):
/// the integral of a segment is looked up in tables indexed by the scalar at entry and
/// exit, built once per transfer function and unit distance with ExactIntegrator.
///
/// Length. A segment's optical depth is exactly proportional to its length L for fixed
/// entry and exit scalars, so a 2D table holds the mean extinction τ̄(s_f, s_b) (double)
/// and T = exp(−L·τ̄) (exact but for the bilinear interpolation in s_f, s_b; expDecay gives
/// T and 1 − T without a libm call). The colour is stored as R = C/(1 − T), the
/// opacity-weighted mean colour of the segment, in a 3D table of floats over (s_f, s_b, v)
/// with v = 1 − 1/√(1 + L/u) ∈ [0, 1) (u the unit distance) at kLengthLevels evenly spaced
/// v: R moves smoothly from the thin limit ∫cσ/∫σ (v = 0) to the thick limit (v → 1),
/// which it approaches like 1/L or 1/√L — both smooth in v — and v covers every length
/// without a clamp. C = R·(1 − T). R is interpolated trilinearly in single precision (four
/// lanes, RGB and a pad, so that one vector operation serves a whole entry; rounding
/// ~1e-7, far below the interpolation error).
///
/// Scalars outside the transfer function's knots see a constant colour and extinction:
/// those parts of a segment are integrated in closed form, the table covers the knot
/// range with `tableSize` evenly spaced scalar nodes.
///
/// Error bound. The stated bound is errorBound(maxLength): twice the largest error over
/// the centres of every table cell (where multilinear interpolation errs most in a smooth
/// cell) up to the length cell holding maxLength, measured against ExactIntegrator. It
/// holds for segments up to maxLength (a mesh's longest tet edge bounds its segments);
/// the tests check random segments against it. The error is first order in the scalar
/// spacing where a knot of the transfer function falls inside a cell, second order
/// elsewhere.
class PreintegratedIntegrator {
 public:
  static constexpr int kLengthLevels = 24;
  /// Largest table size: 512² × 24 colour entries of 16 bytes (100 MB), a few seconds to
  /// build.
  static constexpr int kMaxTableSize = 512;

  /// Builds the tables (this is the integrator's "prepare" time). Throws
  /// std::invalid_argument unless 2 <= tableSize <= kMaxTableSize and unitDistance > 0.
  PreintegratedIntegrator(const TransferFunction& tf, double unitDistance, int tableSize);
  /// Colour and transmittance of one segment from the tables; zero length or a
  /// non-finite scalar gives {0, 1}. Neither throws nor allocates. Inline: a segment with
  /// both scalars in the knot range (the common case) is one lookup, with no call.
  SegmentRadiance integrate(const Segment& seg) const {
    const double length = seg.length();
    const double fi = (seg.sEnter - m_sMin) * m_invStep, fj = (seg.sExit - m_sMin) * m_invStep;
    // A NaN fails every comparison and takes the general path, which rejects it.
    if (length > 0.0 && fi >= 0.0 && fi <= m_last && fj >= 0.0 && fj <= m_last)
      return lookup(fi, fj, length);
    return integrateGeneral(seg);
  }

  /// Scalar nodes per table axis.
  int tableSize() const { return m_size; }
  /// The bound described above for segments up to maxLength (world units); costs about
  /// as much as building the tables.
  PreintegrationError errorBound(double maxLength) const;

 private:
  // Table coordinates fi, fj in [0, size − 1] (node units) of the entry and exit scalars.
  SegmentRadiance lookup(double fi, double fj, double length) const;
  // Scalars inside the knot range (clamped onto it against rounding).
  SegmentRadiance lookupScalars(double sFront, double sBack, double length) const;
  // Every segment: rejects bad ones, cuts off the parts outside the knot range.
  SegmentRadiance integrateGeneral(const Segment& seg) const;
  double scalarAt(int node) const { return m_sMin + node * m_step; }

  // Four float lanes (GCC/Clang vector extension).
  using Lanes = float __attribute__((vector_size(16)));
  // Level index from the bits of a float length: cells of 2⁻⁶ of an octave (the bits
  // above kCellShift), each holding at most one level start (consecutive starts are at
  // least 9% apart). `below` counts the starts below the cell, `startBits` is the bit
  // pattern of the start inside it (UINT32_MAX if none).
  struct LevelCell {
    uint32_t startBits = UINT32_MAX;
    int below = 0;
  };
  static constexpr int kCellShift = 23 - 6;
  int m_cellBase = 0, m_cellLast = 0;  // cell index of the first start; last cell
  std::vector<LevelCell> m_levelCells;

  ExactIntegrator m_exact;
  int m_size = 0;
  double m_last = 1.0;  // m_size − 1, the largest table coordinate
  double m_sMin = 0.0, m_sMax = 0.0, m_step = 1.0, m_invStep = 1.0;
  double m_unit = 1.0;
  float m_invUnit = 1.0f;
  glm::dvec3 m_colorBelow{0.0}, m_colorAbove{0.0};  // constant outside the knots
  double m_sigmaBelow = 0.0, m_sigmaAbove = 0.0;
  std::vector<double> m_meanSigma;  // [i·size + j]: mean extinction from s_i to s_j
  std::vector<float> m_ratio;       // [((i·size + j)·kLengthLevels + m)·4 + c]: R, c < 3
};

inline SegmentRadiance PreintegratedIntegrator::lookup(double fi, double fj, double length) const {
  const int i = std::min(int(fi), m_size - 2), j = std::min(int(fj), m_size - 2);
  const double a = fi - i, b = fj - j;
  const size_t n = size_t(m_size);
  const size_t ij = size_t(i) * n + j;
  // Bilinear mean extinction. Weights times lengths first: they do not wait for the table,
  // so only one multiply and two adds follow its loads on the way to the exponential.
  const double* ms = m_meanSigma.data() + ij;
  const double la = length * a, l1a = length - la;
  const double tau = (l1a * (1.0 - b)) * ms[0] + (l1a * b) * ms[1] +
                     ((la * (1.0 - b)) * ms[n] + (la * b) * ms[n + 1]);
  const ExpDecay decay = expDecay(tau);
  // The length coordinate v = 1 − 1/√(1 + L/u) in single precision (it only places the
  // lookup between two levels), as fm = v·(kLengthLevels − 1). The level m = ⌊fm⌋ that
  // the table addresses need comes from the bits of L (a float): its exponent and top
  // mantissa bits pick a cell of m_levelCells, and one integer comparison with the level
  // start inside that cell (there is at most one) finishes the count. That does not wait
  // for the square root and the division, which only give the fraction c = fm − m,
  // needed last. (Where rounding puts L and fm on different sides of a level's start, c
  // leaves [0, 1] by ~1e-7: harmless.)
  const float lengthF = float(length);
  const uint32_t bits = std::bit_cast<uint32_t>(lengthF);  // ordered like L (L > 0)
  const LevelCell& cell =
      m_levelCells[size_t(std::clamp(int(bits >> kCellShift) - m_cellBase, 0, m_cellLast))];
  const int m = cell.below + int(bits >= cell.startBits);
  const float q = 1.0f + lengthF * m_invUnit;
  const float c = (1.0f - 1.0f / std::sqrt(q)) * float(kLengthLevels - 1) - float(m);
  const float fb = float(b), fa = float(a);
  // Trilinear R: bilinear over (s_f, s_b) at levels m and m + 1, then the lerp over v; one
  // four-lane vector (RGB and the pad) per entry (GCC/Clang vector extension: SSE on
  // x86-64). Lerps throughout, so that equal corners give their value exactly.
  constexpr size_t kEntry = 4, kRow = size_t(kLengthLevels) * kEntry;
  const float* p00 = m_ratio.data() + (ij * kLengthLevels + m) * kEntry;
  const auto bilinear = [&](const float* p) {
    Lanes r00, r01, r10, r11;
    std::memcpy(&r00, p, sizeof r00);
    std::memcpy(&r01, p + kRow, sizeof r01);
    std::memcpy(&r10, p + n * kRow, sizeof r10);
    std::memcpy(&r11, p + n * kRow + kRow, sizeof r11);
    const Lanes r0 = r00 + fb * (r01 - r00), r1 = r10 + fb * (r11 - r10);
    return r0 + fa * (r1 - r0);
  };
  const Lanes lo = bilinear(p00), hi = bilinear(p00 + kEntry);
  const Lanes ratio = lo + c * (hi - lo);
  SegmentRadiance out;
  out.transmittance = decay.transmittance;
  out.color = glm::dvec3(ratio[0], ratio[1], ratio[2]) * decay.opacity;
  return out;
}

}  // namespace tet
