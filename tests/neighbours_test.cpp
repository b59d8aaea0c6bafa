// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/neighbours.h"

#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <map>

#include "mesh/grid.h"

namespace tet {
namespace {

FaceVertices sorted(FaceVertices f) {
  std::sort(f.begin(), f.end());
  return f;
}

// Independent count: how many tets hold each face, through a std::map.
std::map<FaceVertices, int> faceUse(const std::vector<Tet>& tets) {
  std::map<FaceVertices, int> use;
  for (const Tet& t : tets)
    for (int f = 0; f < 4; ++f) ++use[sorted(tetFace(t, f))];
  return use;
}

class NeighboursOnGrid : public ::testing::TestWithParam<GridSplit> {};

TEST_P(NeighboursOnGrid, BoundaryOfABoxAndInteriorPairs) {
  const uint32_t a = 3, b = 4, c = 5;  // cells
  const GridDims d{a + 1, b + 1, c + 1};
  const auto tets = splitGrid(d, GetParam());
  const FaceNeighbours nb(tets, d.pointCount());
  // Every cell wall on the box surface is cut into two triangles. paper5 adds the interior
  // walls, where both cells' two triangles are unmatched (crossing diagonals).
  const size_t box = 2u * 2u * (a * b + b * c + c * a);
  const size_t walls = (a - 1) * b * c + a * (b - 1) * c + a * b * (c - 1);
  EXPECT_EQ(nb.boundaryFaceCount(), GetParam() == GridSplit::kPaper5 ? box + 4 * walls : box);
  EXPECT_EQ(nb.interiorFaceCount(), (4 * tets.size() - nb.boundaryFaceCount()) / 2);
  EXPECT_TRUE(nb.nonManifoldFaces().empty());
}

TEST_P(NeighboursOnGrid, SymmetricAndOnTheSameFace) {
  const GridDims d{4, 3, 5};
  const auto tets = splitGrid(d, GetParam());
  const FaceNeighbours nb(tets, d.pointCount());
  ASSERT_EQ(nb.tetCount(), tets.size());
  size_t boundary = 0;
  for (uint32_t t = 0; t < tets.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      const uint32_t u = nb.neighbour(t, f);
      if (u == FaceNeighbours::kBoundary) {
        ++boundary;
        continue;
      }
      ASSERT_LT(u, tets.size());
      ASSERT_NE(u, t);
      const int g = nb.neighbourFace(t, f);
      ASSERT_GE(g, 0);
      EXPECT_EQ(nb.neighbour(u, g), t) << "tet " << t << " face " << f;
      EXPECT_EQ(nb.neighbourFace(u, g), f);
      EXPECT_EQ(sorted(tetFace(tets[t], f)), sorted(tetFace(tets[u], g)));
    }
  }
  EXPECT_EQ(boundary, nb.boundaryFaceCount());
}

TEST_P(NeighboursOnGrid, AgreesWithAMapOfFaceUses) {
  const GridDims d{5, 4, 3};
  const auto tets = splitGrid(d, GetParam());
  const FaceNeighbours nb(tets, d.pointCount());
  size_t once = 0, twice = 0;
  for (const auto& [face, count] : faceUse(tets)) {
    ASSERT_LE(count, 2);
    (count == 1 ? once : twice)++;
  }
  EXPECT_EQ(nb.boundaryFaceCount(), once);
  EXPECT_EQ(nb.interiorFaceCount(), twice);
}

INSTANTIATE_TEST_SUITE_P(AllSplits, NeighboursOnGrid,
                         ::testing::Values(GridSplit::kPaper5, GridSplit::kAlt5, GridSplit::kKuhn6),
                         [](const auto& info) { return std::string(gridSplitName(info.param)); });

TEST(FaceNeighbours, SingleTetIsAllBoundary) {
  const FaceNeighbours nb({Tet{0, 1, 2, 3}}, 4);
  EXPECT_EQ(nb.boundaryFaceCount(), 4u);
  EXPECT_EQ(nb.interiorFaceCount(), 0u);
  for (int f = 0; f < 4; ++f) {
    EXPECT_EQ(nb.neighbour(0, f), FaceNeighbours::kBoundary);
    EXPECT_EQ(nb.neighbourFace(0, f), -1);
  }
}

TEST(FaceNeighbours, FaceIsOppositeItsVertex) {
  // Tets 0 and 1 share face {1,2,3}: opposite vertex 0 in tet 0 and vertex 4 (slot 2) in tet 1.
  const FaceNeighbours nb({Tet{0, 1, 2, 3}, Tet{3, 2, 4, 1}}, 5);
  EXPECT_EQ(nb.neighbour(0, 0), 1u);
  EXPECT_EQ(nb.neighbourFace(0, 0), 2);
  EXPECT_EQ(nb.neighbour(1, 2), 0u);
  EXPECT_EQ(nb.neighbourFace(1, 2), 0);
  EXPECT_EQ(nb.interiorFaceCount(), 1u);
  EXPECT_EQ(nb.boundaryFaceCount(), 6u);
}

TEST(FaceNeighbours, FaceOfThreeTetsIsReportedNotPaired) {
  const FaceNeighbours nb({Tet{0, 1, 2, 3}, Tet{0, 2, 1, 4}, Tet{0, 1, 2, 5}}, 6);
  ASSERT_EQ(nb.nonManifoldFaces().size(), 1u);
  EXPECT_EQ(nb.nonManifoldFaces()[0].vertices, (FaceVertices{0, 1, 2}));
  EXPECT_EQ(nb.nonManifoldFaces()[0].tetCount, 3u);
  EXPECT_EQ(nb.nonManifoldFaces()[0].firstTet, 0u);
  EXPECT_EQ(nb.code(0, 3), FaceNeighbours::kNonManifold);
  EXPECT_EQ(nb.code(1, 3), FaceNeighbours::kNonManifold);
  EXPECT_EQ(nb.code(2, 3), FaceNeighbours::kNonManifold);
  EXPECT_EQ(nb.interiorFaceCount(), 0u);
  EXPECT_EQ(nb.boundaryFaceCount(), 9u);
}

TEST(FaceNeighbours, SameResultOnOneThread) {
  const GridDims d{12, 11, 10};
  const auto tets = splitGrid(d, GridSplit::kAlt5);
  const FaceNeighbours many(tets, d.pointCount());
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const FaceNeighbours single(tets, d.pointCount());
  EXPECT_EQ(many.codes(), single.codes());
}

TEST(FaceNeighbours, RejectsAVertexOutOfRange) {
  EXPECT_THROW(FaceNeighbours({Tet{0, 1, 2, 7}}, 4), std::invalid_argument);
}

}  // namespace
}  // namespace tet
