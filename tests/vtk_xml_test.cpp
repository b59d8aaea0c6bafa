// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/vtk_xml.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "io/mesh_reader.h"
#include "test_paths.h"
#include "test_support.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

fs::path tempDir() { return testing::scratchDir("tet_vtk_xml_"); }

fs::path writeFile(const std::string& name, const std::string& bytes) {
  return testing::writeFileIn(tempDir(), name, bytes);
}

TetMesh read(const fs::path& path, const std::string& field = "") {
  MeshReadOptions options;
  options.field = field;
  return readMesh(path.string(), options);
}

// ---- A small VTK XML writer of the test's own, for every encoding -------------------

std::string base64(const std::string& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 2]));
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? digits[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? digits[v & 63] : '=';
  }
  return out;
}

struct Encoding {
  std::string format = "ascii";  // ascii | binary | appended
  bool appendedBase64 = false;
  bool zlib = false;
  bool header64 = false;
  bool bigEndian = false;
  size_t blockSize = 40;  // small, so that arrays span several zlib blocks

  std::string label() const {
    return format + (appendedBase64 ? "-base64" : "") + (zlib ? "-zlib" : "") +
           (header64 ? "-u64" : "-u32") + (bigEndian ? "-be" : "-le");
  }
};

template <typename T>
void putValue(std::string& out, T value, bool bigEndian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (bigEndian) std::reverse(b, b + sizeof(T));
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

std::string typedBytes(const std::string& type, const std::vector<double>& values, bool be) {
  std::string out;
  for (double v : values) {
    if (type == "Int8") putValue(out, int8_t(v), be);
    if (type == "UInt8") putValue(out, uint8_t(v), be);
    if (type == "Int16") putValue(out, int16_t(v), be);
    if (type == "UInt16") putValue(out, uint16_t(v), be);
    if (type == "Int32") putValue(out, int32_t(v), be);
    if (type == "UInt32") putValue(out, uint32_t(v), be);
    if (type == "Int64") putValue(out, int64_t(v), be);
    if (type == "UInt64") putValue(out, uint64_t(v), be);
    if (type == "Float32") putValue(out, float(v), be);
    if (type == "Float64") putValue(out, double(v), be);
  }
  return out;
}

class XmlWriter {
 public:
  explicit XmlWriter(Encoding e) : m_e(std::move(e)) {}

  std::string header(const std::string& type) const {
    std::string h = "<?xml version=\"1.0\"?>\n<VTKFile type=\"" + type +
                    "\" version=\"1.0\" byte_order=\"" +
                    (m_e.bigEndian ? "BigEndian" : "LittleEndian") + "\" header_type=\"" +
                    (m_e.header64 ? "UInt64" : "UInt32") + "\"";
    if (m_e.zlib) h += " compressor=\"vtkZLibDataCompressor\"";
    return h + ">\n";
  }

  std::string footer() const {
    if (m_e.format != "appended") return "</VTKFile>\n";
    return std::string("<AppendedData encoding=\"") + (m_e.appendedBase64 ? "base64" : "raw") +
           "\">\n   _" + m_appended + "\n</AppendedData>\n</VTKFile>\n";
  }

  std::string array(const std::string& name, const std::string& type, int components,
                    const std::vector<double>& values) {
    std::string tag = "<DataArray type=\"" + type + "\" Name=\"" + name +
                      "\" NumberOfComponents=\"" + std::to_string(components) + "\" format=\"" +
                      m_e.format + "\"";
    if (m_e.format == "ascii") {
      std::ostringstream text;
      text.precision(17);
      for (double v : values) text << v << " ";
      return tag + ">\n" + text.str() + "\n</DataArray>\n";
    }
    const std::string data = typedBytes(type, values, m_e.bigEndian);
    std::string head, body;
    if (!m_e.zlib) {
      putWord(head, data.size());
      body = data;
    } else {
      const size_t blocks = (data.size() + m_e.blockSize - 1) / m_e.blockSize;
      std::vector<std::string> packed;
      for (size_t b = 0; b < blocks; ++b) {
        const std::string chunk = data.substr(b * m_e.blockSize, m_e.blockSize);
        uLongf size = compressBound(uLong(chunk.size()));
        std::string z(size, '\0');
        compress(reinterpret_cast<Bytef*>(z.data()), &size,
                 reinterpret_cast<const Bytef*>(chunk.data()), uLong(chunk.size()));
        z.resize(size);
        packed.push_back(z);
      }
      putWord(head, blocks);
      putWord(head, m_e.blockSize);
      putWord(head, blocks == 0 ? 0 : data.size() - (blocks - 1) * m_e.blockSize);
      for (const auto& z : packed) putWord(head, z.size());
      for (const auto& z : packed) body += z;
    }
    if (m_e.format == "binary") {
      // VTK encodes header and data together when uncompressed, apart when compressed.
      const std::string text = m_e.zlib ? base64(head) + base64(body) : base64(head + body);
      return tag + ">\n" + text + "\n</DataArray>\n";
    }
    tag += " offset=\"" + std::to_string(m_appended.size()) + "\"/>\n";
    m_appended += m_e.appendedBase64 ? base64(head) + base64(body) : head + body;
    return tag;
  }

 private:
  void putWord(std::string& out, uint64_t v) const {
    if (m_e.header64) {
      putValue(out, v, m_e.bigEndian);
    } else {
      putValue(out, uint32_t(v), m_e.bigEndian);
    }
  }

  Encoding m_e;
  std::string m_appended;
};

std::vector<Encoding> allEncodings() {
  std::vector<Encoding> all{Encoding{}};
  for (const char* format : {"binary", "appended"})
    for (bool b64 : {false, true}) {
      if (std::string(format) == "binary" && b64) continue;
      for (bool zlib : {false, true})
        for (bool h64 : {false, true})
          for (bool be : {false, true}) {
            Encoding e;
            e.format = format;
            e.appendedBase64 = b64;
            e.zlib = zlib;
            e.header64 = h64;
            e.bigEndian = be;
            all.push_back(e);
          }
    }
  Encoding bigBlocks;
  bigBlocks.format = "binary";
  bigBlocks.zlib = true;
  bigBlocks.blockSize = 1 << 15;  // one block per array
  all.push_back(bigBlocks);
  return all;
}

// ---- Test data: two hexahedra, and a curvilinear structured grid ---------------------

const std::vector<double> kTwoHexPoints = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0,
                                           0, 0, 1, 1, 0, 1, 2, 0, 1, 0, 1, 1, 1, 1, 1, 2, 1, 1};
