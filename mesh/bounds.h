// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <glm/glm.hpp>
#include <limits>

namespace tet {

/// Axis-aligned box in world units. Empty until the first point is added.
struct Bounds {
  glm::dvec3 lo{std::numeric_limits<double>::infinity()};
  glm::dvec3 hi{-std::numeric_limits<double>::infinity()};

  void extend(const glm::dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  glm::dvec3 center() const { return 0.5 * (lo + hi); }
  glm::dvec3 extent() const { return hi - lo; }
  /// Length of the box diagonal; 0 for an empty box.
  double diagonal() const { return empty() ? 0.0 : glm::length(hi - lo); }
};

}  // namespace tet
