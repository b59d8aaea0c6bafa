// SPDX-License-Identifier: AGPL-3.0-or-later
// The k-d partition of sort-last rendering: exact cuts conserve volume and ∫scalar, every
// region's pieces stay in its box and weld into a conforming mesh, and the visibility order
// puts the eye's side first.
#include "mesh/kd_partition.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "mesh/grid.h"
#include "render/image_composite.h"

namespace tet {
namespace {

double linearField(const glm::dvec3& p) { return 1.0 + 2.0 * p.x - 0.5 * p.y + 3.0 * p.z; }

// A 6x5x4 grid of a curved block with a linear field plus a bump at the vertices (still
// linear inside each tet, which is all the cuts must preserve).
TetMesh testMesh() {
  const GridDims dims{6, 5, 4};
  std::vector<glm::dvec3> points;
  std::vector<double> scalars;
  for (uint32_t k = 0; k < dims.nz; ++k)
    for (uint32_t j = 0; j < dims.ny; ++j)
      for (uint32_t i = 0; i < dims.nx; ++i) {
        const glm::dvec3 p(i + 0.13 * std::sin(1.7 * j + k), 0.9 * j + 0.07 * i, 1.1 * k);
        points.push_back(p);
        scalars.push_back(linearField(p) + 0.3 * std::cos(i + 2.0 * j + 3.0 * k));
      }
  return gridToTetMesh(dims, std::move(points), std::move(scalars), GridSplit::kAlt5);
}

double meshIntegral(const TetMesh& mesh) {
  double sum = 0.0;
  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const auto s = mesh.tetScalars(t);
    sum += mesh.tetVolume(t) * 0.25 * (s[0] + s[1] + s[2] + s[3]);
  }
  return sum;
}

// Faces used by one tet only, with their total area.
double boundaryArea(const TetMesh& mesh) {
  std::map<std::array<uint32_t, 3>, int> count;
  for (const Tet& t : mesh.tets()) {
    for (int skip = 0; skip < 4; ++skip) {
      std::array<uint32_t, 3> f{};
      int n = 0;
      for (int k = 0; k < 4; ++k)
        if (k != skip) f[n++] = t[k];
      std::sort(f.begin(), f.end());
      ++count[f];
    }
  }
  double area = 0.0;
  for (const auto& [f, n] : count) {
    EXPECT_LE(n, 2) << "a face shared by more than two tets";
    if (n != 1) continue;
    const auto& p = mesh.positions();
    area += 0.5 * glm::length(glm::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]));
  }
  return area;
}

TEST(CutTet, ConservesVolumeAndScalarIntegralForEveryCase) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::array<glm::dvec3, 4> base{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  int straddled = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::array<glm::dvec3, 4> p;
    std::array<double, 4> s;
    for (int k = 0; k < 4; ++k) {
      // Every fourth trial snaps corners to a coarse lattice so that corners on the plane
      // (the 1-1-2, 1-2-1 and 2-1-1 cases) occur.
      p[k] = trial % 4 == 0 ? glm::round(2.0 * base[k] + glm::dvec3(u(rng), u(rng), u(rng)))
                            : base[k] + 0.6 * glm::dvec3(u(rng), u(rng), u(rng));
      s[k] = u(rng);
    }
    const AxisPlane plane{trial % 3, trial % 4 == 0 ? std::round(u(rng)) : 0.3 * u(rng)};
    TetSoup whole, below, above;
    whole.append(p, s);
    cutTet(p, s, plane, below, above);
    if (below.tetCount() > 0 && above.tetCount() > 0) ++straddled;
    const double vol = whole.volume();
    EXPECT_NEAR(below.volume() + above.volume(), vol, 1e-12 * (1.0 + vol)) << "trial " << trial;
    EXPECT_NEAR(below.scalarIntegral() + above.scalarIntegral(), whole.scalarIntegral(),
                1e-12 * (1.0 + vol))
        << "trial " << trial;
    for (const glm::dvec3& q : below.points) EXPECT_LE(q[plane.axis], plane.position);
    for (const glm::dvec3& q : above.points) EXPECT_GE(q[plane.axis], plane.position);
    // The field at every new corner is the tet's own linear field there.
    for (const TetSoup* side : {&below, &above}) {
      for (size_t i = 0; i < side->points.size(); ++i) {
        const glm::dvec3 q = side->points[i];
        // Barycentric coordinates of q in the original tet.
        const double v = orient3d(p[0], p[1], p[2], p[3]);
        if (std::abs(v) < 1e-9) continue;
        const double b0 = orient3d(q, p[1], p[2], p[3]) / v, b1 = orient3d(p[0], q, p[2], p[3]) / v,
                     b2 = orient3d(p[0], p[1], q, p[3]) / v, b3 = orient3d(p[0], p[1], p[2], q) / v;
        EXPECT_NEAR(side->scalars[i], b0 * s[0] + b1 * s[1] + b2 * s[2] + b3 * s[3], 1e-9);
      }
    }
  }
  EXPECT_GT(straddled, 500);
}