const std::vector<double> kTwoHexConnectivity = {0, 1, 4, 3, 6, 7, 10, 9, 1, 2, 5, 4, 7, 8, 11, 10};

std::string twoHexVtu(const Encoding& e, const std::string& connectivityType = "Int64",
                      const std::string& extraArrays = "") {
  XmlWriter w(e);
  std::vector<double> temperature(12);
  for (int i = 0; i < 12; ++i) temperature[i] = 0.5 * i;
  std::string piece = "<Piece NumberOfPoints=\"12\" NumberOfCells=\"2\">\n<PointData>\n";
  piece += w.array("temperature", "Float32", 1, temperature) + extraArrays;
  piece += "</PointData>\n<Points>\n" + w.array("Points", "Float64", 3, kTwoHexPoints);
  piece +=
      "</Points>\n<Cells>\n" + w.array("connectivity", connectivityType, 1, kTwoHexConnectivity);
  piece += w.array("offsets", "Int32", 1, {8, 16}) + w.array("types", "UInt8", 1, {12, 12});
  piece += "</Cells>\n</Piece>\n";
  return w.header("UnstructuredGrid") + "<UnstructuredGrid>\n" + piece + "</UnstructuredGrid>\n" +
         w.footer();
}

using testing::Face;
using testing::faceUse;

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

