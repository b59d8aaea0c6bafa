// SPDX-License-Identifier: AGPL-3.0-or-later
// Every backend (TEST_P) against an independent reference — every tet of the mesh tested with
// the exact CGAL intersection — and against each other; plus the Embree backend's own
// culling. Meshes: structured grids in each split, and a jittered grid.
#include "render/bvh_source.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "mesh/exact_intersection.h"
#include "mesh/neighbours.h"
#include "render/entry_bvh.h"
#include "mesh/grid.h"
#include "render/renderer.h"
#include "render/segment_source.h"

namespace tet {
namespace {

struct MeshCase {
  const char* name;
  GridSplit split;
  double jitter;  // fraction of the spacing each interior point moves by, at most
};

const MeshCase kMeshes[] = {
    {"paper5", GridSplit::kPaper5, 0.0},
    {"alt5", GridSplit::kAlt5, 0.0},
    {"kuhn6", GridSplit::kKuhn6, 0.0},
    {"kuhn6_jittered", GridSplit::kKuhn6, 0.12},
};

// A 6×5×4-point grid with spacing (1, 1.25, 0.75) and a smooth scalar in [0, 1].
TetMesh makeMesh(const MeshCase& c) {
  const GridDims dims{6, 5, 4};
  auto points = regularGridPoints(dims, {0.0, 0.0, 0.0}, {1.0, 1.25, 0.75});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (uint32_t k = 1; k + 1 < dims.nz; ++k)
    for (uint32_t j = 1; j + 1 < dims.ny; ++j)
      for (uint32_t i = 1; i + 1 < dims.nx; ++i)
        points[dims.index(i, j, k)] += c.jitter * glm::dvec3(u(rng), 1.25 * u(rng), 0.75 * u(rng));
  std::vector<double> scalars;
  for (const auto& p : points) scalars.push_back(0.5 + 0.5 * std::sin(p.x + 0.7 * p.y - 0.4 * p.z));
  return gridToTetMesh(dims, std::move(points), std::move(scalars), c.split);
}

// Opacity everywhere: no tet is culled for transparency, so every crossing must be found.
TransferFunction opaqueEverywhere() {
  return TransferFunction({{0.0, {1.0, 0.2, 0.1}}, {1.0, {0.1, 0.3, 1.0}}},
                          {{0.0, 0.3}, {1.0, 0.9}});
}

// Every crossing of every pixel of the camera, from one backend.
std::vector<std::vector<Segment>> allSegments(const SegmentSource& source, const Camera& camera) {
  std::vector<std::vector<Segment>> pixels(size_t(camera.width()) * camera.height());
  std::vector<std::vector<Segment>> tile(16 * 16);
  for (int y0 = 0; y0 < camera.height(); y0 += 16) {
    for (int x0 = 0; x0 < camera.width(); x0 += 16) {
      const TileRect r{x0, y0, std::min(x0 + 16, camera.width()),
                       std::min(y0 + 16, camera.height())};
      source.tileSegments(r, tile);
      for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x)
          pixels[size_t(y) * camera.width() + x] = tile[size_t(y - y0) * r.width() + (x - x0)];
    }
  }
  return pixels;
}

// The exact contact of every tet with `ray` that is not a miss.
std::map<uint32_t, ExactTetIntersection> exactContacts(const TetMesh& mesh, const Ray& ray) {
  std::map<uint32_t, ExactTetIntersection> contacts;
  for (uint32_t t = 0; t < mesh.tetCount(); ++t) {
    const auto p = mesh.tetPoints(t);
    // A cheap, generous slab test first; the exact test decides.
    glm::dvec3 lo = p[0], hi = p[0];
    for (const auto& v : p) lo = glm::min(lo, v), hi = glm::max(hi, v);
    double t0 = 0.0, t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
      const double pad = 1e-9 * (1.0 + std::abs(lo[a]) + std::abs(hi[a]));
      if (ray.dir[a] == 0.0) {
        if (ray.origin[a] < lo[a] - pad || ray.origin[a] > hi[a] + pad) t1 = -1.0;
        continue;
      }
      double ta = (lo[a] - pad - ray.origin[a]) / ray.dir[a];
      double tb = (hi[a] + pad - ray.origin[a]) / ray.dir[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta - 1e-9), t1 = std::min(t1, tb + 1e-9);
    }
    if (t0 > t1) continue;
    const auto e = intersectTetExact(ray.origin, ray.dir, p);
    if (e.contact != ExactContact::kMisses && e.contact != ExactContact::kDegenerate)
      contacts[t] = e;
  }
  return contacts;
}

