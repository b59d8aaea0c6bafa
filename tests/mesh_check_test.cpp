// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/mesh_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "mesh/cgal_checks.h"
#include "mesh/grid.h"

namespace tet {
namespace {

// Swaps the last two vertices of tets that are negative in double arithmetic (the test
// meshes are far from degenerate), so that "inverted" stays out of tests about other things.
std::vector<Tet> positive(const std::vector<glm::dvec3>& p, std::vector<Tet> tets) {
  for (Tet& t : tets)
    if (orient3d(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) < 0) std::swap(t[2], t[3]);
  return tets;
}

TetMesh makeMesh(std::vector<glm::dvec3> points, std::vector<Tet> tets) {
  std::vector<double> scalars(points.size(), 1.0);
  return TetMesh(std::move(points), std::move(tets), std::move(scalars));
}

// Two positive tets sharing face {1,2,3}: a valid mesh.
std::vector<glm::dvec3> twoTetPoints() {
  return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
}
std::vector<Tet> twoTets() { return {Tet{0, 1, 2, 3}, Tet{1, 2, 3, 4}}; }

// The number of defects of each kind, so one test can say "this one and nothing else".
struct Counts {
  size_t inverted, zero, dupVertex, nearDup, unused, dupTet, nonManifold, nonConforming, open,
      nmEdge, nmVertex, extraComponents, nonFinite;
};
Counts counts(const MeshReport& r) {
  return {r.invertedTets.count,          r.zeroVolumeTets.count,
          r.duplicateVertices.count,     r.nearDuplicateVertices.count,
          r.unusedVertices.count,        r.duplicateTets.count,
          r.nonManifoldFaces.count,      r.nonConformingFaces.count,
          r.openBoundaryEdges,           r.nonManifoldBoundaryEdges,
          r.nonManifoldBoundaryVertices, r.components > 1 ? r.components - 1 : 0,
          r.nonFiniteScalars.count};
}
// Every count but the one named is zero, and that one is `expected`.
void expectOnly(const MeshReport& r, size_t Counts::*field, size_t expected) {
  Counts c = counts(r);
  EXPECT_EQ(c.*field, expected);
  c.*field = 0;
  const size_t* all = &c.inverted;
  for (size_t i = 0; i < sizeof(Counts) / sizeof(size_t); ++i)
    EXPECT_EQ(all[i], 0u) << "defect field " << i << " of Counts";
  EXPECT_EQ(r.defectCount(), expected);
  EXPECT_FALSE(r.valid());
}

TEST(MeshCheck, ValidMeshReportsNothing) {
  const MeshReport r = checkMesh(makeMesh(twoTetPoints(), twoTets()));
  EXPECT_TRUE(r.valid());
  EXPECT_EQ(r.defectCount(), 0u);
  EXPECT_EQ(r.positiveTets, 2u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.interiorFaces, 1u);
  EXPECT_EQ(r.boundaryFaces, 6u);
  EXPECT_TRUE(r.boundaryClosed());
  EXPECT_TRUE(r.boundaryManifold());
  EXPECT_EQ(r.quality.measured, 2u);
  EXPECT_NEAR(r.quality.totalVolume, 0.5, 1e-15);
}

TEST(MeshCheck, InvertedTetAsRead) {
  // The second tet's last two vertices swapped: negative in the file. TetMesh reorients it
  // for rendering, but the check reports the file's orientation.
  auto tets = twoTets();
  std::swap(tets[1][2], tets[1][3]);
  const TetMesh mesh = makeMesh(twoTetPoints(), tets);
  ASSERT_EQ(mesh.reorientedCount(), 1u);
  const MeshReport r = checkMesh(mesh);
  expectOnly(r, &Counts::inverted, 1);
  EXPECT_EQ(r.invertedTets.examples, std::vector<uint64_t>{1});
  EXPECT_EQ(r.positiveTets, 1u);
}

TEST(MeshCheck, ZeroVolumeCoplanar) {
  const MeshReport r =
      checkMesh(makeMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 1, 2, 3}}));
  expectOnly(r, &Counts::zero, 1);
  EXPECT_EQ(r.coplanarTets, 1u);
  EXPECT_EQ(r.collinearTets + r.coincidentTets, 0u);
  EXPECT_EQ(r.quality.measured, 0u);
}

