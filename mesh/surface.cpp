// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/surface.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace tet {

void Surface::validate(const std::string& source) const {
  if (facets.empty()) throw std::invalid_argument(source + ": the surface has no facets");
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      std::ostringstream msg;
      msg << source << ": point " << i << " has a non-finite coordinate (" << p.x << ", " << p.y
          << ", " << p.z << ")";
      throw std::invalid_argument(msg.str());
    }
  }
  for (size_t f = 0; f < facets.size(); ++f) {
    if (facets[f].polygons.empty()) {
      std::ostringstream msg;
      msg << source << ": facet " << f << " has no polygons";
      throw std::invalid_argument(msg.str());
    }
    for (size_t k = 0; k < facets[f].polygons.size(); ++k) {
      const auto& poly = facets[f].polygons[k];
      if (poly.empty()) {
        std::ostringstream msg;
        msg << source << ": facet " << f << " polygon " << k << " has no vertices";
        throw std::invalid_argument(msg.str());
      }
      for (uint32_t v : poly) {
        if (v >= points.size()) {
          std::ostringstream msg;
          msg << source << ": facet " << f << " refers to point " << v << ", but there are "
              << points.size() << " points";
          throw std::invalid_argument(msg.str());
        }
      }
    }
  }
  auto checkPoint = [&](const glm::dvec3& p, const char* what, size_t i) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      std::ostringstream msg;
      msg << source << ": " << what << " " << i << " has a non-finite coordinate";
      throw std::invalid_argument(msg.str());
    }
  };
  for (size_t i = 0; i < holes.size(); ++i) checkPoint(holes[i], "hole", i);
  for (size_t i = 0; i < regions.size(); ++i) checkPoint(regions[i].point, "region", i);
}

Bounds Surface::bounds() const {
  Bounds b;
  for (const auto& p : points) b.extend(p);
  return b;
}

bool Surface::isTriangleSurface() const {
  for (const auto& f : facets) {
    if (f.polygons.size() != 1 || !f.holes.empty()) return false;
    const auto& p = f.polygons[0];
    if (p.size() != 3 || p[0] == p[1] || p[1] == p[2] || p[0] == p[2]) return false;
  }
  return true;
}

std::vector<std::array<uint32_t, 3>> Surface::triangles() const {
  std::vector<std::array<uint32_t, 3>> out;
  for (const auto& f : facets)
    for (const auto& p : f.polygons)
      for (size_t k = 1; k + 1 < p.size(); ++k) out.push_back({p[0], p[k], p[k + 1]});
  return out;
}

Surface triangleSurface(std::vector<glm::dvec3> points,
                        const std::vector<std::array<uint32_t, 3>>& triangles) {
  Surface s;
  s.points = std::move(points);
  s.facets.reserve(triangles.size());
  for (const auto& t : triangles) {
    SurfaceFacet f;
    f.polygons.push_back({t[0], t[1], t[2]});
    s.facets.push_back(std::move(f));
  }
  return s;
}

std::vector<std::array<uint32_t, 3>> boundaryTriangles(const TetMesh& mesh) {
  // Faces opposite vertex k of a positively oriented tet, ordered so that the right-hand
  // normal points away from vertex k (out of the tet).
  static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  struct Use {
    std::array<uint32_t, 3> face;
    int count = 0;
  };
  struct KeyHash {
    size_t operator()(const std::array<uint32_t, 3>& k) const {
      uint64_t h = k[0];
      h = h * 0x9E3779B97F4A7C15ull ^ k[1];
      h = h * 0x9E3779B97F4A7C15ull ^ k[2];
      return size_t(h ^ (h >> 29));
    }
  };
  std::unordered_map<std::array<uint32_t, 3>, Use, KeyHash> uses;
  std::vector<std::array<uint32_t, 3>> order;
  uses.reserve(mesh.tetCount() * 2);
  for (const Tet& t : mesh.tets()) {
    for (const auto& fk : kFace) {
      std::array<uint32_t, 3> face{t[fk[0]], t[fk[1]], t[fk[2]]};
      std::array<uint32_t, 3> key = face;
      std::sort(key.begin(), key.end());
      Use& u = uses[key];
      if (u.count++ == 0) {
        u.face = face;
        order.push_back(key);
      }
    }
  }
  std::vector<std::array<uint32_t, 3>> out;
  for (const auto& key : order) {
    const Use& u = uses[key];
    if (u.count == 1) out.push_back(u.face);
  }
  return out;
}

std::vector<std::array<uint32_t, 3>> nonManifoldEdges(
    const std::vector<std::array<uint32_t, 3>>& triangles) {
  std::vector<uint64_t> edges;
  edges.reserve(triangles.size() * 3);
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a > b) std::swap(a, b);
      edges.push_back((uint64_t(a) << 32) | b);
    }
  }
  std::sort(edges.begin(), edges.end());
  std::vector<std::array<uint32_t, 3>> bad;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i != 2) bad.push_back({uint32_t(edges[i] >> 32), uint32_t(edges[i]), uint32_t(j - i)});
    i = j;
  }
  return bad;
}

}  // namespace tet