std::vector<CameraSpec> randomCameras(const TetMesh& mesh, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Bounds& b = mesh.bounds();
  std::vector<CameraSpec> cameras;
  for (int i = 0; i < 3; ++i) {
    CameraSpec c;
    c.target = b.lo + glm::dvec3(u(rng), u(rng), u(rng)) * b.extent();
    c.eye = b.center() + 1.6 * b.diagonal() * glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
    c.up = glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
    c.fovDeg = 35.0 + 20.0 * u(rng);
    c.width = 23;
    c.height = 19;
    cameras.push_back(c);
  }
  // One camera inside the mesh: rays start at t = 0 inside a tet, some tets lie behind.
  CameraSpec inside;
  inside.eye = b.lo + glm::dvec3(0.37, 0.52, 0.41) * b.extent();
  inside.target = inside.eye + glm::dvec3(0.3, -0.2, 1.0);
  inside.fovDeg = 100.0;
  inside.width = inside.height = 21;
  cameras.push_back(inside);
  // One orthographic camera.
  CameraSpec ortho;
  ortho.eye = b.center() + glm::dvec3(-3.0, 2.0, 10.0);
  ortho.target = b.center();
  ortho.orthographic = true;
  ortho.heightWorld = 0.8 * b.diagonal();
  ortho.width = ortho.height = 20;
  cameras.push_back(ortho);
  return cameras;
}

class SegmentSourceTest : public testing::TestWithParam<BackendKind> {};

// Crossing sets equal to the exact reference's, up to zero-length touches; lengths to 1e-9.
TEST_P(SegmentSourceTest, FindsExactlyTheSegmentsOfTheExactReference) {
  const TransferFunction tf = opaqueEverywhere();
  uint64_t rays = 0, crossings = 0;
  for (const MeshCase& mc : kMeshes) {
    const TetMesh mesh = makeMesh(mc);
    for (const CameraSpec& spec : randomCameras(mesh, 42)) {
      const Camera camera(spec);
      const auto source = makeSegmentSource(GetParam(), mesh, camera, tf);
      const auto pixels = allSegments(*source, camera);
      for (int y = 0; y < camera.height(); ++y) {
        for (int x = 0; x < camera.width(); ++x) {
          const Ray ray = camera.pixelRay(x, y);
          const auto exact = exactContacts(mesh, ray);
          const auto& found = pixels[size_t(y) * camera.width() + x];
          const double scale = 1.0 + glm::length(ray.origin) + mesh.bounds().diagonal();
          std::map<uint32_t, const Segment*> byTet;
          for (const Segment& s : found) {
            EXPECT_TRUE(byTet.emplace(s.tet, &s).second)
                << mc.name << " pixel " << x << "," << y << ": tet " << s.tet << " twice";
            const auto e = exact.find(s.tet);
            ASSERT_NE(e, exact.end()) << mc.name << " pixel " << x << "," << y << ": tet " << s.tet
                                      << " found but the exact test says it misses";
            if (e->second.crosses()) {
              EXPECT_NEAR(s.tEnter, e->second.tEnter, 1e-9 * scale);
              EXPECT_NEAR(s.tExit, e->second.tExit, 1e-9 * scale);
            } else {
              // A touch along a face the watertight rule gave to this tet: no volume.
              EXPECT_NE(e->second.contact, ExactContact::kTouchesPoint);
            }
          }
          for (const auto& [tet, e] : exact) {
            if (e.crosses() && e.tLength > 1e-9 * scale) {
              EXPECT_TRUE(byTet.count(tet)) << mc.name << " pixel " << x << "," << y
                                            << ": missed tet " << tet << " of length " << e.tLength;
            }
            if (e.crosses()) ++crossings;
          }
          ++rays;
        }
      }
    }
  }
  EXPECT_GT(crossings, rays);  // most rays cross several tets
}

