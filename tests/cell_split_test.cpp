// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/cell_split.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>

#include "test_support.h"

namespace tet {
namespace {

using testing::Face;
using testing::faceUse;

double totalAbsVolume(const std::vector<glm::dvec3>& p, const std::vector<Tet>& tets) {
  double sum = 0.0;
  for (const Tet& t : tets) sum += std::abs(orient3d(p[t[0]], p[t[1]], p[t[2]], p[t[3]])) / 6.0;
  return sum;
}

// Two unit cubes side by side, x in [0,2]: 12 points at (i, j, k), i in 0..2. `label`
// renumbers the points, so every run sees another global order.
struct TwoCubes {
  std::vector<glm::dvec3> points;
  std::array<uint32_t, 8> left, right;
};

TwoCubes twoCubes(const std::vector<uint32_t>& label) {
  TwoCubes c;
  c.points.resize(12);
  auto id = [&](int i, int j, int k) { return label[i + 3 * (j + 2 * k)]; };
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) c.points[id(i, j, k)] = glm::dvec3(i, j, k);
  for (int x = 0; x < 2; ++x) {
    std::array<uint32_t, 8> h{id(x, 0, 0), id(x + 1, 0, 0), id(x + 1, 1, 0), id(x, 1, 0),
                              id(x, 0, 1), id(x + 1, 0, 1), id(x + 1, 1, 1), id(x, 1, 1)};
    (x == 0 ? c.left : c.right) = h;
  }
  return c;
}

TEST(CellSplit, HexahedronGivesSixTetsFillingTheCube) {
  std::vector<uint32_t> label(12);
  std::iota(label.begin(), label.end(), 0u);
  const TwoCubes c = twoCubes(label);
  std::vector<Tet> tets;
  splitHexahedron(c.left, tets);
  ASSERT_EQ(tets.size(), 6u);
  EXPECT_NEAR(totalAbsVolume(c.points, tets), 1.0, 1e-12);
  for (const Tet& t : tets)
    EXPECT_GT(std::abs(orient3d(c.points[t[0]], c.points[t[1]], c.points[t[2]], c.points[t[3]])),
              1e-9);
}

// Every numbering of the twelve points: the shared face is cut the same way from both
// sides, so each interior triangle has exactly two tets, and the volume is 2 (no overlap).
TEST(CellSplit, NeighbouringHexahedraConformForAnyNumbering) {
  std::mt19937 rng(12345);
  std::vector<uint32_t> label(12);
  std::iota(label.begin(), label.end(), 0u);
  for (int trial = 0; trial < 500; ++trial) {
    std::shuffle(label.begin(), label.end(), rng);
    const TwoCubes c = twoCubes(label);
    std::vector<Tet> tets;
    splitHexahedron(c.left, tets);
    splitHexahedron(c.right, tets);
    ASSERT_EQ(tets.size(), 12u);
    ASSERT_NEAR(totalAbsVolume(c.points, tets), 2.0, 1e-12) << "trial " << trial;
    int boundary = 0;
    for (const auto& [face, n] : faceUse(tets)) {
      ASSERT_LE(n, 2) << "trial " << trial;
      if (n == 1) ++boundary;
    }
    EXPECT_EQ(boundary, 10 * 2) << "trial " << trial;  // 10 boundary quads, 2 triangles each
  }
}

// A unit cube cut into two wedges (prisms) along the diagonal plane x = y, beside a
// pyramid-and-tets neighbour: every numbering conforms and fills the cube.
TEST(CellSplit, WedgesConformAndFillTheCube) {
  std::mt19937 rng(7);
  std::vector<uint32_t> label(8);
  std::iota(label.begin(), label.end(), 0u);
  for (int trial = 0; trial < 200; ++trial) {
    std::shuffle(label.begin(), label.end(), rng);
    std::vector<glm::dvec3> p(8);
    auto id = [&](int x, int y, int z) { return label[x + 2 * y + 4 * z]; };
    for (int z = 0; z < 2; ++z)
      for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x) p[id(x, y, z)] = glm::dvec3(x, y, z);
    std::vector<Tet> tets;
    splitWedge({id(0, 0, 0), id(1, 0, 0), id(1, 1, 0), id(0, 0, 1), id(1, 0, 1), id(1, 1, 1)},
               tets);
    splitWedge({id(0, 0, 0), id(1, 1, 0), id(0, 1, 0), id(0, 0, 1), id(1, 1, 1), id(0, 1, 1)},
               tets);
    ASSERT_EQ(tets.size(), 6u);
    ASSERT_NEAR(totalAbsVolume(p, tets), 1.0, 1e-12) << "trial " << trial;
    for (const auto& [face, n] : faceUse(tets)) ASSERT_LE(n, 2) << "trial " << trial;
  }
}

// A cube is six pyramids around its centre; any numbering fills it exactly once.
TEST(CellSplit, SixPyramidsFillTheCube) {
  std::mt19937 rng(99);
  std::vector<uint32_t> label(9);
  std::iota(label.begin(), label.end(), 0u);
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {1, 3, 7, 5}, {3, 2, 6, 7}, {2, 0, 4, 6}};
  for (int trial = 0; trial < 200; ++trial) {
    std::shuffle(label.begin(), label.end(), rng);
    std::vector<glm::dvec3> p(9);
    for (int c = 0; c < 8; ++c) p[label[c]] = glm::dvec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    p[label[8]] = glm::dvec3(0.5);
    std::vector<Tet> tets;
    for (const auto& f : faces)
      splitPyramid({label[f[0]], label[f[1]], label[f[2]], label[f[3]], label[8]}, tets);
    ASSERT_EQ(tets.size(), 12u);
    ASSERT_NEAR(totalAbsVolume(p, tets), 1.0, 1e-12) << "trial " << trial;
    for (const auto& [face, n] : faceUse(tets)) ASSERT_LE(n, 2) << "trial " << trial;
  }
}

}  // namespace
}  // namespace tet
