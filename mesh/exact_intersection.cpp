// SPDX-License-Identifier: AGPL-3.0-or-later
// The one translation unit with CGAL's exact constructions kernel:
// it costs ~1 GB and ~15 s to compile, so nothing else includes it.
#include "mesh/exact_intersection.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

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

ExactPlaneSigns exactPlaneSigns(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                                const glm::dvec3& origin, const glm::dvec3& dir) {
  using Q = CGAL::Exact_rational;
  const auto vec = [](const glm::dvec3& p, const glm::dvec3& q) {
    return std::array<Q, 3>{Q(p.x) - Q(q.x), Q(p.y) - Q(q.y), Q(p.z) - Q(q.z)};
  };
  const auto u = vec(b, a), v = vec(c, a), w = vec(origin, a);
  const std::array<Q, 3> n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                           u[0] * v[1] - u[1] * v[0]};
  const Q dist = n[0] * w[0] + n[1] * w[1] + n[2] * w[2];
  const Q rate = n[0] * Q(dir.x) + n[1] * Q(dir.y) + n[2] * Q(dir.z);
  return ExactPlaneSigns{int(CGAL::sign(dist)), int(CGAL::sign(rate))};
}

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

namespace {

// Unprotected intervals: their operations assume the FPU rounds upward, which the one
// Protect_FPU_rounding around the interval pass sets (CGAL's "advanced" intervals), instead
// of switching the rounding mode in every operation.
using Interval = CGAL::Interval_nt_advanced;
using Rational = CGAL::Exact_rational;

// The sign of x, or nullopt when the number type cannot tell (an interval holding 0).
std::optional<int> certainSign(const Interval& x) {
  if (x.inf() > 0.0) return 1;
  if (x.sup() < 0.0) return -1;
  if (x.inf() == 0.0 && x.sup() == 0.0) return 0;
  return std::nullopt;
}
std::optional<int> certainSign(const Rational& x) { return CGAL::sign(x); }
// True when the value is known to a relative 2^-46 (intervals) or exactly (rationals).
bool tight(const Interval& x) {
  return x.sup() - x.inf() <= std::ldexp(std::max(std::abs(x.inf()), std::abs(x.sup())), -46);
}
bool tight(const Rational&) { return true; }
double roundedValue(const Interval& x) { return 0.5 * (x.inf() + x.sup()); }
double roundedValue(const Rational& x) { return CGAL::to_double(x); }
Interval lower(const Interval& a, const Interval& b) { return CGAL::min(a, b); }
Interval upper(const Interval& a, const Interval& b) { return CGAL::max(a, b); }
Rational lower(const Rational& a, const Rational& b) { return a < b ? a : b; }
Rational upper(const Rational& a, const Rational& b) { return a < b ? b : a; }

template <class NT>
struct Vec {
  NT x, y, z;
};
template <class NT>
Vec<NT> vec(const glm::dvec3& v) {
  return {NT(v.x), NT(v.y), NT(v.z)};
}
template <class NT>
Vec<NT> operator-(const Vec<NT>& a, const Vec<NT>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class NT>
NT dot(const Vec<NT>& a, const Vec<NT>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class NT>
Vec<NT> cross(const Vec<NT>& a, const Vec<NT>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// The perturbed crossing in number type NT; nullopt when some sign is undecidable in NT.
template <class NT>
std::optional<PerturbedTetCrossing> perturbedCrossing(const glm::dvec3& origin,
                                                      const glm::dvec3& dir, const glm::dvec3& v1,
                                                      const glm::dvec3& v2,
                                                      const std::array<glm::dvec3, 4>& p) {
  PerturbedTetCrossing r;
  const Vec<NT> o = vec<NT>(origin), d = vec<NT>(dir), e1 = vec<NT>(v1), e2 = vec<NT>(v2);
  const std::array<Vec<NT>, 4> q{vec<NT>(p[0]), vec<NT>(p[1]), vec<NT>(p[2]), vec<NT>(p[3])};
  NT tEnter(0);
  std::optional<NT> tExit;
  int inPlane = 0;  // faces whose plane holds the whole ray
  bool keptByPerturbation = true;
  for (int i = 0; i < 4; ++i) {
    const Vec<NT>& a = q[(i + 1) % 4];
    const Vec<NT> n = cross(q[(i + 2) % 4] - a, q[(i + 3) % 4] - a);
    const auto hs = certainSign(dot(n, q[i] - a));
    if (!hs) return std::nullopt;
    if (*hs == 0) {
      r.contact = ExactContact::kDegenerate;
      return r;
    }
    // λ_i(t) ∝ dist + t·rate, positive towards vertex i.
    const NT dist = dot(n, o - a) * NT(*hs);
    const NT rate = dot(n, d) * NT(*hs);
    const auto rs = certainSign(rate);
    if (!rs) return std::nullopt;
    if (*rs == 0) {
      const auto ds = certainSign(dist);
      if (!ds) return std::nullopt;
      if (*ds < 0) return r;  // parallel, outside
      if (*ds == 0) {
        ++inPlane;
        auto side = certainSign(dot(n, e1) * NT(*hs));
        if (!side) return std::nullopt;
        if (*side == 0) side = certainSign(dot(n, e2) * NT(*hs));
        if (!side) return std::nullopt;
        keptByPerturbation = keptByPerturbation && *side > 0;
      }
      continue;
    }
    const NT t = -dist / rate;
    if (*rs > 0)
      tEnter = upper(tEnter, t);
    else
      tExit = tExit ? lower(*tExit, t) : t;
  }
  if (!tExit) return r;  // cannot happen for a non-zero dir (the rates sum to zero)
  const NT length = *tExit - tEnter;
  const auto ls = certainSign(length);
  if (!ls) return std::nullopt;
  if (*ls < 0) return r;
  if (*ls > 0 && !(tight(tEnter) && tight(*tExit) && tight(length))) return std::nullopt;
  r.tEnter = roundedValue(tEnter);
  r.tExit = roundedValue(*tExit);
  if (*ls == 0) {
    r.contact = ExactContact::kTouchesPoint;
    return r;
  }
  r.closedLength = roundedValue(length);
  r.contact = inPlane == 0   ? ExactContact::kCrosses
              : inPlane == 1 ? ExactContact::kTouchesFace
                             : ExactContact::kTouchesEdge;
  r.perturbedLength = keptByPerturbation ? r.closedLength : 0.0;
  return r;
}

}  // namespace

PerturbedTetCrossing intersectTetPerturbedExact(const glm::dvec3& origin, const glm::dvec3& dir,
                                                const glm::dvec3& v1, const glm::dvec3& v2,
                                                const std::array<glm::dvec3, 4>& p) {
  {
    // Interval arithmetic decides almost every case; its midpoints are within a few ulps.
    // Rounding upward for the whole pass, as Interval (unprotected) requires.
    CGAL::Protect_FPU_rounding<true> protect;
    if (auto r = perturbedCrossing<Interval>(origin, dir, v1, v2, p)) return *r;
  }
  return *perturbedCrossing<Rational>(origin, dir, v1, v2, p);
}

// True when a double-precision clipping, with margins some 100 times any rounding it can
// suffer, proves that the ray does not meet the closed tet: then no exact test is needed.
bool certainlyMisses(const glm::dvec3& o, const glm::dvec3& d, const std::array<glm::dvec3, 4>& p) {
  double e2 = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) e2 = std::max(e2, glm::dot(p[i] - p[j], p[i] - p[j]));
  const double e = std::sqrt(e2);
  double lo = 0.0, hi = INFINITY;
  for (int i = 0; i < 4; ++i) {
    const glm::dvec3& a = p[(i + 1) % 4];
    const glm::dvec3 n = glm::cross(p[(i + 2) % 4] - a, p[(i + 3) % 4] - a);
    const double h = glm::dot(n, p[i] - a);
    if (!(std::abs(h) > 1e-6 * e2 * e)) return false;  // flat: leave it to the exact test
    const double sign = h > 0.0 ? 1.0 : -1.0;
    const double dist = sign * glm::dot(n, o - a), rate = sign * glm::dot(n, d);
    // The absolute errors of n are below ~2^-51·e², those of dist and rate below
    // ~2^-50·e²·|o − a| and ~2^-50·e²: faces nearly parallel to the ray add no bound.
    if (!(std::abs(rate) > 1e-6 * e2)) continue;
    const double t = -dist / rate;
    const double margin = 1e-7 * (glm::length(o - a) + std::abs(t) + e);
    if (rate > 0.0)
      lo = std::max(lo, t - margin);
    else
      hi = std::min(hi, t + margin);
  }
  return lo > hi;
}

ExactChordReference::ExactChordReference(const TetMesh& mesh) : m_mesh(mesh) {
  const double pad = 1e-9 * std::max(mesh.bounds().diagonal(), 1e-300);
  m_lo.resize(mesh.tetCount());
  m_hi.resize(mesh.tetCount());
  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const auto p = mesh.tetPoints(t);
    m_lo[t] = glm::min(glm::min(p[0], p[1]), glm::min(p[2], p[3])) - pad;
    m_hi[t] = glm::max(glm::max(p[0], p[1]), glm::max(p[2], p[3])) + pad;
  }
}

ExactChord ExactChordReference::chord(const glm::dvec3& origin, const glm::dvec3& dir,
                                      const glm::dvec3& v1, const glm::dvec3& v2) const {
  ExactChord result;
  const glm::dvec3 inv = 1.0 / dir;  // ±inf for a zero component
  for (size_t t = 0; t < m_lo.size(); ++t) {
    // Slab test on the widened box; a zero component of dir tests the origin directly.
    double t0 = 0.0, t1 = INFINITY;
    bool hit = true;
    for (int a = 0; a < 3 && hit; ++a) {
      if (dir[a] == 0.0) {
        hit = origin[a] >= m_lo[t][a] && origin[a] <= m_hi[t][a];
        continue;
      }
      double ta = (m_lo[t][a] - origin[a]) * inv[a], tb = (m_hi[t][a] - origin[a]) * inv[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      hit = t0 <= t1 * (1.0 + 1e-12) + 1e-300;
    }
    if (!hit) continue;
    const auto p = m_mesh.tetPoints(t);
    if (certainlyMisses(origin, dir, p)) continue;
    const PerturbedTetCrossing c = intersectTetPerturbedExact(origin, dir, v1, v2, p);
    if (c.closedLength > 0.0) {
      result.pieces.push_back(ExactChordPiece{uint32_t(t), c});
      result.chord += c.perturbedLength;
    }
  }
  return result;
}

}  // namespace tet
