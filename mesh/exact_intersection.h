// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <glm/glm.hpp>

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

/// Intersects exactly; `dir` must be non-zero (a zero dir yields kMisses). Finite input only.
ExactTetIntersection intersectTetExact(const glm::dvec3& origin, const glm::dvec3& dir,
                                       const std::array<glm::dvec3, 4>& p);

}  // namespace tet
