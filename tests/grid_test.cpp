// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.h"

namespace tet {
namespace {

using testing::Face;
using testing::faceUse;

// A face lies on the grid's boundary when all three vertices share an extreme coordinate.
bool onBoundary(const Face& f, const GridDims& d) {
  auto ijk = [&](uint32_t v) {
    return std::array<uint32_t, 3>{v % d.nx, (v / d.nx) % d.ny, v / (d.nx * d.ny)};
  };
  const auto a = ijk(f[0]), b = ijk(f[1]), c = ijk(f[2]);
  const uint32_t n[3] = {d.nx - 1, d.ny - 1, d.nz - 1};
  for (int axis = 0; axis < 3; ++axis) {
    for (uint32_t side : {0u, n[axis]})
      if (a[axis] == side && b[axis] == side && c[axis] == side) return true;
  }
  return false;
}

// Interior faces held by only one tet: a face of one tet that is not a face of its
// neighbour across the cell wall.
int unmatchedInteriorFaces(const GridDims& d, GridSplit split) {
  int unmatched = 0;
  for (const auto& [face, count] : faceUse(splitGrid(d, split))) {
    EXPECT_LE(count, 2);
    if (count == 1 && !onBoundary(face, d)) ++unmatched;
  }
  return unmatched;
}

class GridSplitTest : public ::testing::TestWithParam<GridSplit> {};

TEST_P(GridSplitTest, TotalVolumeEqualsGridVolume) {
  const GridDims d{4, 5, 3};
  const auto mesh = gridToTetMesh(d, regularGridPoints(d, {1, 2, 3}, {0.5, 2.0, 1.5}),
                                  std::vector<double>(d.pointCount(), 0.0), GetParam());
  EXPECT_NEAR(mesh.totalVolume(), (3 * 0.5) * (4 * 2.0) * (2 * 1.5), 1e-12);
  EXPECT_EQ(mesh.tetCount(), d.cellCount() * tetsPerCell(GetParam()));
  EXPECT_EQ(mesh.zeroVolumeCount(), 0u);
  for (size_t i = 0; i < mesh.tetCount(); ++i) {
    const auto p = mesh.tetPoints(i);
    ASSERT_GT(orient3d(p[0], p[1], p[2], p[3]), 0.0) << "tet " << i;
  }
}

// A mesh of many blocks of tets (the constructor orients them in parallel): tets inverted
// on purpose are the reoriented ones, listed in tet order, and come back as the grid made
// them; tets that repeat a vertex are counted flat; the first tet with a vertex out of range
// is the one named, though a later block fails too.
TEST(TetMeshConstruction, ReorientsInTetOrderOverManyBlocks) {
  const GridDims d{40, 40, 30};
  const auto points = regularGridPoints(d, {0, 0, 0}, {1.0, 1.0, 1.0});
  const std::vector<Tet> grid = gridTets(d, GridSplit::kAlt5);  // all positive
  ASSERT_GT(grid.size(), size_t(200000));
  std::vector<Tet> tets = grid;
  std::vector<uint32_t> inverted;
  size_t flat = 0;
  for (size_t i = 0; i < tets.size(); ++i) {
    if (i % 11 == 5) {
      tets[i][3] = tets[i][0], ++flat;
    } else if (i % 7 == 3 || i == tets.size() - 1) {
      std::swap(tets[i][2], tets[i][3]);
      inverted.push_back(uint32_t(i));
    }
  }
  const std::vector<double> zero(points.size(), 0.0);
  const TetMesh mesh(points, tets, zero, "s");
  EXPECT_EQ(mesh.reorientedTets(), inverted);
  EXPECT_EQ(mesh.reorientedCount(), inverted.size());
  EXPECT_EQ(mesh.zeroVolumeCount(), flat);
  EXPECT_EQ(mesh.notPositiveCount(), flat);
  for (size_t i = 0; i < tets.size(); ++i)
    if (i % 11 != 5) {
      ASSERT_EQ(mesh.tets()[i], grid[i]) << "tet " << i;
    }

  const uint32_t n = uint32_t(points.size());
  tets = grid;
  tets[250001][1] = n + 7;
  tets[190003][3] = n;
  tets[190003][2] = n + 1;
  try {
    const TetMesh bad(points, tets, zero, "s");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "tet 190003 refers to vertex " + std::to_string(n + 1) +
                                         ", but the mesh has " + std::to_string(n) + " vertices");
  }
}

// Near-flat tets far from the origin, half of them inverted: orient3d rounds differently
// once a tet's last two vertices are swapped, so some reoriented tets come out zero or
// negative again, and notPositiveCount() must count exactly the tets whose orient3d in
// their stored order is not positive (what occupiesSpace() tests), zeros and overflows too.
TEST(TetMeshConstruction, CountsTheTetsWhoseStoredOrientationIsNotPositive) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<glm::dvec3> points;
  std::vector<Tet> tets;
  for (uint32_t i = 0; i < 40000; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double x = unit(rng), y = unit(rng);
      points.push_back(glm::dvec3(x, y, 0.3 * x + 0.7 * y) * 1000.0 + glm::dvec3(1e6));
    }
    const glm::dvec3* p = &points[points.size() - 3];
    points.push_back(p[0] + unit(rng) * (p[1] - p[0]) + unit(rng) * (p[2] - p[0]));
    const uint32_t b = 4 * i;
    tets.push_back({b, b + 1, b + 2, b + 3});
  }
  // One tet whose orient3d overflows to NaN, one exactly flat.
  const uint32_t b = uint32_t(points.size());
  for (const glm::dvec3& q : {glm::dvec3(-1e300, 0, 0), glm::dvec3(1e300, 1e300, 0),
                              glm::dvec3(0, -1e300, 1e300), glm::dvec3(1e300, 0, -1e300),
                              glm::dvec3(0, 0, 0), glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0),
                              glm::dvec3(1, 1, 0)})
    points.push_back(q);
  tets.push_back({b, b + 1, b + 2, b + 3});
  tets.push_back({b + 4, b + 5, b + 6, b + 7});
  const TetMesh mesh(points, tets, std::vector<double>(points.size(), 0.0), "s");
  size_t notPositive = 0, reorientedNotPositive = 0;
  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const auto q = mesh.tetPoints(t);
    const bool positive = orient3d(q[0], q[1], q[2], q[3]) > 0.0;
    notPositive += !positive;
    reorientedNotPositive +=
        !positive && std::binary_search(mesh.reorientedTets().begin(),
                                        mesh.reorientedTets().end(), uint32_t(t));
  }
  EXPECT_GT(mesh.reorientedCount(), 10000u);
  EXPECT_GT(reorientedNotPositive, 0u);  // the case the count must not miss
  EXPECT_GT(notPositive, mesh.zeroVolumeCount());
  EXPECT_EQ(mesh.notPositiveCount(), notPositive);
}

