// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/fields.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "mesh/surface.h"

namespace tet {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, §5.1.5),
// returned as the squared distance.
double squaredDistanceToTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                 const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  auto sq = [&](const glm::dvec3& q) { return glm::dot(p - q, p - q); };
  if (d1 <= 0 && d2 <= 0) return sq(a);
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return sq(b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return sq(a + ab * (d1 / (d1 - d3)));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return sq(c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return sq(a + ac * (d2 / (d2 - d6)));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return sq(b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) {  // degenerate triangle: nearest of its three edges' ends
    return std::min({sq(a), sq(b), sq(c)});
  }
  const double v = vb / denom, w = vc / denom;
  return sq(a + ab * v + ac * w);
}

// A bounding-volume tree over triangles for nearest-distance queries.
class TriangleTree {
 public:
  TriangleTree(const std::vector<glm::dvec3>& points,
               const std::vector<std::array<uint32_t, 3>>& triangles)
      : m_points(points), m_triangles(triangles), m_order(triangles.size()) {
    std::iota(m_order.begin(), m_order.end(), 0u);
    m_centroids.resize(triangles.size());
    for (size_t i = 0; i < triangles.size(); ++i)
      m_centroids[i] =
          (points[triangles[i][0]] + points[triangles[i][1]] + points[triangles[i][2]]) / 3.0;
    if (!triangles.empty()) build(0, triangles.size());
  }

  double distance(const glm::dvec3& p) const {
    if (m_nodes.empty()) return 0.0;
    double best = std::numeric_limits<double>::infinity();
    uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = m_nodes[stack[--top]];
      if (boxDistance(n.box, p) >= best) continue;
      if (n.count > 0) {
        for (uint32_t i = n.first; i < n.first + n.count; ++i) {
          const auto& t = m_triangles[m_order[i]];
          best = std::min(
              best, squaredDistanceToTriangle(p, m_points[t[0]], m_points[t[1]], m_points[t[2]]));
        }
        continue;
      }
      // Visit the nearer child first.
      const double dl = boxDistance(m_nodes[n.first].box, p);
      const double dr = boxDistance(m_nodes[n.first + 1].box, p);
      if (top + 2 > 128) continue;  // cannot happen with median splits below 2^64 triangles
      if (dl < dr) {
        stack[top++] = n.first + 1;
        stack[top++] = n.first;
      } else {
        stack[top++] = n.first;
        stack[top++] = n.first + 1;
      }
    }
    return std::sqrt(best);
  }

 private:
  struct Node {
    Bounds box;
    uint32_t first = 0;  // leaf: first triangle in m_order; inner: left child index
    uint32_t count = 0;  // leaf: triangle count; 0 for an inner node
  };

  static double boxDistance(const Bounds& b, const glm::dvec3& p) {
    const glm::dvec3 d = glm::max(glm::max(b.lo - p, p - b.hi), glm::dvec3(0.0));
    return glm::dot(d, d);
  }

  void build(size_t first, size_t count) {
    m_nodes.push_back({});
    buildNode(0, first, count);
  }

  void buildNode(size_t index, size_t first, size_t count) {
    Bounds box, centres;
    for (size_t i = first; i < first + count; ++i) {
      const auto& t = m_triangles[m_order[i]];
      for (int k = 0; k < 3; ++k) box.extend(m_points[t[k]]);
      centres.extend(m_centroids[m_order[i]]);
    }
    m_nodes[index].box = box;
    if (count <= 4) {
      m_nodes[index].first = uint32_t(first);
      m_nodes[index].count = uint32_t(count);
      return;
    }
    const glm::dvec3 e = centres.extent();
    const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    const size_t mid = first + count / 2;
    std::nth_element(
        m_order.begin() + first, m_order.begin() + mid, m_order.begin() + first + count,
        [&](uint32_t a, uint32_t b) { return m_centroids[a][axis] < m_centroids[b][axis]; });
    const size_t left = m_nodes.size();
    m_nodes.push_back({});
    m_nodes.push_back({});
    m_nodes[index].first = uint32_t(left);
    m_nodes[index].count = 0;
    buildNode(left, first, mid - first);
    buildNode(left + 1, mid, first + count - mid);
  }

  const std::vector<glm::dvec3>& m_points;
  const std::vector<std::array<uint32_t, 3>>& m_triangles;
  std::vector<uint32_t> m_order;
  std::vector<glm::dvec3> m_centroids;
  std::vector<Node> m_nodes;
};

}  // namespace

std::optional<AnalyticField> parseAnalyticField(std::string_view name) {
  if (name == "boundary-distance" || name == "distance") return AnalyticField::kBoundaryDistance;
  if (name == "x") return AnalyticField::kX;
  if (name == "y") return AnalyticField::kY;
  if (name == "z") return AnalyticField::kZ;
  if (name == "radius") return AnalyticField::kRadius;
  if (name == "marschner-lobb" || name == "ml") return AnalyticField::kMarschnerLobb;
  return std::nullopt;
}

