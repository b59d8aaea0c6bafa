// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/camera.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tet {
namespace {

CameraSpec lookDownZ(int w, int h, double fov) {
  CameraSpec spec;
  spec.eye = {0, 0, 10};
  spec.target = {0, 0, 0};
  spec.up = {0, 1, 0};
  spec.fovDeg = fov;
  spec.width = w;
  spec.height = h;
  return spec;
}

TEST(Camera, PixelRayFollowsSpecFormula) {
  const CameraSpec spec{{1, 2, 3}, {-4, 0.5, 7}, {0.1, 1, 0.2}, 40.0, false, 1.0, 320, 200};
  const Camera cam(spec);
  // docs/conventions.md §3, written out independently of Camera.
  const glm::dvec3 f = glm::normalize(spec.target - spec.eye);
  const glm::dvec3 r = glm::normalize(glm::cross(f, spec.up));
  const glm::dvec3 u = glm::cross(r, f);
  const double h = std::tan(40.0 / 2 * M_PI / 180.0), w = h * 320.0 / 200.0;
  for (auto [x, y] : {std::pair{0, 0}, {319, 199}, {17, 123}, {160, 100}}) {
    const glm::dvec3 expected =
        glm::normalize(f + (2 * (x + 0.5) / 320 - 1) * w * r + (1 - 2 * (y + 0.5) / 200) * h * u);
    const Ray ray = cam.pixelRay(x, y);
    EXPECT_NEAR(glm::length(ray.dir - expected), 0.0, 1e-15) << x << "," << y;
    EXPECT_EQ(ray.origin, spec.eye);
  }
}

TEST(Camera, KnownPointLandsOnKnownPixel) {
  // fov 90°: h = 1. A point at depth 10 and height 10·h·(1 − 2(y+0.5)/H) is on row y.
  const Camera cam(lookDownZ(100, 100, 90.0));
  // Pixel (75, 25): a = 2·75.5/100 − 1 = 0.51, b = 1 − 2·25.5/100 = 0.49.
  const glm::dvec3 p(0.51 * 10.0, 0.49 * 10.0, 0.0);
  const ScreenPoint s = cam.project(p);
  EXPECT_NEAR(s.px, 75.5, 1e-12);
  EXPECT_NEAR(s.py, 25.5, 1e-12);
  EXPECT_NEAR(s.depth, 10.0, 1e-12);
  // Right is +x, up is +y, row 0 is the top.
  EXPECT_GT(cam.project({1, 0, 0}).px, 50.0);
  EXPECT_LT(cam.project({0, 1, 0}).py, 50.0);
}

TEST(Camera, ProjectionInvertsPixelRay) {
  const Camera cam({{3, -2, 5}, {0, 0, 0}, {0, 0, 1}, 35.0, false, 1.0, 64, 48});
  for (int y = 0; y < 48; y += 7) {
    for (int x = 0; x < 64; x += 9) {
      const Ray ray = cam.pixelRay(x, y);
      const ScreenPoint s = cam.project(ray.at(4.2));
      EXPECT_NEAR(s.px, x + 0.5, 1e-9);
      EXPECT_NEAR(s.py, y + 0.5, 1e-9);
    }
  }
}

TEST(Camera, OrthographicRaysAreParallelAndStartOnTheEyePlane) {
  CameraSpec spec = lookDownZ(10, 20, 30.0);
  spec.orthographic = true;
  spec.heightWorld = 4.0;  // width 2
  const Camera cam(spec);
  const Ray a = cam.pixelRay(0, 0);
  const Ray b = cam.pixelRay(9, 19);
  EXPECT_EQ(a.dir, glm::dvec3(0, 0, -1));
  EXPECT_EQ(b.dir, a.dir);
  EXPECT_NEAR(a.origin.x, -1.0 + 0.1, 1e-15);
  EXPECT_NEAR(a.origin.y, 2.0 - 0.1, 1e-15);
  EXPECT_NEAR(a.origin.z, 10.0, 1e-15);
  const ScreenPoint s = cam.project({0.3, -0.7, -50});
  EXPECT_NEAR(s.px, (0.3 / 1.0 + 1) * 5, 1e-12);
  EXPECT_NEAR(s.py, (1 - (-0.7) / 2.0) * 10, 1e-12);
}

TEST(Camera, RejectsDegenerateSpecs) {
  CameraSpec spec = lookDownZ(10, 10, 30);
  spec.up = {0, 0, 1};  // parallel to the view direction
  EXPECT_THROW(Camera{spec}, std::invalid_argument);
  spec = lookDownZ(10, 10, 180);
  EXPECT_THROW(Camera{spec}, std::invalid_argument);
  spec = lookDownZ(0, 10, 30);
  EXPECT_THROW(Camera{spec}, std::invalid_argument);
  spec = lookDownZ(10, 10, 30);
  spec.target = spec.eye;
  EXPECT_THROW(Camera{spec}, std::invalid_argument);
}

}  // namespace
}  // namespace tet
