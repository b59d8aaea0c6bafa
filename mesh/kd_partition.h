// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "mesh/bounds.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// Tetrahedra with their own corners: 4 points and 4 scalars per tet, no shared vertices.
/// What cutTet() returns; weldTetSoup() turns it back into an indexed TetMesh.
struct TetSoup {
  std::vector<glm::dvec3> points;  ///< 4 per tet
  std::vector<double> scalars;     ///< 4 per tet, the linear field at each corner

  size_t tetCount() const { return points.size() / 4; }
  void append(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s);
  /// Sum of the tets' volumes.
  double volume() const;
  /// ∫ scalar dV of the linear field: Σ volume × mean of the 4 corner values.
  double scalarIntegral() const;
};

/// The plane x[axis] = position (axis 0, 1, 2).
struct AxisPlane {
  int axis = 0;
  double position = 0.0;
};

/// Cuts one tet exactly by `plane` into tets below (x[axis] ≤ position) and above; a tet
/// that does not straddle the plane goes whole to its side (one lying in the plane: below).
/// Cut points lie on the edges, their coordinate on the axis set to `position` exactly,
/// with the scalar linearly interpolated along the edge, so the field is unchanged. Each
/// edge point is computed from the edge's endpoints in a fixed order (below end first), and
/// the quadrilaterals of the pieces are cut by the diagonal through their lexicographically
/// smallest point (mesh/cell_split.h), so two tets sharing a face cut it identically and
/// the welded pieces conform. Tets are appended with positive orientation.
void cutTet(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
            const AxisPlane& plane, TetSoup& below, TetSoup& above);

/// A k-d split of a box into convex regions, balanced by tet count: each node splits its
/// box across its longest axis at the quantile of the tet centroids that gives its two
/// children a share of the tets proportional to their number of regions.
class KdPartition {
 public:
  /// One node: an inner node splits at `plane`; a leaf (below < 0) is region `region`.
  struct Node {
    AxisPlane plane;
    int below = -1;  ///< child node on the side x[axis] ≤ position; -1 for a leaf
    int above = -1;
    int region = -1;
    Bounds box;
  };

  KdPartition() = default;
  /// Splits `bounds` into `regions` ≥ 1 regions balanced by `centroids` (a sample of the
  /// tets' centroids; the order does not matter). Deterministic: the same input gives the
  /// same tree on every process. Throws std::invalid_argument for regions < 1.
  KdPartition(const Bounds& bounds, std::vector<glm::dvec3> centroids, int regions);

  int regionCount() const { return m_regions; }
  const std::vector<Node>& nodes() const { return m_nodes; }
  /// The box of region r (faces on the split planes, the outer ones on the bounds).
  Bounds regionBox(int r) const;

  /// The regions front to back as seen from `eye`: at every split the child on the eye's
  /// side of the plane comes first. Valid for perspective and for an eye inside the mesh.
  std::vector<int> visibilityOrder(const glm::dvec3& eye) const;
  /// Front to back along a viewing direction (orthographic cameras).
  std::vector<int> visibilityOrderAlong(const glm::dvec3& direction) const;

  /// The region holding point `p` (a point on a split plane: the region below it).
  int regionOf(const glm::dvec3& p) const;

  /// The tets of `mesh` grouped by the region of their centroid, uncut, each group with only
  /// the vertices it uses (positions and scalars bit for bit): spatially coherent pieces
  /// of the same mesh, for writing a parallel file.
  std::vector<TetMesh> pieces(const TetMesh& mesh) const;

  /// Every tet of `mesh` cut exactly into the regions (cutTet at every plane it straddles):
  /// element r is region r's mesh, its corners welded as they are added (bit-identical
  /// position and scalar: one vertex), so pieces of neighbouring tets share vertices and the
  /// region conforms. Indexed, about 23 bytes a tet, not a soup's 128.
  std::vector<TetMesh> cut(const TetMesh& mesh) const;

 private:
  int build(const Bounds& box, std::vector<glm::dvec3>::iterator first,
            std::vector<glm::dvec3>::iterator last, int regions, int& nextRegion);

  std::vector<Node> m_nodes;  ///< m_nodes[0] is the root
  int m_regions = 0;
};

/// Centroids of every `stride`-th tet of `mesh` (stride ≥ 1), the sample KdPartition needs.
std::vector<glm::dvec3> sampleCentroids(const TetMesh& mesh, size_t stride);

/// The indexed mesh of a soup: corners with bit-identical position and scalar become one
/// vertex, so pieces cut from neighbouring tets share their vertices again.
TetMesh weldTetSoup(const TetSoup& soup, std::string scalarName);

/// One mesh of several (the pieces of a parallel file): vertices with bit-identical
/// position and scalar, such as the points two pieces share, become one.
TetMesh mergeMeshes(const std::vector<TetMesh>& meshes);

}  // namespace tet
