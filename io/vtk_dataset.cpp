// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/vtk_dataset.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "mesh/cell_split.h"

namespace tet {
namespace {

const char* vtkCellTypeName(int type) {
  switch (type) {
    case 1:
      return "vertex";
    case 2:
      return "poly-vertex";
    case 3:
      return "line";
    case 4:
      return "poly-line";
    case 5:
      return "triangle";
    case 6:
      return "triangle strip";
    case 7:
      return "polygon";
    case 8:
      return "pixel";
    case 9:
      return "quad";
    case 10:
      return "tetra";
    case 11:
      return "voxel";
    case 12:
      return "hexahedron";
    case 13:
      return "wedge";
    case 14:
      return "pyramid";
    case 15:
      return "pentagonal prism";
    case 16:
      return "hexagonal prism";
    case 21:
      return "quadratic edge";
    case 22:
      return "quadratic triangle";
    case 23:
      return "quadratic quad";
    case 24:
      return "quadratic tetra";
    case 25:
      return "quadratic hexahedron";
    case 26:
      return "quadratic wedge";
    case 27:
      return "quadratic pyramid";
    case 42:
      return "polyhedron";
    default:
      return "unknown";
  }
}

size_t vertexCountOf(int type) {
  switch (type) {
    case 10:
      return 4;
    case 11:
    case 12:
      return 8;
    case 13:
      return 6;
    case 14:
      return 5;
    default:
      return 0;
  }
}

}  // namespace

void appendVtkCell(int type, std::span<const int64_t> ids, size_t pointCount, size_t cellIndex,
                   const std::string& where, std::vector<Tet>& out) {
  const size_t need = vertexCountOf(type);
  if (need == 0) {
    std::ostringstream msg;
    msg << where << ": cell " << cellIndex << " has type " << type << " (" << vtkCellTypeName(type)
        << "); only tetra 10, voxel 11, hexahedron 12, wedge 13 and pyramid 14 fill a volume";
    throw std::runtime_error(msg.str());
  }
  if (ids.size() != need) {
    std::ostringstream msg;
    msg << where << ": cell " << cellIndex << " (" << vtkCellTypeName(type) << ") has "
        << ids.size() << " vertices, expected " << need;
    throw std::runtime_error(msg.str());
  }
  uint32_t v[8];
  for (size_t k = 0; k < need; ++k) {
    if (ids[k] < 0 || uint64_t(ids[k]) >= pointCount) {
      std::ostringstream msg;
      msg << where << ": cell " << cellIndex << " refers to point " << ids[k] << ", but there are "
          << pointCount << " points";
      throw std::runtime_error(msg.str());
    }
    v[k] = uint32_t(ids[k]);
  }
  switch (type) {
    case 10:
      out.push_back({v[0], v[1], v[2], v[3]});
      break;
    case 11:  // a voxel is a hexahedron numbered x fastest: swap 2↔3 and 6↔7
      splitHexahedron({v[0], v[1], v[3], v[2], v[4], v[5], v[7], v[6]}, out);
      break;
    case 12:
      splitHexahedron({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]}, out);
      break;
    case 13:
      splitWedge({v[0], v[1], v[2], v[3], v[4], v[5]}, out);
      break;
    case 14:
      splitPyramid({v[0], v[1], v[2], v[3], v[4]}, out);
      break;
  }
}

std::vector<unsigned char> readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error(path + ": cannot open");
  const std::streamoff size = in.tellg();
  if (size < 0) throw std::runtime_error(path + ": cannot read its size");
  std::vector<unsigned char> bytes(static_cast<size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    throw std::runtime_error(path + ": read failed");
  return bytes;
}

TetMesh vtkDatasetToTetMesh(VtkDataset dataset, const std::string& field, GridSplit split,
                            const std::string& source, bool cellToPoint) {
  MeshArrays arrays;
  if (dataset.grid) {
    if (dataset.points.size() != dataset.grid->pointCount())
      throw std::runtime_error(source + ": grid " + std::to_string(dataset.grid->nx) + "x" +
                               std::to_string(dataset.grid->ny) + "x" +
                               std::to_string(dataset.grid->nz) + " needs " +
                               std::to_string(dataset.grid->pointCount()) + " points, got " +
                               std::to_string(dataset.points.size()));
    arrays.tets = gridTets(*dataset.grid, split);
    arrays.cellCount = dataset.grid->cellCount();
    const int per = tetsPerCell(split);
    arrays.tetCell.resize(arrays.tets.size());
    for (size_t t = 0; t < arrays.tets.size(); ++t) arrays.tetCell[t] = uint32_t(t / per);
  } else {
    arrays.tets = std::move(dataset.tets);
    arrays.tetCell = std::move(dataset.tetCell);
    arrays.cellCount = dataset.cellCount;
  }
  arrays.points = std::move(dataset.points);
  arrays.pointFields = std::move(dataset.fields);
  arrays.cellFields = std::move(dataset.cellFields);
  return meshFromArrays(std::move(arrays), field, cellToPoint, source);
}

}  // namespace tet
