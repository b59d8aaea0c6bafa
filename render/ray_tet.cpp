// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/ray_tet.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tet {
namespace {

// Sign (as ±1, or 0 when undecidable) of dot(n, ε·v1 + ε²·v2) for infinitesimal ε, where
// v1, v2 span the plane perpendicular to `dir`: a fixed, generic displacement of the ray.
double perturbedSide(const glm::dvec3& dir, const glm::dvec3& n) {
  // A direction unlikely to lie in any mesh face plane (irrational-looking components).
  const glm::dvec3 generic(0.5772156649015329, 0.6180339887498949, 0.5345224838248488);
  glm::dvec3 v1 = glm::cross(dir, generic);
  if (glm::dot(v1, v1) < 1e-12) v1 = glm::cross(dir, glm::dvec3(generic.z, -generic.x, generic.y));
  const glm::dvec3 v2 = glm::cross(dir, v1);
  const double d1 = glm::dot(n, v1);
  if (d1 != 0.0) return d1 > 0.0 ? 1.0 : -1.0;
  const double d2 = glm::dot(n, v2);
  if (d2 != 0.0) return d2 > 0.0 ? 1.0 : -1.0;
  return 0.0;
}

}  // namespace

std::optional<TetCrossing> intersectTet(const Ray& ray, const std::array<glm::dvec3, 4>& p,
                                        const std::array<uint32_t, 4>& ids) {
  double tEnter = 0.0;
  double tExit = std::numeric_limits<double>::infinity();
  // Per face i (opposite vertex i): distance of the origin and rate along the ray, both
  // divided by the height of vertex i, which makes them barycentric coordinate λ_i(t).
  std::array<double, 4> lambda0{};
  std::array<double, 4> lambdaRate{};
  for (int i = 0; i < 4; ++i) {
    // The face's vertices in ascending global index: the same plane for both tets.
    std::array<int, 3> f{};
    for (int k = 0, n = 0; k < 4; ++k)
      if (k != i) f[n++] = k;
    if (ids[f[0]] > ids[f[1]]) std::swap(f[0], f[1]);
    if (ids[f[1]] > ids[f[2]]) std::swap(f[1], f[2]);
    if (ids[f[0]] > ids[f[1]]) std::swap(f[0], f[1]);
    const glm::dvec3& a = p[f[0]];
    const glm::dvec3 n = glm::cross(p[f[1]] - a, p[f[2]] - a);
    const double height = glm::dot(n, p[i] - a);  // > 0: n points into the tet
    if (!(height != 0.0)) return std::nullopt;    // zero volume (or NaN): no crossing
    const double dist = glm::dot(n, ray.origin - a);
    const double rate = glm::dot(n, ray.dir);
    lambda0[i] = dist / height;
    lambdaRate[i] = rate / height;
    // Inside means λ_i >= 0, i.e. dist·sign(height) >= 0.
    const double inside = height > 0.0 ? dist : -dist;
    const double inRate = height > 0.0 ? rate : -rate;
    if (inRate == 0.0) {
      // Parallel to the face. Exactly on its plane (a ray along a shared face or edge of
      // an axis-aligned grid), decide as if the ray were displaced by an infinitesimal
      // ε·v1 + ε²·v2 (simulation of simplicity): the displacement depends on the ray
      // alone and the plane is canonical, so every tet around the face or edge decides
      // consistently and exactly one of them keeps the ray.
      const double side =
          inside != 0.0 ? inside : perturbedSide(ray.dir, n) * (height > 0 ? 1 : -1);
      if (!(side > 0.0)) return std::nullopt;
      continue;
    }
    // The same expression, with the same operands, in both tets sharing this face.
    const double t = -dist / rate;
    if (inRate > 0.0)
      tEnter = std::max(tEnter, t);
    else
      tExit = std::min(tExit, t);
  }
  if (!(tEnter < tExit) || !std::isfinite(tExit)) return std::nullopt;
  TetCrossing c;
  c.tEnter = tEnter;
  c.tExit = tExit;
  for (int i = 0; i < 4; ++i) {
    c.baryEnter[i] = std::clamp(lambda0[i] + tEnter * lambdaRate[i], 0.0, 1.0);
    c.baryExit[i] = std::clamp(lambda0[i] + tExit * lambdaRate[i], 0.0, 1.0);
  }
  return c;
}

double interpolateScalar(const std::array<double, 4>& bary, const std::array<double, 4>& s) {
  const double sum = bary[0] + bary[1] + bary[2] + bary[3];
  double v = bary[0] * s[0] + bary[1] * s[1] + bary[2] * s[2] + bary[3] * s[3];
  if (sum > 0.0) v /= sum;
  const double lo = std::min({s[0], s[1], s[2], s[3]});
  const double hi = std::max({s[0], s[1], s[2], s[3]});
  return std::clamp(v, lo, hi);
}

}  // namespace tet