// Total crossing length along a ray equals the exact chord through the mesh, so a ray through
// shared vertices or shared edges counts each piece of its path once. The direction is
// (1,1,1)/√3 or (1,1,0)/√2 rounded, but with equal components, so the ray passes exactly
// through grid points (i,i,i) or grid edges x = y = i.
struct ChordCase {
  const char* what;
  GridSplit split;
  glm::dvec3 eye, target;
  double chord;
};

TEST_P(SegmentSourceTest, RaysThroughSharedVerticesAndEdgesAreCountedOnce) {
  const double z0 = 1.25;
  const ChordCase cases[] = {
      // alt5 has no tet edge along (1,1,1): the ray pierces the vertices (i,i,i).
      {"alt5 through shared vertices",
       GridSplit::kAlt5,
       {-1, -1, -1},
       {0, 0, 0},
       4 * std::sqrt(3.0)},
      // kuhn6's body diagonals are tet edges: the ray runs along shared edges.
      {"kuhn6 along shared edges", GridSplit::kKuhn6, {-1, -1, -1}, {0, 0, 0}, 4 * std::sqrt(3.0)},
      // Along (1,1,0) at z = 1.25 the ray pierces the z-edges x = y = i.
      {"alt5 through shared edges", GridSplit::kAlt5, {-1, -1, z0}, {0, 0, z0}, 4 * std::sqrt(2.0)},
      {"kuhn6 through shared edges",
       GridSplit::kKuhn6,
       {-1, -1, z0},
       {0, 0, z0},
       4 * std::sqrt(2.0)},
  };
  const TransferFunction tf = opaqueEverywhere();
  for (const ChordCase& c : cases) {
    const GridDims dims{5, 5, 5};
    auto points = regularGridPoints(dims, {0, 0, 0}, {1, 1, 1});
    std::vector<double> scalars(points.size(), 0.5);
    const TetMesh mesh = gridToTetMesh(dims, std::move(points), std::move(scalars), c.split);
    CameraSpec spec;
    spec.eye = c.eye;
    spec.target = c.target;
    spec.up = {0, 0, 1};
    spec.width = spec.height = 1;
    const Camera camera(spec);
    const Ray ray = camera.pixelRay(0, 0);
    ASSERT_EQ(ray.dir.x, ray.dir.y);
    const auto source = makeSegmentSource(GetParam(), mesh, camera, tf);
    const auto pixels = allSegments(*source, camera);
    double total = 0.0;
    std::map<uint32_t, int> seen;
    for (const Segment& s : pixels[0]) total += s.length(), ++seen[s.tet];
    for (const auto& [tet, n] : seen) EXPECT_EQ(n, 1) << c.what << ": tet " << tet;
    EXPECT_NEAR(total, c.chord, 1e-12) << c.what << ": " << pixels[0].size() << " crossings";
    // The exact reference agrees on the chord: the sum of the exact interior crossings.
    double exactTotal = 0.0;
    for (const auto& [tet, e] : exactContacts(mesh, ray))
      if (e.crosses()) exactTotal += e.tLength;
    if (c.split == GridSplit::kAlt5) {
      EXPECT_NEAR(exactTotal, c.chord, 1e-12) << c.what;
    }
  }
}

// Culling leaves out what cannot contribute and never changes the image.
TEST_P(SegmentSourceTest, CullingNeverChangesTheImage) {
  const TetMesh mesh = makeMesh(kMeshes[3]);
  // Transparent below s = 0.45: part of the mesh is invisible.
  const TransferFunction tf({{0.0, {1.0, 0.5, 0.0}}, {1.0, {0.0, 0.5, 1.0}}},
                            {{0.0, 0.0}, {0.45, 0.0}, {0.6, 0.7}, {1.0, 0.4}});
  CameraSpec spec;
  spec.eye = mesh.bounds().center() + glm::dvec3(1.0, 1.5, 9.0);
  spec.target = mesh.bounds().lo + glm::dvec3(1.5, 1.5, 1.0);  // zoomed on one corner
  spec.fovDeg = 25.0;
  spec.width = 40;
  spec.height = 32;
  const Camera camera(spec);
  const Integrator integ = makeIntegrator({IntegratorKind::kSamples, 8, 0.5}, tf);
  const auto culled = makeSegmentSource(GetParam(), mesh, camera, tf, SourceOptions{true, {}});
  const auto all = makeSegmentSource(GetParam(), mesh, camera, tf, SourceOptions{false, {}});
  EXPECT_GT(culled->stats().tetsCulledOpacity, 0u);
  // A walk visits only the tets its rays cross: it needs no view culling.
  if (GetParam() == BackendKind::kWalk)
    EXPECT_EQ(culled->stats().tetsCulledView, 0u);
  else
    EXPECT_GT(culled->stats().tetsCulledView, 0u);
  EXPECT_LT(culled->stats().tetsKept, all->stats().tetsKept);
  EXPECT_EQ(culled->stats().tetsKept + culled->stats().tetsCulledOpacity +
                culled->stats().tetsCulledView + culled->stats().tetsCulledDegenerate,
            mesh.tetCount());
  const RenderSettings settings;
  const Image a = render(camera, *culled, integ, settings);
  const Image b = render(camera, *all, integ, settings);
  double maxDiff = 0.0, maxAlpha = 0.0;
  for (size_t i = 0; i < a.rgba.size(); ++i)
    maxDiff = std::max(maxDiff, double(std::abs(a.rgba[i] - b.rgba[i])));
  for (size_t i = 3; i < a.rgba.size(); i += 4) maxAlpha = std::max(maxAlpha, double(a.rgba[i]));
  EXPECT_LE(maxDiff, 1e-6);
  EXPECT_GT(maxAlpha, 0.1);  // something is visible
}