TEST(VtkXml, TwoHexahedraSplitIntoAConformingMesh) {
  const TetMesh mesh = read(writeFile("two_hex.vtu", twoHexVtu(Encoding{})));
  EXPECT_EQ(mesh.vertexCount(), 12u);
  EXPECT_EQ(mesh.tetCount(), 12u);
  EXPECT_NEAR(mesh.totalVolume(), 2.0, 1e-12);
  int boundary = 0;
  for (const auto& [face, n] : faceUse(mesh.tets())) {
    EXPECT_LE(n, 2);
    EXPECT_EQ(n == 1, onBoxSurface(mesh, face));  // once on the surface, twice inside
    boundary += n == 1;
  }
  EXPECT_EQ(boundary, 20);
  for (size_t i = 0; i < 12; ++i) EXPECT_EQ(mesh.scalars()[i], 0.5 * double(i));
}

TEST(VtkXml, EveryEncodingOfAVtuGivesTheSameMesh) {
  const TetMesh ascii = read(writeFile("enc_ascii.vtu", twoHexVtu(Encoding{})));
  for (const Encoding& e : allEncodings()) {
    SCOPED_TRACE(e.label());
    const TetMesh mesh = read(writeFile("enc_" + e.label() + ".vtu", twoHexVtu(e)));
    EXPECT_EQ(mesh.positions(), ascii.positions());
    EXPECT_EQ(mesh.tets(), ascii.tets());
    EXPECT_EQ(mesh.scalars(), ascii.scalars());
  }
}

TEST(VtkXml, EveryNumericTypeReadsItsValues) {
  for (const Encoding& e : {Encoding{}, allEncodings()[3], allEncodings()[12]}) {
    SCOPED_TRACE(e.label());
    for (const char* type :
         {"Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64"}) {
      XmlWriter w(e);
      std::vector<double> values(12);
      const bool isSigned = type[0] == 'I';
      for (int i = 0; i < 12; ++i) values[i] = isSigned ? 10 * i - 60 : 20 * i + 7;
      // The extra array is written by a second writer, so in appended mode its bytes are
      // not in this file's block: use inline encodings for the array, appended for none.
      Encoding inlineE = e;
      if (inlineE.format == "appended") inlineE.format = "binary";
      XmlWriter arrays(inlineE);
      const std::string file = twoHexVtu(
          e, type,
          arrays.array("values", type, 1, values) +
              arrays.array("f64", "Float64", 1, {0, 1e-300, -2.5, 3, 4, 5, 6, 7, 8, 9, 10, 1e300}));
      const fs::path path = writeFile(std::string("type_") + type + ".vtu", file);
      const TetMesh mesh = read(path, "values");
      EXPECT_EQ(mesh.tetCount(), 12u) << type;
      for (int i = 0; i < 12; ++i) EXPECT_EQ(mesh.scalars()[i], values[i]) << type;
      const TetMesh f64 = read(path, "f64");
      EXPECT_EQ(f64.scalars()[1], 1e-300);
      EXPECT_EQ(f64.scalars()[11], 1e300);
    }
  }
}

// A 5×4×3 curvilinear grid: x bent by z, with a scalar and a vector per point.
constexpr int kNx = 5, kNy = 4, kNz = 3;
glm::dvec3 gridPoint(int i, int j, int k) {
  return {i + 0.1 * k * k, j * (1.0 + 0.05 * i), 0.7 * k};
}
double gridDensity(int i, int j, int k) { return 1.0 + i + 10.0 * j + 100.0 * k; }

