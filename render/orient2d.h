// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cmath>

namespace tet {

/// The side of the directed line through 2D points a and b that the origin lies on, as the
/// neighbour walk asks it in a ray's shear frame (the ray is the origin there): the sign of
/// det(a, b) = a.x·b.y − a.y·b.x, which is > 0 when b lies counter-clockwise of a seen from
/// the origin.
///
/// Exact: a floating-point filter decides whenever the rounded determinant is farther from
/// zero than its error bound, and an error-free recomputation (two-product by fma, then an
/// exact expansion sum) decides the rest. Antisymmetric bit for bit: orient2d(b, a) =
/// −orient2d(a, b), since the products commute and the filter and the recomputation are
/// exact or symmetric. An exact zero (the origin on the line) is broken by simulation of
/// simplicity, as if the origin were displaced to (ε, ε²) for an infinitesimal ε: the
/// sign of a.y − b.y, then of b.x − a.x. So every tet around an edge sees the ray on the
/// same side of it, and no ray slips between them. Returns 0 only when a == b (the edge is
/// parallel to the ray: no side to decide).
///
/// Valid while the products neither overflow nor underflow (|coordinates| between ~1e-150
/// and ~1e150 or exactly zero), which holds for coordinates relative to a point of the mesh.
namespace orient_detail {

// a + b = s + e exactly (Knuth's two-sum; needs no FMA contraction, -ffp-contract=off).
inline void twoSum(double a, double b, double& s, double& e) {
  s = a + b;
  const double bv = s - a;
  e = (a - (s - bv)) + (b - bv);
}

// The exact sign of l + le − r − re, four doubles, by growing a non-overlapping expansion
// (Shewchuk 1997, Grow-Expansion): its sign is the sign of its largest nonzero component.
inline int exactSign4(double l, double le, double r, double re) {
  double h[4] = {l, 0.0, 0.0, 0.0};
  int n = 1;
  const double add[3] = {le, -r, -re};
  for (const double b : add) {
    double q = b;
    for (int i = 0; i < n; ++i) {
      double s, e;
      twoSum(q, h[i], s, e);
      h[i] = e;
      q = s;
    }
    h[n++] = q;
  }
  for (int i = n - 1; i >= 0; --i)
    if (h[i] != 0.0) return h[i] > 0.0 ? 1 : -1;
  return 0;
}

// The sign of det(a, b), exactly, when the filter could not tell.
inline int orient2dExact(double ax, double ay, double bx, double by) {
  const double l = ax * by, r = ay * bx;
  return exactSign4(l, std::fma(ax, by, -l), r, std::fma(ay, bx, -r));
}

}  // namespace orient_detail

namespace orient_detail {

// The sign when the filter could not decide: exact, then simulation of simplicity. Kept out
// of line, so that the filtered path inlines into the walk's step.
[[gnu::noinline]] inline int orient2dSlow(double ax, double ay, double bx, double by) {
  const int sign = orient2dExact(ax, ay, bx, by);
  if (sign != 0) return sign;
  // Simulation of simplicity: the origin displaced to (ε, ε²) gives
  // det(a − o, b − o) = det(a, b) + ε·(a.y − b.y) + ε²·(b.x − a.x).
  return ay > by ? 1 : ay < by ? -1 : bx > ax ? 1 : bx < ax ? -1 : 0;
}

}  // namespace orient_detail

/// det(a, b) rounded, and its exact sign (see above) in `sign`.
[[gnu::always_inline]] inline double orient2d(double ax, double ay, double bx, double by,
                                              int& sign) {
  // |fl(fl(l) − fl(r)) − (l − r)| <= (2ε + ε²)(|l| + |r|) with ε = 2⁻⁵³; the bound below
  // is larger, and computing it rounds by less than the margin (Shewchuk's ccwerrboundA).
  constexpr double kEps = 0x1p-53;
  constexpr double kBound = (3.0 + 16.0 * kEps) * kEps;
  const double l = ax * by, r = ay * bx;
  const double det = l - r;
  const double bound = kBound * (std::abs(l) + std::abs(r));
  // The filter almost always decides: one well-predicted branch, and the sign itself
  // without a branch (it is as likely + as −, which a branch would mispredict half the time).
  if (__builtin_expect(std::abs(det) > bound, 1))
    sign = int(det > 0.0) - int(det < 0.0);
  else
    sign = orient_detail::orient2dSlow(ax, ay, bx, by);
  return det;
}

}  // namespace tet
