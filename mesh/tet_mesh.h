// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <utility>
#include <vector>

#include "mesh/bounds.h"

namespace tet {

/// Four 0-based vertex indices of one tetrahedron.
using Tet = std::array<uint32_t, 4>;

/// orient3d of docs/conventions.md §1: positive when p3 lies on the side of plane (p0,p1,p2) that
/// the right-hand rule about p0→p1→p2 points to. Equals six times the signed volume. Plain double
/// arithmetic; the exact sign is the CGAL checks' business.
double orient3d(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                const glm::dvec3& p3);

/// An unstructured tetrahedral mesh with one scalar per vertex (docs/conventions.md §1), or
/// one per tet (cell data: constant over each tet, every tet of a split cell holding its
/// cell's value).
///
/// Flat parallel arrays: positions, tets and scalars; no per-tet objects. The constructor
/// validates the input once (index range, finite coordinates, array sizes) and throws
/// std::invalid_argument naming the index and value at fault. Every tet is normalised to
/// positive orientation by swapping its last two vertices where needed; tets of zero
/// volume are kept and counted, never rejected. Immutable afterwards.
class TetMesh {
 public:
  TetMesh() = default;
  TetMesh(std::vector<glm::dvec3> positions, std::vector<Tet> tets, std::vector<double> scalars,
          std::string scalarName = "scalar");
  /// A mesh whose scalar is cell data: `cellScalars` holds one value per tet (constant over
  /// it). The per-vertex scalars() are then 0 and not the field; tetScalars() gives the
  /// tet's value four times, so every reader of a tet's scalar range sees the constant.
  static TetMesh withCellScalars(std::vector<glm::dvec3> positions, std::vector<Tet> tets,
                                 std::vector<double> cellScalars, std::string scalarName);

  size_t vertexCount() const { return m_positions.size(); }
  size_t tetCount() const { return m_tets.size(); }
  const std::vector<glm::dvec3>& positions() const { return m_positions; }
  const std::vector<Tet>& tets() const { return m_tets; }
  /// One value per vertex; may hold NaN or Inf (counted, see nonFiniteScalarCount()).
  /// All 0 for cell data (see cellScalars()).
  const std::vector<double>& scalars() const { return m_scalars; }
  /// True when the scalar is per tet (cell data), in cellScalars().
  bool cellData() const { return m_cellData; }
  /// One value per tet for cell data, else empty.
  const std::vector<double>& cellScalars() const { return m_cellScalars; }
  /// The field's values as held: cellScalars() for cell data, else scalars().
  const std::vector<double>& fieldValues() const { return m_cellData ? m_cellScalars : m_scalars; }
  const std::string& scalarName() const { return m_scalarName; }

  std::array<glm::dvec3, 4> tetPoints(size_t tet) const {
    const Tet& t = m_tets[tet];
    return {m_positions[t[0]], m_positions[t[1]], m_positions[t[2]], m_positions[t[3]]};
  }
  /// The scalar at the tet's four vertices (cell data: the tet's value, four times).
  std::array<double, 4> tetScalars(size_t tet) const {
    if (m_cellData) {
      const double c = m_cellScalars[tet];
      return {c, c, c, c};
    }
    const Tet& t = m_tets[tet];
    return {m_scalars[t[0]], m_scalars[t[1]], m_scalars[t[2]], m_scalars[t[3]]};
  }
  /// Volume of one tet (>= 0 after normalisation), world units cubed.
  double tetVolume(size_t tet) const;
  /// Sum of all tet volumes.
  double totalVolume() const;

  const Bounds& bounds() const { return m_bounds; }
  /// Smallest and largest finite scalar; {0, 0} when there is none.
  double scalarMin() const { return m_scalarMin; }
  double scalarMax() const { return m_scalarMax; }

  /// Tets whose orient3d evaluated to exactly zero in double.
  size_t zeroVolumeCount() const { return m_zeroVolumeCount; }
  /// Tets whose orient3d, in their stored (normalised) vertex order, is not positive: the
  /// zero ones, those it overflows to NaN, and reoriented ones whose swapped order rounds to
  /// zero or below again. When none, every tet occupies space by that test.
  size_t notPositiveCount() const { return m_notPositiveCount; }
  /// Tets that arrived with negative orientation and were reoriented.
  size_t reorientedCount() const { return m_reorientedCount; }
  /// Indices of the tets the constructor reoriented (their last two vertices were swapped),
  /// ascending. With it the file's own orientation can be recovered (`tetrender check`
  /// reports inverted tets as they were read) while rendering only sees positive tets.
  const std::vector<uint32_t>& reorientedTets() const { return m_reorientedTets; }
  size_t nonFiniteScalarCount() const { return m_nonFiniteScalarCount; }
  /// The mesh's arrays by name and their bytes, as held (capacity, not size).
  std::vector<std::pair<std::string, uint64_t>> memory() const {
    return {{"mesh_tets", m_tets.capacity() * sizeof(Tet)},
            {"mesh_positions", m_positions.capacity() * sizeof(glm::dvec3)},
            {"mesh_scalars", m_scalars.capacity() * sizeof(double)},
            {"mesh_cell_scalars", m_cellScalars.capacity() * sizeof(double)},
            {"mesh_reoriented", m_reorientedTets.capacity() * sizeof(uint32_t)}};
  }

 private:
  void computeScalarRange();
  std::vector<glm::dvec3> m_positions;
  std::vector<Tet> m_tets;
  std::vector<double> m_scalars;
  std::vector<double> m_cellScalars;
  bool m_cellData = false;
  std::string m_scalarName;
  Bounds m_bounds;
  double m_scalarMin = 0.0;
  double m_scalarMax = 0.0;
  size_t m_zeroVolumeCount = 0;
  size_t m_reorientedCount = 0;
  size_t m_notPositiveCount = 0;
  size_t m_nonFiniteScalarCount = 0;
  std::vector<uint32_t> m_reorientedTets;
};

}  // namespace tet