TEST(MeshCheck, ZeroVolumeCollinear) {
  const MeshReport r =
      checkMesh(makeMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {3, 0, 0}}, {{0, 1, 2, 3}}));
  expectOnly(r, &Counts::zero, 1);
  EXPECT_EQ(r.collinearTets, 1u);
  EXPECT_EQ(r.coplanarTets + r.coincidentTets, 0u);
}

TEST(MeshCheck, ZeroVolumeCoincident) {
  // A tet that names one vertex twice.
  const MeshReport r = checkMesh(makeMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2, 2}}));
  expectOnly(r, &Counts::zero, 1);
  EXPECT_EQ(r.coincidentTets, 1u);
  EXPECT_EQ(r.coplanarTets + r.collinearTets, 0u);
}

TEST(MeshCheck, CoincidentPositionsAreAlsoDuplicateVertices) {
  // Two vertex indices at one point: the tet is flat (coincident) and vertex 3 duplicates 0.
  const MeshReport r =
      checkMesh(makeMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}}, {{0, 1, 2, 3}}));
  EXPECT_EQ(r.coincidentTets, 1u);
  EXPECT_EQ(r.duplicateVertices.examples, std::vector<uint64_t>{3});
  EXPECT_EQ(r.defectCount(), 2u);
}

TEST(MeshCheck, DuplicateVertex) {
  // The second tet refers to vertex 5, a copy of vertex 1: merged, the faces still match.
  auto points = twoTetPoints();
  points.push_back(points[1]);
  const MeshReport r = checkMesh(makeMesh(points, {Tet{0, 1, 2, 3}, Tet{5, 2, 3, 4}}));
  expectOnly(r, &Counts::dupVertex, 1);
  EXPECT_EQ(r.duplicateVertices.examples, std::vector<uint64_t>{5});
  EXPECT_EQ(r.interiorFaces, 1u);
}

TEST(MeshCheck, NearDuplicateVertexWithinTolerance) {
  auto points = twoTetPoints();
  points.push_back(points[4] + glm::dvec3(1e-12, 0, 0));
  const std::vector<Tet> tets{Tet{0, 1, 2, 3}, Tet{1, 3, 2, 5}, Tet{1, 2, 3, 4}};
  CheckOptions options;
  options.tolerance = 1e-9;
  const MeshReport r =
      checkMesh(makeMesh(points, {Tet{0, 1, 2, 3}, Tet{1, 2, 3, 4}, Tet{0, 0, 0, 5}}), options);
  EXPECT_EQ(r.nearDuplicateVertices.examples, std::vector<uint64_t>{5});
  EXPECT_EQ(r.duplicateVertices.count, 0u);
  options.tolerance = 0.0;
  EXPECT_EQ(checkMesh(makeMesh(points, twoTets()), options).nearDuplicateVertices.count, 0u);
  options.tolerance = 1e-13;
  EXPECT_EQ(checkMesh(makeMesh(points, twoTets()), options).nearDuplicateVertices.count, 0u);
}

TEST(MeshCheck, UnusedVertex) {
  auto points = twoTetPoints();
  points.push_back({5, 5, 5});
  const MeshReport r = checkMesh(makeMesh(points, twoTets()));
  expectOnly(r, &Counts::unused, 1);
  EXPECT_EQ(r.unusedVertices.examples, std::vector<uint64_t>{5});
}

TEST(MeshCheck, DuplicateTet) {
  auto tets = twoTets();
  tets.push_back({1, 0, 3, 2});  // tet 0's vertices, another (even) order
  const MeshReport r = checkMesh(makeMesh(twoTetPoints(), tets));
  expectOnly(r, &Counts::dupTet, 1);
  EXPECT_EQ(r.duplicateTets.examples, std::vector<uint64_t>{2});
}