std::string gridVts(const Encoding& e, const std::vector<std::array<int, 2>>& kRanges) {
  XmlWriter w(e);
  std::string s = w.header("StructuredGrid") + "<StructuredGrid WholeExtent=\"0 " +
                  std::to_string(kNx - 1) + " 0 " + std::to_string(kNy - 1) + " 0 " +
                  std::to_string(kNz - 1) + "\">\n";
  for (const auto& [k0, k1] : kRanges) {
    std::vector<double> xyz, density, momentum;
    for (int k = k0; k <= k1; ++k)
      for (int j = 0; j < kNy; ++j)
        for (int i = 0; i < kNx; ++i) {
          const glm::dvec3 p = gridPoint(i, j, k);
          xyz.insert(xyz.end(), {p.x, p.y, p.z});
          density.push_back(gridDensity(i, j, k));
          momentum.insert(momentum.end(), {double(i), double(j), double(2 * k)});
        }
    s += "<Piece Extent=\"0 " + std::to_string(kNx - 1) + " 0 " + std::to_string(kNy - 1) + " " +
         std::to_string(k0) + " " + std::to_string(k1) + "\">\n<PointData>\n";
    s += w.array("Density", "Float32", 1, density) + w.array("Momentum", "Float64", 3, momentum);
    s +=
        "</PointData>\n<Points>\n" + w.array("Points", "Float64", 3, xyz) + "</Points>\n</Piece>\n";
  }
  return s + "</StructuredGrid>\n" + w.footer();
}

TEST(VtkXml, StructuredGridIsSplitAlt5WithItsPointsAndFields) {
  const TetMesh mesh = read(writeFile("grid.vts", gridVts(Encoding{}, {{0, kNz - 1}})));
  EXPECT_EQ(mesh.vertexCount(), size_t(kNx * kNy * kNz));
  EXPECT_EQ(mesh.tetCount(), size_t(5 * (kNx - 1) * (kNy - 1) * (kNz - 1)));
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) {
        const size_t v = size_t(i + kNx * (j + kNy * k));
        EXPECT_EQ(mesh.positions()[v], gridPoint(i, j, k));
        EXPECT_EQ(mesh.scalars()[v], gridDensity(i, j, k));
      }
  const TetMesh z =
      read(writeFile("grid_m.vts", gridVts(Encoding{}, {{0, kNz - 1}})), "Momentum:2");
  EXPECT_EQ(z.scalars().back(), 2.0 * (kNz - 1));
}

TEST(VtkXml, EveryEncodingAndPieceLayoutOfAVtsGivesTheSameMesh) {
  const TetMesh reference = read(writeFile("ref.vts", gridVts(Encoding{}, {{0, kNz - 1}})));
  for (const Encoding& e : allEncodings()) {
    for (const auto& pieces : std::vector<std::vector<std::array<int, 2>>>{
             {{0, kNz - 1}}, {{0, 1}, {1, 2}}, {{1, 2}, {0, 1}}, {{0, 0}, {0, 2}}}) {
      SCOPED_TRACE(e.label() + " pieces " + std::to_string(pieces.size()) + " first k " +
                   std::to_string(pieces[0][0]));
      const TetMesh mesh = read(writeFile("g_" + e.label() + ".vts", gridVts(e, pieces)));
      EXPECT_EQ(mesh.positions(), reference.positions());
      EXPECT_EQ(mesh.tets(), reference.tets());
      EXPECT_EQ(mesh.scalars(), reference.scalars());
    }
  }
}

TEST(VtkXml, SeveralUnstructuredPiecesAreConcatenated) {
  for (const Encoding& e : {Encoding{}, allEncodings()[10]}) {
    SCOPED_TRACE(e.label());
    XmlWriter w(e);
    std::string s = w.header("UnstructuredGrid") + "<UnstructuredGrid>\n";
    for (int p = 0; p < 2; ++p) {
      // Each piece one unit hexahedron with its own 8 points, the second shifted by x + 1.
      std::vector<double> xyz, value;
      for (int c = 0; c < 8; ++c) {
        const int x = ((c + 1) / 2) % 2, y = (c / 2) % 2, z = c / 4;
        xyz.insert(xyz.end(), {double(x + p), double(y), double(z)});
        value.push_back(10 * p + c);
      }
      s += "<Piece NumberOfPoints=\"8\" NumberOfCells=\"1\">\n<PointData>\n" +
           w.array("v", "Float64", 1, value) + "</PointData>\n<Points>\n" +
           w.array("Points", "Float32", 3, xyz) + "</Points>\n<Cells>\n" +
           w.array("connectivity", "Int32", 1, {0, 1, 2, 3, 4, 5, 6, 7}) +
           w.array("offsets", "Int64", 1, {8}) + w.array("types", "UInt8", 1, {12}) +
           "</Cells>\n</Piece>\n";
    }
    s += "</UnstructuredGrid>\n" + w.footer();
    const TetMesh mesh = read(writeFile("pieces.vtu", s));
    EXPECT_EQ(mesh.vertexCount(), 16u);
    EXPECT_EQ(mesh.tetCount(), 12u);
    EXPECT_NEAR(mesh.totalVolume(), 2.0, 1e-12);
    EXPECT_EQ(mesh.scalars()[15], 17.0);
    for (size_t t = 6; t < 12; ++t)
      for (uint32_t v : mesh.tets()[t]) EXPECT_GE(v, 8u);  // second piece's own points
  }
}

