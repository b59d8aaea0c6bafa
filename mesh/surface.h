// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "mesh/bounds.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// One facet of a piecewise linear complex (TetGen's PLC): one or more polygons that lie
/// in a common plane (a polygon of 1 or 2 vertices is a point or a segment inside the
/// facet), and holes in the facet, each a point inside the hole.
struct SurfaceFacet {
  std::vector<std::vector<uint32_t>> polygons;  ///< 0-based vertex indices
  std::vector<glm::dvec3> holes;
  int marker = 0;  ///< boundary marker from the file (0: none)
};

/// A subdomain seed of a PLC: the region containing `point` gets `attribute`, and its
/// tetrahedra at most `maxVolume` (world units cubed; <= 0: no constraint).
struct SurfaceRegion {
  glm::dvec3 point{0.0};
  double attribute = 0.0;
  double maxVolume = 0.0;
};

/// A closed surface or PLC as surface files hold it (OFF, STL, PLY: one triangle or
/// polygon per facet; TetGen .poly/.smesh: facets with polygons and holes, volume holes,
/// regions). Plain data; validate() checks indices and coordinates.
struct Surface {
  std::vector<glm::dvec3> points;
  std::vector<SurfaceFacet> facets;
  std::vector<glm::dvec3> holes;  ///< points inside volume holes (carved away)
  std::vector<SurfaceRegion> regions;

  /// Throws std::invalid_argument naming `source` and the facet, polygon or point at
  /// fault: indices out of range, empty polygons, non-finite coordinates, no facets.
  void validate(const std::string& source) const;
  /// Box around the points.
  Bounds bounds() const;
  /// True when every facet is one polygon of three distinct vertices and has no holes.
  bool isTriangleSurface() const;
  /// Every polygon of three or more vertices fanned into triangles (vertex 0 to each edge):
  /// exact for the convex polygons of OFF/PLY/STL files and TetGen's facets.
  std::vector<std::array<uint32_t, 3>> triangles() const;
};

/// Builds a surface from a triangle list (every facet one triangle).
Surface triangleSurface(std::vector<glm::dvec3> points,
                        const std::vector<std::array<uint32_t, 3>>& triangles);

/// The boundary of a tet mesh: every face that belongs to exactly one tetrahedron, oriented
/// with its normal (right-hand rule) pointing out of the mesh. Order: by tet, then by the
/// face opposite vertex 0..3.
std::vector<std::array<uint32_t, 3>> boundaryTriangles(const TetMesh& mesh);

/// Edges of a triangle surface used by other than exactly two triangles, as (a, b, uses)
/// with a < b: empty for a closed 2-manifold surface.
std::vector<std::array<uint32_t, 3>> nonManifoldEdges(
    const std::vector<std::array<uint32_t, 3>>& triangles);

}  // namespace tet
