// SPDX-License-Identifier: AGPL-3.0-or-later
// The paper's sampling integrator against the exact one on a rendered scene: the error
// must fall at first order (halve as N doubles), and the exact and pre-integrated images
// must agree with each other far better than coarse sampling does.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mesh/grid.h"
#include "render/image_metrics.h"
#include "render/integrator.h"
#include "render/renderer.h"
#include "render/segment_source.h"

namespace tet {
namespace {

// A 9³ grid over [0, 4]³ with a smooth analytic field, split alt5.
TetMesh analyticMesh() {
  const GridDims dims{9, 9, 9};
  auto points = regularGridPoints(dims, glm::dvec3(0.0), glm::dvec3(0.5));
  std::vector<double> scalars;
  for (const auto& p : points)
    scalars.push_back(0.5 + 0.5 * std::sin(1.3 * p.x) * std::cos(0.9 * p.y) + 0.1 * p.z);
  return gridToTetMesh(dims, std::move(points), std::move(scalars), GridSplit::kAlt5);
}

struct Fixture {
  TetMesh mesh = analyticMesh();
  TransferFunction tf{{{0.0, {0.1, 0.2, 0.9}}, {0.6, {0.9, 0.9, 0.2}}, {1.2, {0.9, 0.1, 0.1}}},
                      {{0.0, 0.0}, {0.5, 0.4}, {1.2, 1.0}}};
  Camera camera{CameraSpec{{9.0, 7.0, 11.0}, {2.0, 2.0, 2.0}, {0, 1, 0}, 30.0, false, 1.0, 64, 64}};
  std::unique_ptr<SegmentSource> source =
      makeSegmentSource(BackendKind::kProjection, mesh, camera, tf);
  Image image(IntegratorKind kind, int samples = 1, int tableSize = 128) {
    IntegratorSettings s;
    s.kind = kind;
    s.samples = samples;
    s.tableSize = tableSize;
    s.unitDistance = 0.5;
    RenderSettings r;
    r.termination = 0.0;  // the whole integral, no early stop
    return render(camera, *source, makeIntegrator(s, tf), r);
  }
};

// Along a ray the cursor form starts each lookup from the last knot segment: the same
// colour and transmittance as the stateless form, bit for bit, whatever the knots crossed
// (steps, duplicated knots, scalars outside the knots, jumps back and forth).
TEST(SamplingIntegrator, CursorGivesTheStatelessResultsBitForBit) {
  const TransferFunction tf({{0.0, {0.1, 0.2, 0.9}}, {0.3, {0.5, 0.5, 0.5}}, {0.3, {0.9, 0.1, 0.0}},
                             {0.7, {0.2, 0.9, 0.3}}, {1.0, {0.9, 0.1, 0.1}}},
                            {{0.1, 0.0}, {0.4, 0.6}, {0.4, 0.2}, {0.9, 1.0}});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 1.2), len(0.0, 0.5);
  for (const int n : {1, 3, 8}) {
    const SamplingIntegrator integ(tf, 0.7, n);
    SamplingIntegrator::Cursor cursor;
    double s = u(rng), t = 0.0;
    for (int i = 0; i < 20000; ++i) {
      // Mostly small continuous steps (a walk), sometimes a jump (a new ray).
      const double next = i % 97 == 0 ? u(rng) : s + 0.05 * (u(rng) - 0.5);
      const Segment seg{0, t, t + len(rng), s, next};
      const SegmentRadiance a = integ.integrate(seg), b = integ.integrate(seg, cursor);
      ASSERT_EQ(a.transmittance, b.transmittance) << i;
      for (int c = 0; c < 3; ++c) ASSERT_EQ(a.color[c], b.color[c]) << i;
      s = next, t = seg.tExit;
    }
  }
}

TEST(SamplingIntegrator, ConvergesToExactAtFirstOrder) {
  Fixture f;
  const Image exact = f.image(IntegratorKind::kExact);
  double previous = 0.0;
  for (int n = 1; n <= 32; n *= 2) {
    const double e = imageError(f.image(IntegratorKind::kSamples, n), exact).rmse;
    if (n > 1) {
      const double ratio = previous / e;
      EXPECT_GT(ratio, 1.7) << "N = " << n;
      EXPECT_LT(ratio, 2.3) << "N = " << n;
    }
    previous = e;
  }
  EXPECT_GT(previous, 0.0);
}

TEST(PreintegratedIntegrator, RenderedImageIsCloserToExactThanFineSampling) {
  Fixture f;
  const Image exact = f.image(IntegratorKind::kExact);
  const ImageError pre = imageError(f.image(IntegratorKind::kPreintegrated, 1, 128), exact);
  const ImageError samples = imageError(f.image(IntegratorKind::kSamples, 16), exact);
  EXPECT_LT(pre.rmse, samples.rmse);
  EXPECT_LT(pre.maxLevels(), 1.0);
}

}  // namespace
}  // namespace tet
