// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/vtk_legacy.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "io/mesh_reader.h"
#include "io/mesh_writer.h"
#include "test_support.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

fs::path tempDir() { return testing::scratchDir("tet_vtk_legacy_"); }

fs::path writeFile(const std::string& name, const std::string& bytes) {
  return testing::writeFileIn(tempDir(), name, bytes);
}

TetMesh read(const fs::path& path, const std::string& field = "") {
  MeshReadOptions options;
  options.field = field;
  return readMesh(path.string(), options);
}

// The error message of reading `bytes` as a .vtk file ("" when it reads).
std::string errorOf(const std::string& bytes) {
  const fs::path path = writeFile("bad.vtk", bytes);
  try {
    read(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

template <typename T>
void putBE(std::string& out, T value) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  for (size_t k = 0; k < sizeof(T); ++k) out.push_back(char(b[sizeof(T) - 1 - k]));
}

using testing::Face;
using testing::faceUse;

// Two unit hexahedra sharing the face x = 1; points numbered so that the shared face's
// smallest vertex is not where either cell's own order would put it.
const char* kTwoHexPoints =
    "POINTS 12 float\n"
    "0 0 0  1 0 0  2 0 0  0 1 0  1 1 0  2 1 0\n"
    "0 0 1  1 0 1  2 0 1  0 1 1  1 1 1  2 1 1\n";
const char* kTwoHexCells =
    "CELLS 2 18\n"
    "8 0 1 4 3 6 7 10 9\n"
    "8 1 2 5 4 7 8 11 10\n"
    "CELL_TYPES 2\n12\n12\n";

std::string twoHexAscii() {
  std::string s = "# vtk DataFile Version 3.0\ntwo hexes\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  s += kTwoHexPoints;
  s += kTwoHexCells;
  s += "POINT_DATA 12\nSCALARS temperature float 1\nLOOKUP_TABLE default\n";
  for (int i = 0; i < 12; ++i) s += std::to_string(i) + " ";
  s += "\nVECTORS velocity double\n";
  for (int i = 0; i < 12; ++i) s += "3 4 " + std::to_string(i) + "\n";
  s += "FIELD extra 1\npressure 1 12 int\n";
  for (int i = 0; i < 12; ++i) s += std::to_string(100 + i) + " ";
  s += "\nCELL_DATA 2\nSCALARS id int\nLOOKUP_TABLE default\n0 1\n";
  return s;
}

// A triangle on the surface of the box [0,2]×[0,1]×[0,1]: its three vertices share a
// coordinate at the box's extreme.
bool onBoxSurface(const TetMesh& mesh, const std::array<uint32_t, 3>& f) {
  const glm::dvec3 hi(2, 1, 1);
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {0.0, hi[axis]}) {
      bool all = true;
      for (uint32_t v : f) all = all && mesh.positions()[v][axis] == side;
      if (all) return true;
    }
  return false;
}

void expectConformingTwoHex(const TetMesh& mesh) {
  EXPECT_EQ(mesh.vertexCount(), 12u);
  EXPECT_EQ(mesh.tetCount(), 12u);
  EXPECT_NEAR(mesh.totalVolume(), 2.0, 1e-12);
  EXPECT_EQ(mesh.zeroVolumeCount(), 0u);
  int boundary = 0, interior = 0;
  for (const auto& [face, n] : faceUse(mesh.tets())) {
    EXPECT_LE(n, 2);
    // Used once: must be on the surface; twice: must be inside.
    EXPECT_EQ(n == 1, onBoxSurface(mesh, face));
    (n == 1 ? boundary : interior) += 1;
  }
  EXPECT_EQ(boundary, 20);  // 10 boundary quads, 2 triangles each
  EXPECT_GT(interior, 0);
}

TEST(VtkLegacy, TwoHexahedraSplitIntoAConformingMesh) {
  const TetMesh mesh = read(writeFile("two_hex.vtk", twoHexAscii()));
  expectConformingTwoHex(mesh);
  EXPECT_EQ(mesh.scalarName(), "temperature");
  for (size_t i = 0; i < 12; ++i) EXPECT_EQ(mesh.scalars()[i], double(i));
}

TEST(VtkLegacy, FieldPicksVectorMagnitudeComponentAndFieldArrays) {
  const fs::path path = writeFile("two_hex_fields.vtk", twoHexAscii());
  const TetMesh mag = read(path, "velocity");
  const TetMesh mag2 = read(path, "velocity:mag");
  const TetMesh z = read(path, "velocity:2");
  const TetMesh pressure = read(path, "pressure");
  for (size_t i = 0; i < 12; ++i) {
    EXPECT_DOUBLE_EQ(mag.scalars()[i], std::sqrt(25.0 + double(i * i)));
    EXPECT_DOUBLE_EQ(mag2.scalars()[i], mag.scalars()[i]);
    EXPECT_EQ(z.scalars()[i], double(i));
    EXPECT_EQ(pressure.scalars()[i], 100.0 + double(i));
  }
  EXPECT_THROW(read(path, "nosuch"), std::runtime_error);
  EXPECT_THROW(read(path, "velocity:3"), std::runtime_error);
}

TEST(VtkLegacy, BinaryBigEndianMatchesAscii) {
  std::string s = "# vtk DataFile Version 3.0\ntwo hexes\nBINARY\nDATASET UNSTRUCTURED_GRID\n";
  s += "POINTS 12 double\n";
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) {
        putBE(s, double(i));
        putBE(s, double(j));
        putBE(s, double(k));
      }
  s += "\nCELLS 2 18\n";
  for (int32_t v : {8, 0, 1, 4, 3, 6, 7, 10, 9, 8, 1, 2, 5, 4, 7, 8, 11, 10}) putBE(s, v);
  s += "\nCELL_TYPES 2\n";
  putBE(s, int32_t(12));
  putBE(s, int32_t(12));
  s += "\nPOINT_DATA 12\nSCALARS temperature unsigned_short\nLOOKUP_TABLE default\n";
  for (uint16_t i = 0; i < 12; ++i) putBE(s, uint16_t(i * 1000));
  s += "\n";
  const TetMesh binary = read(writeFile("two_hex_binary.vtk", s));
  const TetMesh ascii = read(writeFile("two_hex_ascii.vtk", twoHexAscii()));
  expectConformingTwoHex(binary);
  EXPECT_EQ(binary.positions(), ascii.positions());
  EXPECT_EQ(binary.tets(), ascii.tets());
  for (size_t i = 0; i < 12; ++i) EXPECT_EQ(binary.scalars()[i], 1000.0 * double(i));
}