TEST(MeshCheck, FaceSharedByThreeTets) {
  const MeshReport r = checkMesh(
      makeMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, 1}, {0.3, 0.3, -1}, {0.3, 0.25, 2}},
               {{0, 1, 2, 3}, {0, 2, 1, 4}, {0, 1, 2, 5}}));
  expectOnly(r, &Counts::nonManifold, 1);
  EXPECT_EQ(r.nonManifoldFaces.examples, std::vector<uint64_t>{0});
  EXPECT_EQ(r.components, 1u);
}

TEST(MeshCheck, HangingFace) {
  // A T-junction: the bottom tet's top face ABC is covered by two tets that split edge AB
  // at M; a fourth tet BCDE joins the bottom and the top through faces BCE and BCD, so
  // the mesh is one component. ABC, AMC and MBC are unmatched.
  const glm::dvec3 A(0, 0, 0), B(2, 0, 0), C(0, 2, 0), M(1, 0, 0), D(0.3, 0.3, 1), E(0.3, 0.3, -1);
  const std::vector<glm::dvec3> points{A, B, C, M, D, E};
  const TetMesh mesh =
      makeMesh(points, positive(points, {{0, 1, 2, 5}, {0, 3, 2, 4}, {3, 1, 2, 4}, {1, 2, 4, 5}}));
  const MeshReport r = checkMesh(mesh);
  expectOnly(r, &Counts::nonConforming, 3);
  EXPECT_EQ(r.components, 1u);
}

TEST(MeshCheck, TwoComponents) {
  auto points = twoTetPoints();
  for (int i = 0; i < 4; ++i) points.push_back(points[i] + glm::dvec3(10, 0, 0));
  auto tets = twoTets();
  tets.push_back({5, 6, 7, 8});
  const MeshReport r = checkMesh(makeMesh(points, tets));
  expectOnly(r, &Counts::extraComponents, 1);
  EXPECT_EQ(r.components, 2u);
}

// Cells of an alt5 grid picked by a predicate, as a mesh (unused points dropped by fixMesh
// would renumber; here every grid point stays and unused ones are expected).
TetMesh alt5Cells(const GridDims& d, const std::vector<std::array<uint32_t, 3>>& cells) {
  const auto all = splitGrid(d, GridSplit::kAlt5);
  std::vector<Tet> tets;
  for (const auto& c : cells) {
    EXPECT_TRUE(c[0] + 1 < d.nx && c[1] + 1 < d.ny && c[2] + 1 < d.nz);
    const size_t cell = c[0] + (d.nx - 1) * (c[1] + (d.ny - 1) * c[2]);
    for (int k = 0; k < 5; ++k) tets.push_back(all[5 * cell + k]);
  }
  std::vector<glm::dvec3> points = regularGridPoints(d, glm::dvec3(0), glm::dvec3(1));
  // Keep only used points so that "unused vertex" stays out of the picture.
  std::vector<uint32_t> index(points.size(), 0xFFFFFFFFu);
  std::vector<glm::dvec3> used;
  for (Tet& t : tets)
    for (uint32_t& v : t) {
      if (index[v] == 0xFFFFFFFFu) {
        index[v] = uint32_t(used.size());
        used.push_back(points[v]);
      }
      v = index[v];
    }
  return makeMesh(used, positive(used, tets));
}

TEST(MeshCheck, NonManifoldBoundaryEdge) {
  // Cells (0,0,0) and (1,1,0) touch only along the vertical edge x=y=1, 0<=z<=1; the
  // cells above connect them into one component. Four boundary triangles meet at that
  // edge: the boundary is closed but not a 2-manifold. (A tet mesh whose faces are each
  // held by at most two tets always has a closed boundary: the boundary of a 3-chain.)
  const MeshReport r =
      checkMesh(alt5Cells({3, 3, 3}, {{0, 0, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}}));
  expectOnly(r, &Counts::nmEdge, 1);
  EXPECT_TRUE(r.boundaryClosed());
  EXPECT_FALSE(r.boundaryManifold());
  EXPECT_EQ(r.components, 1u);
}