// Volume of a trilinear hexahedron (corners c[x + 2y + 4z]) by 2×2×2 Gauss quadrature of
// its Jacobian determinant, which is exact: the determinant has degree ≤ 2 per variable.
double trilinearVolume(const std::array<glm::dvec3, 8>& c) {
  const double g[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
  double volume = 0.0;
  for (double u : g)
    for (double v : g)
      for (double w : g) {
        glm::dvec3 du(0.0), dv(0.0), dw(0.0);
        for (int n = 0; n < 8; ++n) {
          const int x = n & 1, y = (n >> 1) & 1, z = (n >> 2) & 1;
          const double fu = x ? u : 1 - u, fv = y ? v : 1 - v, fw = z ? w : 1 - w;
          du += c[n] * ((x ? 1.0 : -1.0) * fv * fw);
          dv += c[n] * ((y ? 1.0 : -1.0) * fu * fw);
          dw += c[n] * ((z ? 1.0 : -1.0) * fu * fv);
        }
        volume += glm::dot(glm::cross(du, dv), dw) / 8.0;
      }
  return volume;
}

TEST(VtkXml, BluntFinGivesTheExpectedTetsAndVolume) {
  const std::string path = std::string(TET_MESHES_DIR) + "/bluntfin.vts";
  MeshReadOptions options;
  options.field = "Density";
  const TetMesh mesh = readMesh(path, options);
  EXPECT_EQ(mesh.vertexCount(), 40960u);
  ASSERT_EQ(mesh.tetCount(), 39u * 31 * 31 * 5);
  // After normalisation no tet is negative. The grid repeats 39 of its points
  // (a collapsed grid line at the fin), so the cells there hold tets with two coincident
  // vertices, of zero volume whatever the split: those, and only those, are not positive.
  size_t positive = 0, collapsed = 0;
  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const auto p = mesh.tetPoints(t);
    const double o = orient3d(p[0], p[1], p[2], p[3]);
    EXPECT_GE(o, 0.0) << "tet " << t;
    bool coincident = false;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) coincident = coincident || p[a] == p[b];
    positive += o > 0.0;
    collapsed += coincident;
    if (o == 0.0) {
      EXPECT_TRUE(coincident) << "tet " << t << " is flat but not collapsed";
    }
  }
  EXPECT_EQ(positive + collapsed, mesh.tetCount());
  EXPECT_EQ(collapsed, 77u);
  EXPECT_EQ(mesh.zeroVolumeCount(), collapsed);
  std::set<std::array<double, 3>> distinct;
  for (const auto& p : mesh.positions()) distinct.insert({p.x, p.y, p.z});
  EXPECT_EQ(distinct.size(), 40960u - 39u);
  // The file's own RangeMin/RangeMax attributes for Density.
  EXPECT_EQ(mesh.scalarMin(), double(0.19259999692440033f));
  EXPECT_EQ(mesh.scalarMax(), double(4.977499961853027f));

  // Sum of the hexahedral cells' volumes, independently of any tet split: each cell as a
  // trilinear hexahedron. The tets' union differs from the union of the trilinear cells
  // only at the grid's boundary (inside, both sides of a face use the same surface), and
  // per boundary face by at most half the volume of the tetrahedron of its 4 corners (the
  // bilinear patch lies between the two diagonal splits and halves the volume between).
  const GridDims d{40, 32, 32};
  const auto& x = mesh.positions();
  double hexes = 0.0;
  for (uint32_t k = 0; k + 1 < d.nz; ++k)
    for (uint32_t j = 0; j + 1 < d.ny; ++j)
      for (uint32_t i = 0; i + 1 < d.nx; ++i) {
        std::array<glm::dvec3, 8> c;
        for (int n = 0; n < 8; ++n)
          c[n] = x[d.index(i + (n & 1), j + ((n >> 1) & 1), k + (n >> 2))];
        hexes += trilinearVolume(c);
      }
  hexes = std::abs(hexes);
  double bound = 0.0;
  auto face = [&](uint32_t a, uint32_t b, uint32_t c, uint32_t e) {
    bound += std::abs(orient3d(x[a], x[b], x[c], x[e])) / 12.0;
  };
  for (uint32_t k = 0; k + 1 < d.nz; ++k)
    for (uint32_t j = 0; j + 1 < d.ny; ++j)
      for (uint32_t i : {0u, d.nx - 1})
        face(d.index(i, j, k), d.index(i, j + 1, k), d.index(i, j + 1, k + 1),
             d.index(i, j, k + 1));
  for (uint32_t k = 0; k + 1 < d.nz; ++k)
    for (uint32_t i = 0; i + 1 < d.nx; ++i)
      for (uint32_t j : {0u, d.ny - 1})
        face(d.index(i, j, k), d.index(i + 1, j, k), d.index(i + 1, j, k + 1),
             d.index(i, j, k + 1));
  for (uint32_t j = 0; j + 1 < d.ny; ++j)
    for (uint32_t i = 0; i + 1 < d.nx; ++i)
      for (uint32_t k : {0u, d.nz - 1})
        face(d.index(i, j, k), d.index(i + 1, j, k), d.index(i + 1, j + 1, k),
             d.index(i, j + 1, k));
  const double tets = mesh.totalVolume();
  std::printf("Blunt Fin: tets %.9g, trilinear hexes %.9g, |diff| %.3g, bound %.3g\n", tets, hexes,
              std::abs(tets - hexes), bound);
  EXPECT_LE(std::abs(tets - hexes), bound + 1e-9 * hexes);
  EXPECT_LT(bound, 1e-3 * hexes);  // the bound is tight enough to mean something
}

