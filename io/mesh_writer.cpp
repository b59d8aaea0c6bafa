// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/mesh_writer.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "io/vtk_legacy.h"

namespace tet {
namespace {

std::filesystem::path temporaryBeside(const std::filesystem::path& target) {
  return target.parent_path() /
         (".tmp-" + std::to_string(::getpid()) + "-" + target.filename().string());
}

void commit(const std::filesystem::path& tmp, const std::filesystem::path& target) {
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(target.string() + ": cannot replace: " + ec.message());
  }
}

void writeTetGen(const std::filesystem::path& nodePath, const TetMesh& mesh) {
  std::filesystem::path elePath = nodePath;
  elePath.replace_extension(".ele");
  const auto nodeTmp = temporaryBeside(nodePath);
  const auto eleTmp = temporaryBeside(elePath);
  {
    std::ofstream out(nodeTmp);
    if (!out) throw std::runtime_error(nodePath.string() + ": cannot write");
    out.precision(17);
    out << "# " << mesh.scalarName() << "\n";
    out << mesh.vertexCount() << " 3 1 0\n";
    for (size_t i = 0; i < mesh.vertexCount(); ++i) {
      const auto& p = mesh.positions()[i];
      out << i << " " << p.x << " " << p.y << " " << p.z << " " << mesh.scalars()[i] << "\n";
    }
    if (!out) throw std::runtime_error(nodePath.string() + ": write failed");
  }
  {
    std::ofstream out(eleTmp);
    if (!out) throw std::runtime_error(elePath.string() + ": cannot write");
    out << mesh.tetCount() << " 4 0\n";
    for (size_t i = 0; i < mesh.tetCount(); ++i) {
      const Tet& t = mesh.tets()[i];
      out << i << " " << t[0] << " " << t[1] << " " << t[2] << " " << t[3] << "\n";
    }
    if (!out) throw std::runtime_error(elePath.string() + ": write failed");
  }
  commit(nodeTmp, nodePath);
  commit(eleTmp, elePath);
}

}  // namespace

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
    return commit(tmp, path);
  }
  throw std::runtime_error(path + ": cannot write meshes as '" + ext + "' (use .node or .vtk)");
}

}  // namespace tet
