// SPDX-License-Identifier: AGPL-3.0-or-later
// FaceNeighbours against a straightforward reference: every face of every tet in a std::map
// keyed by its sorted vertex triple, with the tets (and faces) that hold it in tet order.
// One holder: boundary; two: each the other's neighbour; more: non-manifold, reported once
// with its holder count and lowest tet. Compared code for code, with the counts and the
// non-manifold list, on the meshes of meshes/ (surfaces meshed by TetGen, coarser than
// `tetrender render` meshes them, for time), on grids of every split, shuffled, and on
// adversarial tets: faces held by three and more tets, duplicate tets, tets that repeat a
// vertex, zero-volume tets, a tet of one vertex, vertex numbers far apart.
// The walk's own pairing (WalkMesh: zero-volume tets left out) against the same reference.
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "io/mesh_reader.h"
#include "mesh/grid.h"
#include "mesh/neighbours.h"
#include "render/cull_mask.h"
#include "render/ray_tet.h"
#include "render/walk_mesh.h"
#include "test_paths.h"

namespace tet {
namespace {

struct Reference {
  std::vector<std::array<uint32_t, 4>> codes;
  size_t boundary = 0, interior = 0;
  std::vector<NonManifoldFace> nonManifold;
};

// The reference pairing of `tets` (every tet when `include` is empty, else those it marks;
// the others get kNonManifold on every face, as the walk gives a tet it leaves out).
Reference reference(const std::vector<Tet>& tets, const std::vector<bool>& include = {}) {
  struct Holders {
    uint32_t first = 0, second = 0;  // codes 4·tet + face of the first two, in tet order
    uint32_t count = 0;
  };
  std::map<FaceVertices, Holders> holders;
  for (uint32_t t = 0; t < tets.size(); ++t) {
    if (!include.empty() && !include[t]) continue;
    for (int f = 0; f < 4; ++f) {
      FaceVertices key = tetFace(tets[t], f);
      std::sort(key.begin(), key.end());
      Holders& h = holders[key];
      (h.count == 0 ? h.first : h.second) = 4 * t + uint32_t(f);
      ++h.count;
    }
  }
  Reference r;
  r.codes.assign(tets.size(), {FaceNeighbours::kNonManifold, FaceNeighbours::kNonManifold,
                               FaceNeighbours::kNonManifold, FaceNeighbours::kNonManifold});
  for (const auto& [key, h] : holders) {
    if (h.count == 1) {
      r.codes[h.first >> 2][h.first & 3] = FaceNeighbours::kBoundary;
      ++r.boundary;
    } else if (h.count == 2) {
      r.codes[h.first >> 2][h.first & 3] = h.second;
      r.codes[h.second >> 2][h.second & 3] = h.first;
      ++r.interior;
    } else {
      r.nonManifold.push_back({key, h.count, h.first >> 2});
    }
  }
  return r;
}

void expectSame(const std::vector<Tet>& tets, size_t vertexCount, const std::string& what) {
  const Reference r = reference(tets);
  const FaceNeighbours nb(tets, vertexCount);
  ASSERT_EQ(nb.tetCount(), tets.size()) << what;
  size_t wrong = 0;
  for (uint32_t t = 0; t < tets.size(); ++t)
    for (int f = 0; f < 4; ++f)
      if (nb.code(t, f) != r.codes[t][f] && wrong++ < 5)
        ADD_FAILURE() << what << ": tet " << t << " face " << f << ": " << nb.code(t, f)
                      << ", the reference " << r.codes[t][f];
  EXPECT_EQ(wrong, 0u) << what;
  EXPECT_EQ(nb.boundaryFaceCount(), r.boundary) << what;
  EXPECT_EQ(nb.interiorFaceCount(), r.interior) << what;
  ASSERT_EQ(nb.nonManifoldFaces().size(), r.nonManifold.size()) << what;
  for (size_t i = 0; i < r.nonManifold.size(); ++i) {
    EXPECT_EQ(nb.nonManifoldFaces()[i].vertices, r.nonManifold[i].vertices) << what;
    EXPECT_EQ(nb.nonManifoldFaces()[i].tetCount, r.nonManifold[i].tetCount) << what;
    EXPECT_EQ(nb.nonManifoldFaces()[i].firstTet, r.nonManifold[i].firstTet) << what;
  }
}

// On all threads and on one: the pairing must not depend on the schedule.
void expectSameOnAnyThreads(const std::vector<Tet>& tets, size_t vertexCount,
                            const std::string& what) {
  expectSame(tets, vertexCount, what);
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  expectSame(tets, vertexCount, what + " (one thread)");
}

std::vector<Tet> shuffled(std::vector<Tet> tets, uint32_t seed) {
  std::mt19937 rng(seed);
  std::shuffle(tets.begin(), tets.end(), rng);
  for (Tet& t : tets) std::shuffle(t.begin(), t.end(), rng);
  return tets;
}

TEST(NeighboursReference, MeshesOfTheRepository) {
  const std::string dir = TET_MESHES_DIR + "/";
  MeshReadOptions options;
  options.tetgen.maxVolumeOfBox = 1e-4;  // coarser than render's: a few seconds in all
  for (const std::string name : {"bluntfin.vts", "fuel_64x64x64_uint8.raw", "wedge-1.smesh",
                                 "slit-1.smesh", "spike-1-10.smesh", "sphere.off"}) {
    const TetMesh mesh = readMesh(dir + name, options);
    ASSERT_GT(mesh.tetCount(), 100u) << name;
    expectSame(mesh.tets(), mesh.vertexCount(), name);
  }
}

TEST(NeighboursReference, GridsOfEverySplitInOrderAndShuffled) {
  const GridDims d{9, 7, 6};
  for (const GridSplit split : {GridSplit::kAlt5, GridSplit::kPaper5, GridSplit::kKuhn6}) {
    const auto tets = splitGrid(d, split);
    expectSameOnAnyThreads(tets, d.pointCount(), "grid");
    expectSameOnAnyThreads(shuffled(tets, 7), d.pointCount(), "shuffled grid");
  }
}

TEST(NeighboursReference, AdversarialTets) {
  // Random tets over few vertices: faces held by one to many tets, repeated vertices.
  std::mt19937 rng(19);
  for (const uint32_t vertices : {4u, 6u, 10u, 40u}) {
    std::vector<Tet> tets(3000);
    for (Tet& t : tets)
      for (uint32_t& v : t) v = rng() % vertices;
    expectSameOnAnyThreads(tets, vertices, "random over " + std::to_string(vertices));
  }
  // A grid with its tets duplicated (every face of a copy is held by two or four tets),
  // a face held by three tets, a tet repeating a vertex twice and thrice, one vertex four
  // times, and zero-volume tets (all four vertices on one grid row or plane).
  const GridDims d{6, 5, 4};
  std::vector<Tet> tets = splitGrid(d, GridSplit::kAlt5);
  const size_t n = tets.size();
  for (size_t i = 0; i < n; i += 3) tets.push_back(tets[i]);
  tets.push_back({0, 1, 6, 61});
  tets.push_back({0, 1, 6, 62});
  tets.push_back({0, 1, 6, 63});
  tets.push_back({5, 5, 11, 40});
  tets.push_back({7, 7, 7, 90});
  tets.push_back({9, 9, 9, 9});
  tets.push_back({0, 1, 2, 3});     // one row: no volume
  tets.push_back({0, 1, 6, 7});     // one plane
  tets.push_back({30, 31, 36, 37});
  expectSameOnAnyThreads(tets, d.pointCount(), "adversarial");
  expectSameOnAnyThreads(shuffled(tets, 3), d.pointCount(), "adversarial, shuffled");
  // The same with its vertices renumbered far apart among 3 M (a tet's vertices then
  // differ by more than the packed bucket keys hold), and half of them left as they were.
  const uint32_t spread = 3000017;  // prime: i → i·1000003 mod spread is one to one
  std::vector<Tet> far = tets;
  for (Tet& t : far)
    for (uint32_t& v : t)
      if (v % 2) v = uint32_t(uint64_t(v) * 1000003u % spread);
  expectSameOnAnyThreads(far, spread, "adversarial, vertices far apart");
}

TEST(NeighboursReference, TheWalkPairsTheTetsThatOccupySpace) {
  // A grid with zero-volume tets inserted among its own (flat ones on one plane of the
  // grid, duplicating faces of the grid's tets): the walk pairs the other tets as the
  // reference does without the flat ones, and gives the flat ones no neighbour.
  const GridDims d{6, 5, 4};
  auto points = regularGridPoints(d, {0, 0, 0}, {1, 1, 1});
  std::vector<Tet> tets = splitGrid(d, GridSplit::kAlt5);
  const std::vector<Tet> flat{{0, 1, 6, 7}, {7, 8, 13, 14}, {30, 31, 36, 37}, {0, 1, 2, 3}};
  for (size_t i = 0; i < flat.size(); ++i) tets.insert(tets.begin() + 10 + 17 * i, flat[i]);
  std::vector<double> scalars(points.size(), 1.0);
  const TetMesh mesh(std::move(points), tets, std::move(scalars));
  const WalkMesh walk(mesh);
  ASSERT_FALSE(walk.reordered());
  std::vector<bool> solid(mesh.tetCount());
  size_t flatCount = 0;
  for (uint32_t t = 0; t < mesh.tetCount(); ++t) {
    solid[t] = occupiesSpace(mesh, t);
    flatCount += !solid[t];
  }
  EXPECT_EQ(flatCount, flat.size());
  EXPECT_EQ(walk.flatTetCount(), flat.size());
  const Reference r = reference(mesh.tets(), solid);
  EXPECT_EQ(walk.boundaryFaceCount(), r.boundary);
  for (uint32_t t = 0; t < mesh.tetCount(); ++t) {
    for (int f = 0; f < 4; ++f) {
      const uint32_t want = r.codes[t][f] >= FaceNeighbours::kNonManifold ? WalkMesh::kNoNeighbour
                                                                          : r.codes[t][f];
      const uint32_t got = walk.next(t)[f] >= WalkMesh::kNoNeighbour ? WalkMesh::kNoNeighbour
                                                                      : walk.next(t)[f];
      EXPECT_EQ(got, want) << "tet " << t << " face " << f;
    }
  }
}

TEST(NeighboursReference, TheWalksFlatTetsAreThoseWithAFaceOfZeroHeight) {
  // WalkMesh decides flatness from one face where its height is far from zero; the
  // definition is any of the four canonical face planes giving a height of exactly zero
  // (ray_tet.h's canonicalFace order). Tets near flat at every scale: the fourth vertex
  // off the plane of the other three by 0 to 1 times the tet's size, the tet tiny, huge
  // or far from the origin.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<glm::dvec3> points;
  std::vector<Tet> tets;
  const double offsets[] = {0.0, 1e-17, 1e-16, 1e-14, 1e-12, 1e-10, 1e-9, 1e-8, 1e-6, 1.0};
  const double scales[] = {1.0, 1e-3, 1e-80, 1e-95, 1e6, 1e95};
  for (int k = 0; k < 3000; ++k) {
    const double scale = scales[k % 6];
    const glm::dvec3 origin = glm::dvec3(unit(rng), unit(rng), unit(rng)) * (k % 7 == 0 ? 1e7 : 0.0);
    glm::dvec3 a(unit(rng), unit(rng), unit(rng)), b(unit(rng), unit(rng), unit(rng)),
        c(unit(rng), unit(rng), unit(rng));
    const glm::dvec3 n = glm::normalize(glm::cross(b - a, c - a));
    const glm::dvec3 d = a + unit(rng) * (b - a) + unit(rng) * (c - a) + offsets[k % 10] * n;
    const uint32_t base = uint32_t(points.size());
    for (const glm::dvec3& q : {a, b, c, d}) points.push_back(origin + scale * q);
    tets.push_back({base, base + 1, base + 2, base + 3});
  }
  const TetMesh mesh(points, tets, std::vector<double>(points.size(), 1.0));
  const WalkMesh walk(mesh);
  ASSERT_FALSE(walk.reordered());
  size_t flat = 0;
  for (uint32_t t = 0; t < mesh.tetCount(); ++t) {
    const Tet& v = mesh.tets()[t];
    const auto p = mesh.tetPoints(t);
    bool expected = false;
    for (int i = 0; i < 4; ++i) {
      const auto f = canonicalFace(v, i);
      const glm::dvec3 nrm = glm::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]);
      expected |= !(glm::dot(nrm, p[i] - p[f[0]]) != 0.0);
    }
    EXPECT_EQ(walk.flat(t), expected) << "tet " << t;
    flat += expected;
  }
  EXPECT_GT(flat, 100u);
  EXPECT_LT(flat, mesh.tetCount() - 1000);
}

}  // namespace
}  // namespace tet