TEST(KdPartition, RegionsConserveVolumeIntegralAndConform) {
  const TetMesh mesh = testMesh();
  const double volume = mesh.totalVolume(), integral = meshIntegral(mesh);
  const double area = boundaryArea(mesh);
  for (int regions = 1; regions <= 5; ++regions) {
    const KdPartition kd(mesh.bounds(), sampleCentroids(mesh, 1), regions);
    ASSERT_EQ(kd.regionCount(), regions);
    const auto parts = kd.cut(mesh);
    ASSERT_EQ(int(parts.size()), regions);
    double v = 0.0, s = 0.0;
    size_t tets = 0;
    for (int r = 0; r < regions; ++r) {
      const Bounds box = kd.regionBox(r);
      for (const glm::dvec3& q : parts[r].positions()) {
        for (int a = 0; a < 3; ++a) {
          EXPECT_GE(q[a], box.lo[a]);
          EXPECT_LE(q[a], box.hi[a]);
        }
      }
      v += parts[r].totalVolume();
      s += meshIntegral(parts[r]);
      tets += parts[r].tetCount();
      // Conforming: with one region, its free faces are exactly the mesh's own.
      if (regions == 1) {
        EXPECT_NEAR(boundaryArea(parts[r]), area, 1e-9 * area);
      }
    }
    EXPECT_NEAR(v, volume, 1e-10 * volume) << regions << " regions";
    EXPECT_NEAR(s, integral, 1e-10 * std::abs(integral)) << regions << " regions";
    EXPECT_GE(tets, mesh.tetCount());  // no tet lost: each is whole or cut into pieces
    // Balanced by tet count: no region holds more than twice its share.
    for (int r = 0; r < regions; ++r)
      EXPECT_LE(parts[r].tetCount(), 2 * tets / regions + 10) << "region " << r;
  }
}

TEST(KdPartition, WeldedRegionsConformAcrossTheirCuts) {
  // Two regions of a box mesh: each welded half is closed, so its surface area is exactly
  // the half box's, which a single unmatched diagonal would exceed (a face used once).
  const GridDims dims{5, 5, 5};
  std::vector<glm::dvec3> points = regularGridPoints(dims, glm::dvec3(0.0), glm::dvec3(1.0));
  std::vector<double> scalars;
  for (const auto& p : points) scalars.push_back(linearField(p));
  const TetMesh mesh = gridToTetMesh(dims, points, scalars, GridSplit::kAlt5);
  for (int regions : {2, 3, 4}) {
    const KdPartition kd(mesh.bounds(), sampleCentroids(mesh, 1), regions);
    const auto parts = kd.cut(mesh);
    for (int r = 0; r < regions; ++r) {
      const Bounds box = kd.regionBox(r);
      const glm::dvec3 e = box.extent();
      const TetMesh& part = parts[r];
      EXPECT_NEAR(boundaryArea(part), 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x), 1e-9)
          << regions << " regions, region " << r;
    }
  }
}

