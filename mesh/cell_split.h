// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mesh/tet_mesh.h"

namespace tet {

/// Conforming splits of linear cells into tetrahedra, vertex order as VTK numbers them.
///
/// The rule: every quadrilateral face is cut by the diagonal through its vertex with the
/// smallest global index, and the cell is the cone from its own smallest-index vertex `v`
/// over the triangles of the faces that do not contain `v`. A face holding `v` is then cut
/// through `v`, which is also that face's smallest vertex, so the two cells sharing any
/// face cut it the same way: the mesh conforms, without Steiner points, whatever the
/// numbering. The cone is valid for convex cells (every cell of a sane grid); a warped,
/// non-convex cell may give inverted tets, which TetMesh reorients and counts.
/// Tets are appended to `out` in any orientation (TetMesh normalises them).

/// Hexahedron: bottom quad 0,1,2,3, top quad 4,5,6,7, vertical edges i–(i+4). 6 tets.
void splitHexahedron(const std::array<uint32_t, 8>& v, std::vector<Tet>& out);

/// Wedge (prism): triangles 0,1,2 and 3,4,5, edges 0–3, 1–4, 2–5. 3 tets.
void splitWedge(const std::array<uint32_t, 6>& v, std::vector<Tet>& out);

/// Pyramid: base quad 0,1,2,3, apex 4. 2 tets.
void splitPyramid(const std::array<uint32_t, 5>& v, std::vector<Tet>& out);

}  // namespace tet
