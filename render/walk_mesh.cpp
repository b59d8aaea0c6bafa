// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/walk_mesh.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_reduce.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "mesh/fresh_memory.h"
#include "render/cull_mask.h"
#include "render/ray_tet.h"

namespace tet {

namespace {

// 21 bits of each coordinate, interleaved: the Morton key of a point of the box.
uint64_t mortonKey(const glm::dvec3& p, const Bounds& box) {
  uint64_t key = 0;
  uint32_t q[3];
  for (int a = 0; a < 3; ++a) {
    const double extent = box.hi[a] - box.lo[a];
    const double u = extent > 0.0 ? (p[a] - box.lo[a]) / extent : 0.0;
    q[a] = uint32_t(std::clamp(u, 0.0, 1.0) * double((1u << 21) - 1));
  }
  for (int bit = 20; bit >= 0; --bit)
    for (int a = 0; a < 3; ++a) key = key << 1 | ((q[a] >> bit) & 1u);
  return key;
}

// True when the mesh's tet order is incoherent: on a sample of consecutive tets, the mean
// distance between centroids is over 8 typical tet spacings (box diagonal / ∛tets). A
// mesh written cell by cell (VTK's filters, grids, TetGen) stays near 1; a shuffled one
// is near a third of the diagonal.
bool incoherentOrder(const TetMesh& mesh) {
  const size_t n = mesh.tetCount();
  if (n < 4096) return false;
  const double spacing = mesh.bounds().diagonal() / std::cbrt(double(n));
  if (!(spacing > 0.0)) return false;
  const size_t samples = 4096, stride = (n - 1) / samples;
  double total = 0.0;
  for (size_t k = 0; k < samples; ++k) {
    const size_t t = k * stride;
    const auto a = mesh.tetPoints(t), b = mesh.tetPoints(t + 1);
    total += glm::length((a[0] + a[1] + a[2] + a[3]) - (b[0] + b[1] + b[2] + b[3])) / 4.0;
  }
  return total / double(samples) > 8.0 * spacing;
}

// The rank of each of a tet's vertex ids among the four (ties by position), 2 bits each.
uint8_t rankCodeOf(const Tet& v) {
  uint8_t code = 0;
  for (int k = 0; k < 4; ++k) {
    int rank = 0;
    for (int j = 0; j < 4; ++j) rank += v[j] < v[k] || (v[j] == v[k] && j < k);
    code |= uint8_t(rank << (2 * k));
  }
  return code;
}

// Every rank code is a permutation of 0..3 (ties are broken by position): its index among
// the 24, by code.
struct RankTables {
  std::array<uint8_t, 24> codes{};
  std::array<uint8_t, 256> index{};
  RankTables() {
    std::array<uint8_t, 4> p{0, 1, 2, 3};
    int i = 0;
    do {
      codes[i] = uint8_t(p[0] | p[1] << 2 | p[2] << 4 | p[3] << 6);
      index[codes[i]] = uint8_t(i);
      ++i;
    } while (std::next_permutation(p.begin(), p.end()));
  }
};
const RankTables& rankTables() {
  static const RankTables tables;
  return tables;
}

}  // namespace

const std::array<uint8_t, 24>& WalkMesh::rankCodes() { return rankTables().codes; }

WalkMesh::WalkMesh(const TetMesh& mesh)
    : m_mesh(&mesh),
      m_tets(mesh.tets().data()),
      m_positions(mesh.positions().data()),
      m_scalars(mesh.scalars().data()) {
  const auto start = std::chrono::steady_clock::now();
  const size_t n = mesh.tetCount();
  const size_t nv = mesh.vertexCount();
  const auto blocks = [](size_t count) { return tbb::blocked_range<size_t>(0, count, 1 << 14); };
  // The walk's numbering: the mesh's, or both sorted along a Morton curve.
  std::vector<uint32_t> vertexOrder;  // local → mesh vertex
  if (incoherentOrder(mesh)) {
    const Bounds& box = mesh.bounds();
    const auto& positions = mesh.positions();
    std::vector<std::pair<uint64_t, uint32_t>> keys(nv);
    tbb::parallel_for(blocks(nv), [&](auto r) {
      for (size_t v = r.begin(); v != r.end(); ++v)
        keys[v] = {mortonKey(positions[v], box), uint32_t(v)};
    });
    tbb::parallel_sort(keys.begin(), keys.end());
    vertexOrder.resize(nv);
    std::vector<uint32_t> localVertex(nv);
    m_ownPositions.resize(nv);
    m_ownScalars.resize(nv);
    for (size_t i = 0; i < nv; ++i) {
      const uint32_t v = keys[i].second;
      vertexOrder[i] = v;
      localVertex[v] = uint32_t(i);
      m_ownPositions[i] = positions[v];
      m_ownScalars[i] = mesh.scalars()[v];
    }
    std::vector<std::pair<uint64_t, uint32_t>> tetKeys(n);
    tbb::parallel_for(blocks(n), [&](auto r) {
      for (size_t t = r.begin(); t != r.end(); ++t) {
        const auto p = mesh.tetPoints(t);
        tetKeys[t] = {mortonKey(0.25 * (p[0] + p[1] + p[2] + p[3]), box), uint32_t(t)};
      }
    });
    tbb::parallel_sort(tetKeys.begin(), tetKeys.end());
    m_meshTet.resize(n);
    m_localTet.resize(n);
    m_ownTets.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t t = tetKeys[i].second;
      m_meshTet[i] = t;
      m_localTet[t] = uint32_t(i);
      const Tet& v = mesh.tets()[t];
      m_ownTets[i] = {localVertex[v[0]], localVertex[v[1]], localVertex[v[2]], localVertex[v[3]]};
    }
    m_tets = m_ownTets.data();
    m_positions = m_ownPositions.data();
    m_scalars = m_ownScalars.data();
  }
  const std::vector<Tet>& tets = reordered() ? m_ownTets : mesh.tets();
  m_coordinateScale = tbb::parallel_reduce(
      blocks(nv), 0.0,
      [&](auto r, double scale) {
        for (size_t v = r.begin(); v != r.end(); ++v)
          for (int c = 0; c < 3; ++c) scale = std::max(scale, std::abs(m_positions[v][c]));
        return scale;
      },
      [](double a, double b) { return std::max(a, b); });

