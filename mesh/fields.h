// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/grid.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// Named analytic scalar fields for meshes without data of their own (TetGen meshes).
enum class AnalyticField {
  kBoundaryDistance,  ///< "boundary-distance": distance to the mesh's boundary surface
  kX,                 ///< "x": the x coordinate (likewise y, z)
  kY,
  kZ,
  kRadius,         ///< "radius": distance from the bounding box centre
  kMarschnerLobb,  ///< "marschner-lobb": Marschner & Lobb 1994, bounding box → [-1,1]³
};

/// Parses a field name (also "distance" and "ml"); nullopt for anything else.
std::optional<AnalyticField> parseAnalyticField(std::string_view name);
/// The canonical name, as parseAnalyticField() accepts it.
const char* analyticFieldName(AnalyticField field);
/// Every canonical name, comma-separated, for help texts and errors.
std::string analyticFieldNames();

/// Marschner & Lobb's test signal (IEEE Visualization 1994, eq. 1) at p ∈ [-1,1]³ with its
/// standard parameters f_M = 6, α = 0.25:
/// ρ = (1 − sin(πz/2) + α(1 + cos(2π f_M cos(π r/2)))) / (2(1 + α)), r = √(x² + y²).
double marschnerLobb(const glm::dvec3& p);

/// The field at every vertex of `mesh`. Boundary distance is exact (point-to-triangle
/// distance to the nearest boundary face, through a bounding-volume tree).
std::vector<double> analyticField(const TetMesh& mesh, AnalyticField field);

/// A regular grid of samples: point (i,j,k) at origin + (i,j,k)·spacing, value at
/// index i + nx·(j + ny·k).
struct RegularVolume {
  GridDims dims;
  glm::dvec3 origin{0.0};
  glm::dvec3 spacing{1.0};
  std::vector<double> values;
};

/// Trilinear interpolation of `volume` at `p`; points outside the grid take the value at
/// the nearest grid point on its boundary (clamped, as a texture sampler would). Throws
/// std::invalid_argument when the values disagree with the dims or the spacing is not
/// positive.
double sampleVolume(const RegularVolume& volume, const glm::dvec3& p);

/// sampleVolume() at every vertex of `mesh`.
std::vector<double> sampleVolumeAtVertices(const TetMesh& mesh, const RegularVolume& volume);

/// A copy of `mesh` with `scalars` (one per vertex) as its field named `name`.
TetMesh withScalars(const TetMesh& mesh, std::vector<double> scalars, std::string name);

}  // namespace tet