std::string backendParamName(const testing::TestParamInfo<BackendKind>& info) {
  return backendName(info.param);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, SegmentSourceTest, testing::ValuesIn(kAllBackends),
                         backendParamName);

// The two backends see the same crossing sets and render images that agree to 1e-5.
TEST(BvhSource, MatchesProjectionBackendSegmentsAndImage) {
  const TransferFunction tf = opaqueEverywhere();
  for (const MeshCase& mc : kMeshes) {
    const TetMesh mesh = makeMesh(mc);
    for (const CameraSpec& spec : randomCameras(mesh, 99)) {
      const Camera camera(spec);
      const auto proj = makeSegmentSource(BackendKind::kProjection, mesh, camera, tf);
      const auto bvh = makeSegmentSource(BackendKind::kBvh, mesh, camera, tf);
      const auto a = allSegments(*proj, camera);
      const auto b = allSegments(*bvh, camera);
      for (size_t p = 0; p < a.size(); ++p) {
        auto sa = a[p], sb = b[p];
        auto byTet = [](const Segment& l, const Segment& r) { return l.tet < r.tet; };
        std::sort(sa.begin(), sa.end(), byTet);
        std::sort(sb.begin(), sb.end(), byTet);
        ASSERT_EQ(sa.size(), sb.size()) << mc.name << " pixel " << p;
        for (size_t i = 0; i < sa.size(); ++i) {
          EXPECT_EQ(sa[i].tet, sb[i].tet);
          EXPECT_NEAR(sa[i].tEnter, sb[i].tEnter, 1e-9 * (1.0 + std::abs(sa[i].tEnter)));
          EXPECT_NEAR(sa[i].tExit, sb[i].tExit, 1e-9 * (1.0 + std::abs(sa[i].tExit)));
        }
      }
      const Integrator integ = makeIntegrator({IntegratorKind::kSamples, 4, 1.0}, tf);
      const Image ia = render(camera, *proj, integ, {});
      const Image ib = render(camera, *bvh, integ, {});
      for (size_t i = 0; i < ia.rgba.size(); ++i) ASSERT_NEAR(ia.rgba[i], ib.rgba[i], 1e-5);
    }
  }
}

