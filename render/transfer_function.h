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
    return insideHint(m_color, s, hint) ? lerpAt(m_color, s, hint, &ColorKnot::rgb)
                                        : colorSearching(s, hint);
  }
  double opacityFrom(double s, uint32_t& hint) const {
    return insideHint(m_opacity, s, hint) ? lerpAt(m_opacity, s, hint, &OpacityKnot::alpha)
                                          : opacitySearching(s, hint);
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
  // s strictly inside knot segment hi (upper_bound's index: knots hi − 1 and hi).
  template <class Knot>
  static bool insideHint(const std::vector<Knot>& knots, double s, uint32_t hi) {
    return hi > 0 && hi < knots.size() && knots[hi - 1].s < s && s < knots[hi].s;
  }
  // The value there, interpolated as the search interpolates.
  template <class Knot, class Value>
  static Value lerpAt(const std::vector<Knot>& knots, double s, uint32_t hi, Value Knot::*value) {
    const Knot& lo = knots[hi - 1];
    const Knot& up = knots[hi];
    const double w = (s - lo.s) / (up.s - lo.s);
    return lo.*value + w * (up.*value - lo.*value);
  }
  glm::dvec3 colorSearching(double s, uint32_t& hint) const;
  double opacitySearching(double s, uint32_t& hint) const;
  std::vector<ColorKnot> m_color;
  std::vector<OpacityKnot> m_opacity;
  std::vector<double> m_breakpoints;
};

}  // namespace tet