  // The very test clipTet() starts with: a face of zero (or NaN) height means the tet never
  // yields a crossing. Such tets occupy no space and are left out of the walk's topology.
  // The volume test of every backend's culling is per mesh too: done here, once.
  m_shape.resize(n);
  const auto& rankIndex = rankTables().index;
  const bool allOccupy = mesh.notPositiveCount() == 0;
  m_flatCount = tbb::parallel_reduce(
      blocks(n), size_t(0),
      [&](auto r, size_t count) {
        for (size_t t = r.begin(); t != r.end(); ++t) {
          const Tet& v = tets[t];
          const std::array<glm::dvec3, 4> p{m_positions[v[0]], m_positions[v[1]],
                                            m_positions[v[2]], m_positions[v[3]]};
          // The first face's height h decides for all four when it is far from zero:
          // each face's height is the tet's determinant D (up to sign) computed with an
          // error below 7ε times its permanent (Shewchuk's orient3d bound, the same
          // differences, minors and sum), and the permanent is below 6·L³ for the tet's
          // largest extent L. So |h| > 1e-9·L³ gives |D| > 1e-9·L³ − 5e-15·L³ and every
          // other height at least |D| − 5e-15·L³ > 0. L within [1e-90, 1e90]: no
          // underflow or overflow in L³ or the heights.
          const auto height = [&](int i) {
            const auto f = canonicalFace(v, i);
            const glm::dvec3 nrm = glm::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]);
            return glm::dot(nrm, p[i] - p[f[0]]);
          };
          const glm::dvec3 extent = glm::max(glm::max(p[0], p[1]), glm::max(p[2], p[3])) -
                                    glm::min(glm::min(p[0], p[1]), glm::min(p[2], p[3]));
          const double L = std::max(std::max(extent.x, extent.y), extent.z);
          const double h0 = height(0);
          bool flat = !(h0 != 0.0);
          if (!(L >= 1e-90 && L <= 1e90 && std::abs(h0) > 1e-9 * (L * L * L)))
            for (int i = 1; i < 4; ++i) flat |= !(height(i) != 0.0);
          // (Every tet does when the mesh found none whose orient3d is not positive.)
          const bool volume = allOccupy || tet::occupiesSpace(mesh, meshTet(uint32_t(t)));
          m_shape[t] = uint8_t(rankIndex[rankCodeOf(v)] | (flat ? kFlatShape : 0) |
                               (volume ? 0 : kNoVolume));
          count += flat;
        }
        return count;
      },
      std::plus<>());

  // Faces are paired among the tets that occupy space; with none flat, the codes of the
  // mesh's own tets are the walk's, moved and not copied.
  std::vector<Tet> solid;
  std::vector<uint32_t> original;  // solid index → local index
  if (m_flatCount > 0) {
    solid.reserve(n - m_flatCount);
    original.reserve(n - m_flatCount);
    for (size_t t = 0; t < n; ++t) {
      if (flat(uint32_t(t))) continue;
      solid.push_back(tets[t]);
      original.push_back(uint32_t(t));
    }
  }
  FaceNeighbours neighbours(m_flatCount > 0 ? solid : tets, nv);
  m_boundaryFaces = neighbours.boundaryFaceCount();
  m_nonManifoldFaces = neighbours.nonManifoldFaces().size();
  if (m_nonManifoldFaces > 0) {
    // Three or more tets of positive volume on one face overlap: crossings along a ray
    // then overlap too, which a walk through faces cannot order. Refuse rather than draw a
    // wrong image.
    const NonManifoldFace& f = neighbours.nonManifoldFaces().front();
    const uint32_t first = meshTet(m_flatCount > 0 ? original[f.firstTet] : f.firstTet);
    const auto meshVertex = [&](uint32_t v) { return vertexOrder.empty() ? v : vertexOrder[v]; };
    throw std::invalid_argument(
        "walk backend: " + std::to_string(m_nonManifoldFaces) +
        " faces are held by more than two tets (the first, vertices " +
        std::to_string(meshVertex(f.vertices[0])) + "," +
        std::to_string(meshVertex(f.vertices[1])) + "," +
        std::to_string(meshVertex(f.vertices[2])) + ", by " + std::to_string(f.tetCount) +
        " tets from tet " + std::to_string(first) +
        "); the projection and bvh backends render such meshes");
  }
  if (m_flatCount == 0) {
    m_next = std::move(neighbours).codes();
  } else {
    // Back from the solid tets' numbering to the walk's; flat tets have no neighbours.
    m_next.assign(n, Codes{kNoNeighbour, kNoNeighbour, kNoNeighbour, kNoNeighbour});
    tbb::parallel_for(blocks(solid.size()), [&](auto r) {
      for (size_t k = r.begin(); k != r.end(); ++k) {
        for (int f = 0; f < 4; ++f) {
          const uint32_t c = neighbours.code(uint32_t(k), f);
          if (c < FaceNeighbours::kNonManifold)
            m_next[original[k]][f] = (original[c >> 2] << 2) | (c & 3u);
        }
      }
    });
  }
  m_buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

