// SPDX-License-Identifier: AGPL-3.0-or-later
// Rays the adversarial suite found that double-precision plane clipping (render/ray_tet)
// got wrong, pinned with their exact numbers. The exact references are CGAL's
// (intersectTetExact). Fixed by deciding a face whose float n·dir and n·(o − a) round to
// exactly zero with exact signs (exactPlaneSigns) before falling back on the displacement.
#include <gtest/gtest.h>

#include "io/surface_files.h"
#include "mesh/exact_intersection.h"
#include "mesh/tetgen_mesher.h"
#include "render/ray_tet.h"
#include "test_paths.h"

namespace tet {
namespace {

// A ray from a vertex of the star's tet 15, parallel to one of its faces up to one ulp:
// d.z = −0.63098745436890868 but 3·d.x = 0.63098745436890864, so n·d for the face
// (−0.125,−0.125,−0.125), (−0.125,0.125,−0.125), (0,0,−0.5) (n ∝ (−3, 0, −1)) is about
// −1e-18, not 0. The exact ray leaves the tet at its origin (a touch at a point); the
// double-precision n·d rounds to exactly 0, the face is taken as "in plane", the
// displacement rule keeps it, and the tet gets a crossing of length 0.2612149.
TEST(RayTetRobustness, RayAlmostInAFacePlaneIsDecidedExactly) {
  const std::array<glm::dvec3, 4> p{
      {{-0.125, -0.125, -0.125}, {-0.125, 0.125, -0.125}, {0.125, 0.125, -0.125}, {0, 0, -0.5}}};
  const glm::dvec3 o(-0.125, 0.125, -0.125);
  const glm::dvec3 d(0.21032915145630288, -0.74673722317607549, -0.63098745436890868);
  ASSERT_EQ(intersectTetExact(o, d, p).contact, ExactContact::kTouchesPoint);
  const auto c = intersectTet(Ray{o, d}, p, {0, 1, 2, 13});
  EXPECT_FALSE(c.has_value()) << "crossing of length " << c->tExit - c->tEnter;
}

// The star mesh itself, through the same ray from its boundary vertex: nothing inside.
TEST(RayTetRobustness, RayLeavingTheStarAtAVertexSeesNothing) {
  TetGenOptions options;
  options.quality = 0.0;
  const TetMesh mesh = tetrahedralizeSurface(readSurface(std::string(TET_MESHES_DIR) + "/star.off"),
                                             options, "star.off")
                           .mesh;
  const Ray ray{{-0.125, 0.125, -0.125},
                {0.21032915145630288, -0.74673722317607549, -0.63098745436890868}};
  double sum = 0.0;
  for (uint32_t t = 0; t < mesh.tetCount(); ++t) {
    ASSERT_NE(intersectTetExact(ray.origin, ray.dir, mesh.tetPoints(t)).contact,
              ExactContact::kCrosses);
    if (const auto c = intersectTet(ray, mesh.tetPoints(t), mesh.tets()[t]))
      sum += c->tExit - c->tEnter;
  }
  EXPECT_EQ(sum, 0.0);  // 0.26121490277623455 before the fix
}

}  // namespace
}  // namespace tet
