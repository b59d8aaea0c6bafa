// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "mesh/tet_mesh.h"

namespace tet {

/// Why a tet has exactly zero volume (exact predicates), most specific first.
enum class Degeneracy {
  kCoincident,  ///< two of its corners are the same point (or the same vertex index)
  kCollinear,   ///< three corners on one line, no two equal
  kCoplanar,    ///< four corners in one plane, no three on a line
};

/// Shape classes of poorly shaped tets (after Cheng, Dey, Edelsbrunner, Facello & Teng,
/// "Sliver exudation", J. ACM 2000, and Shewchuk, "What is a good linear finite
/// element?", 2002). A tet is poorly shaped when it has a short edge (shorter than
/// kShortEdgeRatio × its longest), or a dihedral angle below kSmallDihedralDeg or above
/// kLargeDihedralDeg. Its corners are clustered by its short edges:
/// - two clusters (it collapses towards a segment): needle;
/// - three clusters (it collapses towards a triangle): wedge;
/// - four clusters (no short edge; it collapses towards a plane): cap when one corner
///   sees all three of its edges with a dihedral angle over 90° (that corner sits over
///   the opposite face), sliver otherwise (two opposite edges cross in projection).
enum class TetShape { kGood, kNeedle, kWedge, kCap, kSliver };
inline constexpr double kShortEdgeRatio = 0.2;
inline constexpr double kSmallDihedralDeg = 10.0;
inline constexpr double kLargeDihedralDeg = 165.0;

/// The six dihedral angles of a non-degenerate tet, in degrees, at edges
/// (0,1) (0,2) (0,3) (1,2) (1,3) (2,3).
std::array<double, 6> dihedralAnglesDeg(const std::array<glm::dvec3, 4>& p);
/// Circumradius over shortest edge; sqrt(6)/4 ≈ 0.612 for the regular tet.
double radiusEdgeRatio(const std::array<glm::dvec3, 4>& p);
/// The class of a non-degenerate tet (see TetShape).
TetShape classifyShape(const std::array<glm::dvec3, 4>& p);
/// The same with the angles of dihedralAnglesDeg(p) already at hand.
TetShape classifyShape(const std::array<glm::dvec3, 4>& p, const std::array<double, 6>& angles);

/// How checkMesh works.
struct CheckOptions {
  /// Vertices closer than this (world units) count as near duplicates; nullopt:
  /// 1e-9 × the bounding-box diagonal; 0: exact duplicates only.
  std::optional<double> tolerance;
  /// How many example indices each defect keeps.
  size_t maxExamples = 10;
};

/// How many elements have one defect, and the first few of them (indices ascending).
struct DefectList {
  size_t count = 0;
  std::vector<uint64_t> examples;
  /// Counts one more and keeps its index while fewer than maxExamples are kept.
  void add(uint64_t index, size_t maxExamples) {
    ++count;
    if (examples.size() < maxExamples) examples.push_back(index);
  }
};

/// Shape statistics over the tets of non-zero volume (double precision).
struct QualityStats {
  size_t measured = 0;  ///< tets the statistics cover
  double minDihedralDeg = 0.0, maxDihedralDeg = 0.0;
  double minRadiusEdge = 0.0, maxRadiusEdge = 0.0, meanRadiusEdge = 0.0;
  double minVolume = 0.0, maxVolume = 0.0, totalVolume = 0.0;
  size_t needles = 0, wedges = 0, caps = 0, slivers = 0;
  /// All six dihedral angles of every measured tet in 18 bins of 10° (bin k: [10k, 10k+10)).
  std::array<size_t, 18> dihedralHistogram{};
};

/// Everything `tetrender check` finds. Counts are exact; each defect is counted once, in
/// the most specific place (see checkMesh).
struct MeshReport {
  size_t vertexCount = 0, tetCount = 0;  ///< of the mesh checked
  double tolerance = 0.0;                ///< the near-duplicate distance used

  // Orientation, exact, in the orientation the tets had when read.
  size_t positiveTets = 0;
  DefectList invertedTets;                                         ///< negative orientation
  DefectList zeroVolumeTets;                                       ///< orientation exactly zero
  size_t coincidentTets = 0, collinearTets = 0, coplanarTets = 0;  ///< split of zeroVolumeTets

  QualityStats quality;

  // Topology.
  DefectList duplicateVertices;      ///< exactly equal to a lower-numbered vertex
  DefectList nearDuplicateVertices;  ///< within tolerance of a lower-numbered one, not equal
  DefectList unusedVertices;         ///< in no tet
  DefectList duplicateTets;          ///< same vertex set as a lower-numbered tet
  DefectList nonManifoldFaces;       ///< faces held by > 2 tets; examples: lowest tet
  /// Boundary faces that overlap another boundary face with positive area in the same
  /// plane: a face of one tet that is not a face of its neighbour (hanging faces, crossing
  /// diagonals). Examples: packed 4·tet + face.
  DefectList nonConformingFaces;
  size_t boundaryFaces = 0, interiorFaces = 0;  ///< faces held by one tet / by two tets
  size_t openBoundaryEdges = 0;            ///< boundary edges in an odd number of boundary faces
  size_t nonManifoldBoundaryEdges = 0;     ///< boundary edges in 4, 6, … boundary faces
  size_t nonManifoldBoundaryVertices = 0;  ///< boundary faces around it form > 1 fan
  /// Connected through shared faces and through non-conforming contacts (those are
  /// reported as nonConformingFaces, not again as extra components).
  size_t components = 0;
  DefectList nonFiniteScalars;  ///< NaN or Inf

  double seconds = 0.0;  ///< wall time of the check

  /// No boundary edge lies in an odd number of boundary faces.
  bool boundaryClosed() const { return openBoundaryEdges == 0; }
  /// No non-manifold boundary edge and no pinched boundary vertex.
  bool boundaryManifold() const {
    return nonManifoldBoundaryEdges == 0 && nonManifoldBoundaryVertices == 0;
  }
  /// Defects that make the mesh invalid (quality classes are not defects).
  size_t defectCount() const;
  /// No defect at all.
  bool valid() const { return defectCount() == 0; }
};

/// Checks a mesh: exact orientation of every tet as it was read (TetMesh::reorientedTets()
/// undoes the constructor's normalisation), the zero-volume kind, shape quality, and
/// topology. Each defect is reported once: the topology is computed after merging exactly
/// equal vertices, leaving out tets with a repeated vertex and all but the first copy of
/// duplicate tets; boundary edges and vertices of non-manifold faces are not counted again.
MeshReport checkMesh(const TetMesh& mesh, const CheckOptions& options = {});

/// What fixMesh changed.
struct FixSummary {
  size_t mergedVertices = 0;         ///< exact and near duplicates merged into one
  size_t reorientedTets = 0;         ///< negative tets of the file made positive
  size_t droppedZeroVolumeTets = 0;  ///< after merging
  size_t droppedDuplicateTets = 0;
  size_t droppedUnusedVertices = 0;
};

/// A repaired copy and what changed.
struct FixResult {
  TetMesh mesh;        ///< the repaired mesh, every tet positive
  FixSummary summary;  ///< what changed
};

/// Repairs what can be repaired: merges duplicate vertices (exact, and within the
/// tolerance; clusters are chained), reorients negative tets, drops tets of zero volume
/// (exact) and duplicate tets, drops unused vertices. Each vertex keeps the position and
/// scalar of the lowest-numbered vertex of its cluster. Non-manifold faces, non-conforming
/// faces and components are left as they are.
FixResult fixMesh(const TetMesh& mesh, const CheckOptions& options = {});

}  // namespace tet