WalkMesh::~WalkMesh() = default;

void WalkMesh::star(uint32_t start, uint32_t v, std::vector<uint32_t>& out, size_t limit) const {
  const size_t first = out.size();
  out.push_back(start);
  for (size_t i = first; i < out.size() && out.size() - first < limit; ++i) {
    const Tet& ids = tet(out[i]);
    const Codes& codes = next(out[i]);
    for (int f = 0; f < 4; ++f) {
      if (ids[f] == v || codes[f] >= kNoNeighbour) continue;  // face f lacks v
      const uint32_t other = codes[f] >> 2;
      if (std::find(out.begin() + first, out.end(), other) == out.end()) out.push_back(other);
    }
  }
}

std::vector<std::pair<std::string, uint64_t>> WalkMesh::memory() const {
  std::vector<std::pair<std::string, uint64_t>> arrays{
      {"walk_neighbours", m_next.capacity() * sizeof(Codes)},
      {"walk_shape", m_shape.capacity()}};
  if (reordered()) {
    arrays.emplace_back("walk_order", (m_meshTet.capacity() + m_localTet.capacity()) * sizeof(uint32_t));
    arrays.emplace_back("walk_tets", m_ownTets.capacity() * sizeof(Tet));
    arrays.emplace_back("walk_vertices", m_ownPositions.capacity() * sizeof(glm::dvec3) +
                                             m_ownScalars.capacity() * sizeof(double));
  }
  return arrays;
}

}  // namespace tet
