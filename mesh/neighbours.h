// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "mesh/fresh_memory.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// The three vertex indices of a face, ascending.
using FaceVertices = std::array<uint32_t, 3>;

/// Vertices of face `face` of `t` (face i is the one opposite vertex i), in the tet's
/// order with vertex `face` left out: (1,2,3), (0,2,3), (0,1,3), (0,1,2).
inline FaceVertices tetFace(const Tet& t, int face) {
  FaceVertices f{};
  for (int k = 0, n = 0; k < 4; ++k)
    if (k != face) f[n++] = t[k];
  return f;
}

/// The four packed neighbour codes of every tet (FaceNeighbours::code()), in an array that
/// its builder writes whole, so not zeroed first.
using NeighbourCodes = UninitVector<std::array<uint32_t, 4>>;

/// A face held by more than two tets: the face walk cannot say which one is across.
struct NonManifoldFace {
  FaceVertices vertices;  ///< ascending
  uint32_t tetCount = 0;  ///< how many tets hold it (> 2)
  uint32_t firstTet = 0;  ///< the lowest-numbered of them
};

/// For every face of every tet, the tet across it and which of its faces that is, or
/// "boundary". Face i of a tet is the face opposite its vertex i.
///
/// Built once from the tets alone (no geometry): every face is bucketed by its smallest
/// vertex (a counting sort, expected O(n)), each bucket is sorted by the other two vertices
/// and equal faces are paired; buckets are processed in parallel with oneTBB, and the
/// result does not depend on the thread count. Stored flat, 16 bytes per tet: one packed
/// code `4·tet + face` per face, so that a walk reads the next tet and its entry face from
/// one word. Faces held by more than two tets are not paired: they get kNonManifold and are
/// listed in nonManifoldFaces(). A tet that names a vertex twice has two equal faces, which
/// are paired with each other (checkMesh leaves such tets out). Immutable.
class FaceNeighbours {
 public:
  /// Code of a face that no other tet holds.
  static constexpr uint32_t kBoundary = 0xFFFFFFFFu;
  /// Code of a face held by three or more tets.
  static constexpr uint32_t kNonManifold = 0xFFFFFFFEu;
  /// Largest tet count the packed codes can address.
  static constexpr size_t kMaxTets = (size_t(1) << 30) - 1;

  /// No tets.
  FaceNeighbours() = default;
  /// Throws std::invalid_argument when a tet refers to a vertex >= vertexCount or there
  /// are more than kMaxTets tets.
  FaceNeighbours(const std::vector<Tet>& tets, size_t vertexCount);
  /// The neighbours of a mesh's tets.
  explicit FaceNeighbours(const TetMesh& mesh) : FaceNeighbours(mesh.tets(), mesh.vertexCount()) {}

  /// Tets the structure was built from.
  size_t tetCount() const { return m_codes.size(); }
  /// The packed code of face `face` of `tet`: 4·neighbour + neighbour's face, kBoundary or
  /// kNonManifold.
  uint32_t code(uint32_t tet, int face) const { return m_codes[tet][face]; }
  /// The tet across face `face` of `tet`, or kBoundary / kNonManifold.
  uint32_t neighbour(uint32_t tet, int face) const {
    const uint32_t c = m_codes[tet][face];
    return c >= kNonManifold ? c : c >> 2;
  }
  /// Which face of neighbour(tet, face) is the shared one (0–3); -1 when there is none.
  int neighbourFace(uint32_t tet, int face) const {
    const uint32_t c = m_codes[tet][face];
    return c >= kNonManifold ? -1 : int(c & 3u);
  }
  /// All codes, one array of four per tet.
  const NeighbourCodes& codes() const& { return m_codes; }
  /// The codes moved out of a structure about to be dropped (no copy of 16 bytes a tet).
  NeighbourCodes codes() && { return std::move(m_codes); }

  /// Faces held by exactly one tet.
  size_t boundaryFaceCount() const { return m_boundaryFaceCount; }
  /// Faces held by exactly two tets (each counted once).
  size_t interiorFaceCount() const { return m_interiorFaceCount; }
  /// Faces held by more than two tets, ordered by their vertices.
  const std::vector<NonManifoldFace>& nonManifoldFaces() const { return m_nonManifoldFaces; }

 private:
  NeighbourCodes m_codes;
  size_t m_boundaryFaceCount = 0;
  size_t m_interiorFaceCount = 0;
  std::vector<NonManifoldFace> m_nonManifoldFaces;
};

}  // namespace tet
