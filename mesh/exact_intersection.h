// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "mesh/tet_mesh.h"

namespace tet {

/// How a ray meets a tetrahedron, decided with exact arithmetic.
enum class ExactContact {
  kMisses,        ///< no common point
  kCrosses,       ///< a segment of positive length through the tet's interior
  kTouchesPoint,  ///< exactly one common point (a vertex, a point of an edge, or the origin
                  ///< on a face)
  kTouchesEdge,   ///< a segment of positive length along one of the six edges
  kTouchesFace,   ///< a segment of positive length within one face plane, not on an edge
  kDegenerate,  ///< the tet has zero volume: it occupies no space (docs/conventions.md §1), nothing
                ///< to cross
};

/// "crosses", "touches at a point", ...: for reports.
const char* exactContactName(ExactContact contact);

/// The exact meeting of the ray {origin + t·dir, t >= 0} with a tetrahedron.
///
/// Computed with CGAL's exact kernel from the very doubles given (every decision exact; only
/// the reported parameters below are rounded), so it is the referee for the
/// floating-point intersection of the renderer and for disagreements between backends.
/// The parameter t is in units of |dir| (world length when dir is unit, as a Ray's is).
struct ExactTetIntersection {
  ExactContact contact = ExactContact::kMisses;
  /// Where the ray enters and leaves the closed tet (equal for kTouchesPoint), each the exact
  /// value rounded to double with relative error below 2^-45 (≈ 3e-14; exact rationals
  /// are evaluated when interval arithmetic is not that tight). Zero for kMisses and kDegenerate.
  double tEnter = 0.0;
  double tExit = 0.0;
  /// The exact tExit − tEnter, rounded once the same way (a tiny crossing is not lost to
  /// cancellation).
  double tLength = 0.0;
  /// How many of the four face planes hold the entry (and the exit) point exactly:
  /// 0 the interior (only a ray starting inside), 1 a face, 2 an edge, 3 a vertex.
  int facesAtEnter = 0;
  int facesAtExit = 0;
  /// True when the ray passes through the interior: contact == kCrosses.
  bool crosses() const { return contact == ExactContact::kCrosses; }
};

/// The exact signs (−1, 0, +1) of det[b − a, c − a, origin − a] and det[b − a, c − a, dir]:
/// where a ray's origin lies against the plane of triangle (a, b, c), and which way the ray
/// goes through it. For the float clipping to fall back on when its own n·dir or n·(o − a)
/// rounds to exactly zero (a face parallel, or an origin on a face, only up to rounding).
struct ExactPlaneSigns {
  int dist = 0;
  int rate = 0;
};
ExactPlaneSigns exactPlaneSigns(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                                const glm::dvec3& origin, const glm::dvec3& dir);

/// Intersects exactly; `dir` must be non-zero (a zero dir yields kMisses). Finite input only.
ExactTetIntersection intersectTetExact(const glm::dvec3& origin, const glm::dvec3& dir,
                                       const std::array<glm::dvec3, 4>& p);

}  // namespace tet

namespace tet {

/// The limit, as ε → 0⁺, of the crossing of a ray displaced by ε·v1 + ε²·v2 with a
/// tetrahedron (simulation of simplicity), decided exactly.
///
/// Where the ray does not lie in any face plane this is the exact closed crossing (the
/// displacement changes its length by O(ε)). Where it lies exactly in a face plane, the
/// displaced ray is on the side of that plane the sign of n·v1 (then n·v2) says, so of the
/// tets sharing that face (or the edge it runs along) exactly one keeps it. The shared
/// displacement makes the lengths of all tets of a mesh add up to the chord of the union,
/// for every ray. A zero-volume tet has length 0.
struct PerturbedTetCrossing {
  ExactContact contact = ExactContact::kMisses;  ///< of the undisplaced ray, as above
  double tEnter = 0.0;  ///< of the closed contact, rounded (relative error < 2^-45)
  double tExit = 0.0;
  double closedLength = 0.0;     ///< tExit − tEnter of the closed contact (0: none or a point)
  double perturbedLength = 0.0;  ///< the displaced ray's length: closedLength or 0
};

/// Computes PerturbedTetCrossing from the very doubles given: interval arithmetic first,
/// exact rationals where intervals cannot decide (every sign is exact). `dir` non-zero.
PerturbedTetCrossing intersectTetPerturbedExact(const glm::dvec3& origin, const glm::dvec3& dir,
                                                const glm::dvec3& v1, const glm::dvec3& v2,
                                                const std::array<glm::dvec3, 4>& p);

/// The contact of a ray with one tet of a mesh, for ExactChord.
struct ExactChordPiece {
  uint32_t tet = 0;
  PerturbedTetCrossing crossing;
};

/// The exact chord of a ray through the union of a mesh's tets (see ExactChordReference).
struct ExactChord {
  double chord = 0.0;  ///< Σ perturbedLength over all tets (each term exact, rounded once)
  /// Every tet the ray crosses or touches along a segment of positive length, by tet index.
  std::vector<ExactChordPiece> pieces;
};

/// The exact chord of rays through a mesh's union: the sum over its tets of
/// intersectTetPerturbedExact(), which for tets with disjoint interiors is the length of
/// the displaced ray inside the union, in the limit. A double-precision box test (boxes
/// widened far beyond rounding) leaves out the tets a ray cannot meet. Brute force over
/// the boxes: meant for test meshes of up to some thousands of tets. Thread-safe.
class ExactChordReference {
 public:
  explicit ExactChordReference(const TetMesh& mesh);
  ExactChord chord(const glm::dvec3& origin, const glm::dvec3& dir, const glm::dvec3& v1,
                   const glm::dvec3& v2) const;

 private:
  const TetMesh& m_mesh;
  std::vector<glm::dvec3> m_lo, m_hi;  // per tet, widened
};

}  // namespace tet
