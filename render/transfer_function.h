// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

namespace tet {

/// A colour knot of a transfer function: scalar value and linear RGB in [0,1].
struct ColorKnot {
  double s = 0.0;
  glm::dvec3 rgb{0.0};
  bool operator==(const ColorKnot&) const = default;
};

/// An opacity knot: scalar value and opacity α in [0,1].
struct OpacityKnot {
  double s = 0.0;
  double alpha = 0.0;
  bool operator==(const OpacityKnot&) const = default;
};

/// Piecewise-linear colour c(s) and opacity α(s), each over its own knot list, clamped to
/// the end values outside the knots (docs/conventions.md §4). Knots must be non-decreasing in s;
/// two knots at the same s make a step (the value above the step holds at the knot itself).
/// Validated in the constructor (throws std::invalid_argument); immutable afterwards.
class TransferFunction {
 public:
  TransferFunction(std::vector<ColorKnot> color, std::vector<OpacityKnot> opacity);

  /// A ramp over [s0, s1]: ParaView's "Cool to Warm" colours, opacity 0 → 1.
  static TransferFunction ramp(double s0, double s1);

  glm::dvec3 color(double s) const;
  double opacity(double s) const;
  /// The same values, starting the search from `hint` (a per-ray state, 0 at first) and
  /// updating it: along a ray the scalar is continuous, so it is almost always right. The
  /// common case, s strictly inside the hinted knot segment, is inline and interpolates as
  /// the search does (the same bits); the rest calls the search.
  glm::dvec3 colorFrom(double s, uint32_t& hint) const {
    const uint32_t hi = hint;
    if (hi > 0 && hi < m_color.size() && m_color[hi - 1].s < s && s < m_color[hi].s) {
      const ColorKnot& lo = m_color[hi - 1];
      const ColorKnot& up = m_color[hi];
      const double w = (s - lo.s) / (up.s - lo.s);
      return lo.rgb + w * (up.rgb - lo.rgb);
    }
    return colorSearching(s, hint);
  }
  double opacityFrom(double s, uint32_t& hint) const {
    const uint32_t hi = hint;
    if (hi > 0 && hi < m_opacity.size() && m_opacity[hi - 1].s < s && s < m_opacity[hi].s) {
      const OpacityKnot& lo = m_opacity[hi - 1];
      const OpacityKnot& up = m_opacity[hi];
      const double w = (s - lo.s) / (up.s - lo.s);
      return lo.alpha + w * (up.alpha - lo.alpha);
    }
    return opacitySearching(s, hint);
  }
  /// The largest opacity over [min(s0,s1), max(s0,s1)]: zero means a tet whose scalar
  /// stays in that range is invisible.
  double maxOpacity(double s0, double s1) const;

  const std::vector<ColorKnot>& colorKnots() const { return m_color; }
  const std::vector<OpacityKnot>& opacityKnots() const { return m_opacity; }
  /// Every distinct knot value of both lists, sorted: where c and α may change slope.
  const std::vector<double>& breakpoints() const { return m_breakpoints; }

  /// The same knots, value for value (what decides every colour and opacity).
  bool operator==(const TransferFunction& o) const {
    return m_color == o.m_color && m_opacity == o.m_opacity;
  }

 private:
  glm::dvec3 colorSearching(double s, uint32_t& hint) const;
  double opacitySearching(double s, uint32_t& hint) const;
  std::vector<ColorKnot> m_color;
  std::vector<OpacityKnot> m_opacity;
  std::vector<double> m_breakpoints;
};

}  // namespace tet
