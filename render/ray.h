// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <glm/glm.hpp>

namespace tet {

/// A ray from `origin` along unit `dir`; the parameter t is world length (docs/conventions.md §5).
struct Ray {
  glm::dvec3 origin{0.0};
  glm::dvec3 dir{0.0, 0.0, 1.0};  // unit length
  glm::dvec3 at(double t) const { return origin + t * dir; }
};

}  // namespace tet
