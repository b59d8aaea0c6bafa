// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

// Exact geometric predicates for the mesh checks. The implementation (cgal_checks.cpp) is
// the only file of the checks that includes CGAL; this header does not.

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "mesh/mesh_check.h"

namespace tet::exact {

/// Sign (-1, 0, +1) of orient3d (docs/conventions.md §1) of every tet as stored, evaluated exactly
/// on the double coordinates (CGAL's filtered exact predicates). Parallel.
std::vector<int8_t> tetOrientations(const std::vector<glm::dvec3>& positions,
                                    const std::vector<Tet>& tets);

/// Sign of orient3d(p0,p1,p2,p3), exact.
int orientation(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                const glm::dvec3& p3);

/// Why four points of exactly zero orientation are degenerate.
Degeneracy degeneracy(const std::array<glm::dvec3, 4>& p);

/// True iff triangles a and b lie in one plane and their interiors overlap (the
/// intersection has positive area), exactly. Triangles that only touch along an edge or
/// at a point, that are not coplanar, or that are degenerate give false.
bool coplanarTrianglesOverlap(const std::array<glm::dvec3, 3>& a,
                              const std::array<glm::dvec3, 3>& b);

}  // namespace tet::exact
