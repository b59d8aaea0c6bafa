// SPDX-License-Identifier: AGPL-3.0-or-later
// The exact (CGAL) ray–tet intersection, and the renderer's floating-point one checked
// against it. The test links mesh (exact) and render (floating point): two independent paths.
#include "mesh/exact_intersection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mesh/tet_mesh.h"
#include "render/ray_tet.h"

namespace tet {
namespace {

const std::array<glm::dvec3, 4> kUnitTet{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};

TEST(ExactTetIntersection, RayThroughInteriorCrossesWithAnalyticParameters) {
  // x = y = 0.25 along z: enters at z = 0 (t = 1), leaves at z = 0.5 (t = 1.5).
  const auto r = intersectTetExact({0.25, 0.25, -1.0}, {0, 0, 1}, kUnitTet);
  EXPECT_EQ(r.contact, ExactContact::kCrosses);
  EXPECT_EQ(r.tEnter, 1.0);
  EXPECT_EQ(r.tExit, 1.5);
  EXPECT_EQ(r.tLength, 0.5);
  EXPECT_EQ(r.facesAtEnter, 1);
  EXPECT_EQ(r.facesAtExit, 1);
}

TEST(ExactTetIntersection, RayStartingInsideEntersAtZero) {
  const auto r = intersectTetExact({0.1, 0.1, 0.1}, {1, 0, 0}, kUnitTet);
  EXPECT_EQ(r.contact, ExactContact::kCrosses);
  EXPECT_EQ(r.tEnter, 0.0);
  EXPECT_EQ(r.facesAtEnter, 0);
  EXPECT_DOUBLE_EQ(r.tExit, 0.7);
}

TEST(ExactTetIntersection, RayPointingAwayMisses) {
  EXPECT_EQ(intersectTetExact({0.25, 0.25, -1.0}, {0, 0, -1}, kUnitTet).contact,
            ExactContact::kMisses);
  EXPECT_EQ(intersectTetExact({2, 2, 2}, {1, 0, 0}, kUnitTet).contact, ExactContact::kMisses);
}

TEST(ExactTetIntersection, RayThroughVertexOnlyTouchesAtAPoint) {
  // Through vertex (1,0,0) along +y: outside on both sides (y < 0 before, x + y > 1 after).
  const auto r = intersectTetExact({1, -1, 0}, {0, 1, 0}, kUnitTet);
  EXPECT_EQ(r.contact, ExactContact::kTouchesPoint);
  EXPECT_EQ(r.tEnter, 1.0);
  EXPECT_EQ(r.tExit, 1.0);
  EXPECT_EQ(r.tLength, 0.0);
  EXPECT_EQ(r.facesAtEnter, 3);
  // The renderer's intersection gives it no crossing either.
  EXPECT_FALSE(intersectTet(Ray{{1, -1, 0}, {0, 1, 0}}, kUnitTet).has_value());
}

TEST(ExactTetIntersection, RayThroughVertexIntoInteriorCrosses) {
  // From (−1,−1,−1) along (1,1,1): enters at vertex 0, leaves through x+y+z = 1.
  const auto r = intersectTetExact({-1, -1, -1}, {1, 1, 1}, kUnitTet);
  EXPECT_EQ(r.contact, ExactContact::kCrosses);
  EXPECT_EQ(r.tEnter, 1.0);
  EXPECT_EQ(r.facesAtEnter, 3);
  EXPECT_DOUBLE_EQ(r.tExit, 1.0 + 1.0 / 3.0);
  EXPECT_EQ(r.facesAtExit, 1);
}

TEST(ExactTetIntersection, RayAcrossAnEdgeTouchesAtAPoint) {
  // Through the midpoint of edge 0–1 along (0,1,−1): z < 0 afterwards, y < 0 before.
  const auto r = intersectTetExact({0.5, -1, 1}, {0, 1, -1}, kUnitTet);
  EXPECT_EQ(r.contact, ExactContact::kTouchesPoint);
  EXPECT_EQ(r.tEnter, 1.0);
  EXPECT_EQ(r.facesAtEnter, 2);
}

TEST(ExactTetIntersection, RayAlongAnEdgeTouchesAlongTheEdge) {
  const auto r = intersectTetExact({-1, 0, 0}, {1, 0, 0}, kUnitTet);
  EXPECT_EQ(r.contact, ExactContact::kTouchesEdge);
  EXPECT_EQ(r.tEnter, 1.0);
  EXPECT_EQ(r.tExit, 2.0);
  EXPECT_EQ(r.facesAtEnter, 3);  // starts and ends at vertices
  EXPECT_EQ(r.facesAtExit, 3);
}

TEST(ExactTetIntersection, RayWithinAFaceTouchesTheFace) {
  const auto r = intersectTetExact({-1, 0.25, 0}, {1, 0, 0}, kUnitTet);
  EXPECT_EQ(r.contact, ExactContact::kTouchesFace);
  EXPECT_EQ(r.tEnter, 1.0);
  EXPECT_EQ(r.tExit, 1.75);
  EXPECT_EQ(r.facesAtEnter, 2);  // enters on edge x = 0 of face z = 0
  EXPECT_EQ(r.facesAtExit, 2);
}

TEST(ExactTetIntersection, ZeroVolumeTetIsDegenerate) {
  const std::array<glm::dvec3, 4> flat{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}};
  EXPECT_EQ(intersectTetExact({0.2, 0.2, -1}, {0, 0, 1}, flat).contact, ExactContact::kDegenerate);
}

TEST(ExactTetIntersection, NearlyParallelRayResolvedBeyondDoublePrecision) {
  // A ray inside face z = 0 would touch; tilted by 2^-60 it crosses a sliver of the interior
  // whose length the exact kernel still resolves.
  const double eps = std::ldexp(1.0, -60);
  const auto r = intersectTetExact({-1, 0.25, -eps}, {1, 0, eps}, kUnitTet);
  EXPECT_EQ(r.contact, ExactContact::kCrosses);
  EXPECT_GT(r.tLength, 0.0);
  EXPECT_EQ(r.tEnter, 1.0);  // x = 0 and z = 0 together: enters across edge 0–2
  EXPECT_EQ(r.facesAtEnter, 2);
  EXPECT_DOUBLE_EQ(r.tExit, 1.75);  // (1.75 + ε) / (1 + ε)
}

// 1e5 seeded random rays: the renderer's intersection agrees with the exact one wherever the
// exact crossing is longer than the rounding noise, and where they disagree on whether there
// is a crossing at all, the exact length is below that noise.
TEST(ExactTetIntersection, FloatingPointIntersectionAgreesOnRandomRays) {
  std::mt19937_64 rng(20261212);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> box(-2.0, 2.0);
  auto randomPoint = [&] { return glm::dvec3(unit(rng), unit(rng), unit(rng)); };
  // A fifth of the rays under the sanitizers (~10x slower), as the adversarial suite does:
  // the same code paths, without 30 s of a core.
#if defined(TET_ASAN)
  constexpr int kRays = 20000;
#else
  constexpr int kRays = 100000;
#endif
  int crossings = 0, agreed = 0, noise = 0;
  for (int n = 0; n < kRays; ++n) {
    std::array<glm::dvec3, 4> p;
    do {
      for (auto& v : p) v = randomPoint();
    } while (std::abs(orient3d(p[0], p[1], p[2], p[3])) < 1e-3);
    // Aim most rays at a random point of the tet (barycentric), some anywhere; a tenth start
    // inside the tet.
    glm::dvec3 aim = randomPoint();
    if (n % 4 != 0) {
      double w[4], sum = 0.0;
      for (double& x : w) sum += (x = -std::log(1.0 - unit(rng)));
      aim = (w[0] * p[0] + w[1] * p[1] + w[2] * p[2] + w[3] * p[3]) / sum;
    }
    glm::dvec3 origin(box(rng), box(rng), box(rng));
    if (n % 10 == 0) origin = 0.5 * (aim + p[n % 4]);
    if (glm::length(aim - origin) < 1e-6) continue;
    const Ray ray{origin, glm::normalize(aim - origin)};
    const auto exact = intersectTetExact(ray.origin, ray.dir, p);
    const auto fp = intersectTet(ray, p);
    const double scale = 1.0 + glm::length(origin);
    if (exact.crosses()) ++crossings;
    if (exact.crosses() && fp) {
      EXPECT_NEAR(fp->tEnter, exact.tEnter, 1e-9 * scale) << "ray " << n;
      EXPECT_NEAR(fp->tExit, exact.tExit, 1e-9 * scale) << "ray " << n;
      ++agreed;
    } else if (exact.crosses() != fp.has_value()) {
      // One sees a crossing the other does not: only allowed for a sliver below rounding.
      const double len = exact.crosses() ? exact.tLength : fp->tExit - fp->tEnter;
      EXPECT_LT(len, 1e-9 * scale) << "ray " << n << ": exact " << exactContactName(exact.contact);
      ++noise;
    }
  }
  EXPECT_GT(crossings, kRays / 2);  // the sample really exercises crossings
  EXPECT_LT(noise, kRays / 1000);
  RecordProperty("crossings", crossings);
  RecordProperty("sliver_disagreements", noise);
}

}  // namespace
}  // namespace tet
