// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/walk_mesh.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "mesh/neighbours.h"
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

}  // namespace

WalkMesh::WalkMesh(const TetMesh& mesh) : m_mesh(&mesh) {
  const auto start = std::chrono::steady_clock::now();
  const size_t n = mesh.tetCount();
  const auto& positions = mesh.positions();
  // The walk's numbering: the mesh's, or both sorted along a Morton curve.
  std::vector<Tet> reorderedTets;
  std::vector<uint32_t> vertexOrder;  // local → mesh vertex
  if (incoherentOrder(mesh)) {
    const Bounds& box = mesh.bounds();
    const size_t nv = mesh.vertexCount();
    std::vector<std::pair<uint64_t, uint32_t>> keys(nv);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 1 << 14), [&](auto r) {
      for (size_t v = r.begin(); v != r.end(); ++v)
        keys[v] = {mortonKey(positions[v], box), uint32_t(v)};
    });
    tbb::parallel_sort(keys.begin(), keys.end());
    vertexOrder.resize(nv);
    std::vector<uint32_t> localVertex(nv);
    for (size_t i = 0; i < nv; ++i) {
      vertexOrder[i] = keys[i].second;
      localVertex[keys[i].second] = uint32_t(i);
    }
    std::vector<std::pair<uint64_t, uint32_t>> tetKeys(n);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 14), [&](auto r) {
      for (size_t t = r.begin(); t != r.end(); ++t) {
        const auto p = mesh.tetPoints(t);
        tetKeys[t] = {mortonKey(0.25 * (p[0] + p[1] + p[2] + p[3]), box), uint32_t(t)};
      }
    });
    tbb::parallel_sort(tetKeys.begin(), tetKeys.end());
    m_meshTet.resize(n);
    m_localTet.resize(n);
    reorderedTets.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t t = tetKeys[i].second;
      m_meshTet[i] = t;
      m_localTet[t] = uint32_t(i);
      const Tet& v = mesh.tets()[t];
      reorderedTets[i] = {localVertex[v[0]], localVertex[v[1]], localVertex[v[2]], localVertex[v[3]]};
    }
  }
  const std::vector<Tet>& tets = m_meshTet.empty() ? mesh.tets() : reorderedTets;
  const auto point = [&](uint32_t v) -> const glm::dvec3& {
    return positions[vertexOrder.empty() ? v : vertexOrder[v]];
  };
  m_vertices.resize(mesh.vertexCount());
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    const uint32_t from = vertexOrder.empty() ? uint32_t(v) : vertexOrder[v];
    m_vertices[v] = glm::dvec4(positions[from], mesh.scalars()[from]);
    for (int c = 0; c < 3; ++c)
      m_coordinateScale = std::max(m_coordinateScale, std::abs(positions[from][c]));
  }

  m_records.resize(n);
  m_flat.assign(n, 0);
  // The very test clipTet() starts with: a face of zero (or NaN) height means the tet never
  // yields a crossing. Such tets occupy no space and are left out of the walk's topology.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 14), [&](auto r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const Tet& v = tets[t];
      const std::array<glm::dvec3, 4> p{point(v[0]), point(v[1]), point(v[2]), point(v[3])};
      for (int i = 0; i < 4; ++i) {
        const auto f = canonicalFace(v, i);
        const glm::dvec3 nrm = glm::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]);
        if (!(glm::dot(nrm, p[i] - p[f[0]]) != 0.0)) m_flat[t] = 1;
      }
    }
  });
  for (size_t t = 0; t < n; ++t) m_flatCount += m_flat[t];
  {
    // Faces are paired among the tets that occupy space; with none flat, the mesh's own
    // list serves.
    std::vector<Tet> solid;
    std::vector<uint32_t> original;  // solid index → mesh index
    if (m_flatCount > 0) {
      solid.reserve(n - m_flatCount);
      original.reserve(n - m_flatCount);
      for (size_t t = 0; t < n; ++t) {
        if (m_flat[t]) continue;
        solid.push_back(tets[t]);
        original.push_back(uint32_t(t));
      }
    }
    const FaceNeighbours neighbours(m_flatCount > 0 ? solid : tets, mesh.vertexCount());
    m_boundaryFaces = neighbours.boundaryFaceCount();
    m_nonManifoldFaces = neighbours.nonManifoldFaces().size();
    if (m_nonManifoldFaces > 0) {
      // Three or more tets of positive volume on one face overlap: crossings along a ray
      // then overlap too, which a walk through faces cannot order. Refuse rather than
      // draw a wrong image.
      const NonManifoldFace& f = neighbours.nonManifoldFaces().front();
      const uint32_t first = meshTet(m_flatCount > 0 ? original[f.firstTet] : f.firstTet);
      const auto meshVertex = [&](uint32_t v) { return vertexOrder.empty() ? v : vertexOrder[v]; };
      throw std::invalid_argument(
          "walk backend: " + std::to_string(m_nonManifoldFaces) +
          " faces are held by more than two tets (the first, vertices " +
          std::to_string(meshVertex(f.vertices[0])) + "," +
          std::to_string(meshVertex(f.vertices[1])) + "," +
          std::to_string(meshVertex(f.vertices[2])) + ", by " + std::to_string(f.tetCount) + " tets from tet " +
          std::to_string(first) + "); the projection and bvh backends render such meshes");
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 14), [&](auto r) {
      for (size_t t = r.begin(); t != r.end(); ++t) {
        TetRecord& rec = m_records[t];
        rec.v = tets[t];
        rec.next.fill(kNoNeighbour);
      }
    });
    const size_t solidCount = neighbours.tetCount();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, solidCount, 1 << 14), [&](auto r) {
      for (size_t k = r.begin(); k != r.end(); ++k) {
        const uint32_t t = m_flatCount > 0 ? original[k] : uint32_t(k);
        for (int f = 0; f < 4; ++f) {
          const uint32_t c = neighbours.code(uint32_t(k), f);
          if (c >= FaceNeighbours::kNonManifold) continue;
          const uint32_t across = m_flatCount > 0 ? original[c >> 2] : c >> 2;
          m_records[t].next[f] = (across << 2) | (c & 3u);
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
    const TetRecord& rec = m_records[out[i]];
    for (int f = 0; f < 4; ++f) {
      if (rec.v[f] == v || rec.next[f] >= kNoNeighbour) continue;  // face f lacks v
      const uint32_t other = rec.next[f] >> 2;
      if (std::find(out.begin() + first, out.end(), other) == out.end()) out.push_back(other);
    }
  }
}

uint64_t WalkMesh::memoryBytes() const {
  return m_records.capacity() * sizeof(TetRecord) + m_vertices.capacity() * sizeof(glm::dvec4) +
         m_flat.capacity() + (m_meshTet.capacity() + m_localTet.capacity()) * sizeof(uint32_t);
}

}  // namespace tet
