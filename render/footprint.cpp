// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/footprint.h"

#include <algorithm>
#include <cmath>

namespace tet {
namespace {

// Paper eq. 3: the 2D cross product.
double cross2(const glm::dvec2& a, const glm::dvec2& b) { return a.x * b.y - b.x * a.y; }

// Andrew's monotone chain; drops collinear points. Writes the hull CCW into `out` and
// returns its size; `idx` receives the input index of each hull vertex.
int convexHull(const glm::dvec2* pts, int n, glm::dvec2* out, int* idx) {
  n = std::clamp(n, 0, 8);
  int order[8];
  for (int i = 0; i < n; ++i) order[i] = i;
  // Insertion sort by (x, y): at most eight points.
  auto less = [&](int a, int b) {
    return pts[a].x < pts[b].x || (pts[a].x == pts[b].x && pts[a].y < pts[b].y);
  };
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && less(order[j], order[j - 1]); --j) std::swap(order[j], order[j - 1]);
  // Remove exact duplicates.
  int m = 0;
  for (int i = 0; i < n; ++i)
    if (m == 0 || pts[order[i]] != pts[order[m - 1]]) order[m++] = order[i];
  if (m <= 2) {
    for (int i = 0; i < m; ++i) {
      out[i] = pts[order[i]];
      idx[i] = order[i];
    }
    return m;
  }
  std::array<int, 17> h{};
  int k = 0;
  for (int i = 0; i < m; ++i) {
    while (k >= 2 && cross2(pts[h[k - 1]] - pts[h[k - 2]], pts[order[i]] - pts[h[k - 2]]) <= 0.0)
      --k;
    h[k++] = order[i];
  }
  for (int i = m - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower &&
           cross2(pts[h[k - 1]] - pts[h[k - 2]], pts[order[i]] - pts[h[k - 2]]) <= 0.0)
      --k;
    h[k++] = order[i];
  }
  --k;  // the last point repeats the first
  for (int i = 0; i < k; ++i) {
    out[i] = pts[h[i]];
    idx[i] = h[i];
  }
  return k;
}

}  // namespace

Footprint classifyFootprint(const std::array<glm::dvec2, 4>& q) {
  Footprint f;
  std::array<int, 8> idx{};
  f.count = convexHull(q.data(), 4, f.hull.data(), idx.data());
  if (f.count == 4) {
    f.shape = FootprintShape::kQuadrilateral;
    return f;
  }
  f.shape = FootprintShape::kTriangle;
  for (int v = 0; v < 4; ++v) {
    if (std::find(idx.begin(), idx.begin() + f.count, v) == idx.begin() + f.count) {
      f.innerVertex = v;
      break;
    }
  }
  return f;
}

Footprint hullFootprint(const glm::dvec2* points, int n) {
  Footprint f;
  std::array<int, 8> idx{};
  f.count = convexHull(points, std::min(n, 8), f.hull.data(), idx.data());
  f.shape = FootprintShape::kPolygon;
  return f;
}

bool footprintCovers(const Footprint& f, const glm::dvec2& p, double tolerance) {
  if (f.count == 0) return false;
  if (f.count == 1) return glm::length(p - f.hull[0]) <= tolerance;
  if (f.count == 2) {
    const glm::dvec2 d = f.hull[1] - f.hull[0];
    const double len2 = glm::dot(d, d);
    const double w = std::clamp(glm::dot(p - f.hull[0], d) / len2, 0.0, 1.0);
    return glm::length(p - (f.hull[0] + w * d)) <= tolerance;
  }
  // Paper §2.3.5: inside when p is on the inner side of every hull edge (here with a
  // tolerance measured in pixels).
  for (int i = 0; i < f.count; ++i) {
    const glm::dvec2& a = f.hull[i];
    const glm::dvec2& b = f.hull[(i + 1) % f.count];
    const glm::dvec2 e = b - a;
    if (cross2(e, p - a) < -tolerance * std::sqrt(glm::dot(e, e))) return false;
  }
  return true;
}

}  // namespace tet