TEST(MeshCheck, PinchedBoundaryVertex) {
  // Cells (1,1,1) and (2,2,2) touch only at the point (2,2,2); a chain of cells that do
  // not contain that point connects them through faces.
  const MeshReport r = checkMesh(alt5Cells(
      {5, 5, 5},
      {{1, 1, 1}, {1, 1, 0}, {2, 1, 0}, {3, 1, 0}, {3, 2, 0}, {3, 2, 1}, {3, 2, 2}, {2, 2, 2}}));
  expectOnly(r, &Counts::nmVertex, 1);
  EXPECT_FALSE(r.boundaryManifold());
  EXPECT_EQ(r.components, 1u);
}

TEST(MeshCheck, NonFiniteScalar) {
  std::vector<double> scalars{0, 1, std::numeric_limits<double>::quiet_NaN(), 3,
                              std::numeric_limits<double>::infinity()};
  const MeshReport r = checkMesh(TetMesh(twoTetPoints(), twoTets(), scalars));
  expectOnly(r, &Counts::nonFinite, 2);
  EXPECT_EQ(r.nonFiniteScalars.examples, (std::vector<uint64_t>{2, 4}));
}

TEST(MeshCheck, Alt5AndKuhn6GridsAreValid) {
  for (GridSplit split : {GridSplit::kAlt5, GridSplit::kKuhn6}) {
    const GridDims d{5, 4, 6};
    const TetMesh mesh = gridToTetMesh(d, regularGridPoints(d, {0, 0, 0}, {1, 0.5, 2}),
                                       std::vector<double>(d.pointCount(), 0.0), split);
    const MeshReport r = checkMesh(mesh);
    EXPECT_TRUE(r.valid()) << gridSplitName(split) << ": " << r.defectCount() << " defects";
    EXPECT_EQ(r.components, 1u);
    EXPECT_EQ(r.boundaryFaces, 2u * 2u * (4 * 3 + 3 * 5 + 5 * 4));
    EXPECT_NEAR(r.quality.totalVolume, 4 * 1.5 * 10.0, 1e-9);
  }
}

TEST(MeshCheck, Paper5IsNonConformingOnEveryInteriorWall) {
  // 3×3×3 cells: 54 interior walls, two unmatched triangles from each side of each
  // (tests/grid_test.cpp counts the same by face incidence).
  const GridDims d{4, 4, 4};
  const TetMesh mesh = gridToTetMesh(d, regularGridPoints(d, {0, 0, 0}, {1, 1, 1}),
                                     std::vector<double>(d.pointCount(), 0.0), GridSplit::kPaper5);
  const MeshReport r = checkMesh(mesh);
  expectOnly(r, &Counts::nonConforming, 54 * 4);
}

TEST(ExactPredicates, OrientationAgreesWithDoubleAwayFromZero) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 p[4] = {{u(rng), u(rng), u(rng)},
                             {u(rng), u(rng), u(rng)},
                             {u(rng), u(rng), u(rng)},
                             {u(rng), u(rng), u(rng)}};
    const double o = orient3d(p[0], p[1], p[2], p[3]);
    if (std::abs(o) < 1e-9) continue;
    ++checked;
    ASSERT_EQ(exact::orientation(p[0], p[1], p[2], p[3]), o > 0 ? 1 : -1) << i;
    ASSERT_EQ(exact::orientation(p[0], p[1], p[3], p[2]), o > 0 ? -1 : 1) << i;
  }
  EXPECT_GT(checked, 1900);
}

