// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <glm/glm.hpp>

#include "render/camera.h"

namespace tet {

/// True when no pixel ray of `camera` can cross the tet with positive length: all four
/// vertices lie strictly outside one side of the view frustum (left, right, top, bottom of
/// the image) or none lies in front of the camera. Convexity makes the vertex test exact up
/// to a relative margin of 1e-9 kept on the inside.
bool tetOutsideView(const Camera& camera, const std::array<glm::dvec3, 4>& p);

}  // namespace tet
