// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/walk_mesh.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "mesh/neighbours.h"
#include "render/ray_tet.h"

namespace tet {

WalkMesh::WalkMesh(const TetMesh& mesh) : m_mesh(&mesh) {
  const auto start = std::chrono::steady_clock::now();
  const size_t n = mesh.tetCount();
  const auto& positions = mesh.positions();
  m_vertices.resize(mesh.vertexCount());
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    m_vertices[v] = glm::dvec4(positions[v], mesh.scalars()[v]);
    for (int c = 0; c < 3; ++c)
      m_coordinateScale = std::max(m_coordinateScale, std::abs(positions[v][c]));
  }

  m_records.resize(n);
  m_flat.assign(n, 0);
  // The very test clipTet() starts with: a face of zero (or NaN) height means the tet never
  // yields a crossing. Such tets occupy no space and are left out of the walk's topology.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 14), [&](auto r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const Tet& v = mesh.tets()[t];
      const auto p = mesh.tetPoints(t);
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
        solid.push_back(mesh.tets()[t]);
        original.push_back(uint32_t(t));
      }
    }
    const FaceNeighbours neighbours(m_flatCount > 0 ? solid : mesh.tets(), mesh.vertexCount());
    m_boundaryFaces = neighbours.boundaryFaceCount();
    m_nonManifoldFaces = neighbours.nonManifoldFaces().size();
    if (m_nonManifoldFaces > 0) {
      // Three or more tets of positive volume on one face overlap: crossings along a ray
      // then overlap too, which a walk through faces cannot order. Refuse rather than
      // draw a wrong image.
      const NonManifoldFace& f = neighbours.nonManifoldFaces().front();
      const uint32_t first = m_flatCount > 0 ? original[f.firstTet] : f.firstTet;
      throw std::invalid_argument(
          "walk backend: " + std::to_string(m_nonManifoldFaces) +
          " faces are held by more than two tets (the first, vertices " +
          std::to_string(f.vertices[0]) + "," + std::to_string(f.vertices[1]) + "," +
          std::to_string(f.vertices[2]) + ", by " + std::to_string(f.tetCount) + " tets from tet " +
          std::to_string(first) + "); the projection and bvh backends render such meshes");
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 14), [&](auto r) {
      for (size_t t = r.begin(); t != r.end(); ++t) {
        TetRecord& rec = m_records[t];
        rec.v = mesh.tets()[t];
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
         m_flat.capacity();
}

}  // namespace tet
