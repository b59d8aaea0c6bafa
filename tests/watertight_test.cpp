// SPDX-License-Identifier: AGPL-3.0-or-later
// No lost crossings (the seed paper's footnote): rays aimed exactly through shared faces,
// edges and vertices of conforming meshes account for the whole chord, once. Run over
// every backend this build has.
#include <gtest/gtest.h>

#include <algorithm>

#include "mesh/grid.h"
#include "render/segment_source.h"
#include "test_support.h"

namespace tet {
namespace {

struct Case {
  BackendKind backend;
  GridSplit split;
};

class WatertightTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    const GridDims d{4, 4, 4};
    m_mesh = gridToTetMesh(d, regularGridPoints(d, {0, 0, 0}, {1, 1, 1}),
                           std::vector<double>(d.pointCount(), 1.0), GetParam().split);
  }

  std::unique_ptr<SegmentSource> source(const Camera& camera) {
    return makeSegmentSource(GetParam().backend, m_mesh, camera, m_tf, SourceOptions{true, {}});
  }

  // All crossings of pixel (x, y): sorted, non-overlapping, summing to the chord.
  void expectWholeChord(const Camera& camera, int x, int y) {
    auto src = source(camera);
    std::vector<std::vector<Segment>> lists(1);
    src->tileSegments(TileRect{x, y, x + 1, y + 1}, lists);
    auto& segs = lists[0];
    std::sort(segs.begin(), segs.end(), segmentBefore);
    double total = 0.0;
    for (size_t i = 0; i < segs.size(); ++i) {
      total += segs[i].length();
      if (i > 0) {
        EXPECT_NEAR(segs[i].tEnter, segs[i - 1].tExit, 1e-12)
            << "gap or overlap before tet " << segs[i].tet;
      }
    }
    const Ray ray = camera.pixelRay(x, y);
    EXPECT_NEAR(total, testing::boxChord(ray, m_mesh.bounds()), 1e-12)
        << "pixel " << x << "," << y << " with " << segs.size() << " crossings";
  }

  // A 1×1 perspective camera: its one ray is exactly the view direction, through target.
  static Camera aimedAt(const glm::dvec3& eye, const glm::dvec3& target) {
    CameraSpec spec;
    spec.eye = eye;
    spec.target = target;
    const bool vertical = std::abs(glm::normalize(target - eye).z) > 0.99;
    spec.up = vertical ? glm::dvec3(0.0, 1.0, 0.0) : glm::dvec3(0.0, 0.0, 1.0);
    spec.width = spec.height = 1;
    return Camera(spec);
  }

  TetMesh m_mesh;
  TransferFunction m_tf = TransferFunction({{0, {1, 1, 1}}}, {{0, 0.5}});
};

TEST_P(WatertightTest, RayThroughSharedVertexIsCountedOnce) {
  for (const glm::dvec3 eye :
       {glm::dvec3(-2.3, -1.7, -3.1), glm::dvec3(5.5, -0.25, 4.0), glm::dvec3(1.0, 1.0, -4.0)})
    for (const glm::dvec3 vertex : {glm::dvec3(1, 1, 1), glm::dvec3(2, 1, 2)})
      expectWholeChord(aimedAt(eye, vertex), 0, 0);
}

TEST_P(WatertightTest, RayThroughSharedEdgeIsCountedOnce) {
  // Midpoints of an axis edge, of a face diagonal and of a cell-wall edge.
  for (const glm::dvec3 eye : {glm::dvec3(-2.3, -1.7, -3.1), glm::dvec3(4.5, 5.25, -2.0)})
    for (const glm::dvec3 mid :
         {glm::dvec3(1, 1, 1.5), glm::dvec3(1, 1.5, 1.5), glm::dvec3(1.5, 2, 1.5)})
      expectWholeChord(aimedAt(eye, mid), 0, 0);
}

TEST_P(WatertightTest, RayThroughSharedFaceIsCountedOnce) {
  for (const glm::dvec3 eye : {glm::dvec3(-2.3, -1.7, -3.1), glm::dvec3(4.5, 5.25, -2.0)})
    for (const glm::dvec3 p : {glm::dvec3(1, 1.2, 1.7), glm::dvec3(1.3, 2, 1.1)})
      expectWholeChord(aimedAt(eye, p), 0, 0);
}

TEST_P(WatertightTest, RaysAlongGridLinesAndInsideCellWallsAreCountedOnce) {
  // Orthographic view along +z: 32×32 pixels over 8×8 world units, centred at 1.875, puts
  // the ray origins exactly (in binary) at x, y = −2 + k/4: rays along interior edges (both
  // integer), inside cell walls (one integer), along face diagonals' planes and through
  // cell interiors.
  CameraSpec spec;
  spec.eye = {1.875, 1.875, -5.0};
  spec.target = {1.875, 1.875, 0.0};
  spec.up = {0, 1, 0};
  spec.orthographic = true;
  spec.heightWorld = 8.0;
  spec.width = spec.height = 32;
  const Camera camera(spec);
  int checked = 0;
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 32; ++x) {
      const Ray ray = camera.pixelRay(x, y);
      const bool interior =
          ray.origin.x > 0.0 && ray.origin.x < 3.0 && ray.origin.y > 0.0 && ray.origin.y < 3.0;
      if (!interior) continue;  // rays in the boundary's planes have no defined chord
      expectWholeChord(camera, x, y);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 11 * 11);
}

TEST_P(WatertightTest, CameraInsideTheMeshStartsAtTheEye) {
  CameraSpec spec;
  spec.eye = {1.5, 1.25, 1.75};
  spec.target = {3.0, 2.0, 0.5};
  spec.up = {0, 0, 1};
  spec.fovDeg = 100.0;
  spec.width = spec.height = 9;
  const Camera camera(spec);
  for (int y = 0; y < 9; y += 2)
    for (int x = 0; x < 9; x += 2) expectWholeChord(camera, x, y);
}

INSTANTIATE_TEST_SUITE_P(Backends, WatertightTest,
                         ::testing::Values(Case{BackendKind::kProjection, GridSplit::kAlt5},
                                           Case{BackendKind::kProjection, GridSplit::kKuhn6},
                                           Case{BackendKind::kBvh, GridSplit::kAlt5},
                                           Case{BackendKind::kBvh, GridSplit::kKuhn6},
                                           Case{BackendKind::kWalk, GridSplit::kAlt5},
                                           Case{BackendKind::kWalk, GridSplit::kKuhn6}),
                         [](const auto& info) {
                           return std::string(backendName(info.param.backend)) + "_" +
                                  gridSplitName(info.param.split);
                         });

}  // namespace
}  // namespace tet
