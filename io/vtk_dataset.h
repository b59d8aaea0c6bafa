// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "io/point_fields.h"
#include "mesh/grid.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// What a VTK file (legacy or XML) holds once decoded, before a scalar is chosen: the
/// points, either a structured grid's dimensions or the unstructured cells already split
/// into tetrahedra, and every point and cell array.
struct VtkDataset {
  std::vector<glm::dvec3> points;
  std::optional<GridDims> grid;  ///< set for structured grids: points in grid order
  std::vector<Tet> tets;         ///< unstructured grids: cells split (mesh/cell_split.h)
  /// Unstructured grids with cell arrays: the cell of each tet (empty: tet i is cell i).
  std::vector<uint32_t> tetCell;
  size_t cellCount = 0;  ///< unstructured grids: the file's cells (grids: their own count)
  std::vector<PointField> fields;      ///< point arrays
  std::vector<PointField> cellFields;  ///< cell arrays (the file's cell order; grids: x fastest)
};

/// Appends the tetrahedra of one VTK cell: tetra (10) as is; voxel (11), hexahedron (12),
/// wedge (13) and pyramid (14) split conformingly. Throws std::runtime_error starting with
/// `where` for any other type (naming it and `cellIndex`), a wrong vertex count, or a
/// vertex index outside 0..pointCount−1.
void appendVtkCell(int type, std::span<const int64_t> ids, size_t pointCount, size_t cellIndex,
                   const std::string& where, std::vector<Tet>& out);

/// The whole file as bytes; throws std::runtime_error naming `path` when it cannot be read.
std::vector<unsigned char> readWholeFile(const std::string& path);

/// Chooses the scalar (`field`, point or cell data, and `cellToPoint`: meshFromArrays() of
/// io/point_fields.h) and builds the TetMesh; structured grids are split with `split`
/// (docs/conventions.md §2), each cell's tets holding its cell value. Errors start with
/// `source`.
TetMesh vtkDatasetToTetMesh(VtkDataset dataset, const std::string& field, GridSplit split,
                            const std::string& source, bool cellToPoint = false);

}  // namespace tet
