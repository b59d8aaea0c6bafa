// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/surface_mesh.h"

#include <stdexcept>

#include "io/surface_files.h"
#include "mesh/option_error.h"

namespace tet {

SurfaceMesh meshSurfaceFile(const std::string& path, const std::string& field,
                            const TetGenOptions& options, const RegularVolume* volume) {
  std::optional<AnalyticField> analytic = AnalyticField::kBoundaryDistance;
  if (!volume && !field.empty()) {
    analytic = parseAnalyticField(field);
    if (!analytic)
      throw OptionError("field", "'" + field + "' is not an analytic field of a surface (" +
                                     analyticFieldNames() + ")");
  }
  const Surface surface = readSurface(path);
  TetGenResult tg = tetrahedralizeSurface(surface, options, path);
  SurfaceMesh out;
  out.report = tg.report;
  out.surfacePoints = surface.points.size();
  out.surfaceFacets = surface.facets.size();
  if (volume) {
    out.mesh = withScalars(tg.mesh, sampleVolumeAtVertices(tg.mesh, *volume), "volume");
  } else {
    out.mesh =
        withScalars(tg.mesh, analyticField(tg.mesh, *analytic), analyticFieldName(*analytic));
  }
  return out;
}

}  // namespace tet