TEST(ExactPredicates, CoplanarTrianglesOverlap) {
  using T3 = std::array<glm::dvec3, 3>;
  const T3 a{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}}};
  EXPECT_TRUE(exact::coplanarTrianglesOverlap(a, T3{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}));
  EXPECT_TRUE(exact::coplanarTrianglesOverlap(a, T3{{{1, 1, 0}, {-1, 1, 0}, {1, -1, 0}}}));
  // Sharing an edge, from the other side: touching, no overlap.
  EXPECT_FALSE(exact::coplanarTrianglesOverlap(a, T3{{{2, 0, 0}, {0, 2, 0}, {2, 2, 0}}}));
  // Sharing a vertex only.
  EXPECT_FALSE(exact::coplanarTrianglesOverlap(a, T3{{{2, 0, 0}, {3, 0, 0}, {3, 1, 0}}}));
  // Overlapping in projection but in a parallel plane.
  EXPECT_FALSE(exact::coplanarTrianglesOverlap(a, T3{{{0, 0, 1e-300}, {1, 0, 0}, {0, 1, 0}}}));
  // In a tilted plane, with coordinates that are not small integers.
  const glm::dvec3 e1(0.1, 0.7, 0.3), e2(-0.4, 0.25, 0.5);
  const T3 b{{glm::dvec3(0), e1, e2}};
  EXPECT_TRUE(exact::coplanarTrianglesOverlap(b, T3{{0.5 * e1, 0.5 * e2, e1}}));
  // e1 + e2 is rounded in double, so this triangle leaves the plane by an ulp: exactly,
  // it is not coplanar.
  EXPECT_FALSE(exact::coplanarTrianglesOverlap(b, T3{{0.5 * e1, 0.5 * e2, 0.7 * (e1 + e2)}}));
}

TEST(MeshCheck, AllNegativeFileIsAllInverted) {
  std::vector<Tet> tets = twoTets();
  for (Tet& t : tets) std::swap(t[0], t[1]);
  const MeshReport r = checkMesh(makeMesh(twoTetPoints(), tets));
  expectOnly(r, &Counts::inverted, 2);
}

TEST(MeshQuality, RegularTet) {
  const std::array<glm::dvec3, 4> p{{{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}}};
  for (double a : dihedralAnglesDeg(p)) EXPECT_NEAR(a, std::acos(1.0 / 3.0) * 180 / M_PI, 1e-12);
  EXPECT_NEAR(radiusEdgeRatio(p), std::sqrt(6.0) / 4.0, 1e-14);
  EXPECT_EQ(classifyShape(p), TetShape::kGood);
}

