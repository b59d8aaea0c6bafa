// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/ray_tet.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tet {
namespace {

const std::array<glm::dvec3, 4> kUnit{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};

TEST(RayTet, AxisRayThroughUnitTetHasKnownEntryAndExit) {
  // Along z through (0.2, 0.3): enters the face z=0, leaves the face x+y+z=1 at z=0.5.
  const auto c = intersectTet(Ray{{0.2, 0.3, -1}, {0, 0, 1}}, kUnit);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->tEnter, 1.0, 1e-15);
  EXPECT_NEAR(c->tExit, 1.5, 1e-15);
  // Barycentrics of the entry point (0.2, 0.3, 0): λ = (0.5, 0.2, 0.3, 0).
  EXPECT_NEAR(c->baryEnter[0], 0.5, 1e-15);
  EXPECT_NEAR(c->baryEnter[1], 0.2, 1e-15);
  EXPECT_NEAR(c->baryEnter[2], 0.3, 1e-15);
  EXPECT_NEAR(c->baryEnter[3], 0.0, 1e-15);
  EXPECT_NEAR(c->baryExit[3], 0.5, 1e-15);
}

TEST(RayTet, MissesAndRaysPointingAway) {
  EXPECT_FALSE(intersectTet(Ray{{2, 2, -1}, {0, 0, 1}}, kUnit));
  EXPECT_FALSE(intersectTet(Ray{{0.2, 0.2, -1}, {0, 0, -1}}, kUnit));
}

TEST(RayTet, OriginInsideStartsAtZero) {
  const auto c = intersectTet(Ray{{0.1, 0.1, 0.1}, {0, 0, 1}}, kUnit);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->tEnter, 0.0);
  EXPECT_NEAR(c->tExit, 0.7, 1e-15);
}

TEST(RayTet, ZeroVolumeTetGivesNoSegment) {
  const std::array<glm::dvec3, 4> flat{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}};
  const auto seg = intersectTet(Ray{{0.2, 0.2, -1}, {0, 0, 1}}, flat);
  EXPECT_FALSE(seg.has_value() && seg->tExit > seg->tEnter);
  const std::array<glm::dvec3, 4> point{{{1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}}};
  EXPECT_FALSE(intersectTet(Ray{{1, 1, 0}, {0, 0, 1}}, point));
}

TEST(RayTet, RayInASharedFacePlaneBelongsToExactlyOneSide) {
  // Two tets sharing the face (0,1,2) in the plane z = 0; a ray lies in that plane.
  const std::array<glm::dvec3, 5> p{
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, 1}, {0.2, 0.2, -1}}};
  const Ray ray{{-1, 0.25, 0}, {1, 0, 0}};
  const auto above = intersectTet(ray, {p[0], p[1], p[2], p[3]}, {0, 1, 2, 3});
  const auto below = intersectTet(ray, {p[0], p[2], p[1], p[4]}, {0, 2, 1, 4});
  EXPECT_NE(above.has_value(), below.has_value());
  const auto& c = above ? above : below;
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->tExit - c->tEnter, 0.75, 1e-15);  // the chord of the shared triangle
}

TEST(RayTet, SharedFaceGivesBitIdenticalExitAndEntry) {
  // Two tets on either side of the face (a,b,c); oblique ray through the face.
  const glm::dvec3 a(0.1, 0.0, 0.3), b(1.3, 0.2, -0.1), c(0.4, 1.1, 0.2);
  const glm::dvec3 top(0.5, 0.4, 1.7), bottom(0.6, 0.3, -1.3);
  const Ray ray{{0.3, 0.2, 3.0}, glm::normalize(glm::dvec3(0.11, 0.07, -1.0))};
  const auto first = intersectTet(ray, {a, b, c, top}, {7, 3, 9, 1});
  const auto second = intersectTet(ray, {c, a, b, bottom}, {9, 7, 3, 4});
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->tExit, second->tEnter);
}

TEST(RayTet, InterpolatedScalarStaysWithinVertexRange) {
  EXPECT_EQ(interpolateScalar({0.25, 0.25, 0.25, 0.25}, {0, 4, 8, 12}), 6.0);
  EXPECT_EQ(interpolateScalar({1.0, 1e-17, 0, 0}, {1, 1, 1, 1}), 1.0);
}

}  // namespace
}  // namespace tet
