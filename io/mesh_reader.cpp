// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/mesh_reader.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "io/gmsh_files.h"
#include "io/pvtu.h"
#include "io/surface_files.h"
#include "io/surface_mesh.h"
#include "io/tetgen_files.h"
#include "io/vtk_legacy.h"
#include "io/vtk_xml.h"

namespace tet {

TetMesh readMesh(const std::string& path, const MeshReadOptions& options) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such file");
  if (ext == ".raw") return readRawVolume(path, options.raw);
  if (ext == ".node") return readTetGenMesh(path, options.field);
  if (surfaceFormatOf(path)) return meshSurfaceFile(path, options.field, options.tetgen).mesh;
  if (ext == ".msh" || ext == ".mesh")
    return readGmshMesh(path, options.field, options.cellToPoint);
  if (ext == ".vtk")
    return readVtkLegacy(path, options.field, options.raw.split, options.cellToPoint);
  if (ext == ".vtu" || ext == ".vts")
    return readVtkXml(path, options.field, options.raw.split, options.cellToPoint);
  if (ext == ".pvtu") {
    if (options.cellToPoint)
      throw std::runtime_error(path +
                               ": cell-to-point is not available for a .pvtu (its pieces "
                               "are merged by their points)");
    return readVtuPieces(readPvtuIndex(path), options.field);
  }
  throw std::runtime_error(path + ": unknown mesh format '" + ext + "'");
}

}  // namespace tet
