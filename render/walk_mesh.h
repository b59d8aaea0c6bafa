// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <vector>

#include "mesh/tet_mesh.h"

namespace tet {

/// What the neighbour walk keeps per mesh: built once, reused for every view and transfer
/// function (only the visibility mask is per transfer function).
///
/// Layout for the step (Aman, Demirci & Güdükbay 2022, "Tet32"): one 32-byte record per tet
/// with its four vertex ids and the four packed neighbour codes `4·tet + face` of
/// FaceNeighbours, so one cache line gives the next tet and its entry face; positions and
/// scalars packed per vertex (x, y, z, s) in one 32-byte record. Faces are paired among the
/// tets that occupy space: a zero-volume tet gets no neighbours and its faces count as
/// boundary of the tets beside it.
class WalkMesh {
 public:
  /// Code of a face with no single tet across it (boundary or non-manifold).
  static constexpr uint32_t kNoNeighbour = 0xFFFFFFFEu;

  struct TetRecord {
    Tet v;                         ///< vertex ids, as in the mesh
    std::array<uint32_t, 4> next;  ///< 4·neighbour + its face, or >= kNoNeighbour
  };
  static_assert(sizeof(TetRecord) == 32);

  /// Builds the records and the flat-tet flags. `mesh` must outlive it.
  /// Throws std::invalid_argument when a face is held by more than two tets (overlapping
  /// tets, which no walk through faces can order), naming the first such face.
  explicit WalkMesh(const TetMesh& mesh);
  ~WalkMesh();
  WalkMesh(const WalkMesh&) = delete;
  WalkMesh& operator=(const WalkMesh&) = delete;

  const TetMesh& mesh() const { return *m_mesh; }
  /// The walk's own numbering of tets and vertices ("local"): the mesh's, unless its file
  /// order is incoherent (consecutive tets far apart: a shuffled or badly ordered mesh),
  /// when tets and vertices are sorted along a Morton curve at build, so that the walk's
  /// steps touch neighbouring memory. Records, vertices and flags are by local index;
  /// meshTet() and localTet() convert.
  bool reordered() const { return !m_meshTet.empty(); }
  uint32_t meshTet(uint32_t local) const { return m_meshTet.empty() ? local : m_meshTet[local]; }
  uint32_t localTet(uint32_t meshTet) const {
    return m_localTet.empty() ? meshTet : m_localTet[meshTet];
  }
  const TetRecord& record(uint32_t tet) const { return m_records[tet]; }
  /// Position (x, y, z) and scalar (w) of local vertex `v`: the mesh's very doubles.
  const glm::dvec4& vertex(uint32_t v) const { return m_vertices[v]; }
  /// True when the walk's planes can never give the (local) tet a crossing (a face of zero
  /// height).
  bool flat(uint32_t tet) const { return m_flat[tet] != 0; }
  const std::vector<uint8_t>& flatFlags() const { return m_flat; }
  /// Largest |coordinate| of the mesh: the scale of rounding in its face planes.
  double coordinateScale() const { return m_coordinateScale; }

  /// Appends to `out` the tets around vertex `v` reachable from `start` (which holds v)
  /// through faces holding v: the vertex star where it is manifold. At most `limit` tets.
  void star(uint32_t start, uint32_t v, std::vector<uint32_t>& out, size_t limit) const;

  size_t boundaryFaceCount() const { return m_boundaryFaces; }
  size_t nonManifoldFaceCount() const { return m_nonManifoldFaces; }
  size_t flatTetCount() const { return m_flatCount; }
  uint64_t memoryBytes() const;
  double buildSeconds() const { return m_buildSeconds; }

 private:
  const TetMesh* m_mesh;
  std::vector<TetRecord> m_records;
  std::vector<glm::dvec4> m_vertices;
  std::vector<uint8_t> m_flat;
  std::vector<uint32_t> m_meshTet;   // local → mesh tet; empty: the same
  std::vector<uint32_t> m_localTet;  // mesh → local tet; empty: the same
  double m_coordinateScale = 0.0;
  size_t m_boundaryFaces = 0;
  size_t m_nonManifoldFaces = 0;
  size_t m_flatCount = 0;
  double m_buildSeconds = 0.0;
};

}  // namespace tet
