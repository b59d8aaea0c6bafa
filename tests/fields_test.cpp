// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/fields.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "io/surface_files.h"
#include "mesh/tetgen_mesher.h"
#include "test_paths.h"

namespace tet {
namespace {

constexpr double kPi = 3.14159265358979323846;

TetMesh boxGrid(const GridDims& dims, const glm::dvec3& origin, const glm::dvec3& spacing) {
  auto points = regularGridPoints(dims, origin, spacing);
  std::vector<double> zero(points.size(), 0.0);
  return gridToTetMesh(dims, std::move(points), std::move(zero), GridSplit::kAlt5);
}

TEST(AnalyticField, NamesRoundTrip) {
  for (auto f : {AnalyticField::kBoundaryDistance, AnalyticField::kX, AnalyticField::kY,
                 AnalyticField::kZ, AnalyticField::kRadius, AnalyticField::kMarschnerLobb})
    EXPECT_EQ(parseAnalyticField(analyticFieldName(f)), f);
  EXPECT_EQ(parseAnalyticField("distance"), AnalyticField::kBoundaryDistance);
  EXPECT_EQ(parseAnalyticField("ml"), AnalyticField::kMarschnerLobb);
  EXPECT_FALSE(parseAnalyticField("Density"));
}

TEST(AnalyticField, CoordinatesAndRadiusMatchTheirFormulas) {
  const TetMesh m = boxGrid({3, 4, 5}, {-1, 2, 10}, {0.5, 0.25, 2});
  const auto x = analyticField(m, AnalyticField::kX);
  const auto y = analyticField(m, AnalyticField::kY);
  const auto z = analyticField(m, AnalyticField::kZ);
  const auto r = analyticField(m, AnalyticField::kRadius);
  const glm::dvec3 centre(-1 + 0.5, 2 + 0.375, 10 + 4);  // box (-1..0, 2..2.75, 10..18)
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const glm::dvec3 p = m.positions()[i];
    EXPECT_EQ(x[i], p.x);
    EXPECT_EQ(y[i], p.y);
    EXPECT_EQ(z[i], p.z);
    EXPECT_NEAR(
        r[i],
        std::sqrt((p.x - centre.x) * (p.x - centre.x) + (p.y - centre.y) * (p.y - centre.y) +
                  (p.z - centre.z) * (p.z - centre.z)),
        1e-12);
  }
}

TEST(AnalyticField, MarschnerLobbHasItsTextbookValues) {
  // ρ = (1 − sin(πz/2) + α(1 + cos(2π·6·cos(πr/2)))) / (2(1 + α)), α = 1/4, by hand:
  EXPECT_NEAR(marschnerLobb({0, 0, 0}), 0.6, 1e-15);   // (1 − 0 + ½) / 2.5
  EXPECT_NEAR(marschnerLobb({0, 0, 1}), 0.2, 1e-15);   // (1 − 1 + ½) / 2.5
  EXPECT_NEAR(marschnerLobb({0, 0, -1}), 1.0, 1e-15);  // (1 + 1 + ½) / 2.5
  EXPECT_NEAR(marschnerLobb({1, 0, 0}), 0.6, 1e-15);   // cos(π/2) = 0 → ρ_r = 1
  // r = 2/3: cos(π/3) = ½ → ρ_r = cos(6π) = 1.
  EXPECT_NEAR(marschnerLobb({0, 2.0 / 3.0, 0}), 0.6, 1e-14);
  // r where cos(πr/2) = 1/12 → ρ_r = cos(π) = −1: (1 + 0) / 2.5.
  const double r = 2.0 / kPi * std::acos(1.0 / 12.0);
  EXPECT_NEAR(marschnerLobb({r / std::sqrt(2.0), r / std::sqrt(2.0), 0}), 0.4, 1e-12);
}

TEST(AnalyticField, MarschnerLobbMapsTheBoundingBoxOntoTheCube) {
  const TetMesh m = boxGrid({3, 3, 3}, {10, 20, 30}, {1, 2, 4});  // box centre (11, 22, 34)
  const auto f = analyticField(m, AnalyticField::kMarschnerLobb);
  const GridDims d{3, 3, 3};
  EXPECT_NEAR(f[d.index(1, 1, 1)], 0.6, 1e-15);  // centre → origin
  EXPECT_NEAR(f[d.index(1, 1, 2)], 0.2, 1e-15);  // top → z = 1
  EXPECT_NEAR(f[d.index(1, 1, 0)], 1.0, 1e-15);  // bottom → z = −1
}

TEST(AnalyticField, BoundaryDistanceInABoxIsTheDistanceToTheNearestSide) {
  const TetMesh m = boxGrid({6, 5, 7}, {0, 0, 0}, {0.5, 1, 0.75});  // box 2.5 × 4 × 4.5
  const auto d = analyticField(m, AnalyticField::kBoundaryDistance);
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const glm::dvec3 p = m.positions()[i];
    const double expected = std::min({p.x, 2.5 - p.x, p.y, 4 - p.y, p.z, 4.5 - p.z});
    EXPECT_NEAR(d[i], expected, 1e-12) << "vertex " << i;
  }
}