TEST(VtkLegacy, Version5OffsetsAndConnectivity) {
  std::string s = "# vtk DataFile Version 5.1\nv5\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  s += kTwoHexPoints;
  s += "CELLS 3 16\nOFFSETS vtktypeint64\n0 8 16\nCONNECTIVITY vtktypeint64\n"
       "0 1 4 3 6 7 10 9\n1 2 5 4 7 8 11 10\nCELL_TYPES 2\n12\n12\n";
  s += "METADATA\nINFORMATION 0\n\n";
  s += "POINT_DATA 12\nVECTORS v float\n";
  for (int i = 0; i < 12; ++i) s += "1 2 " + std::to_string(i) + "\n";
  // As VTK 9 writes it: an unnamed component is an empty line.
  s += "METADATA\nCOMPONENT_NAMES\nL%20X\n\nL%20Z\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION "
       "vtkDataArray\nDATA 2 0 6.25\n\nSCALARS after float\nLOOKUP_TABLE default\n";
  for (int i = 0; i < 12; ++i) s += std::to_string(i) + " ";
  expectConformingTwoHex(read(writeFile("v5.vtk", s)));
  EXPECT_EQ(read(writeFile("v5.vtk", s), "after").scalars()[11], 11.0);
}

TEST(VtkLegacy, VoxelWedgeAndPyramidVolumes) {
  // A unit voxel (x fastest), a wedge and a pyramid over the same unit square base.
  std::string s = "# vtk DataFile Version 3.0\ncells\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  s += "POINTS 8 float\n0 0 0 1 0 0 0 1 0 1 1 0 0 0 1 1 0 1 0 1 1 1 1 1\n";
  s += "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n11\n";
  EXPECT_NEAR(read(writeFile("voxel.vtk", s)).totalVolume(), 1.0, 1e-12);

  std::string w = "# vtk DataFile Version 3.0\ncells\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  w += "POINTS 6 float\n0 0 0 1 0 0 0 1 0 0 0 2 1 0 2 0 1 2\n";
  w += "CELLS 1 7\n6 0 1 2 3 4 5\nCELL_TYPES 1\n13\n";
  const TetMesh wedge = read(writeFile("wedge.vtk", w));
  EXPECT_EQ(wedge.tetCount(), 3u);
  EXPECT_NEAR(wedge.totalVolume(), 1.0, 1e-12);  // half a unit square × 2

  std::string p = "# vtk DataFile Version 3.0\ncells\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  p += "POINTS 5 float\n0 0 0 1 0 0 1 1 0 0 1 0 0.5 0.5 3\n";
  p += "CELLS 1 6\n5 0 1 2 3 4\nCELL_TYPES 1\n14\n";
  const TetMesh pyramid = read(writeFile("pyramid.vtk", p));
  EXPECT_EQ(pyramid.tetCount(), 2u);
  EXPECT_NEAR(pyramid.totalVolume(), 1.0, 1e-12);  // base 1 × height 3 / 3
}

