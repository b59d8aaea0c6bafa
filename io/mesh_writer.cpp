// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/mesh_writer.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "io/tetgen_files.h"

namespace tet {

void writeMesh(const std::string& path, const TetMesh& mesh) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  const auto dir = std::filesystem::path(path).parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir))
    throw std::runtime_error(path + ": folder '" + dir.string() + "' does not exist");
  if (ext == ".node") return writeTetGen(path, mesh);
  throw std::runtime_error(path + ": cannot write meshes as '" + ext + "' (use .node)");
}

}  // namespace tet