TEST(AnalyticField, BoundaryDistanceOnATetGenSphereMatchesBruteForce) {
  const Surface sphere = readSurface(TET_MESHES_DIR + "/sphere.off");
  TetGenOptions o;
  o.maxVolume = 0.002;
  o.keepBoundary = true;
  const TetMesh m = tetrahedralizeSurface(sphere, o, "sphere").mesh;
  const auto d = analyticField(m, AnalyticField::kBoundaryDistance);
  // Brute force over the input triangles, sampling each triangle densely: an upper bound
  // that approaches the exact distance from above.
  const auto tris = sphere.triangles();
  double worst = 0.0;
  for (size_t i = 0; i < m.vertexCount(); i += 7) {
    const glm::dvec3 p = m.positions()[i];
    double best = 1e300;
    for (const auto& t : tris) {
      const glm::dvec3 a = sphere.points[t[0]], b = sphere.points[t[1]], c = sphere.points[t[2]];
      constexpr int kN = 24;
      for (int u = 0; u <= kN; ++u)
        for (int v = 0; u + v <= kN; ++v) {
          const glm::dvec3 q = a + (b - a) * (double(u) / kN) + (c - a) * (double(v) / kN);
          best = std::min(best, glm::length(p - q));
        }
    }
    EXPECT_LE(d[i], best + 1e-12) << "vertex " << i;  // exact is never above a sample
    worst = std::max(worst, best - d[i]);
  }
  EXPECT_LT(worst, 0.01);                                 // sampling spacing ≈ edge/24 ≈ 0.006
  EXPECT_GT(*std::max_element(d.begin(), d.end()), 0.3);  // the centre is ~0.49 deep
}

TEST(VolumeSampling, IsExactForALinearVolume) {
  RegularVolume v;
  v.dims = {5, 4, 6};
  v.origin = {1, 2, 3};
  v.spacing = {0.5, 1, 2};
  auto f = [](const glm::dvec3& p) { return 3.0 + 2.0 * p.x - 0.5 * p.y + 0.25 * p.z; };
  for (uint32_t k = 0; k < 6; ++k)
    for (uint32_t j = 0; j < 4; ++j)
      for (uint32_t i = 0; i < 5; ++i)
        v.values.push_back(f(v.origin + glm::dvec3(i, j, k) * v.spacing));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(1, 3), uy(2, 5), uz(3, 13);
  for (int n = 0; n < 1000; ++n) {
    const glm::dvec3 p(ux(rng), uy(rng), uz(rng));
    EXPECT_NEAR(sampleVolume(v, p), f(p), 1e-12);
  }
  EXPECT_NEAR(sampleVolume(v, {3, 5, 13}), f({3, 5, 13}), 1e-12);  // the far corner
  EXPECT_NEAR(sampleVolume(v, {-10, 2, 3}), f({1, 2, 3}), 1e-12);  // clamped outside
}

TEST(VolumeSampling, IsTrilinearAndHitsGridValues) {
  RegularVolume v;
  v.dims = {2, 2, 2};
  v.values = {0, 1, 2, 3, 4, 5, 6, 100};  // not linear: the xyz term matters
  EXPECT_NEAR(sampleVolume(v, {1, 1, 1}), 100, 1e-12);
  EXPECT_NEAR(sampleVolume(v, {0.5, 0.5, 0.5}), (0 + 1 + 2 + 3 + 4 + 5 + 6 + 100) / 8.0, 1e-12);
  v.values.pop_back();
  EXPECT_THROW(sampleVolume(v, {0, 0, 0}), std::invalid_argument);
}

TEST(VolumeSampling, AtVerticesOfAMesh) {
  RegularVolume v;
  v.dims = {3, 3, 3};
  for (int n = 0; n < 27; ++n) v.values.push_back(n % 3 + 10 * (n / 9));  // x + 10 z
  const TetMesh m = boxGrid({5, 5, 5}, {0, 0, 0}, {0.5, 0.5, 0.5});
  const auto s = sampleVolumeAtVertices(m, v);
  for (size_t i = 0; i < m.vertexCount(); ++i)
    EXPECT_NEAR(s[i], m.positions()[i].x + 10 * m.positions()[i].z, 1e-12);
  const TetMesh with = withScalars(m, s, "volume");
  EXPECT_EQ(with.scalarName(), "volume");
  EXPECT_EQ(with.scalarMax(), 22.0);
}

}  // namespace
}  // namespace tet
