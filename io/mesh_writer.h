// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>

#include "mesh/tet_mesh.h"

namespace tet {

/// Writes a tet mesh with its scalar, format from the extension: `.vtk` (legacy binary
/// unstructured grid, io/vtk_legacy.h) or `.node` (with `.ele` beside it, TetGen, 0-based,
/// the scalar as the first node attribute). Written through temporary files and renamed,
/// so a failure leaves nothing behind. Throws std::runtime_error naming the file.
void writeMesh(const std::string& path, const TetMesh& mesh);

}  // namespace tet
