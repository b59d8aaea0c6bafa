// SPDX-License-Identifier: AGPL-3.0-or-later
// The neighbour walk against the projection backend, by the walk's accuracy contract (the
// same tets and the same t up to the rounding bound, front to back, contiguous, no tet
// twice; README "The walk's accuracy contract"), on meshes and cameras where a walk can go
// wrong — rays leaving and re-entering a non-convex mesh, cameras
// exactly on a vertex, an edge or a face, a face held by three tets, early termination.
#include "render/walk_source.h"

#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>
#include <random>

#include "mesh/grid.h"
#include "render/compositor.h"
#include "render/cull_mask.h"
#include "render/renderer.h"
#include "render/segment_source.h"
#include "render/walk_mesh.h"
#include "test_support.h"

namespace tet {
namespace {

TetMesh gridMesh(GridDims d, glm::dvec3 origin, GridSplit split = GridSplit::kAlt5) {
  auto points = regularGridPoints(d, origin, {1, 1, 1});
  std::vector<double> scalars(points.size());
  for (size_t i = 0; i < points.size(); ++i) scalars[i] = 0.1 * points[i].x + 0.05 * points[i].z;
  return gridToTetMesh(d, std::move(points), std::move(scalars), split);
}

// Two 4×4×4-point grids with a gap of one unit between them along x: non-convex.
TetMesh twoBlocks() {
  const TetMesh a = gridMesh({4, 4, 4}, {0, 0, 0});
  const TetMesh b = gridMesh({4, 4, 4}, {4, 0, 0});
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

const TransferFunction kVisible({{0.0, {1, 0.5, 0.2}}, {1.0, {0.2, 0.5, 1}}}, {{0.0, 0.3}});

// Every pixel: the walk's crossings against the projection backend's, by the contract; and
// no ray abandoned.
void expectSameSegments(const TetMesh& mesh, const Camera& camera, const TransferFunction& tf,
                         int* nonEmpty = nullptr) {
  const auto walk = makeSegmentSource(BackendKind::kWalk, mesh, camera, tf);
  const auto proj = makeSegmentSource(BackendKind::kProjection, mesh, camera, tf);
  std::vector<std::vector<Segment>> w(1), p(1);
  int count = 0;
  for (int y = 0; y < camera.height(); ++y) {
    for (int x = 0; x < camera.width(); ++x) {
      walk->tileSegments({x, y, x + 1, y + 1}, w);
      proj->tileSegments({x, y, x + 1, y + 1}, p);
      EXPECT_TRUE(testing::withinContract(w[0], p[0], mesh, camera.pixelRay(x, y)))
          << "pixel " << x << "," << y;
      count += !w[0].empty();
    }
  }
  if (nonEmpty) *nonEmpty = count;
}

Camera perspective(glm::dvec3 eye, glm::dvec3 target, int size, double fov = 60.0) {
  CameraSpec spec;
  spec.eye = eye;
  spec.target = target;
  spec.up =
      std::abs(glm::normalize(target - eye).z) > 0.99 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
  spec.fovDeg = fov;
  spec.width = spec.height = size;
  return Camera(spec);
}

TEST(WalkSource, LeavesAndReentersANonConvexMesh) {
  const TetMesh mesh = twoBlocks();
  // Looking along +x through both blocks and the gap between them.
  const Camera camera = perspective({-6.0, 1.3, 1.7}, {10.0, 1.6, 1.4}, 24, 20.0);
  int nonEmpty = 0;
  expectSameSegments(mesh, camera, kVisible, &nonEmpty);
  EXPECT_GT(nonEmpty, 100);
  // The chord through both blocks: the sum of the two box chords.
  const auto walk = makeSegmentSource(BackendKind::kWalk, mesh, camera, kVisible);
  std::vector<std::vector<Segment>> out(1);
  walk->tileSegments({12, 12, 13, 13}, out);
  double total = 0.0;
  for (const Segment& s : out[0]) total += s.length();
  const Ray ray = camera.pixelRay(12, 12);
  Bounds a, b;
  a.extend({0, 0, 0}), a.extend({3, 3, 3});
  b.extend({4, 0, 0}), b.extend({7, 3, 3});
  EXPECT_NEAR(total, testing::boxChord(ray, a) + testing::boxChord(ray, b), 1e-12);
}

TEST(WalkSource, CameraExactlyOnAVertexAnEdgeOrAFace) {
  for (const GridSplit split : {GridSplit::kAlt5, GridSplit::kKuhn6}) {
    const TetMesh mesh = gridMesh({5, 5, 5}, {0, 0, 0}, split);
    for (const glm::dvec3 eye : {glm::dvec3(2, 2, 2), glm::dvec3(2, 1.5, 1), glm::dvec3(1, 2, 2),
                                 glm::dvec3(1.5, 2.5, 2), glm::dvec3(0, 2, 2)}) {
      const Camera camera = perspective(eye, eye + glm::dvec3(1.0, 0.3, 0.2), 16, 150.0);
      expectSameSegments(mesh, camera, kVisible);
      // From the eye: every ray's crossings add up to its chord from t = 0.
      const auto walk = makeSegmentSource(BackendKind::kWalk, mesh, camera, kVisible);
      std::vector<std::vector<Segment>> out(1);
      for (int y = 0; y < 16; y += 3) {
        for (int x = 0; x < 16; x += 3) {
          walk->tileSegments({x, y, x + 1, y + 1}, out);
          double total = 0.0;
          for (const Segment& s : out[0]) total += s.length();
          EXPECT_NEAR(total, testing::boxChord(camera.pixelRay(x, y), mesh.bounds()), 1e-12)
              << gridSplitName(split) << " eye " << eye.x << "," << eye.y << "," << eye.z;
        }
      }
    }
  }
}

// The counters of --stats: no ray is ever abandoned at the step bound, the fast step
// carries nearly every step (fallbacks only around edges and vertices the rays pass
// exactly), and entries are counted; from outside, from inside and orthographic along a
// grid axis (rays in the cell walls).
TEST(WalkSource, NoRayAbandonedAndFallbacksAreRare) {
  const TetMesh mesh = twoBlocks();
  const TetMesh grid = gridMesh({6, 6, 6}, {0, 0, 0}, GridSplit::kKuhn6);
  CameraSpec ortho = perspective({2.5, 2.5, 12.0}, {2.5, 2.5, 0.0}, 40, 30.0).spec();
  ortho.orthographic = true;
  ortho.heightWorld = 5.0;
  const Integrator integ = makeIntegrator({IntegratorKind::kExact, 8, 0.5, 128}, kVisible);
  struct Case {
    const TetMesh* mesh;
    Camera camera;
  };
  for (const Case& c : {Case{&mesh, perspective({-6.0, 1.3, 1.7}, {10.0, 1.6, 1.4}, 40, 25.0)},
                        Case{&mesh, perspective({1.4, 1.6, 1.3}, {9.0, 1.5, 1.5}, 40, 60.0)},
                        Case{&grid, Camera(ortho)}}) {
    const auto walk = makeSegmentSource(BackendKind::kWalk, *c.mesh, c.camera, kVisible);
    TraceStats stats;
    RenderSettings settings;
    settings.termination = 0.0;
    render(c.camera, *walk, integ, settings, &stats);
    EXPECT_EQ(stats.abandoned, 0u);
    EXPECT_GT(stats.steps, 0u);
    EXPECT_GT(stats.entries, 0u);
    EXPECT_LT(stats.fallbacks, stats.steps / 10) << stats.fallbacks << " of " << stats.steps;
    expectSameSegments(*c.mesh, c.camera, kVisible);
  }
}

// A 26³ grid with a wavy field: under kBands (opacity 0 below 0) its visible region is
// bands and blobs with gaps of every length between them.
TetMesh wavyGrid() {
  const GridDims d{26, 26, 26};
  auto points = regularGridPoints(d, glm::dvec3(0), {1, 1, 1});
  std::vector<double> scalars(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 p = points[i];
    scalars[i] = std::sin(0.45 * p.x + 0.2 * p.z) * std::cos(0.3 * p.y) + 0.02 * p.z - 0.25;
  }
  return gridToTetMesh(d, std::move(points), std::move(scalars), GridSplit::kAlt5);
}
// Opacity 0 below the knot at 0: those tets are culled, the rest are visible.
const TransferFunction kBands({{-1.0, {0.1, 0.2, 0.9}}, {1.0, {0.9, 0.3, 0.1}}},
                              {{-1.0, 0.0}, {0.0, 0.0}, {0.01, 0.4}, {1.0, 0.4}});

// Under a transfer function that hides bands of the volume, the walk goes through the short
// gaps between visible tets tet by tet (nothing integrated there) and asks the entry
// structure only past longer ones: the crossings are still the projection backend's (by
// the contract), and so is the image. The bands are a few tets thick where the field's
// zero set is steep and tens of tets where it is flat, so both ways are taken (checked
// below on the projection backend's crossings of every tet).
TEST(WalkSource, WalksThroughGapsInTheVisibleRegion) {
  const TetMesh mesh = wavyGrid();
  const TransferFunction& bands = kBands;
  const Camera camera = perspective({-14.0, 40.0, 33.0}, {12.5, 12.5, 12.5}, 48, 40.0);
  // The gaps: runs of tets with no vertex above 0 between visible ones, along every ray.
  size_t shortest = SIZE_MAX, longest = 0;
  {
    const auto every = makeSegmentSource(BackendKind::kProjection, mesh, camera, kVisible);
    std::vector<std::vector<Segment>> out(1);
    for (int y = 0; y < camera.height(); ++y) {
      for (int x = 0; x < camera.width(); ++x) {
        every->tileSegments({x, y, x + 1, y + 1}, out);
        std::sort(out[0].begin(), out[0].end(), segmentBefore);
        size_t gap = 0;
        bool seen = false;
        for (const Segment& seg : out[0]) {
          const Tet& v = mesh.tets()[seg.tet];
          double top = -1e300;
          for (const uint32_t i : v) top = std::max(top, mesh.scalars()[i]);
          if (top > 0.0) {
            if (seen && gap > 0) shortest = std::min(shortest, gap), longest = std::max(longest, gap);
            seen = true, gap = 0;
          } else {
            ++gap;
          }
        }
      }
    }
  }
  EXPECT_LE(shortest, 4u);
  EXPECT_GE(longest, 48u);  // longer than the 32 the walk goes through (kDarkSteps)
  expectSameSegments(mesh, camera, bands);
  const Integrator integ = makeIntegrator({IntegratorKind::kExact, 8, 1.0, 128}, bands);
  RenderSettings settings;
  settings.termination = 0.0;
  TraceStats walkStats, projStats;
  const auto walk = makeSegmentSource(BackendKind::kWalk, mesh, camera, bands);
  const auto proj = makeSegmentSource(BackendKind::kProjection, mesh, camera, bands);
  const Image a = render(camera, *walk, integ, settings, &walkStats);
  const Image b = render(camera, *proj, integ, settings, &projStats);
  EXPECT_TRUE(testing::imagesWithin(a, b, 1e-5, 1e-6));
  EXPECT_EQ(walkStats.abandoned, 0u);
  // Invisible tets were stepped through: steps beyond the crossings integrated.
  EXPECT_GT(walkStats.steps, walkStats.integrated + walkStats.integrated / 10);
}

// pixelExit(), the per-tile bound the traced pixels end their rays at instead of asking the
// entry BVH, against the crossings the entry BVH finds (raySegments(), which does not read
// it): no crossing of a pixel's ray ends beyond it, and where it is −∞ there is none. It
// must also be of use: finite wherever the eye is outside the region, and −∞ on tiles whose
// rays cross the mesh but miss the visible region (the wavy grid's holes: 10 and 93 pixels
// here); +∞ only where the view cannot bound it (the eye in the region).
TEST(WalkSource, PixelExitBoundsEveryCrossingOfItsPixel) {
  const TetMesh blocks = twoBlocks(), wavy = wavyGrid();
  CameraSpec ortho = perspective({-20.0, 40.0, 33.0}, {12.5, 12.5, 12.5}, 96, 40.0).spec();
  ortho.orthographic = true;
  ortho.heightWorld = 40.0;
  struct Case {
    const char* name;
    const TetMesh& mesh;
    const TransferFunction& tf;
    Camera camera;
    bool gaps;  // whole tiles of rays through the mesh miss the visible region
  };
  const Case cases[] = {
      {"two blocks", blocks, kVisible, perspective({-6.0, 1.3, 1.7}, {10.0, 1.6, 1.4}, 32, 20.0), false},
      {"two blocks from above", blocks, kVisible, perspective({3.5, 1.5, 9.0}, {3.5, 1.5, 1.5}, 96, 70.0), false},
      {"two blocks, eye a hair off a face", blocks, kVisible,
       perspective({-1e-4, 1.5, 1.5}, {3.0, 1.5, 1.5}, 32, 90.0), false},
      {"wavy", wavy, kBands, perspective({-14.0, 40.0, 33.0}, {12.5, 12.5, 12.5}, 96, 40.0), true},
      {"wavy, orthographic", wavy, kBands, Camera(ortho), true},
  };
  for (const Case& c : cases) {
    const WalkSource walk(std::make_shared<const WalkMesh>(c.mesh), c.camera, c.tf, SourceOptions{});
    std::vector<Segment> segs;
    int crossed = 0, skipped = 0;
    for (int y = 0; y < c.camera.height(); ++y) {
      for (int x = 0; x < c.camera.width(); ++x) {
        const Ray ray = c.camera.pixelRay(x, y);
        const double bound = walk.pixelExit(x, y);
        segs.clear();  // (raySegments() appends)
        walk.raySegments(ray, segs);
        ASSERT_FALSE(std::isinf(bound) && bound > 0) << c.name << ": the eye is outside";
        if (segs.empty()) {
          skipped += testing::boxChord(ray, c.mesh.bounds()) > 0.0 &&
                     bound == -std::numeric_limits<double>::infinity();
          continue;
        }
        ++crossed;
        for (const Segment& seg : segs) {
          ASSERT_LE(seg.tExit, bound) << c.name << ", pixel " << x << "," << y;
        }
      }
    }
    EXPECT_GT(crossed, 50) << c.name;
    if (c.gaps) {
      EXPECT_GT(skipped, 5) << c.name;
    }
  }
  // The eye inside a block: no bound.
  const Camera inside = perspective({1.4, 1.6, 1.3}, {9.0, 1.5, 1.5}, 16, 60.0);
  const WalkSource walk(std::make_shared<const WalkMesh>(blocks), inside, kVisible, SourceOptions{});
  for (int y = 0; y < inside.height(); ++y)
    for (int x = 0; x < inside.width(); ++x)
      ASSERT_EQ(walk.pixelExit(x, y), std::numeric_limits<double>::infinity());
}

// A mesh in random order (tets and vertices shuffled) is walked in a Morton order of its
// own: the walk reorders it, reports the mesh's own tet indices (checked against the
// projection backend's tet by tet) and renders the image of the ordered mesh.
TEST(WalkSource, ReordersAShuffledMeshAndReportsTheMeshsTets) {
  const TetMesh ordered = gridMesh({20, 20, 20}, {0, 0, 0});
  const TetMesh shuffled = testing::shuffledMesh(ordered, 3);
  EXPECT_FALSE(WalkMesh(ordered).reordered());
  EXPECT_TRUE(WalkMesh(shuffled).reordered());
  // One copy of the mesh: beside it the walk holds 16 bytes a tet of neighbour codes and
  // one of shape flags; only a reordered mesh adds its own tets, vertices and numbering.
  const auto arrays = [](const TetMesh& m) {
    std::map<std::string, uint64_t> named;
    for (const auto& [name, bytes] : WalkMesh(m).memory()) named[name] = bytes;
    return named;
  };
  const auto plain = arrays(ordered), sorted = arrays(shuffled);
  const uint64_t n = ordered.tetCount(), nv = ordered.vertexCount();
  EXPECT_EQ(plain, (std::map<std::string, uint64_t>{{"walk_neighbours", 16 * n}, {"walk_shape", n}}));
  EXPECT_EQ(sorted.at("walk_tets"), 16 * n);
  EXPECT_EQ(sorted.at("walk_vertices"), 32 * nv);
  EXPECT_EQ(sorted.at("walk_order"), 8 * n);
  const Camera camera = perspective({-12.0, 7.3, 25.7}, {9.5, 9.5, 9.5}, 24, 40.0);
  expectSameSegments(shuffled, camera, kVisible);
  const Integrator integ = makeIntegrator({IntegratorKind::kExact, 8, 2.0, 128}, kVisible);
  const auto a = makeSegmentSource(BackendKind::kWalk, shuffled, camera, kVisible);
  const auto b = makeSegmentSource(BackendKind::kWalk, ordered, camera, kVisible);
  EXPECT_TRUE(testing::imagesWithin(render(camera, *a, integ, RenderSettings{}),
                                    render(camera, *b, integ, RenderSettings{}), 1e-5, 1e-6));
  // locate() answers in the mesh's numbering too: the tets it names hold the point.
  const glm::dvec3 q(4.3, 5.6, 7.45);
  const WalkSource walk(std::make_shared<const WalkMesh>(shuffled), camera, kVisible, {});
  const auto held = walk.locate(q);
  ASSERT_FALSE(held.empty());
  for (const uint32_t t : held) {
    const auto p = shuffled.tetPoints(t);
    glm::dvec3 lo = p[0], hi = p[0];
    for (const auto& v : p) lo = glm::min(lo, v), hi = glm::max(hi, v);
    EXPECT_TRUE(glm::all(glm::lessThanEqual(lo, q)) && glm::all(glm::lessThanEqual(q, hi))) << t;
  }
}

TEST(WalkSource, LocatesTheTetsThatHoldAPoint) {
  const TetMesh mesh = gridMesh({4, 4, 4}, {0, 0, 0});
  const auto walkMesh = std::make_shared<const WalkMesh>(mesh);
  const WalkSource walk(walkMesh, perspective({-5, 1, 1}, {1, 1, 1}, 4), kVisible, {});
  // A cell interior point: held by one tet; a grid vertex in the middle: by every tet
  // around it (alt5: 2 cells × … ; at least the 8 cells' corners' tets).
  EXPECT_GE(walk.locate({1.3, 1.6, 1.45}).size(), 1u);
  EXPECT_GE(walk.locate({1.0, 1.0, 1.0}).size(), 8u);
  EXPECT_TRUE(walk.locate({-0.5, 1.0, 1.0}).empty());
  EXPECT_TRUE(walk.locate({1.0, 7.0, 1.0}).empty());
}

// Three tets on one face overlap: their crossings overlap along a ray, which no walk
// through faces can order. The walk refuses the mesh with a clear message instead of
// drawing a wrong image; the list backends render it.
TEST(WalkSource, RefusesAFaceHeldByThreeTets) {
  std::vector<glm::dvec3> points{{0, 0, 0},     {1, 0, 0},      {0, 1, 0},
                                 {0.3, 0.3, 1}, {0.3, 0.3, -1}, {0.2, 0.2, 0.8}};
  std::vector<Tet> tets{{0, 1, 2, 3}, {0, 1, 2, 4}, {0, 1, 2, 5}};
  const TetMesh mesh(points, tets, std::vector<double>(points.size(), 0.5));
  const Camera camera = perspective({0.3, 0.25, -3.0}, {0.3, 0.25, 0.0}, 12, 20.0);
  try {
    makeSegmentSource(BackendKind::kWalk, mesh, camera, kVisible);
    FAIL() << "the walk accepted a non-manifold face";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1 faces are held by more than two tets"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("vertices 0,1,2, by 3 tets"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(makeSegmentSource(BackendKind::kProjection, mesh, camera, kVisible));
}

TEST(WalkSource, StopsAtEarlyTerminationWithTheSameImage) {
  const TetMesh mesh = gridMesh({8, 8, 8}, {0, 0, 0});
  const TransferFunction dense({{0.0, {1, 0.5, 0.2}}, {1.0, {0.2, 0.5, 1}}}, {{0.0, 1.0}});
  const Camera camera = perspective({-6, 3.1, 3.7}, {3.5, 3.5, 3.5}, 32, 40.0);
  const Integrator integ = makeIntegrator({IntegratorKind::kExact, 8, 0.05, 128}, dense);
  const auto walk = makeSegmentSource(BackendKind::kWalk, mesh, camera, dense);
  const auto proj = makeSegmentSource(BackendKind::kProjection, mesh, camera, dense);
  RenderSettings settings;
  TraceStats ws, ps;
  const Image a = render(camera, *walk, integ, settings, &ws);
  const Image b = render(camera, *proj, integ, settings, &ps);
  EXPECT_TRUE(testing::imagesWithin(a, b, 1e-5, 1e-6));
  EXPECT_EQ(ws.abandoned, 0u);
  // Dense enough that every ray stops early: the walk integrates about as many crossings.
  EXPECT_NEAR(double(ws.integrated), double(ps.integrated), 0.01 * double(ps.integrated));
  // The walk never produced a crossing past termination; the list source gathered them all.
  EXPECT_EQ(ws.segments, ws.integrated);
  EXPECT_LT(ws.segments, ps.segments);
  EXPECT_GE(ws.steps, ws.segments);
}

TEST(WalkSource, SameImageWhateverTheThreadCount) {
  const TetMesh mesh = twoBlocks();
  const Camera camera = perspective({-6.0, 1.3, 1.7}, {10.0, 1.6, 1.4}, 40, 25.0);
  const Integrator integ = makeIntegrator({IntegratorKind::kExact, 8, 0.5, 128}, kVisible);
  const auto walk = makeSegmentSource(BackendKind::kWalk, mesh, camera, kVisible);
  Image one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = render(camera, *walk, integ, RenderSettings{});
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = render(camera, *walk, integ, RenderSettings{});
  }
  EXPECT_EQ(one.rgba, two.rgba);
}

// A source built from another view's (the viewer's fast path when only the camera moves)
// renders each new view exactly as a source built from scratch for it: from outside, from
// inside the mesh (the eye's tets are per view) and orthographic.
TEST(WalkSource, SharedTransferFunctionPartGivesTheSameImageForANewView) {
  const TetMesh mesh = twoBlocks();
  const auto walkMesh = std::make_shared<const WalkMesh>(mesh);
  const Camera first = perspective({-6.0, 1.3, 1.7}, {10.0, 1.6, 1.4}, 24, 25.0);
  const WalkSource base(walkMesh, first, kVisible, SourceOptions{});
  const Integrator integ = makeIntegrator({IntegratorKind::kExact, 8, 0.5, 128}, kVisible);
  CameraSpec ortho = perspective({3.5, 9.0, 1.5}, {3.5, 1.5, 1.5}, 24, 25.0).spec();
  ortho.up = {0, 0, 1};
  ortho.orthographic = true;
  ortho.heightWorld = 5.0;
  for (const Camera& next : {perspective({12.0, -4.0, 6.0}, {3.5, 1.5, 1.5}, 24, 30.0),
                             perspective({1.4, 1.6, 1.3}, {9.0, 1.5, 1.5}, 24, 60.0),  // inside
                             Camera(ortho)}) {
    const WalkSource shared(base, next);
    const WalkSource fresh(walkMesh, next, kVisible, SourceOptions{});
    TraceStats a, b;
    const Image one = render(next, shared, integ, RenderSettings{}, &a);
    const Image two = render(next, fresh, integ, RenderSettings{}, &b);
    EXPECT_EQ(one.rgba, two.rgba);
    EXPECT_EQ(a.segments, b.segments);
    EXPECT_GT(a.segments, 0u);
    EXPECT_EQ(shared.stats().tetsKept, fresh.stats().tetsKept);
  }
}

// The walk decides each tet's visibility from classes of its vertices' scalars (one pass
// over the vertices per transfer function); it must cull exactly what every backend's
// cull (contributingTets: occupiesSpace, opacityReaches) culls. Scalars on a few values,
// transfer functions with knots on those very values, steps (two knots at one value), zero
// runs, and scalars so large that a sum of four overflows (opacityReaches: invisible).
TEST(WalkSource, CullsExactlyWhatEveryBackendCulls) {
  const GridDims d{7, 6, 5};
  auto points = regularGridPoints(d, {0, 0, 0}, {1, 1, 1});
  std::vector<double> scalars(points.size());
  std::mt19937 rng(19);
  for (size_t i = 0; i < scalars.size(); ++i) scalars[i] = double(rng() % 9) * 0.5;
  for (size_t i = 0; i < scalars.size(); ++i)
    if (rng() % 6 == 0) scalars[i] = rng() % 2 ? 1.6e308 : -1.6e308;
  const TetMesh mesh = gridToTetMesh(d, std::move(points), std::move(scalars), GridSplit::kAlt5);
  const Camera camera = perspective({-6.0, 1.3, 1.7}, {3.0, 2.5, 2.0}, 8, 40.0);
  int differentKept = 0;
  for (int round = 0; round < 300; ++round) {
    std::vector<OpacityKnot> opacity;
    const int knots = 1 + int(rng() % 6);
    double at = double(rng() % 9) * 0.5 - 1.0;
    for (int k = 0; k < knots; ++k) {
      opacity.push_back({at, rng() % 3 == 0 ? 0.0 : 0.25 * double(rng() % 5)});
      at += double(rng() % 3) * 0.5;  // 0: a step
    }
    if (round % 50 == 0) opacity = {{-1e308, 0.0}, {1e308, 1.0}};
    const TransferFunction tf({{0.0, {1, 1, 1}}}, opacity);
    SourceStats expected;
    const size_t kept = contributingTets(mesh, tf, true, expected).size();
    const auto walk = makeSegmentSource(BackendKind::kWalk, mesh, camera, tf);
    const SourceStats& got = walk->stats();
    ASSERT_EQ(got.tetsKept, kept) << "round " << round;
    ASSERT_EQ(got.tetsCulledOpacity, expected.tetsCulledOpacity) << "round " << round;
    ASSERT_EQ(got.tetsCulledDegenerate, expected.tetsCulledDegenerate) << "round " << round;
    differentKept += kept > 0 && kept < mesh.tetCount();
  }
  EXPECT_GT(differentKept, 100) << "the transfer functions cull some tets and keep others";
}

}  // namespace
}  // namespace tet
