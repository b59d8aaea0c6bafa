// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>

#include "io/raw_volume.h"
#include "mesh/tet_mesh.h"
#include "mesh/tetgen_mesher.h"

namespace tet {

/// How to turn a file into a TetMesh.
struct MeshReadOptions {
  std::string field;     ///< point array used as the scalar; empty: the first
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
