// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/surface_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <set>

#include "test_paths.h"

namespace tet {
namespace {

const std::string kData = TET_MESHES_DIR + "/";

using Tri = std::array<uint32_t, 3>;

// Triangles as sets of corner positions, independent of vertex numbering and rotation.
std::multiset<std::array<double, 9>> triangleSet(const Surface& s) {
  std::multiset<std::array<double, 9>> out;
  for (const Tri& t : s.triangles()) {
    // Rotate so the smallest index position comes first (keeps orientation).
    std::array<glm::dvec3, 3> p{s.points[t[0]], s.points[t[1]], s.points[t[2]]};
    auto less = [](const glm::dvec3& a, const glm::dvec3& b) {
      return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    };
    while (less(p[1], p[0]) || less(p[2], p[0])) std::rotate(p.begin(), p.begin() + 1, p.end());
    out.insert({p[0].x, p[0].y, p[0].z, p[1].x, p[1].y, p[1].z, p[2].x, p[2].y, p[2].z});
  }
  return out;
}

std::string parseError(const std::string& bytes, SurfaceFormat format) {
  try {
    parseSurface(bytes, format, "s");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// A unit tetrahedron, outward-facing triangles.
const std::vector<glm::dvec3> kTetPoints{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const std::vector<Tri> kTetTriangles{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

std::string tetOff() {
  return "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
}

std::string tetStlAscii() {
  std::string s = "solid tet\n";
  for (const Tri& t : kTetTriangles) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (uint32_t v : t) {
      const auto& p = kTetPoints[v];
      s += "   vertex " + std::to_string(p.x) + " " + std::to_string(p.y) + " " +
           std::to_string(p.z) + "\n";
    }
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid tet\n";
}

template <class T>
void putLE(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}
template <class T>
void putBE(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

std::string tetStlBinary(uint32_t claimed = 4) {
  std::string s(80, ' ');
  std::memcpy(s.data(), "solid but binary", 16);  // binary files may say "solid" too
  putLE<uint32_t>(s, claimed);
  for (const Tri& t : kTetTriangles) {
    for (int k = 0; k < 3; ++k) putLE<float>(s, 0.0f);
    for (uint32_t v : t)
      for (int k = 0; k < 3; ++k) putLE<float>(s, float(kTetPoints[v][k]));
    putLE<uint16_t>(s, 0);
  }
  return s;
}

// A PLY of the tet with an extra vertex property and an extra face property, so that the
// reader has to skip them.
std::string tetPly(const std::string& format) {
  std::string s = "ply\nformat " + format +
                  " 1.0\ncomment test\nelement vertex 4\nproperty float x\nproperty double y\n"
                  "property float z\nproperty uchar red\nelement face 4\n"
                  "property list uchar int vertex_indices\nproperty ushort flags\nend_header\n";
  const bool big = format == "binary_big_endian";
  for (const auto& p : kTetPoints) {
    if (format == "ascii") {
      s += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + " 7\n";
    } else if (big) {
      putBE<float>(s, float(p.x)), putBE<double>(s, p.y), putBE<float>(s, float(p.z));
      s += char(7);
    } else {
      putLE<float>(s, float(p.x)), putLE<double>(s, p.y), putLE<float>(s, float(p.z));
      s += char(7);
    }
  }
  for (const Tri& t : kTetTriangles) {
    if (format == "ascii") {
      s += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
           " 65535\n";
      continue;
    }
    s += char(3);
    for (uint32_t v : t) big ? putBE<int32_t>(s, int32_t(v)) : putLE<int32_t>(s, int32_t(v));
    big ? putBE<uint16_t>(s, 65535) : putLE<uint16_t>(s, 65535);
  }
  return s;
}

TEST(SurfaceFiles, FormatComesFromTheExtension) {
  EXPECT_EQ(surfaceFormatOf("a/b.OFF"), SurfaceFormat::kOff);
  EXPECT_EQ(surfaceFormatOf("x.stl"), SurfaceFormat::kStl);
  EXPECT_EQ(surfaceFormatOf("x.ply"), SurfaceFormat::kPly);
  EXPECT_EQ(surfaceFormatOf("x.poly"), SurfaceFormat::kPoly);
  EXPECT_EQ(surfaceFormatOf("x.smesh"), SurfaceFormat::kSmesh);
  EXPECT_FALSE(surfaceFormatOf("x.vtk"));
}

TEST(SurfaceFiles, EveryFormatReadsTheSameTetrahedron) {
  const Surface off = parseSurface(tetOff(), SurfaceFormat::kOff, "t.off");
  const auto expected = triangleSet(off);
  ASSERT_EQ(off.points.size(), 4u);
  ASSERT_EQ(expected.size(), 4u);
  const std::vector<std::pair<std::string, Surface>> others = {
      {"stl ascii", parseSurface(tetStlAscii(), SurfaceFormat::kStl, "a.stl")},
      {"stl binary", parseSurface(tetStlBinary(), SurfaceFormat::kStl, "b.stl")},
      {"ply ascii", parseSurface(tetPly("ascii"), SurfaceFormat::kPly, "a.ply")},
      {"ply le", parseSurface(tetPly("binary_little_endian"), SurfaceFormat::kPly, "l.ply")},
      {"ply be", parseSurface(tetPly("binary_big_endian"), SurfaceFormat::kPly, "b.ply")},
  };
  for (const auto& [name, s] : others) {
    EXPECT_EQ(s.points.size(), 4u) << name;  // STL corners merged back into 4 vertices
    EXPECT_EQ(triangleSet(s), expected) << name;
    EXPECT_TRUE(nonManifoldEdges(s.triangles()).empty()) << name;
  }
}

TEST(SurfaceFiles, PolygonsAreFannedIntoTriangles) {
  const Surface s = parseSurface("OFF 4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n",
                                 SurfaceFormat::kOff, "quad.off");
  ASSERT_EQ(s.facets.size(), 2u);
  EXPECT_EQ(s.triangles()[0], (Tri{0, 1, 2}));
  EXPECT_EQ(s.triangles()[1], (Tri{0, 2, 3}));
}

TEST(SurfaceFiles, RealOffFilesAreClosedSurfaces) {
  for (const char* name : {"sphere.off", "star.off", "fandisk.off"}) {
    const Surface s = readSurface(kData + name);
    EXPECT_TRUE(s.isTriangleSurface()) << name;
    EXPECT_TRUE(nonManifoldEdges(s.triangles()).empty()) << name;
  }
  const Surface sphere = readSurface(kData + "sphere.off");
  EXPECT_EQ(sphere.points.size(), 162u);
  EXPECT_EQ(sphere.facets.size(), 320u);
  EXPECT_EQ(readSurface(kData + "fandisk.off").points.size(), 6475u);
}

TEST(SurfaceFiles, PolyReadsFacetHolesVolumeHolesAndRegions) {
  const Surface s = readSurface(kData + "example.poly");
  ASSERT_EQ(s.points.size(), 28u);
  ASSERT_EQ(s.facets.size(), 23u);
  // Facet 3 of the file (index 2): two polygons, one hole, marker 3; 1-based indices.
  const SurfaceFacet& f = s.facets[2];
  ASSERT_EQ(f.polygons.size(), 2u);
  EXPECT_EQ(f.polygons[1], (std::vector<uint32_t>{20, 21, 25, 24}));
  ASSERT_EQ(f.holes.size(), 1u);
  EXPECT_EQ(f.holes[0], glm::dvec3(1, 0, 2.25));
  EXPECT_EQ(f.marker, 3);
  ASSERT_EQ(s.holes.size(), 2u);
  EXPECT_EQ(s.holes[1], glm::dvec3(1, 0.4, 0.75));
  ASSERT_EQ(s.regions.size(), 2u);
  EXPECT_EQ(s.regions[1].point, glm::dvec3(1, 0.5, 4));
  EXPECT_EQ(s.regions[1].attribute, 20);
  EXPECT_EQ(s.regions[1].maxVolume, 0.01);
  EXPECT_EQ(s.regions[0].attribute, 10);
  EXPECT_EQ(s.regions[0].maxVolume, 0.001);
}

TEST(SurfaceFiles, SmeshFilesRead) {
  const Surface bunny = readSurface(kData + "stanfordbunny.smesh");
  EXPECT_EQ(bunny.points.size(), 1520u);
  EXPECT_TRUE(bunny.isTriangleSurface());
  EXPECT_TRUE(nonManifoldEdges(bunny.triangles()).empty());
  ASSERT_EQ(bunny.regions.size(), 1u);
  EXPECT_EQ(bunny.regions[0].attribute, 3.0);
  const Surface slit = readSurface(kData + "slit-1.smesh");
  EXPECT_EQ(slit.points.size(), 14u);
  EXPECT_EQ(slit.facets.size(), 13u);
  EXPECT_EQ(slit.facets[12].polygons[0], (std::vector<uint32_t>{4, 7, 11, 10}));
  EXPECT_EQ(slit.facets[12].marker, 2);
  EXPECT_EQ(readSurface(kData + "spike-1-10.smesh").facets[0].polygons[0].size(), 10u);
  EXPECT_EQ(readSurface(kData + "wedge-1.smesh").points.size(), 6u);
}

TEST(SurfaceFilesBadInput, TruncatedFilesNameFileAndLine) {
  const std::string off = parseError("OFF\n4 4 0\n0 0 0\n1 0 0\n", SurfaceFormat::kOff);
  EXPECT_NE(off.find("s:2: header says"), std::string::npos) << off;  // the size check
  const std::string padded =
      parseError("OFF\n4 4 0\n0 0 0\n1 0 0\n#" + std::string(60, '.'), SurfaceFormat::kOff);
  EXPECT_NE(padded.find("s:5: unexpected end of file, expected vertex 2"), std::string::npos)
      << padded;
  const std::string stl = tetStlAscii();
  const std::string cut = parseError(stl.substr(0, stl.size() / 2), SurfaceFormat::kStl);
  EXPECT_NE(cut.find("unexpected end of file"), std::string::npos) << cut;
  const std::string ply = tetPly("binary_little_endian");
  const std::string plyCut = parseError(ply.substr(0, ply.size() - 3), SurfaceFormat::kPly);
  EXPECT_NE(plyCut.find("s: byte "), std::string::npos) << plyCut;
  const std::string smesh = parseError(
      "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n4 0\n3 0 1 2\n" + std::string(40, '#'),
      SurfaceFormat::kSmesh);
  EXPECT_NE(smesh.find("expected facet 1"), std::string::npos) << smesh;
}

TEST(SurfaceFilesBadInput, BinaryStlCountMustMatchTheFileSize) {
  const std::string e = parseError(tetStlBinary(5), SurfaceFormat::kStl);
  EXPECT_NE(e.find("binary STL header says 5 triangles (84 + 50·5 = 334 bytes), but the file "
                   "has 284 bytes"),
            std::string::npos)
      << e;
  EXPECT_NE(parseError(tetStlBinary().substr(0, 50), SurfaceFormat::kStl).find("truncated"),
            std::string::npos);
}

TEST(SurfaceFilesBadInput, HeadersClaimingMoreThanTheFileHolds) {
  EXPECT_NE(parseError("OFF\n1000000000000 1 0\n0 0 0\n", SurfaceFormat::kOff)
                .find("s:2: vertex count 1000000000000 is out of range"),
            std::string::npos);
  EXPECT_NE(parseError("OFF\n4000000000 4000000000 0\n", SurfaceFormat::kOff).find("header says"),
            std::string::npos);
  std::string ply = tetPly("binary_little_endian");
  ply.replace(ply.find("vertex 4"), 8, "vertex 4000000000");
  EXPECT_NE(parseError(ply, SurfaceFormat::kPly).find("header says 4000000000 'vertex'"),
            std::string::npos);
  EXPECT_NE(parseError("3000000000 3 0 0\n", SurfaceFormat::kPoly).find("header says"),
            std::string::npos);
}

TEST(SurfaceFilesBadInput, IndicesOutOfRangeOrNegative) {
  std::string off = tetOff();
  off.replace(off.rfind("3 1 2 3"), 7, "3 1 2 4");
  EXPECT_NE(parseError(off, SurfaceFormat::kOff).find("s:10: vertex index 4 is out of range"),
            std::string::npos);
  off = tetOff();
  off.replace(off.rfind("3 1 2 3"), 7, "3 1 -2 3");
  EXPECT_NE(parseError(off, SurfaceFormat::kOff).find("vertex index -2"), std::string::npos);
  std::string ply = tetPly("ascii");
  ply.replace(ply.rfind("3 1 2 3"), 7, "3 1 2 9");
  EXPECT_NE(parseError(ply, SurfaceFormat::kPly).find("vertex index 9 is out of range"),
            std::string::npos);
  const std::string smesh = parseError(
      "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n1 0\n3 0 1 4\n", SurfaceFormat::kSmesh);
  EXPECT_NE(smesh.find("s:7: vertex 4 is out of range"), std::string::npos) << smesh;
}

TEST(SurfaceFilesBadInput, NonFiniteCoordinates) {
  std::string off = tetOff();
  off.replace(off.find("1 0 0"), 5, "1 nan 0");
  EXPECT_NE(parseError(off, SurfaceFormat::kOff).find("s:4: y is nan"), std::string::npos);
  std::string stl = tetStlBinary();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(stl.data() + 84 + 12, &nan, 4);
  EXPECT_NE(parseError(stl, SurfaceFormat::kStl).find("s: byte 96: triangle 0 corner 0"),
            std::string::npos);
  std::string ply = tetPly("ascii");
  ply.replace(ply.find("end_header\n") + 11, 8, "inf");
  EXPECT_NE(parseError(ply, SurfaceFormat::kPly).find("is not finite"), std::string::npos);
}

TEST(SurfaceFilesBadInput, CountsThatDisagreeWithTheData) {
  EXPECT_NE(parseError(tetOff() + "3 0 1 2\n", SurfaceFormat::kOff).find("more data than"),
            std::string::npos);
  EXPECT_NE(parseError(tetPly("binary_little_endian") + "x", SurfaceFormat::kPly)
                .find("more data than the header's elements"),
            std::string::npos);
  EXPECT_NE(parseError("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", SurfaceFormat::kOff)
                .find("a face of 4 vertices needs 5 values"),
            std::string::npos);
}

TEST(SurfaceFilesBadInput, UnknownHeadersAndTypes) {
  EXPECT_NE(parseError("PLY\n", SurfaceFormat::kPly).find("not a PLY file"), std::string::npos);
  std::string ply = tetPly("ascii");
  ply.replace(ply.find("property uchar red"), 18, "property quad red");
  EXPECT_NE(parseError(ply, SurfaceFormat::kPly).find("unknown property type 'quad'"),
            std::string::npos);
  EXPECT_NE(parseError("NOPE\n", SurfaceFormat::kOff).find("not an OFF file"), std::string::npos);
  EXPECT_NE(parseError("solid x\nfacet normal 0 0 1\nvertex 0 0 0\n", SurfaceFormat::kStl)
                .find("s:3: unexpected 'vertex'"),
            std::string::npos);
}

TEST(SurfaceFilesBadInput, PolySeparateNodeFileMissing) {
  EXPECT_NE(parseError("0 3 0 0\n1 0\n3 0 1 2\n", SurfaceFormat::kPoly).find("separate .node"),
            std::string::npos);
  const Surface s = parseSurface("0 3 0 0\n1 0\n1\n3 1 2 3\n", SurfaceFormat::kPoly, "p.poly",
                                 "3 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n");
  EXPECT_EQ(s.facets[0].polygons[0], (std::vector<uint32_t>{0, 1, 2}));
}

}  // namespace
}  // namespace tet
