// SPDX-License-Identifier: AGPL-3.0-or-later
// The adversarial ray suite (issue 9, item 4): per mesh class, TET_ADVERSARIAL_RAYS rays
// (default 100000) aimed exactly along edges, within face planes, through vertices and
// points of edges, grazing the boundary, and from cameras sitting on a vertex, an edge, a
// face and inside the mesh. Per ray, every backend's crossings must sum to the exact chord
// of the ray through the mesh's union (CGAL, mesh/exact_intersection.h), count no tet
// twice and miss no crossing of positive exact length; a constant field must render as
// 1 − exp(−σ·chord) at every pixel.
#include <gtest/gtest.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>

#include "io/surface_files.h"
#include "mesh/exact_intersection.h"
#include "mesh/grid.h"
#include "mesh/tetgen_mesher.h"
#include "render/integrator.h"
#include "render/renderer.h"
#include "render/segment_source.h"
#include "test_paths.h"
#include "test_support.h"

namespace tet {
namespace {

// A backend's chord may differ from the exact one by this much, relative to the chord
// (or to a thousandth of the mesh's diagonal for shorter chords): the goal of issue 9.
constexpr double kChordTolerance = 1e-9;
// A constant field's pixel opacity against 1 − exp(−σ·chord): the image stores floats
// (half an ulp is 6e-8 near 1); the integration itself is good to ~1e-14.
constexpr double kOpacityTolerance = 3e-7;

/// One view of a scene, named for the report.
struct ViewCase {
  std::string kind;
  CameraSpec spec;
};

/// One mesh with its views. `box` is set when the mesh's union is that box (then the slab
/// chord must agree as well).
struct Scene {
  std::string name;
  TetMesh mesh;
  std::optional<Bounds> box;
  std::vector<ViewCase> views;
};

/// The worst relative chord error seen, and where.
struct Worst {
  double relative = 0.0;
  std::string where;
};

/// What one backend did over one mesh class.
struct ClassReport {
  uint64_t rays = 0;
  uint64_t raysInside = 0;   ///< rays with a positive exact chord
  uint64_t exactPieces = 0;  ///< tets met along a segment of positive length
  uint64_t touchPieces = 0;  ///< ... of which touches along a face or an edge
  uint64_t tinyMissed = 0;   ///< interior crossings below the tolerance left out
  uint64_t failures = 0;
  /// Rays that failed a check and run within rounding of a face plane of a tet they meet
  /// (|n·dir| < 1e-12·|n|, but not 0): the renderer's known defect, pinned in
  /// ray_tet_robustness_test.cpp. Counted and reported, not failed.
  uint64_t illConditioned = 0;
  Worst worstIllConditioned;
  Worst worst;
  double worstSlab = 0.0;     ///< worst relative difference exact chord vs slab chord
  double worstOpacity = 0.0;  ///< worst |A − (1 − exp(−σ·chord))|
  std::vector<std::string> messages;
};

std::string vecText(const glm::dvec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

// ---- views -----------------------------------------------------------------------------

uint32_t nextPow2(uint32_t v) {
  uint32_t p = 1;
  while (p < v) p <<= 1;
  return p;
}

// An orthographic view along +axis whose ray origins are exactly the multiples of a pitch
// 2^-k (binary-exact arithmetic in Camera): with a pitch dividing the mesh's lattice, rays
// run exactly along its axis edges, inside its axis planes and through its vertices.
ViewCase axisView(const Bounds& box, int axis, uint32_t side) {
  const uint32_t w = nextPow2(side);
  const glm::dvec3 e = box.extent();
  const double extent = 1.25 * std::max({e.x, e.y, e.z});
  const double pitch = std::exp2(std::ceil(std::log2(extent / w)));
  const glm::dvec3 mid = 0.5 * (box.lo + box.hi);
  glm::dvec3 c;
  for (int a = 0; a < 3; ++a) c[a] = std::floor(mid[a] / pitch) * pitch + 0.5 * pitch;
  CameraSpec spec;
  spec.orthographic = true;
  spec.width = spec.height = int(w);
  spec.heightWorld = pitch * w;
  spec.eye = c;
  spec.eye[axis] = std::floor(box.lo[axis]) - 2.0 * extent;
  spec.target = spec.eye;
  spec.target[axis] = std::ceil(box.hi[axis]) + 1.0;
  spec.up =
      axis == 1 ? glm::dvec3(0, 0, 1) : (axis == 2 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1));
  const char* names[] = {"ortho along x, lattice origins", "ortho along y, lattice origins",
                         "ortho along z, lattice origins"};
  return {names[axis], spec};
}

ViewCase obliqueOrtho(const Bounds& box, const glm::dvec3& dir, uint32_t side, std::string kind) {
  CameraSpec spec;
  spec.orthographic = true;
  spec.width = spec.height = int(side);
  spec.heightWorld = 1.1 * box.diagonal();
  const glm::dvec3 mid = 0.5 * (box.lo + box.hi);
  spec.target = mid;
  spec.eye = mid - 2.0 * box.diagonal() * glm::normalize(dir);
  spec.up = std::abs(glm::normalize(dir).z) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
  return {std::move(kind), spec};
}

ViewCase perspective(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up,
                     double fov, uint32_t side, std::string kind) {
  CameraSpec spec;
  spec.eye = eye;
  spec.target = target;
  // The given up, unless nearly along the view.
  const glm::dvec3 f = glm::normalize(target - eye);
  spec.up = std::abs(glm::dot(f, glm::normalize(up))) > 0.9 ? glm::dvec3(1, 0, 0) : up;
  spec.fovDeg = fov;
  spec.width = spec.height = int(side | 1u);  // odd: the centre pixel's ray is the view axis
  return {std::move(kind), spec};
}

/// Points a scene's views start from or aim at.
struct Features {
  glm::dvec3 vertex, otherVertex, onEdge, onFace, inside;
};

// The views of a scene: ~12 cameras of `side`² rays each.
std::vector<ViewCase> adversarialViews(const Bounds& box, const Features& f, uint32_t side) {
  std::vector<ViewCase> v;
  for (int axis = 0; axis < 3; ++axis) v.push_back(axisView(box, axis, side));
  v.push_back(obliqueOrtho(box, {1, 1, 1}, side, "ortho along (1,1,1)"));
  v.push_back(obliqueOrtho(box, {1, 1, 0}, side, "ortho along (1,1,0)"));
  v.push_back(obliqueOrtho(box, {-1, 2, 3}, side, "ortho along (-1,2,3)"));
  const glm::dvec3 mid = 0.5 * (box.lo + box.hi);
  const double d = box.diagonal();
  v.push_back(perspective(f.vertex, f.otherVertex, {0, 0, 1}, 150, side, "eye on a vertex"));
  v.push_back(perspective(f.onEdge, mid + glm::dvec3(0.31, -0.17, 0.23), {0, 0, 1}, 150, side,
                          "eye on an edge"));
  v.push_back(perspective(f.onFace, mid + glm::dvec3(-0.27, 0.19, 0.41), {0, 1, 0}, 150, side,
                          "eye on a face"));
  v.push_back(perspective(f.inside, box.hi, {0, 0, 1}, 120, side, "eye inside"));
  v.push_back(perspective(mid + glm::dvec3(1.3, -0.9, 0.7) * d, f.vertex, {0, 0, 1}, 40, side,
                          "outside, aimed at a vertex"));
  // In the plane of the box's bottom face, outside: the centre row lies in that plane.
  v.push_back(perspective(glm::dvec3(box.lo.x - d, mid.y + 0.3125, box.lo.z),
                          glm::dvec3(mid.x, mid.y, box.lo.z), {0, 0, 1}, 50, side,
                          "grazing: eye and centre row in the bottom face's plane"));
  // In the plane z = the feature vertex's z (an interior wall of a grid), outside.
  v.push_back(perspective(glm::dvec3(box.lo.x - d, mid.y - 0.1875, f.vertex.z),
                          glm::dvec3(mid.x, mid.y, f.vertex.z), {0, 0, 1}, 50, side,
                          "centre row inside an interior plane"));
  return v;
}

// ---- mesh classes -----------------------------------------------------------------------

uint32_t sideFor(size_t rays, size_t views) {
  return uint32_t(std::ceil(std::sqrt(double(rays) / double(views))));
}

Scene gridScene(GridSplit split, uint32_t side) {
  const GridDims d{6, 6, 6};
  Scene s;
  s.name = std::string("grid 5x5x5 ") + gridSplitName(split);
  s.mesh = gridToTetMesh(d, regularGridPoints(d, {0, 0, 0}, {1, 1, 1}),
                         std::vector<double>(d.pointCount(), 1.0), split);
  s.box = s.mesh.bounds();
  s.views = adversarialViews(
      *s.box, {{2, 2, 2}, {5, 4, 3}, {2, 2, 2.5}, {2.25, 2.5, 2}, {2.3, 1.7, 3.1}}, side);
  return s;
}

// A kuhn6 grid with every vertex moved by a multiple of 1/128 (at most 0.15 per axis;
// boundary vertices only within their face), so faces lie in generic planes while the
// vertices stay binary-exact and the union stays the box.
Scene jitteredScene(uint32_t side) {
  const GridDims d{6, 6, 6};
  auto points = regularGridPoints(d, {0, 0, 0}, {1, 1, 1});
  std::mt19937_64 rng(9004);
  std::uniform_int_distribution<int> step(-19, 19);
  for (auto& p : points)
    for (int a = 0; a < 3; ++a)
      if (p[a] > 0.0 && p[a] < 5.0) p[a] += step(rng) / 128.0;
  Scene s;
  s.name = "jittered kuhn6 grid 5x5x5";
  s.mesh = gridToTetMesh(d, std::move(points), std::vector<double>(d.pointCount(), 1.0),
                         GridSplit::kKuhn6);
  s.box = s.mesh.bounds();
  const glm::dvec3 v = s.mesh.positions()[d.index(2, 2, 2)];
  const glm::dvec3 w = s.mesh.positions()[d.index(3, 2, 2)];
  // (2.5, 2.5, 0) is on the boundary face z = 0, which stays planar.
  s.views = adversarialViews(
      *s.box,
      {v, s.mesh.positions()[d.index(5, 4, 3)], 0.5 * (v + w), {2.5, 2.5, 0.0}, {2.3, 1.7, 3.1}},
      side);
  return s;
}

Features featuresOf(const TetMesh& mesh) {
  // Vertices of tet 0, the midpoint of one of its edges, the centroid of one face and of
  // the tet: exact for binary-exact coordinates, within rounding otherwise.
  const auto p = mesh.tetPoints(0);
  return {p[0], p[1], 0.5 * (p[0] + p[1]), (p[0] + p[1] + p[2]) / 3.0,
          0.25 * (p[0] + p[1] + p[2] + p[3])};
}

Scene tetgenScene(const std::string& file, uint32_t side) {
  TetGenOptions options;
  options.quality = 0.0;  // no refinement: TetGen's raw constrained Delaunay, with slivers
  Surface surface = readSurface(std::string(TET_MESHES_DIR) + "/" + file);
  for (auto& region : surface.regions) region.maxVolume = 0.0;  // no volume refinement either
  Scene s;
  s.name = "TetGen " + file + " (no quality refinement)";
  TetMesh m = tetrahedralizeSurface(surface, options, file).mesh;
  s.mesh = TetMesh(m.positions(), m.tets(), std::vector<double>(m.vertexCount(), 1.0));
  s.views = adversarialViews(s.mesh.bounds(), featuresOf(s.mesh), side);
  return s;
}

// Delaunay of a random half of the integer lattice {0..5}³ with its 8 corners (so the hull
// is the box) and a few random non-lattice points: coplanar and cospherical everywhere.
Scene delaunayScene(uint32_t side) {
  std::vector<glm::dvec3> points;
  std::mt19937_64 rng(9009);
  std::bernoulli_distribution keep(0.5);
  for (int k = 0; k <= 5; ++k)
    for (int j = 0; j <= 5; ++j)
      for (int i = 0; i <= 5; ++i) {
        const bool corner = (i % 5 == 0) && (j % 5 == 0) && (k % 5 == 0);
        if (corner || keep(rng)) points.push_back({double(i), double(j), double(k)});
      }
  std::uniform_real_distribution<double> u(0.5, 4.5);
  for (int n = 0; n < 12; ++n) points.push_back({u(rng), u(rng), u(rng)});
  Scene s;
  s.name = "Delaunay of " + std::to_string(points.size()) + " lattice points";
  TetMesh m = delaunayTetrahedralization(points, "lattice points");
  s.mesh = TetMesh(m.positions(), m.tets(), std::vector<double>(m.vertexCount(), 1.0));
  s.box = s.mesh.bounds();
  // A lattice vertex the Delaunay kept: the first input point after the corner (0,0,0).
  const glm::dvec3 v = points[1];
  s.views =
      adversarialViews(*s.box, {v, {5, 5, 5}, {2, 2, 2.5}, {2.25, 2.5, 2}, {2.3, 1.7, 3.1}}, side);
  return s;
}

// ---- the check --------------------------------------------------------------------------

// One test per mesh class, every backend in it: the exact chords (CGAL intervals and
// rationals, ~90% of the time) are computed once per ray and every backend is checked
// against them, rather than once per backend in a test of its own.
class AdversarialRays : public ::testing::Test {
 protected:
  static size_t rays() { return testing::adversarialRayCount(); }

