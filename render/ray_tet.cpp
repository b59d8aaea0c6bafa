// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/ray_tet.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tet {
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

std::optional<TetClip> clipTet(const Ray& ray, const std::array<glm::dvec3, 4>& p,
                               const std::array<uint32_t, 4>& ids) {
  std::array<FaceEval, 4> face;
  for (int i = 0; i < 4; ++i) {
    // The face's vertices in ascending global index: the same plane for both tets.
    const auto f = canonicalFace(ids, i);
    face[i] = evalFace(p[f[0]], p[f[1]], p[f[2]], p[i], ray);
  }
  TetClip c;
  const auto faceVertices = [&](int i) {
    const auto f = canonicalFace(ids, i);
    return std::array<glm::dvec3, 3>{p[f[0]], p[f[1]], p[f[2]]};
  };
  if (!clipFromFaces<true>(face, ray, c, faceVertices)) return std::nullopt;
  return c;
}

std::optional<TetCrossing> intersectTet(const Ray& ray, const std::array<glm::dvec3, 4>& p,
                                        const std::array<uint32_t, 4>& ids) {
  const auto clip = clipTet(ray, p, ids);
  if (!clip) return std::nullopt;
  TetCrossing c;
  c.tEnter = clip->tEnter;
  c.tExit = clip->tExit;
  c.baryEnter = clipBary(*clip, c.tEnter);
  c.baryExit = clipBary(*clip, c.tExit);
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