INSTANTIATE_TEST_SUITE_P(AllSplits, GridSplitTest,
                         ::testing::Values(GridSplit::kPaper5, GridSplit::kAlt5, GridSplit::kKuhn6),
                         [](const auto& info) { return std::string(gridSplitName(info.param)); });

TEST(GridSplit, Alt5AndKuhn6Conform) {
  const GridDims d{4, 4, 4};
  EXPECT_EQ(unmatchedInteriorFaces(d, GridSplit::kAlt5), 0);
  EXPECT_EQ(unmatchedInteriorFaces(d, GridSplit::kKuhn6), 0);
}

TEST(GridSplit, Paper5DoesNotConformOnA3x3x3CellGrid) {
  // Independent count: in a 3×3×3-cell grid there are 3·(2·3·3) = 54 interior cell walls.
  // paper5 puts the same split in every cell, so on each wall the two cells' diagonals
  // cross (the split's face diagonals all meet at 000 on one side and at 111 on the
  // other side's opposite face): each wall carries 2 unmatched triangles from each cell.
  const GridDims d{4, 4, 4};
  EXPECT_EQ(unmatchedInteriorFaces(d, GridSplit::kPaper5), 54 * 4);
}

TEST(GridSplit, Paper5MatchesThePaperInCellZero) {
  const GridDims d{2, 2, 2};
  const auto tets = splitGrid(d, GridSplit::kPaper5);
  ASSERT_EQ(tets.size(), 5u);
  // {000,001,011,101} with labels xyz: 001 is z=1 → index 4; 011 → 6; 101 → 5.
  EXPECT_EQ(tets[0], (Tet{0, 4, 6, 5}));
  EXPECT_EQ(tets[4], (Tet{7, 5, 3, 6}));
}

TEST(GridSplit, ParsesNames) {
  EXPECT_EQ(parseGridSplit("alt5"), GridSplit::kAlt5);
  EXPECT_EQ(parseGridSplit("kuhn6"), GridSplit::kKuhn6);
  EXPECT_EQ(parseGridSplit("paper5"), GridSplit::kPaper5);
  EXPECT_FALSE(parseGridSplit("six"));
}

}  // namespace
}  // namespace tet