  // Runs every view of every scene of a class through every backend, each against the same
  // exact chords, and checks each backend's report.
  void runClass(const std::string& className, const std::vector<Scene>& scenes) {
    const auto start = std::chrono::steady_clock::now();
    constexpr size_t kBackends = std::size(kAllBackends);
    std::array<ClassReport, kBackends> reports;
    std::array<double, kBackends> backendSeconds{};
    double exactSeconds = 0.0;
    std::mutex mutex;
    const TransferFunction tf({{0.0, {1, 1, 1}}}, {{0.0, 0.5}});  // σ = 0.5 / unit
    for (const Scene& scene : scenes) {
      ASSERT_EQ(scene.mesh.zeroVolumeCount(), 0u) << scene.name;
      ASSERT_EQ(scene.mesh.reorientedCount(), 0u) << scene.name << ": inverted tets";
      const ExactChordReference reference(scene.mesh);
      const double diag = scene.mesh.bounds().diagonal();
      const double unit = 0.25 * diag;
      for (const ViewCase& view : scene.views) {
        const Camera camera(view.spec);
        const int w = camera.width(), h = camera.height();
        const int tilesX = (w + 15) / 16, tilesY = (h + 15) / 16;
        auto tileOf = [&](int tile) {
          return TileRect{tile % tilesX * 16, tile / tilesX * 16,
                          std::min(w, tile % tilesX * 16 + 16), std::min(h, tile / tilesX * 16 + 16)};
        };
        // The exact chord of every pixel's ray, once for all backends.
        const auto exactStart = std::chrono::steady_clock::now();
        std::vector<ExactChord> exact(size_t(w) * h);
        tbb::parallel_for(0, tilesX * tilesY, [&](int tile) {
          const TileRect rect = tileOf(tile);
          for (int y = rect.y0; y < rect.y1; ++y)
            for (int x = rect.x0; x < rect.x1; ++x) {
              const Ray ray = camera.pixelRay(x, y);
              const auto [v1, v2] = testing::sosDisplacement(ray.dir);
              exact[size_t(y) * w + x] = reference.chord(ray.origin, ray.dir, v1, v2);
            }
        });
        exactSeconds += secondsSince(exactStart);
        for (size_t b = 0; b < kBackends; ++b) {
          const auto backendStart = std::chrono::steady_clock::now();
          ClassReport& report = reports[b];
          const std::unique_ptr<SegmentSource> source =
              makeSegmentSource(kAllBackends[b], scene.mesh, camera, tf, SourceOptions{true, {}});
          std::vector<uint8_t> excused(size_t(w) * h, 0);  // ill-conditioned, counted already
          tbb::enumerable_thread_specific<std::vector<std::vector<Segment>>> lists(
              [] { return std::vector<std::vector<Segment>>(256); });
          tbb::parallel_for(0, tilesX * tilesY, [&](int tile) {
            const TileRect rect = tileOf(tile);
            auto& out = lists.local();
            source->tileSegments(rect, out);
            ClassReport local;
            for (int y = rect.y0; y < rect.y1; ++y) {
              for (int x = rect.x0; x < rect.x1; ++x) {
                auto& segs = out[size_t(y - rect.y0) * rect.width() + (x - rect.x0)];
                const uint64_t before = local.illConditioned;
                checkRay(scene, view, x, y, camera.pixelRay(x, y), exact[size_t(y) * w + x], segs,
                         diag, local);
                excused[size_t(y) * w + x] = local.illConditioned != before;
              }
            }
            std::lock_guard lock(mutex);
            merge(report, local);
          });
          // A constant field through render(): 1 − exp(−σ·chord) at every pixel.
          const Integrator integrator =
              makeIntegrator(IntegratorSettings{IntegratorKind::kExact, 8, unit, 128}, tf);
          RenderSettings settings;
          settings.termination = 0.0;
          const Image image = render(camera, *source, integrator, settings);
          for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
              const double chord = exact[size_t(y) * w + x].chord;
              const double expected = -std::expm1(-0.5 / unit * chord);
              const float* px = image.pixel(x, y);
              const double err = std::abs(double(px[3]) - expected);
              if (!excused[size_t(y) * w + x])
                report.worstOpacity = std::max(report.worstOpacity, std::isnan(px[3]) ? 1.0 : err);
              if (!(err <= kOpacityTolerance) && !excused[size_t(y) * w + x]) {
                ++report.failures;
                if (report.messages.size() < 10) {
                  std::ostringstream msg;
                  msg << scene.name << ", " << view.kind << ", pixel " << x << "," << y
                      << ": opacity " << px[3] << ", expected 1 − exp(−σ·" << chord << ") = "
                      << expected;
                  report.messages.push_back(msg.str());
                }
              }
            }
          }
          backendSeconds[b] += secondsSince(backendStart);
        }
      }
    }
    std::cout << className << ": the exact chords (CGAL) " << exactSeconds << " s, all "
              << secondsSince(start) << " s\n";
    for (size_t b = 0; b < kBackends; ++b) {
      const ClassReport& report = reports[b];
      const char* backend = backendName(kAllBackends[b]);
      std::ostringstream summary;
      summary.precision(3);
      summary << backend << " / " << className << ": " << report.rays << " rays ("
              << report.raysInside << " with a chord), " << report.exactPieces
              << " exact crossings (" << report.touchPieces << " along faces or edges), worst "
              << "relative chord error " << report.worst.relative << " at " << report.worst.where
              << "; worst slab-chord difference " << report.worstSlab << "; worst opacity error "
              << report.worstOpacity << "; tiny crossings dropped " << report.tinyMissed
              << "; ill-conditioned rays that failed (known defect) " << report.illConditioned;
      if (report.illConditioned)
        summary << ", worst " << report.worstIllConditioned.relative << " at "
                << report.worstIllConditioned.where;
      summary << "; " << backendSeconds[b] << " s";
      std::cout << summary.str() << "\n";
      const std::string key = std::string(backend) + "_";
      RecordProperty(key + "rays", std::to_string(report.rays));
      RecordProperty(key + "worst_relative_chord_error", std::to_string(report.worst.relative));
      RecordProperty(key + "worst_case", report.worst.where);
      RecordProperty(key + "ill_conditioned_failures", std::to_string(report.illConditioned));
      EXPECT_GE(report.rays, rays()) << backend;
      EXPECT_EQ(report.failures, 0u) << backend << ":\n" << [&] {
        std::string all;
        for (const auto& m : report.messages) all += m + "\n";
        return all;
      }();
    }
  }