TEST(BvhSource, ViewCullingCountsTetsBehindAndBesideTheCamera) {
  const TetMesh mesh = makeMesh(kMeshes[1]);
  CameraSpec spec;  // inside the mesh, looking along +x: the half at lower x is behind
  spec.eye = mesh.bounds().center();
  spec.target = spec.eye + glm::dvec3(1, 0, 0);
  spec.up = {0, 0, 1};
  spec.fovDeg = 20.0;
  spec.width = spec.height = 8;
  const Camera camera(spec);
  BvhSource source(mesh, camera, opaqueEverywhere(), SourceOptions{});
  const SourceStats& s = source.stats();
  EXPECT_GT(s.tetsCulledView, mesh.tetCount() / 2);
  EXPECT_EQ(s.tetsKept + s.tetsCulledView + s.tetsCulledOpacity + s.tetsCulledDegenerate,
            mesh.tetCount());
  EXPECT_GT(s.tetsKept, 0u);
  EXPECT_GT(s.buildSeconds, 0.0);
  EXPECT_GT(source.boxPadding(), 0.0);
  EXPECT_LT(source.boxPadding(), 1e-4);
  // A tet wholly behind the eye, and one just in front of it, by the frustum test itself.
  const glm::dvec3 e = spec.eye;
  EXPECT_TRUE(tetOutsideView(camera, {{e - glm::dvec3(1, 0, 0), e - glm::dvec3(2, 0, 0),
                                       e - glm::dvec3(1, 1, 0), e - glm::dvec3(1, 0, 1)}}));
  EXPECT_FALSE(tetOutsideView(camera, {{e + glm::dvec3(1, 0, 0), e + glm::dvec3(2, 0, 0),
                                        e + glm::dvec3(1, 1, 0), e + glm::dvec3(1, 0, 1)}}));
  // Beside the frustum: far to the camera's left (+y is left when looking along +x, z up).
  EXPECT_TRUE(tetOutsideView(camera, {{e + glm::dvec3(1, 5, 0), e + glm::dvec3(2, 5, 0),
                                       e + glm::dvec3(1, 6, 0), e + glm::dvec3(1, 5, 1)}}));
}

// The entry structure's triangles against the exact reference: on a jittered grid (every
// tet indexed by its box, the mesh's boundary faces as triangles), for rays from outside,
// firstFace() names a boundary face of the tet the ray enters first (exact contacts, the
// least entry), and nothing for a ray that misses the mesh; from inside the mesh, where the
// ray only leaves through the boundary, nothing either: faces met from behind do not count.
TEST(EntryBvh, FirstFaceIsWhereTheRayComesIn) {
  const TetMesh mesh = makeMesh(kMeshes[3]);
  const FaceNeighbours neighbours(mesh);
  std::vector<uint32_t> all(mesh.tetCount());
  std::iota(all.begin(), all.end(), 0u);
  std::vector<EntryBvh::Face> boundary;
  for (uint32_t t = 0; t < mesh.tetCount(); ++t)
    for (uint32_t f = 0; f < 4; ++f)
      if (neighbours.code(t, int(f)) == FaceNeighbours::kBoundary) boundary.push_back({t, f});
  const EntryBvh bvh(mesh, all, boundary);
  EXPECT_EQ(bvh.faceCount(), boundary.size());
  int hits = 0, agree = 0, misses = 0;
  for (const CameraSpec& spec : randomCameras(mesh, 11)) {
    const Camera camera(spec);
    const bool inside = spec.fovDeg == 100.0;
    for (int y = 0; y < camera.height(); ++y) {
      for (int x = 0; x < camera.width(); ++x) {
        const Ray ray = camera.pixelRay(x, y);
        EntryBvh::Face face;
        const bool found = bvh.firstFace(ray, 0.0, face);
        if (inside) {
          EXPECT_FALSE(found) << "pixel " << x << "," << y << ": a face met from inside";
          continue;
        }
        const auto contacts = exactContacts(mesh, ray);
        double first = INFINITY;
        std::vector<uint32_t> firstTets;
        for (const auto& [tet, e] : contacts) {
          if (!e.crosses()) continue;
          if (e.tEnter < first) first = e.tEnter, firstTets.clear();
          if (e.tEnter == first) firstTets.push_back(tet);
        }
        if (firstTets.empty()) {
          misses += !found;
          continue;
        }
        ++hits;
        ASSERT_TRUE(found) << "pixel " << x << "," << y << " enters the mesh at t = " << first;
        EXPECT_EQ(neighbours.code(face.tet, int(face.face)), FaceNeighbours::kBoundary);
        agree += std::find(firstTets.begin(), firstTets.end(), face.tet) != firstTets.end();
      }
    }
  }
  EXPECT_GT(hits, 500);
  EXPECT_GT(misses, 100);
  // A ray through an edge or vertex of the boundary (exactly, or within float rounding) may
  // be given a neighbour of the first tet: the walk then asks the boxes.
  EXPECT_GE(agree, hits - hits / 100) << agree << " of " << hits;
}

