// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>

#include "mesh/fields.h"
#include "mesh/tetgen_mesher.h"

namespace tet {

/// A surface file tetrahedralised by TetGen, with a scalar field at the vertices.
struct SurfaceMesh {
  TetMesh mesh;
  TetGenReport report;
  size_t surfacePoints = 0;
  size_t surfaceFacets = 0;
};

/// Reads a surface (.off .stl .ply .poly .smesh), tetrahedralises it with `options`, and
/// gives it the analytic field named `field` (mesh/fields.h; empty: "boundary-distance"),
/// or, when `volume` is given, the volume sampled at the vertices (field name "volume").
/// Throws std::runtime_error naming the file, or the field and the names there are.
SurfaceMesh meshSurfaceFile(const std::string& path, const std::string& field,
                            const TetGenOptions& options, const RegularVolume* volume = nullptr);

}  // namespace tet