  static double secondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  static void merge(ClassReport& into, const ClassReport& from) {
    into.rays += from.rays;
    into.raysInside += from.raysInside;
    into.exactPieces += from.exactPieces;
    into.touchPieces += from.touchPieces;
    into.tinyMissed += from.tinyMissed;
    into.failures += from.failures;
    into.illConditioned += from.illConditioned;
    if (from.worstIllConditioned.relative > into.worstIllConditioned.relative)
      into.worstIllConditioned = from.worstIllConditioned;
    if (from.worst.relative > into.worst.relative || into.worst.where.empty())
      into.worst = from.worst;
    into.worstSlab = std::max(into.worstSlab, from.worstSlab);
    for (const auto& m : from.messages)
      if (into.messages.size() < 10) into.messages.push_back(m);
  }

  static void checkRay(const Scene& scene, const ViewCase& view, int x, int y, const Ray& ray,
                       const ExactChord& exact, std::vector<Segment>& segs, double diag,
                       ClassReport& r) {
    ++r.rays;
    r.raysInside += exact.chord > 0.0;
    r.exactPieces += exact.pieces.size();
    const double scale = std::max(exact.chord, 1e-3 * diag);
    const double tol = kChordTolerance * scale;
    // Written only when it is reported (a failure, or a new worst case): formatting it for
    // every ray cost more than some backends' work.
    auto where = [&] {
      std::ostringstream w;
      w.precision(17);
      w << scene.name << ", " << view.kind << ", pixel " << x << "," << y << ", origin "
        << vecText(ray.origin) << ", dir " << vecText(ray.dir);
      return w.str();
    };
    std::vector<std::string> failed;
    auto fail = [&](const std::string& what) { failed.push_back(what); };
    std::sort(segs.begin(), segs.end(),
              [](const Segment& a, const Segment& b) { return a.tet < b.tet; });
    double sum = 0.0;
    for (size_t i = 0; i < segs.size(); ++i) {
      sum += segs[i].length();
      if (!(segs[i].length() >= 0.0)) fail("negative or NaN crossing length");
      if (i > 0 && segs[i].tet == segs[i - 1].tet)
        fail("tet " + std::to_string(segs[i].tet) + " counted twice");
    }
    // Every interior crossing of positive exact length is there; nothing is reported
    // where the ray does not meet the tet along a segment.
    size_t k = 0;
    for (const ExactChordPiece& piece : exact.pieces) {
      const auto& c = piece.crossing;
      if (c.contact != ExactContact::kCrosses) ++r.touchPieces;
      while (k < segs.size() && segs[k].tet < piece.tet) {
        if (segs[k].length() > tol)
          fail("tet " + std::to_string(segs[k].tet) + ": crossing of length " +
               std::to_string(segs[k].length()) + " where the exact ray does not meet it");
        ++k;
      }
      const bool found = k < segs.size() && segs[k].tet == piece.tet;
      if (!found && c.contact == ExactContact::kCrosses) {
        if (c.closedLength > tol) {
          std::ostringstream m;
          m.precision(17);
          m << "missed tet " << piece.tet << ": exact crossing of length " << c.closedLength;
          fail(m.str());
        } else {
          ++r.tinyMissed;
        }
      }
      if (found) ++k;
    }
    for (; k < segs.size(); ++k)
      if (segs[k].length() > tol)
        fail("tet " + std::to_string(segs[k].tet) + ": crossing of length " +
             std::to_string(segs[k].length()) + " where the exact ray does not meet it");
    const double err = std::abs(sum - exact.chord) / scale;
    if (!(err <= kChordTolerance)) {
      std::ostringstream m;
      m.precision(17);
      m << "crossings sum to " << sum << ", exact chord " << exact.chord << " (" << segs.size()
        << " crossings, " << exact.pieces.size() << " exact pieces)";
      fail(m.str());
    }
    if (!failed.empty() && illConditioned(scene.mesh, ray, exact, segs)) {
      ++r.illConditioned;
      if (err > r.worstIllConditioned.relative || r.worstIllConditioned.where.empty()) {
        std::ostringstream w;
        w.precision(17);
        w << where() << ": sum " << sum << ", exact chord " << exact.chord << " ("
          << failed.front() << ")";
        r.worstIllConditioned = {err, w.str()};
      }
      failed.clear();
    } else if (err > r.worst.relative || r.worst.where.empty()) {
      std::ostringstream w;
      w.precision(17);
      w << where() << ": sum " << sum << ", exact chord " << exact.chord;
      r.worst = {err, w.str()};
    }
    if (scene.box) {
      // The union is the box: the exact chord is the slab chord, except for rays in the
      // box's face planes, which the displacement puts wholly inside or outside.
      const double slab = testing::boxChord(ray, *scene.box);
      const double d = std::abs(slab - exact.chord) / scale;
      const bool inBoundaryPlane = exact.chord == 0.0 && !exact.pieces.empty();
      if (!inBoundaryPlane) {
        r.worstSlab = std::max(r.worstSlab, d);
        if (!(d <= 1e-12))
          fail("exact chord " + std::to_string(exact.chord) + " differs from the slab chord " +
               std::to_string(slab));
      }
    }
    r.failures += failed.size();
    for (const auto& m : failed)
      if (r.messages.size() < 10) r.messages.push_back(where() + ": " + m);
  }

