// SPDX-License-Identifier: AGPL-3.0-or-later
// The walk's packet kernels (render/walk_packet.h: AVX-512 and AVX2) against the scalar walk
// they stand in for: the same image bit for bit, and the same counts (crossings, steps, entry
// queries, fallbacks), on the scenes where the two could part — rays leaving and re-entering a
// non-convex mesh, an orthographic view along a grid axis (vertices projecting onto each
// other: the kernel sends those steps back), a camera inside the mesh, a mesh walked in a
// reordered numbering, gaps of invisible tets, knots crossed inside tets, and rays turned
// opaque early. The kernel's lanes leave and join the packet in all of them, so the scalar
// and vector halves of a ray meet many times per image.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "io/mesh_reader.h"
#include "mesh/grid.h"
#include "render/integrator.h"
#include "render/renderer.h"
#include "render/segment_source.h"
#include "render/walk_packet.h"
#include "render/walk_source.h"
#include "test_paths.h"
#include "test_support.h"

namespace tet {
namespace {

TetMesh gridMesh(GridDims d, glm::dvec3 origin) {
  auto points = regularGridPoints(d, origin, {1, 1, 1});
  std::vector<double> scalars(points.size());
  // A scalar with several knots of the transfer functions below inside most tets' ranges.
  for (size_t i = 0; i < points.size(); ++i)
    scalars[i] = std::sin(0.7 * points[i].x) * std::cos(0.5 * points[i].y) + 0.08 * points[i].z;
  return gridToTetMesh(d, std::move(points), std::move(scalars), GridSplit::kAlt5);
}

// Two grids with a gap of one unit between them along x: rays leave and come back.
TetMesh twoBlocks() {
  const TetMesh a = gridMesh({7, 7, 7}, {0, 0, 0});
  const TetMesh b = gridMesh({7, 7, 7}, {7, 0, 0});
  std::vector<glm::dvec3> points = a.positions();
  points.insert(points.end(), b.positions().begin(), b.positions().end());
  std::vector<double> scalars = a.scalars();
  scalars.insert(scalars.end(), b.scalars().begin(), b.scalars().end());
  std::vector<Tet> tets = a.tets();
  const uint32_t offset = uint32_t(a.vertexCount());
  for (Tet t : b.tets())
    tets.push_back({t[0] + offset, t[1] + offset, t[2] + offset, t[3] + offset});
  return TetMesh(std::move(points), std::move(tets), std::move(scalars));
}

Camera perspective(glm::dvec3 eye, glm::dvec3 target, int size, double fov) {
  CameraSpec spec;
  spec.eye = eye;
  spec.target = target;
  spec.up = {0, 0, 1};
  spec.fovDeg = fov;
  spec.width = spec.height = size;
  return Camera(spec);
}

Camera orthoAlongY(glm::dvec3 target, double height, int size) {
  CameraSpec spec;
  spec.eye = target - glm::dvec3(0, 30, 0);
  spec.target = target;
  spec.up = {0, 0, 1};
  spec.orthographic = true;
  spec.heightWorld = height;
  spec.width = spec.height = size;
  return Camera(spec);
}

// Opacity on part of the range only (gaps of invisible tets), colour and opacity knots
// inside the scalar's range.
const TransferFunction kPatchy({{-1.0, {0.1, 0.2, 0.9}}, {0.0, {0.2, 0.9, 0.3}}, {0.6, {0.9, 0.3, 0.1}}},
                               {{-1.0, 0.0}, {-0.2, 0.0}, {0.1, 0.4}, {0.5, 0.05}, {0.8, 0.9}});
// Dense: most rays turn opaque after a few tets.
const TransferFunction kDense({{-1.0, {1, 0.5, 0.2}}, {1.5, {0.2, 0.5, 1}}}, {{-1.0, 1.0}});
// More knots than the `samples` batch holds in registers (16): its gathers.
TransferFunction manyKnots() {
  std::vector<ColorKnot> color;
  std::vector<OpacityKnot> opacity;
  for (int k = 0; k < 23; ++k) {
    const double s = -1.0 + 2.2 * k / 22.0;
    color.push_back({s, {0.5 + 0.5 * std::sin(k), 0.5 + 0.5 * std::cos(1.3 * k), k / 22.0}});
    opacity.push_back({s, k % 5 == 0 ? 0.0 : 0.2 + 0.15 * std::sin(0.7 * k)});
  }
  return TransferFunction(std::move(color), std::move(opacity));
}
const TransferFunction kManyKnots = manyKnots();

struct Case {
  const char* name;
  TetMesh mesh;
  Camera camera;
  const TransferFunction* tf;
  double unitDistance;
};

std::vector<Case> cases() {
  const TetMesh grid = gridMesh({14, 14, 14}, {0, 0, 0});
  const glm::dvec3 centre(6.5, 6.5, 6.5);
  std::vector<Case> out;
  out.push_back({"oblique", grid, perspective({-14, 5.3, 21}, centre, 64, 40.0), &kPatchy, 1.0});
  out.push_back({"dense", grid, perspective({-14, 5.3, 21}, centre, 64, 40.0), &kDense, 0.2});
  out.push_back({"many knots", grid, perspective({-14, 5.3, 21}, centre, 64, 40.0), &kManyKnots, 1.0});
  out.push_back({"inside", grid, perspective({6.2, 6.4, 6.1}, {20, 9, 8}, 64, 70.0), &kPatchy, 1.0});
  out.push_back({"ortho along an axis", grid, orthoAlongY(centre, 15.0, 64), &kPatchy, 1.0});
  out.push_back({"two blocks", twoBlocks(), perspective({-9, 2.7, 3.9}, {10, 3.1, 3.2}, 64, 35.0),
                 &kPatchy, 1.0});
  out.push_back({"shuffled", testing::shuffledMesh(grid, 11), perspective({21, -13, 17}, centre, 64, 40.0),
                 &kPatchy, 1.0});
  // Blunt Fin (meshes/bluntfin.vts, a curvilinear CFD grid with a collapsed grid line):
  // real geometry, where the double path takes over near edges and vertices and hands back
  // to the packet, so a lane's last tets must follow it out of the packet.
  MeshReadOptions read;
  read.field = "Density";
  // The README's Blunt Fin transfer function (docs/bluntfin_density.json).
  static const TransferFunction bluntFinTf(
      {{0.2, {0.05, 0.35, 1.0}}, {0.5, {0.3, 0.75, 1.0}}, {0.8, {0.5, 0.5, 0.5}},
       {1.3, {0.3, 0.9, 0.4}}, {2.0, {1.0, 0.95, 0.2}}, {3.2, {1.0, 0.5, 0.0}},
       {5.0, {1.0, 0.0, 0.05}}},
      {{0.2, 0.9}, {0.45, 0.35}, {0.65, 0.0}, {1.25, 0.0}, {1.6, 0.04}, {2.2, 0.1}, {3.2, 0.5},
       {5.0, 1.0}});
  out.push_back({"Blunt Fin", readMesh(std::string(TET_MESHES_DIR) + "/bluntfin.vts", read),
                 perspective({-9, 17, 17}, {3, 3, 1.5}, 160, 40.0), &bluntFinTf, 0.12});
  return out;
}

void sameImageAndCounts(SimdChoice kernel) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const auto walkMesh = std::make_shared<const WalkMesh>(c.mesh);
    SourceOptions packets, scalar;
    packets.walkMesh = scalar.walkMesh = walkMesh;
    packets.simd = kernel;
    scalar.simd = SimdChoice::kSse2;
    const WalkSource vector(walkMesh, c.camera, *c.tf, packets);
    const WalkSource plain(walkMesh, c.camera, *c.tf, scalar);
    ASSERT_STREQ(vector.stats().simd, enumName<SimdChoice>(kSimdNames, kernel));
    ASSERT_STREQ(plain.stats().simd, "sse2");
    // Every integrator: `exact` by its batch kernel, the others lane by lane, each with its
    // own cursor (or none) carried in and out of the packet.
    for (const IntegratorSettings& settings :
         {IntegratorSettings{IntegratorKind::kExact, 8, c.unitDistance, 128},
          IntegratorSettings{IntegratorKind::kSamples, 1, c.unitDistance, 128},
          IntegratorSettings{IntegratorKind::kSamples, 3, c.unitDistance, 128},
          IntegratorSettings{IntegratorKind::kPreintegrated, 8, c.unitDistance, 64}}) {
      SCOPED_TRACE(integratorName(settings.kind) + std::to_string(settings.samples));
      const Integrator integ = makeIntegrator(settings, *c.tf);
      TraceStats a, b;
      const Image one = render(c.camera, vector, integ, RenderSettings{}, &a);
      const Image two = render(c.camera, plain, integ, RenderSettings{}, &b);
      EXPECT_EQ(one.rgba, two.rgba);
      EXPECT_EQ(a.segments, b.segments);
      EXPECT_EQ(a.integrated, b.integrated);
      EXPECT_EQ(a.steps, b.steps);
      EXPECT_EQ(a.entries, b.entries);
      EXPECT_EQ(a.fallbacks, b.fallbacks);
      EXPECT_EQ(a.abandoned, 0u);
      // Enough happened for the comparison to mean something: many crossings per ray, and
      // pixels that are neither empty nor opaque.
      EXPECT_GT(a.segments, 8u * uint64_t(c.camera.width() * c.camera.height()) / 4);
      size_t partial = 0;
      for (size_t i = 3; i < one.rgba.size(); i += 4)
        partial += one.rgba[i] > 0.02f && one.rgba[i] < 0.98f;
      if (c.tf != &kDense) {
        EXPECT_GT(partial, one.rgba.size() / 4 / 16);
      }
    }
  }
}

