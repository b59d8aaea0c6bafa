// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <glm/glm.hpp>

namespace tet {

/// Shape of a tet's screen-space projection (seed paper §2.3.4–2.3.5).
enum class FootprintShape {
  kTriangle,       ///< one projected vertex lies inside (or on) the triangle of the others
  kQuadrilateral,  ///< the four projected vertices are in convex position
  kPolygon,        ///< a tet clipped by the camera's near plane: up to 7 hull vertices
};

/// A convex screen-space footprint: its hull vertices in counter-clockwise order (in
/// pixel coordinates, y down, so "counter-clockwise" is as seen on screen mirrored).
struct Footprint {
  FootprintShape shape = FootprintShape::kTriangle;
  int count = 0;  ///< hull vertices (1 or 2 only for degenerate, zero-area projections)
  std::array<glm::dvec2, 8> hull{};
  /// For a triangle from four points: which input vertex lies inside (−1 otherwise).
  int innerVertex = -1;
};

/// Classifies four projected vertices as triangle or quadrilateral and orders the hull.
/// Equivalent to the paper's "is one vertex inside the triangle of the other three" test,
/// but computed as a convex hull, so coincident and collinear projections (a tet seen
/// edge-on, a vertex exactly behind another) are a triangle, not a special case.
Footprint classifyFootprint(const std::array<glm::dvec2, 4>& q);

/// The convex hull of `n` (<= 8) points, as a footprint of shape kPolygon.
Footprint hullFootprint(const glm::dvec2* points, int n);

/// True when `p` lies inside the footprint or within `tolerance` pixels of it. Callers
/// use a small positive tolerance so that the list is conservative: the exact decision
/// is the ray–tet intersection's, and a missed candidate would be a lost segment.
bool footprintCovers(const Footprint& f, const glm::dvec2& p, double tolerance);

}  // namespace tet
