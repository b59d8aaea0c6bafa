// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/pvtu.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <pugixml.hpp>
#include <stdexcept>

#include "io/atomic_file.h"
#include "io/vtk_xml.h"
#include "mesh/grid.h"
#include "mesh/kd_partition.h"

namespace tet {
namespace {

constexpr uint8_t kVtkTetra = 10;

// An appended block: UInt64 byte count, then the bytes.
template <typename T>
void appendBlock(std::ofstream& out, const std::vector<T>& values) {
  const uint64_t bytes = values.size() * sizeof(T);
  out.write(reinterpret_cast<const char*>(&bytes), sizeof bytes);
  out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(bytes));
}

std::string xmlEscaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

void writeVtuFile(const std::filesystem::path& path, const TetMesh& mesh) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  const uint64_t n = mesh.vertexCount(), m = mesh.tetCount();
  const uint64_t scalarBytes = 8 + 8 * n, pointBytes = 8 + 24 * n, connBytes = 8 + 32 * m,
                 offsetBytes = 8 + 8 * m;
  const std::string name = xmlEscaped(mesh.scalarName());
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << m << "\">\n"
      << "      <PointData Scalars=\"" << name << "\">\n"
      << "        <DataArray type=\"Float64\" Name=\"" << name
      << "\" format=\"appended\" offset=\"0\"/>\n      </PointData>\n"
      << "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" "
         "format=\"appended\" offset=\""
      << scalarBytes << "\"/>\n      </Points>\n      <Cells>\n"
      << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\""
      << scalarBytes + pointBytes << "\"/>\n"
      << "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\""
      << scalarBytes + pointBytes + connBytes << "\"/>\n"
      << "        <DataArray type=\"UInt8\" Name=\"types\" format=\"appended\" offset=\""
      << scalarBytes + pointBytes + connBytes + offsetBytes << "\"/>\n"
      << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n"
         "  <AppendedData encoding=\"raw\">\n   _";
  appendBlock(out, mesh.scalars());
  std::vector<double> xyz;
  xyz.reserve(3 * n);
  for (const glm::dvec3& p : mesh.positions()) xyz.insert(xyz.end(), {p.x, p.y, p.z});
  appendBlock(out, xyz);
  xyz = {};
  std::vector<int64_t> conn;
  conn.reserve(4 * m);
  for (const Tet& t : mesh.tets()) conn.insert(conn.end(), {t[0], t[1], t[2], t[3]});
  appendBlock(out, conn);
  conn.clear();
  for (uint64_t i = 1; i <= m; ++i) conn.push_back(int64_t(4 * i));
  appendBlock(out, conn);
  appendBlock(out, std::vector<uint8_t>(m, kVtkTetra));
  out << "\n  </AppendedData>\n</VTKFile>\n";
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": write failed (disk full?)");
}

// Writes through a temporary beside `target`, renamed when complete.
template <typename Write>
void writeAtomically(const std::filesystem::path& target, Write write) {
  const auto tmp = temporaryBeside(target);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  commitTemporary(tmp, target);
}

}  // namespace

std::vector<std::string> readPvtuIndex(const std::string& path) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(path.c_str());
  if (!parsed)
    throw std::runtime_error(path + ": byte " + std::to_string(parsed.offset) + ": " +
                             parsed.description());
  const pugi::xml_node root = doc.child("VTKFile");
  if (!root || std::string(root.attribute("type").value()) != "PUnstructuredGrid")
    throw std::runtime_error(path + ": not a VTKFile of type PUnstructuredGrid");
  const pugi::xml_node grid = root.child("PUnstructuredGrid");
  if (!grid) throw std::runtime_error(path + ": no PUnstructuredGrid element");
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::vector<std::string> pieces;
  for (const pugi::xml_node piece : grid.children("Piece")) {
    const std::string source = piece.attribute("Source").value();
    if (source.empty())
      throw std::runtime_error(path + ": Piece " + std::to_string(pieces.size()) +
                               " has no Source");
    pieces.push_back((folder / source).lexically_normal().string());
  }
  if (pieces.empty()) throw std::runtime_error(path + ": lists no Piece");
  return pieces;
}

TetMesh readVtuPieces(const std::vector<std::string>& paths, const std::string& field) {
  std::vector<TetMesh> meshes;
  meshes.reserve(paths.size());
  for (const std::string& p : paths) {
    if (!std::filesystem::exists(p)) throw std::runtime_error(p + ": no such file");
    meshes.push_back(readVtkXml(p, field, GridSplit::kAlt5));
    if (meshes.back().cellData())
      throw std::runtime_error(p + ": '" + meshes.back().scalarName() +
                               "' is a cell array; a .pvtu's pieces are merged by their points, "
                               "so only point arrays are read from a .pvtu");
  }
  if (meshes.empty()) return TetMesh();
  if (meshes.size() == 1) return std::move(meshes[0]);
  return mergeMeshes(meshes);
}

void writeVtu(const std::string& path, const TetMesh& mesh) {
  writeAtomically(path, [&](const std::filesystem::path& tmp) { writeVtuFile(tmp, mesh); });
}

void writePvtu(const std::string& path, const std::vector<TetMesh>& pieces) {
  const std::filesystem::path index(path);
  if (index.extension() != ".pvtu")
    throw std::runtime_error(path + ": a parallel mesh is written as .pvtu");
  if (pieces.empty()) throw std::runtime_error(path + ": no pieces to write");
  const std::filesystem::path dir = index.parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir))
    throw std::runtime_error(path + ": folder '" + dir.string() + "' does not exist");
  const std::string name = index.stem().string();
  const std::filesystem::path pieceDir = dir / name;
  std::error_code ec;
  std::filesystem::create_directories(pieceDir, ec);
  if (ec || !std::filesystem::is_directory(pieceDir))
    throw std::runtime_error(pieceDir.string() + ": cannot create the folder of pieces");
  std::vector<std::string> sources;
  for (size_t k = 0; k < pieces.size(); ++k) {
    const std::string source = name + "/" + name + "_" + std::to_string(k) + ".vtu";
    writeVtu((dir / source).string(), pieces[k]);
    sources.push_back(source);
  }
  const std::string scalar = xmlEscaped(pieces[0].scalarName());
  writeAtomically(index, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(path + ": cannot open for writing");
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt64\">\n  <PUnstructuredGrid GhostLevel=\"0\">\n"
        << "    <PPointData Scalars=\"" << scalar
        << "\">\n      <PDataArray type=\"Float64\" Name=\"" << scalar
        << "\"/>\n    </PPointData>\n"
        << "    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n"
           "    </PPoints>\n";
    for (const std::string& s : sources) out << "    <Piece Source=\"" << xmlEscaped(s) << "\"/>\n";
    out << "  </PUnstructuredGrid>\n</VTKFile>\n";
    out.close();
    if (!out) throw std::runtime_error(path + ": write failed (disk full?)");
  });
}

}  // namespace tet
