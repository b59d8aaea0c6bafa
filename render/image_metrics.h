// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <glm/glm.hpp>

#include "render/image.h"

namespace tet {

/// Error of an image against a reference (docs/conventions.md §7), both composited over the same
/// background: RMSE over every RGB value, and the largest absolute difference.
struct ImageError {
  double rmse = 0.0;                                  ///< linear units, [0, 1]
  double maxAbs = 0.0;                                ///< linear units, [0, 1]
  double rmseLevels() const { return 255.0 * rmse; }  ///< in 8-bit levels
  double maxLevels() const { return 255.0 * maxAbs; }
};

/// Compares `image` with `reference` composited over `background` (docs/conventions.md §5: C +
/// T·bg). Throws std::invalid_argument when the sizes differ.
ImageError imageError(const Image& image, const Image& reference,
                      const glm::dvec3& background = glm::dvec3(0.0));

}  // namespace tet
