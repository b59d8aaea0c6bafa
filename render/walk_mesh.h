// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mesh/fresh_memory.h"
#include "mesh/neighbours.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// What the neighbour walk keeps per mesh: built once, reused for every view and transfer
/// function (only the visibility mask is per transfer function).
///
/// One copy of the mesh: the walk reads the mesh's own tets, positions and scalars and
/// adds only the four packed neighbour codes `4·tet + face` of FaceNeighbours per tet (16
/// bytes), so a step reads the next tet and its entry face from one word (Aman, Demirci &
/// Güdükbay 2022). Faces are paired among the tets that occupy space: a zero-volume tet
/// gets no neighbours and its faces count as boundary of the tets beside it. Only a mesh
/// whose file order is incoherent gets its own, reordered copy (see reordered()).
class WalkMesh {
 public:
  /// Code of a face with no single tet across it (boundary or non-manifold).
  static constexpr uint32_t kNoNeighbour = FaceNeighbours::kNonManifold;
  using Codes = std::array<uint32_t, 4>;

  /// Pairs the faces and flags the flat tets. `mesh` must outlive it.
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
  /// steps touch neighbouring memory; only then does the walk keep tets, positions and
  /// scalars of its own. Everything here is by local index; meshTet() and localTet()
  /// convert.
  bool reordered() const { return !m_meshTet.empty(); }
  uint32_t meshTet(uint32_t local) const { return m_meshTet.empty() ? local : m_meshTet[local]; }
  uint32_t localTet(uint32_t meshTet) const {
    return m_localTet.empty() ? meshTet : m_localTet[meshTet];
  }
  /// Vertex ids of (local) tet `t`, local vertex numbers.
  const Tet& tet(uint32_t t) const { return m_tets[t]; }
  /// 4·neighbour + its face across each face of `t` (face i opposite vertex i), or
  /// >= kNoNeighbour.
  const Codes& next(uint32_t t) const { return m_next[t]; }
  /// Position of local vertex `v`: the mesh's very doubles.
  const glm::dvec3& position(uint32_t v) const { return m_positions[v]; }
  double scalar(uint32_t v) const { return m_scalars[v]; }
  /// All the scalars, by local vertex (for a kernel that gathers them).
  const double* scalars() const { return m_scalars; }
  /// True when the walk's planes can never give the (local) tet a crossing (a face of zero
  /// height).
  bool flat(uint32_t tet) const { return (m_shape[tet] & kFlatShape) != 0; }
  /// False for a tet of zero or negative volume (exact orientation): culled under every
  /// transfer function, as occupiesSpace() culls it for every backend.
  bool occupiesSpace(uint32_t tet) const { return (m_shape[tet] & kNoVolume) == 0; }
  /// The rank of each of the (local) tet's four vertex ids among the four (ties by
  /// position), two bits each from vertex 0: the order of canonicalFace() without sorting.
  /// Per mesh, so that a transfer function's flags need not compute it.
  uint8_t rankCode(uint32_t tet) const { return rankCodes()[m_shape[tet] & kRankMask]; }
  /// The shape byte of the (local) tet: rankCodes() index in the low five bits, then
  /// kFlatShape and kNoVolume. For a pass over every tet that wants all three at once.
  uint8_t shape(uint32_t tet) const { return m_shape[tet]; }
  static constexpr uint8_t kRankMask = 31, kFlatShape = 32, kNoVolume = 64;
  /// The 24 rank codes (the permutations of 0..3, two bits each), by shape index.
  static const std::array<uint8_t, 24>& rankCodes();
  /// Largest |coordinate| of the mesh: the scale of rounding in its face planes.
  double coordinateScale() const { return m_coordinateScale; }

  /// Appends to `out` the tets around vertex `v` reachable from `start` (which holds v)
  /// through faces holding v: the vertex star where it is manifold. At most `limit` tets.
  void star(uint32_t start, uint32_t v, std::vector<uint32_t>& out, size_t limit) const;

  size_t boundaryFaceCount() const { return m_boundaryFaces; }
  size_t nonManifoldFaceCount() const { return m_nonManifoldFaces; }
  size_t flatTetCount() const { return m_flatCount; }
  /// The arrays the walk keeps beside the mesh, by name.
  std::vector<std::pair<std::string, uint64_t>> memory() const;
  double buildSeconds() const { return m_buildSeconds; }

 private:
  const TetMesh* m_mesh;
  const Tet* m_tets;                // the mesh's, or m_ownTets
  const glm::dvec3* m_positions;    // the mesh's, or m_ownPositions
  const double* m_scalars;          // the mesh's, or m_ownScalars
  NeighbourCodes m_next;
  UninitVector<uint8_t> m_shape;     // per local tet: rank index, kFlatShape, kNoVolume
  std::vector<uint32_t> m_meshTet;   // local → mesh tet; empty: the same
  std::vector<uint32_t> m_localTet;  // mesh → local tet; empty: the same
  std::vector<Tet> m_ownTets;        // only when reordered
  std::vector<glm::dvec3> m_ownPositions;
  std::vector<double> m_ownScalars;
  double m_coordinateScale = 0.0;
  size_t m_boundaryFaces = 0;
  size_t m_nonManifoldFaces = 0;
  size_t m_flatCount = 0;
  double m_buildSeconds = 0.0;
};

}  // namespace tet
