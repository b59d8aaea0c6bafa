// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <glm/glm.hpp>

namespace tet {

/// What one segment contributes: premultiplied colour and transmittance (docs/conventions.md §5).
/// The compositor applies it front to back: C += T·color; T *= transmittance (seed paper eq. 4–5
/// with R_color premultiplied and R_opacity = 1 − transmittance).
struct SegmentRadiance {
  glm::dvec3 color{0.0};
  double transmittance = 1.0;
};

}  // namespace tet
