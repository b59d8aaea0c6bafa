// SPDX-License-Identifier: AGPL-3.0-or-later
// The exact predicates of the mesh checks: the one translation unit of the checks that
// includes CGAL (CGAL headers are slow and memory-hungry to compile). Predicates only, on
// the input doubles: Epick's filtered predicates are exact, so no exact constructions
// are needed.
#include "mesh/cgal_checks.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace tet::exact {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Point2 = Kernel::Point_2;

Point3 point(const glm::dvec3& p) { return Point3(p.x, p.y, p.z); }

// Drops coordinate `axis`; the remaining two keep their cyclic order so that projection
// along a positive normal component preserves orientation (the sign does not matter here).
Point2 project(const glm::dvec3& p, int axis) {
  switch (axis) {
    case 0:
      return Point2(p.y, p.z);
    case 1:
      return Point2(p.z, p.x);
    default:
      return Point2(p.x, p.y);
  }
}

int sign(CGAL::Orientation o) { return o == CGAL::POSITIVE ? 1 : o == CGAL::NEGATIVE ? -1 : 0; }

}  // namespace

int orientation(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                const glm::dvec3& p3) {
  // CGAL::orientation(p,q,r,s) is the sign of det(q−p, r−p, s−p): orient3d
  // (docs/conventions.md §1).
  return sign(CGAL::orientation(point(p0), point(p1), point(p2), point(p3)));
}

std::vector<int8_t> tetOrientations(const std::vector<glm::dvec3>& positions,
                                    const std::vector<Tet>& tets) {
  std::vector<int8_t> out(tets.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tets.size(), 1 << 14),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i) {
                        const Tet& t = tets[i];
                        out[i] = int8_t(orientation(positions[t[0]], positions[t[1]],
                                                    positions[t[2]], positions[t[3]]));
                      }
                    });
  return out;
}

Degeneracy degeneracy(const std::array<glm::dvec3, 4>& p) {
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      if (p[i] == p[j]) return Degeneracy::kCoincident;
  static constexpr int kTriples[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  for (const auto& tr : kTriples) {
    if (CGAL::collinear(point(p[tr[0]]), point(p[tr[1]]), point(p[tr[2]])))
      return Degeneracy::kCollinear;
  }
  return Degeneracy::kCoplanar;
}

bool coplanarTrianglesOverlap(const std::array<glm::dvec3, 3>& a,
                              const std::array<glm::dvec3, 3>& b) {
  const Point3 a0 = point(a[0]), a1 = point(a[1]), a2 = point(a[2]);
  if (CGAL::collinear(a0, a1, a2)) return false;
  for (const glm::dvec3& q : b)
    if (CGAL::orientation(a0, a1, a2, point(q)) != CGAL::COPLANAR) return false;

  // Project onto the coordinate plane where `a` keeps a non-zero area; since `b` lies in
  // a's plane, the projection is an affine bijection of that plane and keeps overlaps.
  const glm::dvec3 n = glm::cross(a[1] - a[0], a[2] - a[0]);
  std::array<int, 3> axes{0, 1, 2};
  std::sort(axes.begin(), axes.end(),
            [&](int i, int j) { return std::abs(n[i]) > std::abs(n[j]); });
  for (int axis : axes) {
    std::array<Point2, 3> pa{project(a[0], axis), project(a[1], axis), project(a[2], axis)};
    const CGAL::Orientation oa = CGAL::orientation(pa[0], pa[1], pa[2]);
    if (oa == CGAL::COLLINEAR) continue;
    std::array<Point2, 3> pb{project(b[0], axis), project(b[1], axis), project(b[2], axis)};
    const CGAL::Orientation ob = CGAL::orientation(pb[0], pb[1], pb[2]);
    if (ob == CGAL::COLLINEAR) return false;
    if (oa == CGAL::CLOCKWISE) std::swap(pa[1], pa[2]);
    if (ob == CGAL::CLOCKWISE) std::swap(pb[1], pb[2]);
    // Two convex polygons have disjoint interiors iff the line through some edge of one
    // of them leaves the other entirely in its closed outer half-plane.
    auto separates = [](const std::array<Point2, 3>& p, const std::array<Point2, 3>& q) {
      for (int e = 0; e < 3; ++e) {
        const Point2& s = p[e];
        const Point2& t = p[(e + 1) % 3];
        bool allOutside = true;
        for (const Point2& r : q)
          if (CGAL::orientation(s, t, r) == CGAL::LEFT_TURN) allOutside = false;
        if (allOutside) return true;
      }
      return false;
    };
    return !separates(pa, pb) && !separates(pb, pa);
  }
  return false;  // unreachable for a non-degenerate `a`
}

}  // namespace tet::exact
