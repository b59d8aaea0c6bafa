// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>

#include "io/raw_volume.h"
#include "mesh/tet_mesh.h"
#include "mesh/tetgen_mesher.h"

namespace tet {

/// How to turn a file into a TetMesh.
struct MeshReadOptions {
  /// The point or cell array used as the scalar (docs/conventions.md §8: NAME, point:NAME,
  /// cell:NAME, NAME:0|1|2|x|y|z|mag); empty: the first point array, else the first cell array.
  std::string field;
  /// Convert a cell array to point data as VTK's vtkCellDataToPointData does (each point the
  /// mean of its cells' values) instead of rendering it constant per cell.
  bool cellToPoint = false;
  RawVolumeOptions raw;  ///< for .raw volumes
  /// Surfaces (.off .stl .ply .poly .smesh) are tetrahedralised by TetGen with these, and
  /// `field` names their analytic field (mesh/fields.h; default boundary-distance).
  /// Default: quality 2 and tets of at most 1e-5 of the bounding box's volume.
  TetGenOptions tetgen{.maxVolumeOfBox = 1e-5};
};

/// Reads any supported mesh file, chosen by extension. Throws std::runtime_error naming
/// the file and what is wrong with it.
TetMesh readMesh(const std::string& path, const MeshReadOptions& options);

}  // namespace tet
