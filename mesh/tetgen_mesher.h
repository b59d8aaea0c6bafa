// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mesh/surface.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// TetGen switches, as options. Defaults: a quality mesh (radius–edge ratio ≤ 2, TetGen's
/// own `-q` default), no volume bound, Steiner points allowed on the boundary.
struct TetGenOptions {
  double quality = 2.0;      ///< radius–edge bound (`-q`); 0: no quality refinement
  double minDihedral = 0.0;  ///< minimum dihedral angle in degrees (`-q/D`); 0: TetGen's
  double maxVolume = 0.0;    ///< global maximum tet volume (`-a`); 0: none
  /// When maxVolume is 0: the bound as a fraction of the surface's bounding-box volume
  /// (0: none). `tetrender render` uses 1e-5 so that a field has interior vertices.
  double maxVolumeOfBox = 0.0;
  bool keepBoundary = false;  ///< `-Y`: no Steiner points on the input boundary
  /// Region volume bounds and attributes from the PLC (`-a` without a number, `-A`) are
  /// applied whenever the surface has regions.
  bool verbose = false;  ///< drop `-Q` and let TetGen print its statistics to stdout
  /// Run TetGen in a forked child process, so that a crash inside TetGen becomes an error
  /// (TetGen 1.5.0 segfaults on some inputs its own checks miss) instead of killing us.
  bool isolate = true;
};

/// What TetGen did.
struct TetGenReport {
  std::string switches;  ///< the switch string passed to tetrahedralize()
  double seconds = 0.0;
  size_t inputPoints = 0;
  size_t inputFacets = 0;
  size_t steinerPoints = 0;  ///< output vertices minus input points
};

/// The result: the tet mesh (scalar 0 named "zero"; give it a field with mesh/fields.h),
/// its boundary triangles as TetGen reports them, and the report.
struct TetGenResult {
  TetMesh mesh;
  std::vector<std::array<uint32_t, 3>> boundary;
  TetGenReport report;
};

/// Tetrahedralises the volume a closed surface or PLC encloses with TetGen's library API
/// (the one place that includes <tetgen.h>). `source` names the input in errors.
/// Throws std::runtime_error with a clear reason for TetGen's failures (self-intersecting
/// facets, an open surface that encloses no volume, features too small, out of memory, ...)
/// and for a triangle surface with edges not shared by exactly two triangles; never exits.
TetGenResult tetrahedralizeSurface(const Surface& surface, const TetGenOptions& options,
                                   const std::string& source);

/// The TetGen switch string for `options` on `surface` (e.g. "pzQq2a0.01Y").
std::string tetgenSwitches(const TetGenOptions& options, const Surface& surface);

/// The Delaunay tetrahedralisation of a point set (TetGen without `-p`: no surface, no
/// quality refinement, no Steiner points): the tets fill the convex hull of the points.
/// Duplicate points are merged by TetGen and take no part. Scalar 0 named "zero".
/// Throws std::runtime_error when TetGen fails or the points span no volume.
TetMesh delaunayTetrahedralization(const std::vector<glm::dvec3>& points,
                                   const std::string& source);

}  // namespace tet