TEST(VtkLegacy, StructuredPointsBecomeAlt5Grid) {
  std::string s = "# vtk DataFile Version 2.0\nvolume\nBINARY\nDATASET STRUCTURED_POINTS\n";
  s += "DIMENSIONS 3 4 5\nORIGIN 1 2 3\nSPACING 0.5 1 2\nPOINT_DATA 60\n";
  s += "SCALARS density float 1\nLOOKUP_TABLE default\n";
  for (int i = 0; i < 60; ++i) putBE(s, float(i) * 0.25f);
  const TetMesh mesh = read(writeFile("points.vtk", s));
  EXPECT_EQ(mesh.vertexCount(), 60u);
  EXPECT_EQ(mesh.tetCount(), 2u * 3 * 4 * 5);
  EXPECT_NEAR(mesh.totalVolume(), (2 * 0.5) * (3 * 1.0) * (4 * 2.0), 1e-9);
  EXPECT_EQ(mesh.positions()[59], glm::dvec3(2.0, 5.0, 11.0));
  EXPECT_EQ(mesh.scalars()[59], 59 * 0.25);
}

TEST(VtkLegacy, StructuredGridKeepsItsCurvedPoints) {
  // A 2×2×2 grid with one corner pulled out: one cell, 5 tets, volume by hand.
  std::string s = "# vtk DataFile Version 3.0\ncurved\nASCII\nDATASET STRUCTURED_GRID\n";
  s += "DIMENSIONS 2 2 2\nPOINTS 8 double\n0 0 0 1 0 0 0 1 0 1 1 0 0 0 1 1 0 1 0 1 1 2 2 2\n";
  s += "POINT_DATA 8\nSCALARS s double\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7\n";
  const TetMesh mesh = read(writeFile("curved.vtk", s));
  EXPECT_EQ(mesh.tetCount(), 5u);
  EXPECT_EQ(mesh.positions()[7], glm::dvec3(2.0));
  // alt5 cell (0,0,0) is even: corner 111 only in {111,101,110,011}, whose volume grows
  // from 1/6 to that of (2,2,2),(1,0,1),(1,1,0),(0,1,1): |det| / 6 = 4/6.
  EXPECT_NEAR(mesh.totalVolume(), 1.0 - 1.0 / 6.0 + 4.0 / 6.0, 1e-12);
}

TEST(VtkLegacy, WriteThenReadGivesTheSameMesh) {
  std::vector<glm::dvec3> points = regularGridPoints({4, 3, 5}, {0.1, -2, 3}, {0.3, 0.7, 1.1});
  for (size_t i = 0; i < points.size(); ++i) points[i] += 0.01 * std::sin(double(i));
  std::vector<double> scalars(points.size());
  for (size_t i = 0; i < scalars.size(); ++i) scalars[i] = std::cos(0.37 * double(i)) * 1e3;
  const TetMesh original = gridToTetMesh({4, 3, 5}, points, scalars, GridSplit::kKuhn6, "my field");
  const fs::path path = tempDir() / "round.vtk";
  writeMesh(path.string(), original);
  const TetMesh back = read(path);
  EXPECT_EQ(back.positions(), original.positions());
  EXPECT_EQ(back.tets(), original.tets());
  EXPECT_EQ(back.scalars(), original.scalars());
  EXPECT_EQ(back.scalarName(), "my_field");
  EXPECT_EQ(back.reorientedCount(), 0u);
}

// Bad input: every case is a one-line error naming the file and the place.
struct BadCase {
  const char* name;
  std::string bytes;
  const char* expect;  // a piece of the message
};

