// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/tetgen_mesher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "io/surface_files.h"
#include "test_paths.h"

namespace tet {
namespace {

const std::string kData = TET_MESHES_DIR + "/";
using Tri = std::array<uint32_t, 3>;

// Volume enclosed by outward-oriented triangles, by the divergence theorem:
// V = Σ (1/6) p0 · (p1 × p2).
double enclosedVolume(const std::vector<glm::dvec3>& p, const std::vector<Tri>& tris) {
  double v = 0.0;
  for (const Tri& t : tris) v += glm::dot(p[t[0]], glm::cross(p[t[1]], p[t[2]])) / 6.0;
  return v;
}

double tetVolumeSum(const TetMesh& mesh) {
  double v = 0.0;
  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const auto p = mesh.tetPoints(t);
    v += glm::dot(glm::cross(p[1] - p[0], p[2] - p[0]), p[3] - p[0]) / 6.0;
  }
  return v;
}

// Faces used by exactly one tet, found here independently of mesh/surface.cpp, as sorted
// triples of vertex positions.
std::set<std::array<double, 9>> boundaryByPosition(const TetMesh& mesh) {
  std::map<Tri, int> use;
  for (const Tet& t : mesh.tets())
    for (int skip = 0; skip < 4; ++skip) {
      Tri f{};
      for (int k = 0, n = 0; k < 4; ++k)
        if (k != skip) f[n++] = t[k];
      std::sort(f.begin(), f.end());
      ++use[f];
    }
  std::set<std::array<double, 9>> out;
  for (const auto& [f, n] : use) {
    if (n != 1) continue;
    std::array<glm::dvec3, 3> p{mesh.positions()[f[0]], mesh.positions()[f[1]],
                                mesh.positions()[f[2]]};
    std::sort(p.begin(), p.end(), [](const glm::dvec3& a, const glm::dvec3& b) {
      return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    });
    out.insert({p[0].x, p[0].y, p[0].z, p[1].x, p[1].y, p[1].z, p[2].x, p[2].y, p[2].z});
  }
  return out;
}

std::set<std::array<double, 9>> trianglesByPosition(const Surface& s) {
  std::set<std::array<double, 9>> out;
  for (const Tri& t : s.triangles()) {
    std::array<glm::dvec3, 3> p{s.points[t[0]], s.points[t[1]], s.points[t[2]]};
    std::sort(p.begin(), p.end(), [](const glm::dvec3& a, const glm::dvec3& b) {
      return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    });
    out.insert({p[0].x, p[0].y, p[0].z, p[1].x, p[1].y, p[1].z, p[2].x, p[2].y, p[2].z});
  }
  return out;
}

std::string mesherError(const Surface& s, const TetGenOptions& o = {}) {
  try {
    tetrahedralizeSurface(s, o, "test surface");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// An axis-aligned box [lo, hi] as 12 outward triangles.
Surface boxSurface(const glm::dvec3& lo, const glm::dvec3& hi, uint32_t base = 0, Surface s = {}) {
  for (int i = 0; i < 8; ++i)
    s.points.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  const Tri quads[6][2] = {{{0, 2, 3}, {0, 3, 1}}, {{4, 5, 7}, {4, 7, 6}}, {{0, 1, 5}, {0, 5, 4}},
                           {{2, 6, 7}, {2, 7, 3}}, {{0, 4, 6}, {0, 6, 2}}, {{1, 3, 7}, {1, 7, 5}}};
  for (const auto& q : quads)
    for (const Tri& t : q) {
      SurfaceFacet f;
      f.polygons.push_back({t[0] + base, t[1] + base, t[2] + base});
      s.facets.push_back(f);
    }
  return s;
}

TEST(TetGenMesher, SphereVolumeMatchesTheDivergenceTheorem) {
  const Surface sphere = readSurface(kData + "sphere.off");
  const double enclosed = enclosedVolume(sphere.points, sphere.triangles());
  ASSERT_GT(enclosed, 0.0);  // the file's triangles face outward
  for (const bool keep : {false, true}) {
    TetGenOptions o;
    o.keepBoundary = keep;
    o.maxVolume = 0.001;
    const TetGenResult r = tetrahedralizeSurface(sphere, o, "sphere.off");
    EXPECT_GT(r.mesh.tetCount(), keep ? 900u : 2000u);
    EXPECT_NEAR(r.mesh.totalVolume(), enclosed, 0.01 * enclosed) << "keep " << keep;
    EXPECT_NEAR(tetVolumeSum(r.mesh), enclosed, 1e-9 * enclosed);  // every tet positive
    // TetGen 1.5 treats -a as a refinement goal: a tet whose split would encroach on the
    // boundary may stay a little larger (measured here: 1 of 2,141, by 12 %); with -Y the
    // boundary cannot be split at all, so no bound is checked then.
    size_t over = 0;
    double largest = 0.0;
    for (size_t t = 0; t < r.mesh.tetCount(); ++t) {
      over += r.mesh.tetVolume(t) > o.maxVolume;
      largest = std::max(largest, r.mesh.tetVolume(t));
    }
    if (!keep) {
      EXPECT_LT(double(over), 0.01 * double(r.mesh.tetCount())) << over << " tets over";
      EXPECT_LT(largest, 1.25 * o.maxVolume);
    }
  }
}

TEST(TetGenMesher, KeepBoundaryGivesBoundaryFacesEqualToTheInputTriangles) {
  const Surface sphere = readSurface(kData + "sphere.off");
  TetGenOptions o;
  o.keepBoundary = true;
  o.maxVolume = 0.001;
  const TetGenResult r = tetrahedralizeSurface(sphere, o, "sphere.off");
  EXPECT_GT(r.report.steinerPoints, 0u);  // interior points were added …
  EXPECT_EQ(boundaryByPosition(r.mesh), trianglesByPosition(sphere));  // … none on the boundary
  // mesh/surface.cpp's boundary, oriented outward, encloses the same volume.
  const auto boundary = boundaryTriangles(r.mesh);
  EXPECT_EQ(boundary.size(), sphere.facets.size());
  EXPECT_NEAR(enclosedVolume(r.mesh.positions(), boundary),
              enclosedVolume(sphere.points, sphere.triangles()), 1e-12);
  EXPECT_EQ(r.boundary.size(), sphere.facets.size());  // TetGen's own face list agrees
}

TEST(TetGenMesher, WithoutKeepBoundaryTheBoundaryIsRefinedButCoversTheSameSurface) {
  const Surface sphere = readSurface(kData + "sphere.off");
  TetGenOptions o;
  o.quality = 1.2;
  const TetGenResult r = tetrahedralizeSurface(sphere, o, "sphere.off");
  const auto boundary = boundaryTriangles(r.mesh);
  EXPECT_GE(boundary.size(), sphere.facets.size());
  EXPECT_NEAR(enclosedVolume(r.mesh.positions(), boundary),
              enclosedVolume(sphere.points, sphere.triangles()), 1e-9);
}

TEST(TetGenMesher, PlcVolumeHolesAreCarvedAway) {
  // example.poly: a 2×2×5 box with two box-shaped holes of 1.5·1.25·0.5 and 1.5·1.5·0.5.
  const Surface s = readSurface(kData + "example.poly");
  const TetGenResult r = tetrahedralizeSurface(s, {}, "example.poly");
  EXPECT_NEAR(r.mesh.totalVolume(), 20.0 - 0.9375 - 1.125, 1e-9);
  EXPECT_NE(r.report.switches.find("A"), std::string::npos);  // regions applied
  for (size_t t = 0; t < r.mesh.tetCount(); ++t) {
    const auto p = r.mesh.tetPoints(t);
    const glm::dvec3 c = (p[0] + p[1] + p[2] + p[3]) / 4.0;
    const bool inHole = c.x > 0.25 && c.x < 1.75 && c.y < 1.5 &&
                        ((c.y > 0.25 && c.z > 0.5 && c.z < 1) || (c.z > 2 && c.z < 2.5));
    ASSERT_FALSE(inHole) << "tet " << t << " centroid " << c.x << "," << c.y << "," << c.z;
  }
}

TEST(TetGenMesher, HardPlcsMesh) {
  for (const char* name : {"slit-1.smesh", "spike-1-10.smesh", "wedge-1.smesh"}) {
    const Surface s = readSurface(kData + name);
    const TetGenResult r = tetrahedralizeSurface(s, {}, name);
    EXPECT_GT(r.mesh.tetCount(), 0u) << name;
    EXPECT_EQ(r.mesh.zeroVolumeCount(), 0u) << name;
  }
  // The wedge is a triangular prism: ½ · 1 · 1 · tan(1°) · 1.
  const TetGenResult w = tetrahedralizeSurface(readSurface(kData + "wedge-1.smesh"), {}, "w");
  EXPECT_NEAR(w.mesh.totalVolume(), 0.5 * 0.017452406437283512, 1e-12);
}

TEST(TetGenMesher, SelfIntersectingSurfaceGivesAClearError) {
  // Two boxes that overlap: each closed, together crossing each other.
  Surface s = boxSurface({0, 0, 0}, {1, 1, 1});
  s = boxSurface({0.5, 0.5, 0.5}, {1.5, 1.5, 1.5}, 8, s);
  const std::string e = mesherError(s);
  EXPECT_NE(e.find("test surface: the surface intersects itself"), std::string::npos) << e;
  // The sphere with one vertex pushed through to the other side.
  Surface sphere = readSurface(kData + "sphere.off");
  sphere.points[0] *= -1.5;
  EXPECT_NE(mesherError(sphere).find("intersects itself"), std::string::npos);
}

TEST(TetGenMesher, OpenSurfaceGivesAClearError) {
  Surface sphere = readSurface(kData + "sphere.off");
  sphere.facets.pop_back();
  const std::string e = mesherError(sphere);
  EXPECT_NE(e.find("test surface: the surface is open: edge"), std::string::npos) << e;
  // An open PLC (the wedge without its bottom) encloses nothing.
  Surface wedge = readSurface(kData + "wedge-1.smesh");
  wedge.facets.erase(wedge.facets.begin());
  const std::string w = mesherError(wedge);
  EXPECT_NE(w.find("TetGen produced no tetrahedra"), std::string::npos) << w;
}

TEST(TetGenMesher, NonPlanarFacetGivesAClearError) {
  Surface wedge = readSurface(kData + "wedge-1.smesh");
  wedge.points[3].z += 0.01;  // corner of the bottom quad (facet 0) lifted off its plane
  const std::string e = mesherError(wedge);
  EXPECT_NE(e.find("test surface: facet 0 is not planar: point"), std::string::npos) << e;
}

TEST(TetGenMesher, CrashInsideTetGenBecomesAnError) {
#if defined(TET_ASAN)
  GTEST_SKIP() << "the sanitizer build runs TetGen in-process (ASan's allocator, in GCC 12's "
                  "runtime and clang 14's alike, is not fork-safe), so a crash in TetGen is "
                  "not isolated there; the release build runs this test";
#endif
  // Found by perturbing wedge-1.smesh: three corners of a quad coincide. TetGen 1.5.0
  // dies with SIGSEGV on it; the forked worker turns that into an error.
  Surface s;
  const double t = 0.017452406437283512;
  s.points = {{0, 1, 0}, {0, 1, 0}, {1, 1, t}, {0, 1, 0}, {1, 0, t}, {1, 1, t}};
  for (const std::vector<uint32_t>& poly : std::vector<std::vector<uint32_t>>{
           {0, 2, 3, 1}, {0, 4, 5, 1}, {0, 2, 4}, {1, 3, 5}, {2, 3, 5, 4}}) {
    SurfaceFacet f;
    f.polygons.push_back(poly);
    s.facets.push_back(f);
  }
  const std::string e = mesherError(s);
  EXPECT_NE(e.find("test surface: TetGen crashed (signal"), std::string::npos) << e;
}

TEST(TetGenMesher, DegenerateInputsGiveClearErrors) {
  Surface flat;
  flat.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  flat.facets.resize(2);
  flat.facets[0].polygons = {{0, 1, 2}};
  flat.facets[1].polygons = {{0, 2, 1}};
  EXPECT_NE(mesherError(flat).find("flat"), std::string::npos) << mesherError(flat);
  Surface bad = boxSurface({0, 0, 0}, {1, 1, 1});
  bad.facets[3].polygons[0][1] = 99;
  EXPECT_NE(mesherError(bad).find("facet 3 refers to point 99"), std::string::npos);
  Surface empty;
  EXPECT_NE(mesherError(empty).find("no facets"), std::string::npos);
  TetGenOptions q;
  q.quality = 0.5;
  EXPECT_NE(mesherError(boxSurface({0, 0, 0}, {1, 1, 1}), q).find("quality: "), std::string::npos);
}

TEST(TetGenMesher, SwitchesFollowTheOptions) {
  TetGenOptions o;
  o.quality = 1.5;
  o.minDihedral = 10;
  o.maxVolume = 0.25;
  o.keepBoundary = true;
  EXPECT_EQ(tetgenSwitches(o, boxSurface({0, 0, 0}, {1, 1, 1})), "pzQq1.5/10a0.25Y");
  o = {};
  o.quality = 0;
  o.maxVolumeOfBox = 0.5;
  EXPECT_EQ(tetgenSwitches(o, boxSurface({0, 0, 0}, {2, 1, 1})), "pzQa1");
}

TEST(TetGenMesher, BoxWithoutSteinerPointsIsExact) {
  TetGenOptions o;
  o.quality = 0;
  const TetGenResult r = tetrahedralizeSurface(boxSurface({0, 0, 0}, {2, 3, 4}), o, "box");
  EXPECT_EQ(r.mesh.vertexCount(), 8u);
  EXPECT_NEAR(r.mesh.totalVolume(), 24.0, 1e-12);
}

}  // namespace
}  // namespace tet