// ---- Bad input ------------------------------------------------------------------------

std::string errorOf(const std::string& bytes, const std::string& name = "bad.vtu") {
  const fs::path path = writeFile(name, bytes);
  try {
    read(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// The offset="N" of the appended DataArray called `name`.
size_t appendedOffsetOf(const std::string& file, const std::string& name) {
  const size_t at = file.find("offset=\"", file.find("Name=\"" + name + "\"")) + 8;
  return std::stoul(file.substr(at, file.find('"', at) - at));
}

struct BadCase {
  const char* name;
  std::string bytes;
  const char* expect;
};

TEST(VtkXml, BadInputGivesOneLineErrors) {
  const std::string ascii = twoHexVtu(Encoding{});
  Encoding raw;
  raw.format = "appended";
  Encoding rawZ = raw;
  rawZ.zlib = true;
  Encoding b64;
  b64.format = "binary";
  Encoding b64Z = b64;
  b64Z.zlib = true;
  const std::string appended = twoHexVtu(raw);
  const std::string appendedZ = twoHexVtu(rawZ);
  const std::string inline64 = twoHexVtu(b64);
  const std::string inline64Z = twoHexVtu(b64Z);
  // The first zlib stream starts right after the first header; flip bytes inside it.
  std::string corruptZ = appendedZ;
  {
    const size_t start = corruptZ.find("   _") + 4 + 5 * 4;  // 3 words + 2 block sizes
    for (size_t k = 2; k < 8; ++k) corruptZ[start + k] = char(corruptZ[start + k] ^ 0x5a);
  }
  // A first header that claims a terabyte.
  std::string lying = appended;
  {
    const size_t start = lying.find("   _") + 4;
    lying[start + 3] = char(0x7f);
  }
  // The connectivity array has no expected size: its header is checked against the data.
  std::string lyingConnectivity = appended;
  lyingConnectivity[lyingConnectivity.find("   _") + 4 +
                    appendedOffsetOf(appended, "connectivity") + 3] = char(0x7f);
  // Base64 that stops inside a group of four.
  std::string shortBase64 = inline64;
  shortBase64.erase(shortBase64.find("\n</DataArray>") - 2, 2);
  // Cut the raw appended block in the middle.
  const std::string truncated = appended.substr(0, appended.find("   _") + 64);
  const std::string grid = gridVts(Encoding{}, {{0, kNz - 1}});

  const std::vector<BadCase> cases = {
      {"not xml", "this is not xml", "XML"},
      {"unclosed xml", ascii.substr(0, ascii.size() / 2), "XML"},
      {"no VTKFile", "<?xml version=\"1.0\"?><Other/>", "no <VTKFile>"},
      {"polydata", replaced(ascii, "\"UnstructuredGrid\"", "\"PolyData\""), "PolyData"},
      {"byte order", replaced(ascii, "LittleEndian", "MiddleEndian"), "MiddleEndian"},
      {"header type", replaced(ascii, "header_type=\"UInt32\"", "header_type=\"UInt16\""),
       "UInt16"},
      {"compressor",
       replaced(inline64, "header_type=\"UInt32\"",
                "header_type=\"UInt32\" compressor=\"vtkLZ4DataCompressor\""),
       "vtkLZ4DataCompressor"},
      {"unknown type", replaced(ascii, "\"Float32\"", "\"Float16\""), "unknown type 'Float16'"},
      {"float connectivity",
       replaced(ascii, "type=\"Int64\" Name=\"connectivity\"",
                "type=\"Float32\" Name=\"connectivity\""),
       "must hold integers"},
      {"unknown format", replaced(ascii, "format=\"ascii\"", "format=\"hex\""), "'hex'"},
      {"count disagrees", replaced(ascii, "NumberOfPoints=\"12\"", "NumberOfPoints=\"11\""),
       "has 36 values, expected 33"},
      {"huge count ascii", replaced(ascii, "NumberOfPoints=\"12\"", "NumberOfPoints=\"999999999\""),
       "expects 2999999997 values"},
      {"bad count", replaced(ascii, "NumberOfPoints=\"12\"", "NumberOfPoints=\"-1\""),
       "is not a count"},
      {"nan", replaced(ascii, "\n0 0 0 1 0 0 2", "\n0 nan 0 1 0 0 2"), "non-finite"},
      {"inf", replaced(ascii, "\n0 0 0 1 0 0 2", "\n0 0 -inf 1 0 0 2"), "non-finite"},
      {"not a number", replaced(ascii, "\n0 0 0 1 0 0 2", "\n0 0 zero 1 0 0 2"), "'zero'"},
      {"index out of range", replaced(ascii, "0 1 4 3 6 7 10 9", "0 1 4 3 6 7 10 12"),
       "refers to point 12"},
      {"negative index", replaced(ascii, "0 1 4 3 6 7 10 9", "0 1 4 3 6 -7 10 9"),
       "refers to point -7"},
      {"triangle", replaced(ascii, "\n12 12 ", "\n5 12 "), "cell 0 has type 5 (triangle)"},
      {"polyhedron", replaced(ascii, "\n12 12 ", "\n12 42 "), "cell 1 has type 42 (polyhedron)"},
      {"offsets beyond", replaced(ascii, "\n8 16 ", "\n8 17 "), "ends at offset 17"},
      {"offsets decrease", replaced(ascii, "\n8 16 ", "\n8 4 "), "ends at offset 4"},
      {"broken base64", replaced(inline64, "AAAA", "AA*A"), "character '*' is not base64"},
      {"base64 padding", replaced(inline64, "AAAA", "A=AA"), "'='"},
      {"base64 truncated", shortBase64, "inside a 4-character group"},
      {"broken zlib", corruptZ, "zlib block"},
      {"header disagrees", lying, "header says 2130706480 bytes, expected 48"},
      {"header claims more", lyingConnectivity, "header claims 2130706560 bytes"},
      {"truncated appended", truncated, "header claims 288 bytes, but at most 4 remain"},
      {"appended offset", replaced(appended, "offset=\"0\"", "offset=\"99999\""), "past the"},
      {"no marker", replaced(appended, "   _", "   "), "must start with '_'"},
      {"no piece", replaced(replaced(ascii, "<Piece", "<Peace"), "</Piece>", "</Peace>"),
       "no Piece"},
      {"no points", replaced(replaced(ascii, "<Points>", "<Pts>"), "</Points>", "</Pts>"),
       "no <Points>"},
  };
  for (const auto& c : cases) {
    if (std::string(c.expect).empty()) continue;
    const std::string message = errorOf(c.bytes);
    EXPECT_NE(message.find(c.expect), std::string::npos) << c.name << ": '" << message << "'";
    EXPECT_NE(message.find("bad.vtu"), std::string::npos) << c.name << ": " << message;
    EXPECT_NE(message.find("byte "), std::string::npos) << c.name << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << c.name << ": " << message;
  }

  const std::vector<BadCase> gridCases = {
      {"whole extent lies", replaced(grid, "WholeExtent=\"0 4", "WholeExtent=\"0 400000"),
       "Pieces hold"},
      {"piece outside", replaced(grid, "Extent=\"0 4 0 3 0 2\"", "Extent=\"0 4 0 3 1 3\""),
       "outside WholeExtent"},
      {"bad extent", replaced(grid, "WholeExtent=\"0 4", "WholeExtent=\"4 0"),
       "not a valid extent"},
      {"points components",
       replaced(grid, "Name=\"Points\" NumberOfComponents=\"3\"",
                "Name=\"Points\" NumberOfComponents=\"2\""),
       "3 components"},
  };
  for (const auto& c : gridCases) {
    const std::string message = errorOf(c.bytes, "bad.vts");
    EXPECT_NE(message.find(c.expect), std::string::npos) << c.name << ": '" << message << "'";
    EXPECT_NE(message.find("bad.vts"), std::string::npos) << c.name << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << c.name << ": " << message;
  }
}

// A compressed block that claims to inflate 10^9 bytes from a handful: refused from the
// header, before any allocation.
TEST(VtkXml, ZlibHeaderBeyondDeflateRatioIsRefused) {
  Encoding e;
  e.format = "appended";
  e.zlib = true;
  std::string file = twoHexVtu(e);
  const size_t start = file.find("   _") + 4;
  // First array (temperature, 48 bytes): [blocks][blockSize][lastSize][size0...]
  auto put32 = [&](size_t at, uint32_t v) { std::memcpy(&file[start + at], &v, 4); };
  put32(0, 1);
  put32(4, 1000000000);
  put32(8, 1000000000);
  std::string message;
  try {
    parseVtkXml(reinterpret_cast<const unsigned char*>(file.data()), file.size(), "ratio.vtu");
  } catch (const std::runtime_error& ex) {
    message = ex.what();
  }
  EXPECT_NE(message.find("header says 1000000000 bytes, expected 48"), std::string::npos)
      << message;
  // Connectivity has no expected size, so the ratio check refuses it.
  file = twoHexVtu(e);
  const size_t conn = file.find("   _") + 4 + appendedOffsetOf(file, "connectivity");
  put32(conn - start + 4, 1000000000);
  put32(conn - start + 8, 1000000000);
  try {
    parseVtkXml(reinterpret_cast<const unsigned char*>(file.data()), file.size(), "ratio.vtu");
    message.clear();
  } catch (const std::runtime_error& ex) {
    message = ex.what();
  }
  EXPECT_NE(message.find("beyond zlib's ratio"), std::string::npos) << message;
}

}  // namespace
}  // namespace tet
