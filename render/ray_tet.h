// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <optional>

#include "render/ray.h"

namespace tet {

/// Where a ray crosses one tet: entry and exit parameters (tEnter < tExit) and the
/// barycentric coordinates of the entry and exit points.
struct TetCrossing {
  double tEnter = 0.0;
  double tExit = 0.0;
  std::array<double, 4> baryEnter{};
  std::array<double, 4> baryExit{};
};

/// Intersects a ray (t in [0, ∞)) with a tet by clipping it against the four face planes.
///
/// Watertight by construction: each face plane is computed from its three vertices sorted
/// by their global index `ids`, so two tets sharing a face compute the very same plane and
/// the same crossing parameter, bit for bit — the exit of one is the entry of the next, and
/// no ray slips between them (the seed paper's footnote). A ray lying exactly in a face
/// plane — along a shared face or a shared edge — is decided as if displaced by a fixed
/// infinitesimal offset (simulation of simplicity), so exactly one of the tets around that
/// face or edge keeps it. A crossing of zero length is no crossing; a zero-volume tet
/// never yields one, and nothing here produces NaN or Inf for finite input.
std::optional<TetCrossing> intersectTet(const Ray& ray, const std::array<glm::dvec3, 4>& p,
                                        const std::array<uint32_t, 4>& ids);

/// The same for a stand-alone tet, its vertices numbered 0..3.
inline std::optional<TetCrossing> intersectTet(const Ray& ray, const std::array<glm::dvec3, 4>& p) {
  return intersectTet(ray, p, {0, 1, 2, 3});
}

/// The scalar at barycentric coordinates `bary`, clamped to the range of the vertex values
/// (the linear interpolant never leaves it; rounding may).
double interpolateScalar(const std::array<double, 4>& bary, const std::array<double, 4>& s);

}  // namespace tet
