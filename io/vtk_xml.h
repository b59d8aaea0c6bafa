// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstddef>
#include <string>

#include "io/vtk_dataset.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// Decodes a VTK XML file held in memory: `UnstructuredGrid` (.vtu) or `StructuredGrid`
/// (.vts), one or several Pieces; DataArrays `ascii`, `binary` (base64) or `appended`
/// (raw or base64), uncompressed or vtkZLibDataCompressor blocks, UInt32 or UInt64
/// header_type, either byte_order, every numeric type (Int8 … UInt64, Float32, Float64).
/// Pieces of a StructuredGrid are placed by their Extent into the WholeExtent (shared
/// boundary points may repeat). XML parsing is pugixml's, inflation zlib's. Sizes claimed
/// by headers are checked against the bytes present before anything is allocated. Throws
/// std::runtime_error "`source`: byte B: what".
VtkDataset parseVtkXml(const unsigned char* data, size_t size, const std::string& source);

/// Reads a `.vtu` or `.vts` file into a TetMesh (`field` and `cellToPoint` as
/// meshFromArrays() of io/point_fields.h: `<PointData>` and `<CellData>` arrays; `split` for
/// structured grids).
TetMesh readVtkXml(const std::string& path, const std::string& field, GridSplit split,
                   bool cellToPoint = false);

}  // namespace tet