const char* analyticFieldName(AnalyticField field) {
  switch (field) {
    case AnalyticField::kBoundaryDistance:
      return "boundary-distance";
    case AnalyticField::kX:
      return "x";
    case AnalyticField::kY:
      return "y";
    case AnalyticField::kZ:
      return "z";
    case AnalyticField::kRadius:
      return "radius";
    case AnalyticField::kMarschnerLobb:
      return "marschner-lobb";
  }
  return "?";
}

std::string analyticFieldNames() { return "boundary-distance, x, y, z, radius, marschner-lobb"; }

double marschnerLobb(const glm::dvec3& p) {
  constexpr double kFm = 6.0, kAlpha = 0.25;
  const double r = std::sqrt(p.x * p.x + p.y * p.y);
  const double rho = std::cos(2.0 * kPi * kFm * std::cos(kPi * r / 2.0));
  return (1.0 - std::sin(kPi * p.z / 2.0) + kAlpha * (1.0 + rho)) / (2.0 * (1.0 + kAlpha));
}

std::vector<double> analyticField(const TetMesh& mesh, AnalyticField field) {
  const auto& pts = mesh.positions();
  std::vector<double> out(pts.size(), 0.0);
  const Bounds& b = mesh.bounds();
  switch (field) {
    case AnalyticField::kBoundaryDistance: {
      const auto boundary = boundaryTriangles(mesh);
      const TriangleTree tree(pts, boundary);
      for (size_t i = 0; i < pts.size(); ++i) out[i] = tree.distance(pts[i]);
      break;
    }
    case AnalyticField::kX:
    case AnalyticField::kY:
    case AnalyticField::kZ: {
      const int axis = int(field) - int(AnalyticField::kX);
      for (size_t i = 0; i < pts.size(); ++i) out[i] = pts[i][axis];
      break;
    }
    case AnalyticField::kRadius: {
      const glm::dvec3 c = b.empty() ? glm::dvec3(0.0) : b.center();
      for (size_t i = 0; i < pts.size(); ++i) out[i] = glm::length(pts[i] - c);
      break;
    }
    case AnalyticField::kMarschnerLobb: {
      if (b.empty()) break;
      const glm::dvec3 c = b.center();
      const glm::dvec3 half = 0.5 * b.extent();
      for (size_t i = 0; i < pts.size(); ++i) {
        glm::dvec3 q(0.0);
        for (int k = 0; k < 3; ++k) q[k] = half[k] > 0 ? (pts[i][k] - c[k]) / half[k] : 0.0;
        out[i] = marschnerLobb(q);
      }
      break;
    }
  }
  return out;
}

double sampleVolume(const RegularVolume& v, const glm::dvec3& p) {
  if (v.values.size() != v.dims.pointCount() || v.values.empty()) {
    std::ostringstream msg;
    msg << "volume has " << v.values.size() << " values for " << v.dims.nx << "x" << v.dims.ny
        << "x" << v.dims.nz << " points";
    throw std::invalid_argument(msg.str());
  }
  if (!(v.spacing.x > 0 && v.spacing.y > 0 && v.spacing.z > 0))
    throw std::invalid_argument("volume spacing must be positive");
  const uint32_t n[3] = {v.dims.nx, v.dims.ny, v.dims.nz};
  uint32_t i0[3], i1[3];
  double f[3];
  for (int k = 0; k < 3; ++k) {
    double g = (p[k] - v.origin[k]) / v.spacing[k];
    g = std::clamp(g, 0.0, double(n[k] - 1));
    if (!(g == g)) g = 0.0;  // NaN position: the first sample
    const double fl = std::min(std::floor(g), double(n[k] > 1 ? n[k] - 2 : 0));
    i0[k] = uint32_t(fl);
    i1[k] = std::min(i0[k] + 1, n[k] - 1);
    f[k] = g - fl;
  }
  auto at = [&](uint32_t i, uint32_t j, uint32_t k) { return v.values[v.dims.index(i, j, k)]; };
  const double c00 = at(i0[0], i0[1], i0[2]) * (1 - f[0]) + at(i1[0], i0[1], i0[2]) * f[0];
  const double c10 = at(i0[0], i1[1], i0[2]) * (1 - f[0]) + at(i1[0], i1[1], i0[2]) * f[0];
  const double c01 = at(i0[0], i0[1], i1[2]) * (1 - f[0]) + at(i1[0], i0[1], i1[2]) * f[0];
  const double c11 = at(i0[0], i1[1], i1[2]) * (1 - f[0]) + at(i1[0], i1[1], i1[2]) * f[0];
  const double c0 = c00 * (1 - f[1]) + c10 * f[1];
  const double c1 = c01 * (1 - f[1]) + c11 * f[1];
  return c0 * (1 - f[2]) + c1 * f[2];
}

std::vector<double> sampleVolumeAtVertices(const TetMesh& mesh, const RegularVolume& volume) {
  std::vector<double> out(mesh.vertexCount());
  for (size_t i = 0; i < out.size(); ++i) out[i] = sampleVolume(volume, mesh.positions()[i]);
  return out;
}

TetMesh withScalars(const TetMesh& mesh, std::vector<double> scalars, std::string name) {
  return TetMesh(mesh.positions(), mesh.tets(), std::move(scalars), std::move(name));
}

}  // namespace tet
