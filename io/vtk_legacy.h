// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstddef>
#include <string>

#include "io/vtk_dataset.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// Decodes a VTK legacy file (`# vtk DataFile Version 2.0 … 5.1`) held in memory:
/// DATASET UNSTRUCTURED_GRID, STRUCTURED_GRID or STRUCTURED_POINTS, ASCII or BINARY
/// (big-endian, as the format prescribes); POINT_DATA SCALARS (with LOOKUP_TABLE), VECTORS,
/// NORMALS, TENSORS, TEXTURE_COORDINATES and FIELD arrays become point fields; CELL_DATA is
/// read and skipped. Both cell layouts: the classic `CELLS n size` and version 5's
/// OFFSETS/CONNECTIVITY. Every count is checked against the bytes left before anything is
/// allocated. Throws std::runtime_error "`source`: line L, byte B: what".
VtkDataset parseVtkLegacy(const unsigned char* data, size_t size, const std::string& source);

/// Reads a `.vtk` legacy file into a TetMesh (`field` and `cellToPoint` as meshFromArrays()
/// of io/point_fields.h: POINT_DATA and CELL_DATA arrays; `split` for structured grids). The file is streamed through a window of a few MB, never held whole;
/// cell lists are kept compactly (a list of tetra becomes the mesh's tets in place), so
/// loading holds little more than the mesh.
TetMesh readVtkLegacy(const std::string& path, const std::string& field, GridSplit split,
                      bool cellToPoint = false);

/// Writes `mesh` as a legacy VTK 3.0 BINARY UNSTRUCTURED_GRID of tetra cells with the
/// scalar as POINT_DATA SCALARS (double), which ParaView and VTK open. Throws
/// std::runtime_error naming the file; the caller makes the write atomic.
void writeVtkLegacy(const std::string& path, const TetMesh& mesh);

}  // namespace tet
