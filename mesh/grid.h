// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "mesh/enum_names.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// How each hexahedral cell of a structured grid becomes tetrahedra (docs/conventions.md §2).
enum class GridSplit {
  kPaper5,  ///< the seed paper's five tets, identical in every cell (NOT conforming)
  kAlt5,    ///< five tets, mirrored (x → 1−x) in odd cells: conforming; the default
  kKuhn6,   ///< six tets around the diagonal 000–111: conforming
};

/// The one name table of GridSplit.
inline constexpr EnumName<GridSplit> kGridSplitNames[] = {
    {GridSplit::kPaper5, "paper5"}, {GridSplit::kAlt5, "alt5"}, {GridSplit::kKuhn6, "kuhn6"}};
/// "paper5", "alt5" or "kuhn6"; nullopt for anything else.
inline std::optional<GridSplit> parseGridSplit(std::string_view name) {
  return parseEnum<GridSplit>(kGridSplitNames, name);
}
inline const char* gridSplitName(GridSplit split) {
  return enumName<GridSplit>(kGridSplitNames, split);
}

/// Point counts of a structured grid; point (i,j,k) has index i + nx·(j + ny·k).
struct GridDims {
  uint32_t nx = 0, ny = 0, nz = 0;
  uint64_t pointCount() const { return uint64_t(nx) * ny * nz; }
  uint64_t cellCount() const {
    return nx < 2 || ny < 2 || nz < 2 ? 0 : uint64_t(nx - 1) * (ny - 1) * (nz - 1);
  }
  uint32_t index(uint32_t i, uint32_t j, uint32_t k) const { return i + nx * (j + ny * k); }
};

/// Tets per cell of a split (5 or 6).
int tetsPerCell(GridSplit split);

/// The tetrahedra of a structured grid's cells, in cell order (x fastest), `tetsPerCell`
/// per cell. Throws std::invalid_argument when the grid has over 2^32 points.
std::vector<Tet> splitGrid(const GridDims& dims, GridSplit split);

/// splitGrid() with every tet oriented positively in index space (i,j,k), as
/// gridToTetMesh() builds them: `tetsPerCell` per cell, in cell order.
std::vector<Tet> gridTets(const GridDims& dims, GridSplit split);

/// A regular grid's point positions: origin + (i,j,k) ⊙ spacing.
std::vector<glm::dvec3> regularGridPoints(const GridDims& dims, const glm::dvec3& origin,
                                          const glm::dvec3& spacing);

/// Tetrahedralises a (possibly curvilinear) structured grid with one scalar per point.
TetMesh gridToTetMesh(const GridDims& dims, std::vector<glm::dvec3> points,
                      std::vector<double> scalars, GridSplit split,
                      std::string scalarName = "scalar");

}  // namespace tet
