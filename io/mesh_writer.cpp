// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/mesh_writer.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "io/atomic_file.h"
#include "io/tetgen_files.h"
#include "io/vtk_legacy.h"

namespace tet {

void writeMesh(const std::string& path, const TetMesh& mesh) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  const auto dir = std::filesystem::path(path).parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir))
    throw std::runtime_error(path + ": folder '" + dir.string() + "' does not exist");
  if (ext == ".node") return writeTetGen(path, mesh);
  if (ext == ".vtk") {
    const auto tmp = temporaryBeside(path);
    try {
      writeVtkLegacy(tmp.string(), mesh);
    } catch (...) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw;
    }
    return commitTemporary(tmp, path);
  }
  throw std::runtime_error(path + ": cannot write meshes as '" + ext + "' (use .node or .vtk)");
}

}  // namespace tet
