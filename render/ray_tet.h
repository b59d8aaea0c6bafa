// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <limits>
#include <optional>
#include <utility>

#include "mesh/exact_intersection.h"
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

/// Face i of a tet (the face opposite vertex i) as the tet's local vertex numbers in
/// ascending global index `ids`: the canonical order both tets sharing the face use.
inline std::array<int, 3> canonicalFace(const std::array<uint32_t, 4>& ids, int i) {
  std::array<int, 3> f{};
  for (int k = 0, n = 0; k < 4; ++k)
    if (k != i) f[n++] = k;
  if (ids[f[0]] > ids[f[1]]) std::swap(f[0], f[1]);
  if (ids[f[1]] > ids[f[2]]) std::swap(f[1], f[2]);
  if (ids[f[0]] > ids[f[1]]) std::swap(f[0], f[1]);
  return f;
}

/// One face plane against a ray: n = (b − a) × (c − a) from the face's vertices in
/// canonical order, the signed distances (scaled by |n|) of the ray origin and of the
/// opposite vertex, and the rate along the ray. Every backend evaluates faces through this
/// one function, so two tets sharing a face get the very same numbers, bit for bit.
struct FaceEval {
  glm::dvec3 n{0.0};
  double dist = 0.0;    ///< n·(origin − a)
  double rate = 0.0;    ///< n·dir
  double height = 0.0;  ///< n·(opposite − a): > 0 when n points into the tet
};
inline FaceEval evalFace(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                         const glm::dvec3& opposite, const Ray& ray) {
  FaceEval e;
  e.n = glm::cross(b - a, c - a);
  e.height = glm::dot(e.n, opposite - a);
  e.dist = glm::dot(e.n, ray.origin - a);
  e.rate = glm::dot(e.n, ray.dir);
  return e;
}

/// Sign (±1, or 0 when undecidable) of the side an infinitesimally displaced copy of a ray
/// along `dir` lies on, for a ray exactly in the plane with normal `n` (simulation of
/// simplicity; the displacement depends on the direction alone).
double perturbedSide(const glm::dvec3& dir, const glm::dvec3& n);

/// A ray clipped by a tet's four face planes, with which faces bound the crossing (what a
/// walk needs to step on).
struct TetClip {
  double tEnter = 0.0;
  double tExit = 0.0;
  int enterFace = -1;     ///< the face the ray enters through; -1: it starts inside (t = 0)
  int exitFace = -1;      ///< the face it leaves through
  bool enterTie = false;  ///< another face plane gives the same tEnter (an edge or vertex)
  bool exitTie = false;   ///< another face plane gives the same tExit
  std::array<double, 4> lambda0{};     ///< barycentric λ_i at t = 0 (when asked for)
  std::array<double, 4> lambdaRate{};  ///< dλ_i/dt
};

/// The clip from the four evaluated faces (face i opposite vertex i). Every backend's
/// crossing goes through this one function, so the walk's crossings are the others', bit
/// for bit. Empty when the crossing has no positive length, or the tet zero volume.
/// With kBary false the barycentric rates are left out (a tet that is only stepped over).
///
/// `faceVertices(i)` gives face i's three canonical vertices; it is asked only when a
/// face's float n·dir or n·(o − a) rounds to exactly zero, where the exact signs decide.
template <bool kBary, class FaceVertices>
inline bool clipFromFaces(const std::array<FaceEval, 4>& face, const Ray& ray, TetClip& c,
                          const FaceVertices& faceVertices) {
  c.tEnter = 0.0;
  c.tExit = std::numeric_limits<double>::infinity();
  c.enterFace = c.exitFace = -1;
  c.enterTie = c.exitTie = false;
  for (int i = 0; i < 4; ++i) {
    const FaceEval& e = face[i];
    if (!(e.height != 0.0)) return false;  // zero volume (or NaN): no crossing
    // Distance of the origin and rate along the ray, both divided by the height of vertex
    // i, are the barycentric coordinate λ_i(t).
    if constexpr (kBary) {
      // One division for both (every backend computes them so: the same values).
      const double inverse = 1.0 / e.height;
      c.lambda0[i] = e.dist * inverse;
      c.lambdaRate[i] = e.rate * inverse;
    }
    // Inside means λ_i >= 0, i.e. dist·sign(height) >= 0.
    const double inside = e.height > 0.0 ? e.dist : -e.dist;
    const double inRate = e.height > 0.0 ? e.rate : -e.rate;
    if (inRate == 0.0) {
      // Parallel to the face — in float. Where the origin is off the plane, its side
      // decides. On it (n·(o − a) = 0 in float too), the exact signs decide (both tets of a
      // face ask the same question of the same canonical vertices, so they agree): a ray
      // only nearly parallel goes in or out at t = 0; one exactly in the plane (along a
      // shared face or edge of an axis-aligned grid) is decided as if displaced by an
      // infinitesimal ε·v1 + ε²·v2 (simulation of simplicity), which depends on the ray
      // alone, so every tet around the face or edge decides alike and exactly one keeps it.
      double side = inside;
      if (side == 0.0) {
        const auto [a, b, v] = faceVertices(i);
        const ExactPlaneSigns exact = exactPlaneSigns(a, b, v, ray.origin, ray.dir);
        const double sign = e.height > 0 ? 1.0 : -1.0;
        side = exact.dist != 0   ? exact.dist * sign
               : exact.rate != 0 ? exact.rate * sign
                                 : perturbedSide(ray.dir, e.n) * sign;
      }
      if (!(side > 0.0)) return false;
      continue;
    }
    // The same expression, with the same operands, in both tets sharing this face.
    const double t = -e.dist / e.rate;
    if (inRate > 0.0) {
      if (t > c.tEnter)
        c.tEnter = t, c.enterFace = i, c.enterTie = false;
      else if (t == c.tEnter && c.enterFace >= 0)
        c.enterTie = true;
    } else if (t < c.tExit) {
      c.tExit = t, c.exitFace = i, c.exitTie = false;
    } else if (t == c.tExit) {
      c.exitTie = true;
    }
  }
  return c.tEnter < c.tExit && std::isfinite(c.tExit);
}

/// The clip of intersectTet() below, or nothing when the crossing is empty.
std::optional<TetClip> clipTet(const Ray& ray, const std::array<glm::dvec3, 4>& p,
                               const std::array<uint32_t, 4>& ids);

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

/// The barycentric coordinates of the clip's entry (or exit) point, clamped to [0, 1].
inline std::array<double, 4> clipBary(const TetClip& c, double t) {
  std::array<double, 4> b{};
  for (int i = 0; i < 4; ++i) b[i] = std::clamp(c.lambda0[i] + t * c.lambdaRate[i], 0.0, 1.0);
  return b;
}

/// The scalar at barycentric coordinates `bary`, clamped to the range of the vertex values
/// (the linear interpolant never leaves it; rounding may).
double interpolateScalar(const std::array<double, 4>& bary, const std::array<double, 4>& s);

}  // namespace tet
