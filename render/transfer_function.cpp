// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tet {
namespace {

template <class Knot>
void checkKnots(const std::vector<Knot>& knots, const char* what) {
  if (knots.empty()) throw std::invalid_argument(std::string(what) + " knot list is empty");
  for (size_t i = 0; i < knots.size(); ++i) {
    if (!std::isfinite(knots[i].s)) {
      std::ostringstream msg;
      msg << what << " knot " << i << " has non-finite scalar " << knots[i].s;
      throw std::invalid_argument(msg.str());
    }
    if (i > 0 && knots[i].s < knots[i - 1].s) {
      std::ostringstream msg;
      msg << what << " knots are not non-decreasing: knot " << i << " at " << knots[i].s
          << " follows " << knots[i - 1].s;
      throw std::invalid_argument(msg.str());
    }
  }
}

void checkUnit(double v, const char* what, size_t i) {
  if (!(v >= 0.0 && v <= 1.0)) {
    std::ostringstream msg;
    msg << what << " knot " << i << " has value " << v << " outside [0, 1]";
    throw std::invalid_argument(msg.str());
  }
}

// Piecewise-linear lookup. upper_bound puts s exactly on a duplicated knot above the step.
// `hint` (may be null) is the answer of the last lookup, upper_bound's index: while s stays
// in that knot segment a compare against its ends replaces the search, with the same result
// (the header's inline colorFrom()/opacityFrom() take the strict inside of it the same way).
template <class Knot, class Value>
Value lookup(const std::vector<Knot>& knots, double s, Value Knot::*value, uint32_t* hint) {
  if (!(s > knots.front().s)) return knots.front().*value;
  if (!(s < knots.back().s)) return knots.back().*value;
  size_t hi = hint ? *hint : 0;
  if (!(hi > 0 && hi < knots.size() && knots[hi - 1].s <= s && s < knots[hi].s)) {
    hi = size_t(std::upper_bound(knots.begin(), knots.end(), s,
                                 [](double v, const Knot& k) { return v < k.s; }) -
                knots.begin());
    if (hint) *hint = uint32_t(hi);
  }
  const Knot& lo = knots[hi - 1];
  const Knot& up = knots[hi];
  const double w = (s - lo.s) / (up.s - lo.s);
  return lo.*value + w * (up.*value - lo.*value);
}

}  // namespace

TransferFunction::TransferFunction(std::vector<ColorKnot> color, std::vector<OpacityKnot> opacity)
    : m_color(std::move(color)), m_opacity(std::move(opacity)) {
  checkKnots(m_color, "colour");
  checkKnots(m_opacity, "opacity");
  for (size_t i = 0; i < m_color.size(); ++i)
    for (int c = 0; c < 3; ++c) checkUnit(m_color[i].rgb[c], "colour", i);
  for (size_t i = 0; i < m_opacity.size(); ++i) checkUnit(m_opacity[i].alpha, "opacity", i);
  for (const auto& k : m_color) m_breakpoints.push_back(k.s);
  for (const auto& k : m_opacity) m_breakpoints.push_back(k.s);
  std::sort(m_breakpoints.begin(), m_breakpoints.end());
  m_breakpoints.erase(std::unique(m_breakpoints.begin(), m_breakpoints.end()), m_breakpoints.end());
}

TransferFunction TransferFunction::ramp(double s0, double s1) {
  if (!(s1 > s0)) s1 = s0 + 1.0;  // a constant field still gets a usable ramp
  const double mid = 0.5 * (s0 + s1);
  return TransferFunction({{s0, {0.231373, 0.298039, 0.752941}},
                           {mid, {0.865003, 0.865003, 0.865003}},
                           {s1, {0.705882, 0.0156863, 0.14902}}},
                          {{s0, 0.0}, {s1, 1.0}});
}

glm::dvec3 TransferFunction::color(double s) const {
  return lookup(m_color, s, &ColorKnot::rgb, nullptr);
}

double TransferFunction::opacity(double s) const {
  return lookup(m_opacity, s, &OpacityKnot::alpha, nullptr);
}

glm::dvec3 TransferFunction::colorSearching(double s, uint32_t& hint) const {
  return lookup(m_color, s, &ColorKnot::rgb, &hint);
}

double TransferFunction::opacitySearching(double s, uint32_t& hint) const {
  return lookup(m_opacity, s, &OpacityKnot::alpha, &hint);
}

double TransferFunction::maxOpacity(double s0, double s1) const {
  if (s1 < s0) std::swap(s0, s1);
  double m = std::max(opacity(s0), opacity(s1));
  for (const auto& k : m_opacity)
    if (k.s >= s0 && k.s <= s1) m = std::max(m, k.alpha);
  return m;
}

}  // namespace tet