// The entry boxes hold groups of consecutive tets of the list under one box: a query must
// still find, for every ray, the least (entry, tet) crossing among the indexed tets, as a
// test of every one of them does. On a jittered grid of 20,250 tets (five grouping chunks),
// with the list in mesh order (groups form), with holes in it (groups end at the jumps) and
// shuffled (far-apart tets are not grouped), the query from t = 0 and from part way along.
TEST(EntryBvh, GroupedBoxesFindTheFirstCrossingAsEveryTetTested) {
  const GridDims dims{16, 16, 16};
  auto points = regularGridPoints(dims, {-1.0, 0.5, 2.0}, {0.3, 0.25, 0.35});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& p : points) p += 0.08 * glm::dvec3(u(rng), u(rng), u(rng));
  std::vector<double> scalars(points.size(), 0.5);
  const TetMesh mesh = gridToTetMesh(dims, std::move(points), std::move(scalars), GridSplit::kKuhn6);
  ASSERT_EQ(mesh.tetCount(), 20250u);
  std::vector<uint32_t> ordered(mesh.tetCount());
  std::iota(ordered.begin(), ordered.end(), 0u);
  std::vector<uint32_t> holes;
  for (uint32_t t = 0; t < mesh.tetCount(); ++t)
    if (t % 97 < 60) holes.push_back(t);
  std::vector<uint32_t> shuffled = holes;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  // The least (entry, tet) crossing past tFrom among the candidates it is shown.
  struct Best {
    const TetMesh* mesh;
    const Ray* ray;
    double tFrom;
    Segment seg{};
    bool any = false;
    void consider(uint32_t tet) {
      const auto s = crossTet(*mesh, tet, *ray);
      if (s && s->tExit > tFrom && (!any || segmentBefore(*s, seg))) seg = *s, any = true;
    }
    double limit() const { return any ? seg.tEnter : std::numeric_limits<double>::infinity(); }
  };
  const EntryBvh::Test test = [](void* user, uint32_t tet) {
    auto& b = *static_cast<Best*>(user);
    b.consider(tet);
    return b.limit();
  };
  for (const auto* list : {&ordered, &holes, &shuffled}) {
    const EntryBvh bvh(mesh, *list);
    ASSERT_EQ(bvh.tetCount(), list->size());
    ASSERT_GT(bvh.groupCount(), 0u);
    ASSERT_LE(bvh.groupCount(), list->size());
    if (list == &ordered) {
      EXPECT_LT(bvh.groupCount(), list->size() / 3);
    }
    std::vector<Ray> rays;
    for (const CameraSpec& spec : randomCameras(mesh, 5)) {
      const Camera camera(spec);
      for (int y = 0; y < camera.height(); y += 2)
        for (int x = 0; x < camera.width(); x += 2) rays.push_back(camera.pixelRay(x, y));
    }
    int found = 0;
    for (const Ray& ray : rays) {
      for (const double tFrom : {0.0, 0.5 * mesh.bounds().diagonal()}) {
        Best viaBvh{&mesh, &ray, tFrom}, every{&mesh, &ray, tFrom};
        bvh.query(ray, tFrom, std::numeric_limits<double>::infinity(), test, &viaBvh);
        for (const uint32_t t : *list) every.consider(t);
        ASSERT_EQ(viaBvh.any, every.any) << "from t = " << tFrom;
        if (!every.any) continue;
        ++found;
        EXPECT_EQ(viaBvh.seg.tet, every.seg.tet);
        EXPECT_EQ(viaBvh.seg.tEnter, every.seg.tEnter);
      }
    }
    EXPECT_GT(found, int(rays.size()) / 2);
  }
}

TEST(BvhSource, EmptySceneGivesNoSegments) {
  const TetMesh mesh = makeMesh(kMeshes[1]);
  const TransferFunction invisible({{0.0, {1, 1, 1}}, {1.0, {1, 1, 1}}}, {{0.0, 0.0}, {1.0, 0.0}});
  CameraSpec spec;
  spec.eye = mesh.bounds().center() + glm::dvec3(0, 0, 20);
  spec.target = mesh.bounds().center();
  spec.width = spec.height = 4;
  const Camera camera(spec);
  BvhSource source(mesh, camera, invisible, SourceOptions{});
  EXPECT_EQ(source.stats().tetsKept, 0u);
  std::vector<Segment> out;
  source.raySegments(camera.pixelRay(2, 2), out);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace tet