TEST(MeshQuality, CubeCornerTet) {
  const std::array<glm::dvec3, 4> p{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  const auto a = dihedralAnglesDeg(p);
  const double slanted = std::acos(1.0 / std::sqrt(3.0)) * 180 / M_PI;
  for (int e = 0; e < 3; ++e) EXPECT_NEAR(a[e], 90.0, 1e-12);  // edges at the corner
  for (int e = 3; e < 6; ++e) EXPECT_NEAR(a[e], slanted, 1e-12);
  // Circumcentre (1/2,1/2,1/2): R = √3/2, shortest edge 1.
  EXPECT_NEAR(radiusEdgeRatio(p), std::sqrt(3.0) / 2.0, 1e-14);
}

TEST(MeshQuality, ClassifiesTheFourBadShapes) {
  // Needle: a tiny base triangle far below its apex (collapses to a segment).
  EXPECT_EQ(classifyShape({{{0, 0, 0}, {0.05, 0, 0}, {0, 0.05, 0}, {0.01, 0.01, 1}}}),
            TetShape::kNeedle);
  // Wedge: one short edge (collapses to a triangle).
  EXPECT_EQ(classifyShape({{{0, 0, 0}, {0.05, 0, 0}, {0.5, 1, 0}, {0.4, 0.3, 1}}}),
            TetShape::kWedge);
  // Cap: the apex just above the centroid of a good triangle.
  const double h = std::sqrt(3.0) / 2;
  EXPECT_EQ(classifyShape({{{0, 0, 0}, {1, 0, 0}, {0.5, h, 0}, {0.5, h / 3, 0.02}}}),
            TetShape::kCap);
  // Sliver: a square's corners alternately lifted a little; its diagonals cross.
  EXPECT_EQ(classifyShape({{{0, 0, 0}, {1, 1, 0}, {1, 0, 0.05}, {0, 1, 0.05}}}), TetShape::kSliver);
}

TEST(MeshQuality, HistogramHoldsSixAnglesPerTet) {
  const GridDims d{4, 4, 4};
  const TetMesh mesh = gridToTetMesh(d, regularGridPoints(d, {0, 0, 0}, {1, 1, 1}),
                                     std::vector<double>(d.pointCount(), 0.0), GridSplit::kAlt5);
  const MeshReport r = checkMesh(mesh);
  size_t sum = 0;
  for (size_t n : r.quality.dihedralHistogram) sum += n;
  EXPECT_EQ(sum, 6 * mesh.tetCount());
  // alt5 cells: corner tets have 90° and 60° angles... every angle is 60°, 70.5° or 90°.
  EXPECT_NEAR(r.quality.minDihedralDeg, 54.7356103172, 1e-9);
  EXPECT_NEAR(r.quality.maxDihedralDeg, 90.0, 1e-9);
  EXPECT_EQ(r.quality.needles + r.quality.wedges + r.quality.caps + r.quality.slivers, 0u);
}

TEST(MeshFix, RepairsWhatIsRepairable) {
  // One of each: inverted tet, flat tet, duplicate vertex, duplicate tet, unused vertex.
  auto points = twoTetPoints();
  points.push_back(points[1]);             // 5: copy of 1
  points.push_back({9, 9, 9});             // 6: unused
  points.push_back({0.5, 0.5, 0});         // 7: on face z=0 → flat tet {0,1,2,7}... coplanar
  std::vector<Tet> tets{Tet{0, 1, 3, 2},   // inverted
                        Tet{5, 2, 3, 4},   // uses the copy
                        Tet{0, 1, 2, 7},   // flat
                        Tet{1, 2, 3, 4}};  // duplicate of tet 1 after merging
  const TetMesh mesh = makeMesh(points, tets);
  const FixResult fixed = fixMesh(mesh);
  EXPECT_EQ(fixed.summary.mergedVertices, 1u);
  EXPECT_EQ(fixed.summary.reorientedTets, 1u);
  EXPECT_EQ(fixed.summary.droppedZeroVolumeTets, 1u);
  EXPECT_EQ(fixed.summary.droppedDuplicateTets, 1u);
  EXPECT_EQ(fixed.summary.droppedUnusedVertices, 2u);  // 6, and 7 once the flat tet is gone
  EXPECT_EQ(fixed.mesh.tetCount(), 2u);
  EXPECT_EQ(fixed.mesh.vertexCount(), 5u);
  const MeshReport after = checkMesh(fixed.mesh);
  EXPECT_TRUE(after.valid()) << after.defectCount() << " defects left";
  EXPECT_NEAR(after.quality.totalVolume, 0.5, 1e-15);
}

TEST(MeshFix, MergesNearDuplicatesWithinTolerance) {
  auto points = twoTetPoints();
  points.push_back(points[1] + glm::dvec3(0, 1e-12, 0));
  const TetMesh mesh = makeMesh(points, {Tet{0, 1, 2, 3}, Tet{5, 2, 3, 4}});
  CheckOptions options;
  options.tolerance = 1e-9;
  const FixResult fixed = fixMesh(mesh, options);
  EXPECT_EQ(fixed.summary.mergedVertices, 1u);
  EXPECT_TRUE(checkMesh(fixed.mesh, options).valid());
}

TEST(MeshFix, ValidMeshIsUnchanged) {
  const TetMesh mesh = makeMesh(twoTetPoints(), twoTets());
  const FixResult fixed = fixMesh(mesh);
  EXPECT_EQ(fixed.mesh.positions(), mesh.positions());
  EXPECT_EQ(fixed.mesh.tets(), mesh.tets());
  EXPECT_EQ(fixed.summary.mergedVertices + fixed.summary.reorientedTets +
                fixed.summary.droppedZeroVolumeTets + fixed.summary.droppedDuplicateTets +
                fixed.summary.droppedUnusedVertices,
            0u);
}

}  // namespace
}  // namespace tet
