// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>
#include <vector>

#include "mesh/tet_mesh.h"

namespace tet {

/// The piece files a ParaView parallel unstructured grid (`.pvtu`) lists, in its order,
/// each `Source` resolved against the `.pvtu`'s folder. Reads only the index, not the
/// pieces. Throws std::runtime_error naming the file (and the piece) at fault.
std::vector<std::string> readPvtuIndex(const std::string& path);

/// Reads the `.vtu` pieces `paths` (io/vtk_xml.h, `field` as there) and merges them into one
/// mesh, the points that pieces share welded (mesh/kd_partition.h mergeMeshes).
TetMesh readVtuPieces(const std::vector<std::string>& paths, const std::string& field);

/// Writes `mesh` as a VTK XML UnstructuredGrid of tetra cells (`.vtu`): Float64 points,
/// Int64 connectivity and offsets, the scalar as a Float64 point array named
/// mesh.scalarName(), appended raw data with UInt64 headers. Through a temporary file and a
/// rename. Throws std::runtime_error naming the file.
void writeVtu(const std::string& path, const TetMesh& mesh);

/// Writes `pieces` as a ParaView parallel unstructured grid: `DIR/NAME.pvtu` and, beside
/// it, the folder `DIR/NAME/` of pieces `NAME_0.vtu` … (ParaView's own layout). The index
/// is written last, so a failure never leaves a `.pvtu` naming missing pieces. Throws
/// std::runtime_error naming the file or folder at fault.
void writePvtu(const std::string& path, const std::vector<TetMesh>& pieces);

}  // namespace tet