std::string header(const char* encoding = "ASCII") {
  return std::string("# vtk DataFile Version 3.0\nbad\n") + encoding +
         "\nDATASET UNSTRUCTURED_GRID\n";
}

TEST(VtkLegacy, BadInputGivesOneLineErrors) {
  std::string binaryTruncated = header("BINARY") + "POINTS 4 float\n";
  for (int i = 0; i < 5; ++i) putBE(binaryTruncated, 1.0f);
  std::string hugeBinary = header("BINARY") + "POINTS 1000000000 double\n";
  putBE(hugeBinary, 1.0);
  const std::string tetPoints = "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\n";
  const std::vector<BadCase> cases = {
      {"not vtk", "hello\n", "not a VTK legacy file"},
      {"bad encoding", "# vtk DataFile Version 3.0\nt\nEBCDIC\n", "neither ASCII nor BINARY"},
      {"polydata", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\n", "POLYDATA"},
      {"truncated ascii", header() + "POINTS 4 float\n0 0 0 1 0", "cannot fit"},
      {"truncated binary", binaryTruncated, "need 48 bytes"},
      {"huge header", hugeBinary, "only 8 remain"},
      {"nan coordinate", header() + "POINTS 4 float\n0 0 0 1 0 0 0 nan 0 0 0 1\n", "non-finite"},
      {"inf coordinate", header() + "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 inf\n", "non-finite"},
      {"unknown type", header() + "POINTS 4 quaternion\n", "unknown data type 'quaternion'"},
      {"bit type", header() + "POINTS 4 bit\n", "'bit'"},
      {"unknown keyword", header() + tetPoints + "POLYGONS 1 4\n", "unknown keyword 'POLYGONS'"},
      {"index out of range", header() + tetPoints + "CELLS 1 5\n4 0 1 2 4\nCELL_TYPES 1\n10\n",
       "refers to point 4"},
      {"negative index", header() + tetPoints + "CELLS 1 5\n4 0 1 -2 3\nCELL_TYPES 1\n10\n",
       "refers to point -2"},
      {"triangle cell", header() + tetPoints + "CELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n5\n",
       "cell 0 has type 5 (triangle)"},
      {"quadratic cell", header() + tetPoints + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n24\n",
       "type 24 (quadratic tetra)"},
      {"wrong vertex count", header() + tetPoints + "CELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n10\n",
       "has 3 vertices, expected 4"},
      {"cell types disagree", header() + tetPoints + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 2\n10 10\n",
       "CELL_TYPES 2 disagrees"},
      {"cell size lies", header() + tetPoints + "CELLS 1 6\n4 0 1 2 3 0\nCELL_TYPES 1\n10\n",
       "CELLS size is 6"},
      {"cell count overruns", header() + tetPoints + "CELLS 1 5\n9 0 1 2 3\nCELL_TYPES 1\n10\n",
       "claims 9 vertices"},
      {"point data count", header() + tetPoints + "POINT_DATA 5\n", "POINT_DATA 5 disagrees"},
      {"not a number", header() + "POINTS 4 float\n0 0 0 1 0 0 0 x 0 0 0 1\n",
       "'x' is not a number"},
      {"no cells", header() + tetPoints, "without CELLS"},
      {"points without data",
       "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 1000 1000 "
       "1000\n",
       "without a POINT_DATA or CELL_DATA array"},
      {"grid dims too big",
       "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_GRID\nDIMENSIONS 0 1 1\n",
       "out of 1..2^20"},
      {"empty", "", "not a VTK legacy file"},
      {"dimensions after data",
       "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nPOINT_DATA 1\nSCALARS "
       "s float\nLOOKUP_TABLE default\n1\nDIMENSIONS 1000 1000 1000\n",
       "DIMENSIONS disagree with POINT_DATA 1"},
  };
  for (const auto& c : cases) {
    const std::string message = errorOf(c.bytes);
    EXPECT_NE(message.find(c.expect), std::string::npos) << c.name << ": '" << message << "'";
    EXPECT_NE(message.find("bad.vtk"), std::string::npos) << c.name << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << c.name << ": " << message;
  }
}

TEST(VtkLegacy, ErrorsNameTheLine) {
  const std::string message = errorOf(header() + "POINTS 4 float\n0 0 0\n1 0 0\n0 oops 0\n0 0 1\n");
  EXPECT_NE(message.find("line 8"), std::string::npos) << message;
}

}  // namespace
}  // namespace tet
