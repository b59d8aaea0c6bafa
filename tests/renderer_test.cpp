// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/renderer.h"

#include <gtest/gtest.h>
#include <oneapi/tbb/task_arena.h>

#include <cmath>

#include "mesh/grid.h"
#include "test_support.h"

namespace tet {
namespace {

TetMesh boxMesh(const GridDims& d, const glm::dvec3& spacing, GridSplit split,
                double (*field)(const glm::dvec3&)) {
  auto points = regularGridPoints(d, {0, 0, 0}, spacing);
  std::vector<double> s;
  for (const auto& p : points) s.push_back(field(p));
  return gridToTetMesh(d, std::move(points), std::move(s), split);
}

Image renderWith(const TetMesh& mesh, const CameraSpec& spec, const TransferFunction& tf,
                 const IntegratorSettings& integ, double termination = 0.0) {
  const Camera camera(spec);
  const auto source = makeSegmentSource(BackendKind::kProjection, mesh, camera, tf);
  RenderSettings settings;
  settings.termination = termination;
  return render(camera, *source, makeIntegrator(integ, tf), settings);
}

TEST(Renderer, ConstantFieldInABoxGivesOneMinusExpSigmaL) {
  const TetMesh mesh =
      boxMesh({4, 3, 5}, {0.7, 0.5, 0.4}, GridSplit::kAlt5, [](const glm::dvec3&) { return 0.5; });
  const glm::dvec3 c(0.2, 0.6, 1.0);
  const TransferFunction tf({{0, c}}, {{0, 0.3}});
  const double u = 0.5, sigma = 0.3 / u;
  for (const glm::dvec3 eye : {glm::dvec3(-2.0, 3.5, 4.0), glm::dvec3(1.0, 0.4, 0.9)}) {
    CameraSpec spec;
    spec.eye = eye;  // the second eye is inside the box
    spec.target = {1.05, 0.5, 0.8};
    spec.up = {0, 0, 1};
    spec.fovDeg = 60.0;
    spec.width = spec.height = 40;
    const Image image = renderWith(mesh, spec, tf, {IntegratorKind::kSamples, 3, u});
    const Camera camera(spec);
    int hits = 0;
    for (int y = 0; y < 40; ++y) {
      for (int x = 0; x < 40; ++x) {
        const double chord = testing::boxChord(camera.pixelRay(x, y), mesh.bounds());
        const double a = 1.0 - std::exp(-sigma * chord);
        const float* px = image.pixel(x, y);
        ASSERT_NEAR(px[3], a, 1e-4) << x << "," << y;
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(px[k], c[k] * a, 1e-4) << x << "," << y;
        hits += chord > 0.0;
      }
    }
    EXPECT_GT(hits, 100);
  }
}

// Scalar = x; opacity α(s) = s; constant white. Along +x through the unit cube:
// ∫σ = ∫₀¹ x/u dx = 1/(2u), so A = 1 − exp(−1/(2u)) for every pixel on the cube.
TEST(Renderer, LinearFieldConvergesAtFirstOrderAsSamplesGrow) {
  const TetMesh mesh = boxMesh({5, 5, 5}, {0.25, 0.25, 0.25}, GridSplit::kAlt5,
                               [](const glm::dvec3& p) { return p.x; });
  const TransferFunction tf({{0, {1, 1, 1}}}, {{0, 0}, {1, 1}});
  const double u = 0.4;
  const double exact = 1.0 - std::exp(-1.0 / (2.0 * u));
  CameraSpec spec;
  spec.eye = {-1.0, 0.5, 0.5};
  spec.target = {0.0, 0.5, 0.5};
  spec.up = {0, 0, 1};
  spec.orthographic = true;
  spec.heightWorld = 0.8;
  spec.width = spec.height = 8;
  double previous = 0.0;
  for (int n : {1, 2, 4, 8, 16}) {
    const Image image = renderWith(mesh, spec, tf, {IntegratorKind::kSamples, n, u});
    double err = 0.0;
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) err = std::max(err, std::abs(image.pixel(x, y)[3] - exact));
    if (n > 1) {
      const double ratio = previous / err;
      EXPECT_GT(ratio, 1.6) << "N=" << n;
      EXPECT_LT(ratio, 2.4) << "N=" << n;
    }
    previous = err;
  }
  EXPECT_LT(previous, 0.01);
}

TEST(Renderer, SameImageWhateverTheThreadCount) {
  const TetMesh mesh = boxMesh({9, 8, 7}, {1, 1, 1}, GridSplit::kAlt5, [](const glm::dvec3& p) {
    return std::sin(p.x) * std::cos(0.7 * p.y) + 0.1 * p.z;
  });
  const TransferFunction tf = TransferFunction::ramp(-1.0, 1.5);
  CameraSpec spec;
  spec.eye = {14, -9, 11};
  spec.target = {4, 3.5, 3};
  spec.up = {0, 0, 1};
  spec.width = 70;
  spec.height = 50;
  Image one, two;
  tbb::task_arena(1).execute([&] {
    one = renderWith(mesh, spec, tf, {IntegratorKind::kSamples, 4, 0.3}, 1.0 / 512);
  });
  tbb::task_arena(2).execute([&] {
    two = renderWith(mesh, spec, tf, {IntegratorKind::kSamples, 4, 0.3}, 1.0 / 512);
  });
  ASSERT_EQ(one.rgba.size(), two.rgba.size());
  EXPECT_EQ(one.rgba, two.rgba);
  double sum = 0.0;
  for (float v : one.rgba) sum += v;
  EXPECT_GT(sum, 10.0);  // the scene is not empty
}

// The cancellation hook of an interactive viewer: once the flag is raised, no further tile
// starts; the tiles already done are exactly those of the full render, the rest stay
// transparent, and the stats say the image is partial.
TEST(Renderer, CancelFlagStopsBeforeTheNextTile) {
  const TetMesh mesh = boxMesh({9, 8, 7}, {1, 1, 1}, GridSplit::kAlt5, [](const glm::dvec3& p) {
    return std::sin(p.x) * std::cos(0.7 * p.y) + 0.1 * p.z;
  });
  const TransferFunction tf({{-1.0, {1, 1, 1}}}, {{-1.0, 0.5}});  // every pixel that hits: A > 0
  CameraSpec spec;
  spec.eye = {4, 3.5, 30};
  spec.target = {4, 3.5, 3};
  spec.width = 96;  // 6 × 6 tiles of 16, all of them on the mesh
  spec.height = 96;
  spec.fovDeg = 10;
  const Camera camera(spec);
  const auto source = makeSegmentSource(BackendKind::kWalk, mesh, camera, tf);
  const Integrator integrator = makeIntegrator({IntegratorKind::kExact, 8, 0.5}, tf);
  RenderSettings settings;
  TraceStats fullStats;
  const Image full = render(camera, *source, integrator, settings, &fullStats);
  EXPECT_FALSE(fullStats.cancelled);

  std::atomic<bool> cancel{false};
  settings.cancel = &cancel;
  settings.progress = [&cancel](size_t done, size_t) {
    if (done == 3) cancel = true;
  };
  TraceStats stats;
  Image partial;
  tbb::task_arena(1).execute(
      [&] { partial = render(camera, *source, integrator, settings, &stats); });
  EXPECT_TRUE(stats.cancelled);
  int tilesDone = 0, tilesEmpty = 0;
  for (int ty = 0; ty < 6; ++ty)
    for (int tx = 0; tx < 6; ++tx) {
      bool same = true, empty = true;
      for (int y = ty * 16; y < ty * 16 + 16; ++y)
        for (int x = tx * 16; x < tx * 16 + 16; ++x)
          for (int c = 0; c < 4; ++c) {
            same = same && partial.pixel(x, y)[c] == full.pixel(x, y)[c];
            empty = empty && partial.pixel(x, y)[c] == 0.0f;
          }
      ASSERT_TRUE(same || empty) << "tile " << tx << "," << ty;
      tilesDone += same && !empty;
      tilesEmpty += empty;
    }
  EXPECT_EQ(tilesDone, 3);
  EXPECT_EQ(tilesEmpty, 33);
}

TEST(Renderer, EarlyTerminationErrorStaysBelowTheThreshold) {
  const TetMesh mesh =
      boxMesh({6, 6, 6}, {1, 1, 1}, GridSplit::kKuhn6, [](const glm::dvec3& p) { return p.z; });
  const TransferFunction tf({{0, {1, 0.5, 0.25}}, {5, {0.1, 0.9, 0.3}}}, {{0, 0.9}, {5, 0.9}});
  CameraSpec spec;
  spec.eye = {2.5, 2.5, 20};
  spec.target = {2.5, 2.5, 2.5};
  spec.width = spec.height = 16;
  const Image full = renderWith(mesh, spec, tf, {IntegratorKind::kSamples, 2, 0.2}, 0.0);
  const Image early = renderWith(mesh, spec, tf, {IntegratorKind::kSamples, 2, 0.2}, 1.0 / 512);
  for (size_t i = 0; i < full.rgba.size(); ++i)
    EXPECT_NEAR(full.rgba[i], early.rgba[i], 1.0 / 512 + 1e-6);
}

}  // namespace
}  // namespace tet