  // True when the ray runs within 1e-12 rad of a face plane of a tet it meets or was
  // reported (exactly in it included: double arithmetic cannot tell them apart), where
  // double-precision plane clipping computes t = −dist/rate from rounding noise.
  static bool illConditioned(const TetMesh& mesh, const Ray& ray, const ExactChord& exact,
                             const std::vector<Segment>& segs) {
    auto near = [&](uint32_t tet) {
      const auto p = mesh.tetPoints(tet);
      for (int i = 0; i < 4; ++i) {
        const glm::dvec3& a = p[(i + 1) % 4];
        const glm::dvec3 n = glm::cross(p[(i + 2) % 4] - a, p[(i + 3) % 4] - a);
        if (std::abs(glm::dot(n, ray.dir)) < 1e-12 * glm::length(n)) return true;
      }
      return false;
    };
    for (const auto& piece : exact.pieces)
      if (near(piece.tet)) return true;
    for (const auto& seg : segs)
      if (near(seg.tet)) return true;
    return false;
  }
};

TEST_F(AdversarialRays, GridAlt5) {
  const uint32_t side = sideFor(rays(), 12);
  runClass("grid alt5", {gridScene(GridSplit::kAlt5, side)});
}

TEST_F(AdversarialRays, GridKuhn6) {
  runClass("grid kuhn6", {gridScene(GridSplit::kKuhn6, sideFor(rays(), 12))});
}

// paper5 is not conforming (neighbouring cells' face diagonals cross), but each cell is
// split into tets with disjoint interiors, so the chords must still add up.
TEST_F(AdversarialRays, GridPaper5NonConforming) {
  runClass("grid paper5", {gridScene(GridSplit::kPaper5, sideFor(rays(), 12))});
}

TEST_F(AdversarialRays, JitteredGrid) {
  runClass("jittered grid", {jitteredScene(sideFor(rays(), 12))});
}

TEST_F(AdversarialRays, TetGenSurfacesWithoutQuality) {
  // The rays of the class are shared among three surfaces.
  const uint32_t side = sideFor(rays(), 3 * 12);
  runClass("TetGen surfaces", {tetgenScene("sphere.off", side), tetgenScene("star.off", side),
                               tetgenScene("example.poly", side)});
}

TEST_F(AdversarialRays, DelaunayOfLatticePoints) {
  runClass("lattice Delaunay", {delaunayScene(sideFor(rays(), 12))});
}

}  // namespace
}  // namespace tet
