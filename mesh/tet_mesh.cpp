// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/tet_mesh.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

namespace tet {

double orient3d(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                const glm::dvec3& p3) {
  return glm::dot(glm::cross(p1 - p0, p2 - p0), p3 - p0);
}

TetMesh::TetMesh(std::vector<glm::dvec3> positions, std::vector<Tet> tets,
                 std::vector<double> scalars, std::string scalarName)
    : m_positions(std::move(positions)),
      m_tets(std::move(tets)),
      m_scalars(std::move(scalars)),
      m_scalarName(std::move(scalarName)) {
  if (m_scalars.size() != m_positions.size()) {
    std::ostringstream msg;
    msg << "mesh has " << m_positions.size() << " vertices but " << m_scalars.size()
        << " scalar values";
    throw std::invalid_argument(msg.str());
  }
  for (size_t i = 0; i < m_positions.size(); ++i) {
    const glm::dvec3& p = m_positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      std::ostringstream msg;
      msg << "vertex " << i << " has a non-finite coordinate (" << p.x << ", " << p.y << ", " << p.z
          << ")";
      throw std::invalid_argument(msg.str());
    }
    m_bounds.extend(p);
  }
  computeScalarRange();
  // Blocks of tets checked and oriented in parallel (a large mesh's load waited on this one
  // pass); the first bad tet and the reoriented list come out in tet order, as from one
  // pass in order.
  const uint64_t n = m_positions.size();
  constexpr size_t kBlock = size_t(1) << 16;
  struct Block {
    std::vector<uint32_t> reoriented;
    size_t zeroVolume = 0;
    size_t notPositive = 0;
    size_t badTet = SIZE_MAX;
  };
  std::vector<Block> blocks((m_tets.size() + kBlock - 1) / kBlock);
  tbb::parallel_for(size_t(0), blocks.size(), [&](size_t b) {
    Block& block = blocks[b];
    const size_t end = std::min(m_tets.size(), (b + 1) * kBlock);
    for (size_t i = b * kBlock; i < end; ++i) {
      Tet& t = m_tets[i];
      if (t[0] >= n || t[1] >= n || t[2] >= n || t[3] >= n) {
        block.badTet = i;
        return;
      }
      const double o =
          orient3d(m_positions[t[0]], m_positions[t[1]], m_positions[t[2]], m_positions[t[3]]);
      if (o < 0.0) {
        std::swap(t[2], t[3]);
        block.reoriented.push_back(uint32_t(i));
        // Swapped, orient3d rounds differently: a near-flat tet may come out zero or
        // negative again.
        const double swapped =
            orient3d(m_positions[t[0]], m_positions[t[1]], m_positions[t[2]], m_positions[t[3]]);
        block.notPositive += !(swapped > 0.0);
      } else {
        block.zeroVolume += o == 0.0;
        block.notPositive += !(o > 0.0);  // zero, or NaN from an overflow
      }
    }
  });
  size_t reoriented = 0;
  for (const Block& block : blocks) {
    if (block.badTet != SIZE_MAX) {
      const Tet& t = m_tets[block.badTet];
      const uint32_t v = *std::find_if(t.begin(), t.end(), [&](uint32_t k) { return k >= n; });
      std::ostringstream msg;
      msg << "tet " << block.badTet << " refers to vertex " << v << ", but the mesh has " << n
          << " vertices";
      throw std::invalid_argument(msg.str());
    }
    reoriented += block.reoriented.size();
    m_zeroVolumeCount += block.zeroVolume;
    m_notPositiveCount += block.notPositive;
  }
  m_reorientedTets.reserve(reoriented);
  for (const Block& block : blocks)
    m_reorientedTets.insert(m_reorientedTets.end(), block.reoriented.begin(),
                            block.reoriented.end());
  m_reorientedCount = reoriented;
}

TetMesh TetMesh::withCellScalars(std::vector<glm::dvec3> positions, std::vector<Tet> tets,
                                 std::vector<double> cellScalars, std::string scalarName) {
  if (cellScalars.size() != tets.size()) {
    std::ostringstream msg;
    msg << "mesh has " << tets.size() << " tets but " << cellScalars.size() << " cell values";
    throw std::invalid_argument(msg.str());
  }
  const size_t vertices = positions.size();
  TetMesh mesh(std::move(positions), std::move(tets), std::vector<double>(vertices, 0.0),
               std::move(scalarName));
  mesh.m_cellScalars = std::move(cellScalars);
  mesh.m_cellData = true;
  mesh.m_nonFiniteScalarCount = 0;
  mesh.computeScalarRange();
  return mesh;
}

void TetMesh::computeScalarRange() {
  bool haveScalar = false;
  m_scalarMin = m_scalarMax = 0.0;
  for (double s : fieldValues()) {
    if (!std::isfinite(s)) {
      ++m_nonFiniteScalarCount;
      continue;
    }
    if (!haveScalar) {
      m_scalarMin = m_scalarMax = s;
      haveScalar = true;
    }
    m_scalarMin = std::min(m_scalarMin, s);
    m_scalarMax = std::max(m_scalarMax, s);
  }
}

double TetMesh::tetVolume(size_t tet) const {
  const auto p = tetPoints(tet);
  return std::abs(orient3d(p[0], p[1], p[2], p[3])) / 6.0;
}

double TetMesh::totalVolume() const {
  double sum = 0.0;
  for (size_t i = 0; i < m_tets.size(); ++i) sum += tetVolume(i);
  return sum;
}

}  // namespace tet
