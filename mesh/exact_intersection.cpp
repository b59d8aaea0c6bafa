// SPDX-License-Identifier: AGPL-3.0-or-later
// The one translation unit with CGAL's exact constructions kernel:
// it costs ~1 GB and ~15 s to compile, so nothing else includes it.
#include "mesh/exact_intersection.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace tet {
namespace {

using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using FT = Kernel::FT;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;

Point toPoint(const glm::dvec3& v) { return Point(v.x, v.y, v.z); }

// The exact value to a relative error below 2^-45: the midpoint of the interval
// approximation once that is at most 2^-44 relative wide, else the exact value (evaluated
// with rationals) rounded. CGAL::to_double alone would accept a relative error of 1e-5.
double toDouble(const FT& x) {
  const auto& i = x.approx();
  if (i.inf() == i.sup()) return i.inf();
  if (i.sup() - i.inf() <= std::ldexp(std::max(std::abs(i.inf()), std::abs(i.sup())), -44))
    return 0.5 * (i.inf() + i.sup());
  return CGAL::to_double(x.exact());
}

}  // namespace

const char* exactContactName(ExactContact contact) {
  switch (contact) {
    case ExactContact::kMisses:
      return "misses";
    case ExactContact::kCrosses:
      return "crosses";
    case ExactContact::kTouchesPoint:
      return "touches at a point";
    case ExactContact::kTouchesEdge:
      return "touches along an edge";
    case ExactContact::kTouchesFace:
      return "touches within a face";
    case ExactContact::kDegenerate:
      return "zero-volume tet";
  }
  return "?";
}

ExactTetIntersection intersectTetExact(const glm::dvec3& origin, const glm::dvec3& dir,
                                       const std::array<glm::dvec3, 4>& p) {
  ExactTetIntersection result;
  const Point o = toPoint(origin);
  const Vector d(dir.x, dir.y, dir.z);
  if (d == CGAL::NULL_VECTOR) return result;
  const std::array<Point, 4> q{toPoint(p[0]), toPoint(p[1]), toPoint(p[2]), toPoint(p[3])};
  if (CGAL::orientation(q[0], q[1], q[2], q[3]) == CGAL::COPLANAR) {
    result.contact = ExactContact::kDegenerate;
    return result;
  }
  // Barycentric coordinate of face i (opposite vertex i) along the ray, up to the positive
  // factor |height_i|: λ_i(t) ∝ dist_i + t·rate_i, the signed distance to the face plane
  // measured towards vertex i. The closed tet is {λ_i >= 0 for all i}.
  std::array<FT, 4> dist, rate;
  for (int i = 0; i < 4; ++i) {
    const Point& a = q[(i + 1) % 4];
    const Point& b = q[(i + 2) % 4];
    const Point& c = q[(i + 3) % 4];
    Vector n = CGAL::cross_product(b - a, c - a);
    if (CGAL::sign(n * (q[i] - a)) == CGAL::NEGATIVE) n = -n;  // point towards vertex i
    dist[i] = n * (o - a);
    rate[i] = n * d;
  }
  // Clip the parameter interval [0, ∞) against the four half-spaces, remembering which
  // face set each end: comparing a lazy exact number with itself would force its exact
  // evaluation, comparing different ones is mostly decided by interval arithmetic.
  std::array<std::optional<FT>, 4> tPlane;  // where the ray meets plane i (not parallel)
  FT tEnter(0);
  std::optional<FT> tExit;
  int enterFace = -1, exitFace = -1;
  for (int i = 0; i < 4; ++i) {
    const CGAL::Sign s = CGAL::sign(rate[i]);
    if (s == CGAL::ZERO) {
      if (CGAL::sign(dist[i]) == CGAL::NEGATIVE) return result;  // parallel and outside
      continue;
    }
    tPlane[i] = -dist[i] / rate[i];
    if (s == CGAL::POSITIVE) {
      if (*tPlane[i] > tEnter) tEnter = *tPlane[i], enterFace = i;
    } else if (!tExit || *tPlane[i] < *tExit) {
      tExit = *tPlane[i], exitFace = i;
    }
  }
  // The barycentric rates sum to zero and d ≠ 0, so some rate is negative: tExit is set.
  if (!tExit || *tExit < tEnter) return result;
  // How many planes hold the point at t, given that plane `known` does (−1: none known).
  auto facesAt = [&](const FT& t, int known) {
    int n = 0;
    for (int i = 0; i < 4; ++i) {
      if (i == known)
        ++n;
      else if (!tPlane[i])
        n += (CGAL::sign(dist[i]) == CGAL::ZERO) ? 1 : 0;
      else
        n += *tPlane[i] == t ? 1 : 0;
    }
    return n;
  };
  result.tEnter = toDouble(tEnter);
  result.tExit = toDouble(*tExit);
  result.tLength = toDouble(*tExit - tEnter);
  result.facesAtEnter = facesAt(tEnter, enterFace);
  result.facesAtExit = facesAt(*tExit, exitFace);
  if (*tExit == tEnter) {
    result.contact = ExactContact::kTouchesPoint;
    return result;
  }
  // On a segment inside the closed tet each λ_i is linear and non-negative, so it vanishes at
  // the midpoint only if it vanishes all along: the count of such planes says where it runs.
  const FT tMid = (tEnter + *tExit) / 2;
  int facesAlong = 0;
  for (int i = 0; i < 4; ++i)
    facesAlong += (CGAL::sign(dist[i] + tMid * rate[i]) == CGAL::ZERO) ? 1 : 0;
  switch (facesAlong) {
    case 0:
      result.contact = ExactContact::kCrosses;
      break;
    case 1:
      result.contact = ExactContact::kTouchesFace;
      break;
    default:
      result.contact = ExactContact::kTouchesEdge;
      break;
  }
  return result;
}

}  // namespace tet