TEST(KdPartition, VisibilityOrderPutsTheEyesSideFirst) {
  Bounds box;
  box.extend({0, 0, 0});
  box.extend({4, 1, 1});  // long in x: the root splits x
  std::vector<glm::dvec3> c;
  for (int i = 0; i < 400; ++i) c.push_back({(i + 0.5) / 100.0, 0.5, 0.5});
  const KdPartition kd(box, c, 4);
  // Four slabs along x in order 0..3 (each child splits x again: still the longest axis).
  for (int r = 0; r < 4; ++r) EXPECT_NEAR(kd.regionBox(r).lo.x, r, 0.02);
  EXPECT_EQ(kd.visibilityOrder({-1, 0.5, 0.5}), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(kd.visibilityOrder({9, 0.5, 0.5}), (std::vector<int>{3, 2, 1, 0}));
  // An eye inside region 2: it first, then its neighbours outwards on each side.
  const auto inside = kd.visibilityOrder({2.5, 0.5, 0.5});
  EXPECT_EQ(inside.front(), 2);
  EXPECT_LT(std::find(inside.begin(), inside.end(), 1) - inside.begin(),
            std::find(inside.begin(), inside.end(), 0) - inside.begin());
  EXPECT_EQ(kd.visibilityOrderAlong({-1, 0, 0}), (std::vector<int>{3, 2, 1, 0}));
}

TEST(WeldTetSoup, CornersOfNeighboursBecomeShared) {
  const TetMesh mesh = testMesh();
  TetSoup soup;
  for (size_t t = 0; t < mesh.tetCount(); ++t) soup.append(mesh.tetPoints(t), mesh.tetScalars(t));
  const TetMesh welded = weldTetSoup(soup, "scalar");
  EXPECT_EQ(welded.vertexCount(), mesh.vertexCount());
  EXPECT_EQ(welded.tetCount(), mesh.tetCount());
  EXPECT_NEAR(boundaryArea(welded), boundaryArea(mesh), 1e-12 * boundaryArea(mesh));
}

TEST(MergeMeshes, SharedPointsOfPiecesBecomeOne) {
  const TetMesh mesh = testMesh();
  const KdPartition kd(mesh.bounds(), sampleCentroids(mesh, 1), 3);
  const std::vector<TetMesh> parts = kd.cut(mesh);
  const TetMesh merged = mergeMeshes(parts);
  size_t sum = 0;
  for (const auto& p : parts) sum += p.vertexCount();
  EXPECT_LT(merged.vertexCount(), sum);
  EXPECT_NEAR(merged.totalVolume(), mesh.totalVolume(), 1e-10 * mesh.totalVolume());
  EXPECT_NEAR(meshIntegral(merged), meshIntegral(mesh), 1e-10 * std::abs(meshIntegral(mesh)));
}

TEST(CompositeOver, MatchesOneRayCrossingTwoRegions) {
  // Two slabs of constant colour: the ray's own C += T·c, T *= T_seg equals front over back.
  const double c1 = 0.3, t1 = 0.6, c2 = 0.5, t2 = 0.2;
  const float front[4] = {float(c1), float(c1), float(c1), float(1 - t1)};
  float back[4] = {float(c2), float(c2), float(c2), float(1 - t2)};
  compositeOverPixels(front, back, 1);
  EXPECT_NEAR(back[0], c1 + t1 * c2, 1e-7);
  EXPECT_NEAR(back[3], 1 - t1 * t2, 1e-7);
  // Associative: (a over b) over c == a over (b over c); not commutative.
  const float a[4] = {0.1f, 0.2f, 0.05f, 0.3f}, b[4] = {0.4f, 0.1f, 0.3f, 0.6f};
  float c[4] = {0.2f, 0.3f, 0.1f, 0.5f}, ab[4] = {b[0], b[1], b[2], b[3]}, bc[4];
  std::copy(c, c + 4, bc);
  compositeOverPixels(a, ab, 1);
  compositeOverPixels(ab, c, 1);
  compositeOverPixels(b, bc, 1);
  compositeOverPixels(a, bc, 1);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(c[k], bc[k], 1e-6);
  float ba[4] = {a[0], a[1], a[2], a[3]};
  compositeOverPixels(b, ba, 1);
  EXPECT_GT(std::abs(ba[0] - ab[0]), 1e-3);
}

}  // namespace
}  // namespace tet
