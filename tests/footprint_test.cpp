// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/footprint.h"

#include <gtest/gtest.h>

#include "mesh/tet_mesh.h"
#include "render/projection_source.h"

namespace tet {
namespace {

TEST(Footprint, ConvexPositionIsAQuadrilateral) {
  const auto f = classifyFootprint({glm::dvec2{0, 0}, {4, 0}, {4, 4}, {0, 4}});
  EXPECT_EQ(f.shape, FootprintShape::kQuadrilateral);
  EXPECT_EQ(f.count, 4);
  EXPECT_EQ(f.innerVertex, -1);
  EXPECT_TRUE(footprintCovers(f, {2, 2}, 0.0));
  EXPECT_FALSE(footprintCovers(f, {4.5, 2}, 1e-6));
}

TEST(Footprint, VertexInsideTheOthersIsATriangle) {
  const auto f = classifyFootprint({glm::dvec2{0, 0}, {6, 0}, {1, 1}, {0, 6}});
  EXPECT_EQ(f.shape, FootprintShape::kTriangle);
  EXPECT_EQ(f.count, 3);
  EXPECT_EQ(f.innerVertex, 2);
  EXPECT_TRUE(footprintCovers(f, {2.9, 2.9}, 0.0));
  EXPECT_FALSE(footprintCovers(f, {3.1, 3.1}, 1e-6));
}

TEST(Footprint, ToleranceMakesEdgePixelsCandidates) {
  const auto f = classifyFootprint({glm::dvec2{0, 0}, {2, 0}, {2, 2}, {0, 2}});
  EXPECT_TRUE(footprintCovers(f, {2.0 + 1e-9, 1.0}, 1e-6));
  EXPECT_FALSE(footprintCovers(f, {2.0 + 1e-3, 1.0}, 1e-6));
}

// Real tets through the projection backend: an orthographic camera looking down −z.
ProjectionSource sourceFor(const TetMesh& mesh, const Camera& camera, const TransferFunction& tf) {
  return ProjectionSource(mesh, camera, tf, SourceOptions{false, {}});
}

Camera orthoDownZ() {
  CameraSpec spec;
  spec.eye = {0, 0, 10};
  spec.target = {0, 0, 0};
  spec.up = {0, 1, 0};
  spec.orthographic = true;
  spec.heightWorld = 10;
  spec.width = spec.height = 10;
  return Camera(spec);
}

TEST(Footprint, TetSeenEdgeOnIsATriangle) {
  // Edge (0,0,-1)–(0,0,1) is parallel to the view: both ends project to one point.
  const TetMesh mesh({{0, 0, -1}, {0, 0, 1}, {3, 0, 0}, {0, 3, 0}}, {{0, 1, 2, 3}}, {0, 0, 0, 0});
  const auto tf = TransferFunction::ramp(0, 1);
  const Camera cam = orthoDownZ();
  const auto source = sourceFor(mesh, cam, tf);
  const auto f = source.footprint(0);
  EXPECT_EQ(f.shape, FootprintShape::kTriangle);
  EXPECT_EQ(f.count, 3);
}

TEST(Footprint, VertexExactlyBehindAnotherIsATriangle) {
  // (1,1,2) is exactly behind (1,1,-2) in an orthographic view down z.
  const TetMesh mesh({{1, 1, 2}, {4, 1, 0}, {1, 4, 0}, {1, 1, -2}}, {{0, 1, 2, 3}}, {0, 0, 0, 0});
  const auto tf = TransferFunction::ramp(0, 1);
  const Camera cam = orthoDownZ();
  const auto source = sourceFor(mesh, cam, tf);
  EXPECT_EQ(source.footprint(0).shape, FootprintShape::kTriangle);
}

TEST(Footprint, TetFacingTheViewWithApexInsideIsATriangleOtherwiseAQuad) {
  const auto tf = TransferFunction::ramp(0, 1);
  const Camera cam = orthoDownZ();
  const TetMesh apexInside({{0, 0, 0}, {4, 0, 0}, {0, 4, 0}, {1, 1, 2}}, {{0, 1, 2, 3}},
                           {0, 0, 0, 0});
  EXPECT_EQ(sourceFor(apexInside, cam, tf).footprint(0).shape, FootprintShape::kTriangle);
  const TetMesh crossed({{0, 0, 0}, {2, 2, 0}, {2, 0, 1}, {0, 2, 1}}, {{0, 1, 2, 3}}, {0, 0, 0, 0});
  EXPECT_EQ(sourceFor(crossed, cam, tf).footprint(0).shape, FootprintShape::kQuadrilateral);
}

}  // namespace
}  // namespace tet