TEST(WalkPacket, SameImageAndCountsAsTheScalarWalk) {
  if (!walk_packet::supported())
    GTEST_SKIP() << "this CPU cannot run AVX-512 (avx512f, avx512dq, avx512vl): the packet "
                    "kernel is never used here";
  sameImageAndCounts(SimdChoice::kAvx512);
}

// The AVX2 kernel, the same way (on an AVX-512 CPU too: it runs wherever AVX2 does). Its
// `exact` and `samples` N = 1 lanes take those integrators' AVX2 batches, as on a CPU
// without AVX-512 (render/exact_integrator_avx2.cpp, render/sampling_batch_avx2.cpp).
TEST(WalkPacket, Avx2KernelGivesTheScalarWalksImageAndCounts) {
  if (!walk_packet::supportedAvx2())
    GTEST_SKIP() << "this CPU cannot run AVX2: the AVX2 packet kernel is never used here";
  sameImageAndCounts(SimdChoice::kAvx2);
}

// `avx512` and `avx2` take their packets (refused where the CPU lacks them), `auto` the
// widest, `sse2` the scalar walk; the image does not change with them.
TEST(WalkPacket, SimdChoiceSelectsTheKernel) {
  const TetMesh mesh = gridMesh({6, 6, 6}, {0, 0, 0});
  const Camera camera = perspective({-8, 2.3, 9}, {2.5, 2.5, 2.5}, 24, 40.0);
  const auto walkMesh = std::make_shared<const WalkMesh>(mesh);
  const Integrator integ = makeIntegrator({IntegratorKind::kExact, 8, 1.0, 128}, kPatchy);
  Image reference;
  for (const SimdChoice choice :
       {SimdChoice::kSse2, SimdChoice::kAvx2, SimdChoice::kAuto, SimdChoice::kAvx512}) {
    SourceOptions options;
    options.walkMesh = walkMesh;
    options.simd = choice;
    if ((choice == SimdChoice::kAvx512 && !walk_packet::supported()) ||
        (choice == SimdChoice::kAvx2 && !walk_packet::supportedAvx2())) {
      EXPECT_THROW(WalkSource(walkMesh, camera, kPatchy, options), std::invalid_argument);
      continue;
    }
    const WalkSource source(walkMesh, camera, kPatchy, options);
    const char* expected = "sse2";
    if (choice == SimdChoice::kAvx512 || choice == SimdChoice::kAvx2)
      expected = enumName<SimdChoice>(kSimdNames, choice);
    else if (choice == SimdChoice::kAuto)
      expected = walk_packet::supported() ? "avx512" : walk_packet::supportedAvx2() ? "avx2" : "sse2";
    EXPECT_STREQ(source.stats().simd, expected) << enumName<SimdChoice>(kSimdNames, choice);
    const Image image = render(camera, source, integ, RenderSettings{});
    if (reference.rgba.empty())
      reference = image;
    else
      EXPECT_EQ(image.rgba, reference.rgba) << enumName<SimdChoice>(kSimdNames, choice);
  }
}

}  // namespace
}  // namespace tet
