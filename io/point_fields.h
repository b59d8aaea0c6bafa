// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mesh/tet_mesh.h"

namespace tet {

/// A named point (or cell) array as files hold it: `components` values per tuple, interleaved.
struct PointField {
  std::string name;
  int components = 1;
  std::vector<double> values;  ///< tuples · components (a tuple per point, or per cell)
};

/// Picks the scalar of docs/conventions.md §8 `--field` among point arrays: "" (the first
/// array), "NAME" (a 1-component array, or a vector array by magnitude), "NAME:mag"
/// (magnitude), "NAME:K" or "NAME:x|y|z" (component K, x = 0). Throws std::runtime_error
/// naming `source`, the request and the arrays there are.
std::vector<double> selectField(const std::vector<PointField>& fields, const std::string& request,
                                size_t pointCount, const std::string& source,
                                std::string* chosenName = nullptr);

/// What a file holds before a scalar is chosen: its vertices, its volume cells already split
/// into tets, which file cell each tet comes from, and its point and cell arrays.
struct MeshArrays {
  std::vector<glm::dvec3> points;
  std::vector<Tet> tets;
  /// The file cell of each tet, nondecreasing (a cell's tets are consecutive); empty: tet i
  /// is cell i (a file of tetrahedra only).
  std::vector<uint32_t> tetCell;
  size_t cellCount = 0;                 ///< the file's volume cells
  std::vector<PointField> pointFields;  ///< points.size() tuples each
  std::vector<PointField> cellFields;   ///< cellCount tuples each
};

/// The scalar's choice and conversion (docs/conventions.md §8):
/// - `field` "" takes the first point array, else the first cell array; "NAME" a point or
///   a cell array of that name (both: the point array, with a note on stderr), with the
///   component suffixes of selectField(); "point:NAME" and "cell:NAME" choose the kind
///   ("point:" or "cell:" alone: the first of that kind).
/// - a cell array becomes per-tet values, constant over each tet (TetMesh::withCellScalars);
///   with `cellToPoint` it is converted to point data instead, as VTK's
///   vtkCellDataToPointData does (cellToPointAverage()), and a bare NAME or "" then looks
///   among the cell arrays first.
/// - a file with no point or cell array at all gets the constant 0 (with a note on stderr).
/// Throws std::runtime_error starting with `source`; a name that is not there lists the
/// point and cell arrays there are.
TetMesh meshFromArrays(MeshArrays arrays, const std::string& field, bool cellToPoint,
                       const std::string& source);

/// vtkCellDataToPointData's rule: each point gets the mean of the values of the cells that
/// use it (each cell counted once, however many of its tets hold the point), in ascending
/// cell order; a point no cell uses gets 0. `tetCell` as in MeshArrays.
std::vector<double> cellToPointAverage(const std::vector<Tet>& tets,
                                       const std::vector<uint32_t>& tetCell,
                                       const std::vector<double>& cellValues, size_t pointCount);

}  // namespace tet
