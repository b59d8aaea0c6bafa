// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>

namespace tet {

/// A segment: the piece of a ray inside one tetrahedron, the record every backend
/// produces and every integrator consumes. Inside a tet the scalar is linear along the
/// ray, so the scalar at entry and exit determines it on the whole segment.
struct Segment {
  uint32_t tet = 0;     ///< index into TetMesh::tets()
  double tEnter = 0.0;  ///< ray parameter (world length) where the ray enters
  double tExit = 0.0;   ///< ... and leaves; tExit > tEnter for a segment of positive length
  double sEnter = 0.0;  ///< interpolated scalar at tEnter
  double sExit = 0.0;   ///< interpolated scalar at tExit
  double length() const { return tExit - tEnter; }
};

/// Front-to-back order: by entry distance, ties by tet index, so that the order (and so
/// the image) does not depend on the order a backend found the segments in.
inline bool segmentBefore(const Segment& a, const Segment& b) {
  return a.tEnter < b.tEnter || (a.tEnter == b.tEnter && a.tet < b.tet);
}

}  // namespace tet
