// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/mesh_check.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_reduce.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

#include "mesh/cgal_checks.h"
#include "mesh/neighbours.h"

namespace tet {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

// Union–find whose root is always the smallest member.
class DisjointSets {
 public:
  explicit DisjointSets(size_t n) : m_parent(n) { std::iota(m_parent.begin(), m_parent.end(), 0); }
  uint32_t find(uint32_t x) {
    while (m_parent[x] != x) {
      m_parent[x] = m_parent[m_parent[x]];
      x = m_parent[x];
    }
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a < b) std::swap(a, b);
    m_parent[a] = b;
  }

 private:
  std::vector<uint32_t> m_parent;
};

void addSorted(DefectList& list, std::vector<uint64_t> indices, size_t maxExamples) {
  std::sort(indices.begin(), indices.end());
  for (uint64_t i : indices) list.add(i, maxExamples);
}

bool hasRepeatedVertex(const Tet& t) {
  return t[0] == t[1] || t[0] == t[2] || t[0] == t[3] || t[1] == t[2] || t[1] == t[3] ||
         t[2] == t[3];
}

double effectiveTolerance(const TetMesh& mesh, const CheckOptions& options) {
  const double tol = options.tolerance.value_or(1e-9 * mesh.bounds().diagonal());
  return std::max(tol, 0.0);
}

// Vertices at exactly the same position: rep[v] is the lowest index at p_v.
std::vector<uint32_t> exactRepresentatives(const std::vector<glm::dvec3>& p) {
  std::vector<uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  tbb::parallel_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return std::tie(p[a].x, p[a].y, p[a].z, a) < std::tie(p[b].x, p[b].y, p[b].z, b);
  });
  std::vector<uint32_t> rep(p.size());
  for (size_t i = 0; i < order.size(); ++i) {
    const uint32_t v = order[i];
    rep[v] = (i > 0 && p[order[i - 1]] == p[v]) ? rep[order[i - 1]] : v;
  }
  return rep;
}

// A grid hash of the vertices: sorted by cell, so that the vertices near a point are found
// by binary search in the few cells around it.
class VertexGrid {
 public:
  VertexGrid(const std::vector<glm::dvec3>& p, const Bounds& bounds, double tolerance)
      : m_lo(bounds.lo) {
    // Cells of at least 1e-15 × the diagonal keep the integer cell coordinates in range.
    m_tolerance = tolerance;
    m_cell = std::max(8.0 * tolerance, 1e-15 * std::max(bounds.diagonal(), 1e-300));
    m_entries.resize(p.size());
    tbb::parallel_for(size_t(0), p.size(), [&](size_t v) {
      const auto c = cellOf(p[v]);
      m_entries[v] = {c[0], c[1], c[2], uint32_t(v)};
    });
    tbb::parallel_sort(m_entries.begin(), m_entries.end());
  }

  /// Calls f(u) for every vertex u in the cells that the box p ± tolerance overlaps
  /// (usually one: cells are eight tolerances wide).
  template <typename F>
  void forNear(const glm::dvec3& p, F&& f) const {
    const auto a = cellOf(p - glm::dvec3(m_tolerance)), b = cellOf(p + glm::dvec3(m_tolerance));
    for (int64_t z = a[2]; z <= b[2]; ++z)
      for (int64_t y = a[1]; y <= b[1]; ++y)
        for (int64_t x = a[0]; x <= b[0]; ++x) {
          const Entry lo{x, y, z, 0};
          auto it = std::lower_bound(m_entries.begin(), m_entries.end(), lo);
          for (; it != m_entries.end() && it->x == x && it->y == y && it->z == z; ++it)
            f(it->index);
        }
  }

 private:
  struct Entry {
    int64_t x, y, z;
    uint32_t index;
    bool operator<(const Entry& o) const {
      return std::tie(x, y, z, index) < std::tie(o.x, o.y, o.z, o.index);
    }
  };
  std::array<int64_t, 3> cellOf(const glm::dvec3& p) const {
    const glm::dvec3 q = (p - m_lo) / m_cell;
    return {int64_t(std::floor(q.x)), int64_t(std::floor(q.y)), int64_t(std::floor(q.z))};
  }
  glm::dvec3 m_lo;
  double m_tolerance = 0.0;
  double m_cell = 1.0;
  std::vector<Entry> m_entries;
};

double distance2(const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 d = a - b;
  return glm::dot(d, d);
}

std::array<uint32_t, 4> sortedTet(Tet t) {
  std::sort(t.begin(), t.end());
  return t;
}

struct QualityAccumulator {
  QualityStats s;
  double radiusEdgeSum = 0.0;
  QualityAccumulator() {
    constexpr double inf = std::numeric_limits<double>::infinity();
    s.minDihedralDeg = s.minRadiusEdge = s.minVolume = inf;
    s.maxDihedralDeg = s.maxRadiusEdge = s.maxVolume = -inf;
  }
  void add(const std::array<glm::dvec3, 4>& p) {
    const double volume = std::abs(orient3d(p[0], p[1], p[2], p[3])) / 6.0;
    if (!(volume > 0.0)) return;  // exact non-zero but below double resolution
    const auto angles = dihedralAnglesDeg(p);
    const double re = radiusEdgeRatio(p);
    ++s.measured;
    for (double a : angles) {
      s.minDihedralDeg = std::min(s.minDihedralDeg, a);
      s.maxDihedralDeg = std::max(s.maxDihedralDeg, a);
      s.dihedralHistogram[std::clamp(int(a / 10.0), 0, 17)]++;
    }
    s.minRadiusEdge = std::min(s.minRadiusEdge, re);
    s.maxRadiusEdge = std::max(s.maxRadiusEdge, re);
    radiusEdgeSum += re;
    s.minVolume = std::min(s.minVolume, volume);
    s.maxVolume = std::max(s.maxVolume, volume);
    s.totalVolume += volume;
    switch (classifyShape(p, angles)) {
      case TetShape::kNeedle:
        ++s.needles;
        break;
      case TetShape::kWedge:
        ++s.wedges;
        break;
      case TetShape::kCap:
        ++s.caps;
        break;
      case TetShape::kSliver:
        ++s.slivers;
        break;
      case TetShape::kGood:
        break;
    }
  }
  void join(const QualityAccumulator& o) {
    s.measured += o.s.measured;
    s.minDihedralDeg = std::min(s.minDihedralDeg, o.s.minDihedralDeg);
    s.maxDihedralDeg = std::max(s.maxDihedralDeg, o.s.maxDihedralDeg);
    s.minRadiusEdge = std::min(s.minRadiusEdge, o.s.minRadiusEdge);
    s.maxRadiusEdge = std::max(s.maxRadiusEdge, o.s.maxRadiusEdge);
    s.minVolume = std::min(s.minVolume, o.s.minVolume);
    s.maxVolume = std::max(s.maxVolume, o.s.maxVolume);
    s.totalVolume += o.s.totalVolume;
    radiusEdgeSum += o.radiusEdgeSum;
    s.needles += o.s.needles;
    s.wedges += o.s.wedges;
    s.caps += o.s.caps;
    s.slivers += o.s.slivers;
    for (size_t k = 0; k < s.dihedralHistogram.size(); ++k)
      s.dihedralHistogram[k] += o.s.dihedralHistogram[k];
  }
  QualityStats finish() const {
    QualityStats out = s;
    if (out.measured == 0) {
      out = QualityStats{};
    } else {
      out.meanRadiusEdge = radiusEdgeSum / double(out.measured);
    }
    return out;
  }
};

// Boundary analysis of the faces held by one tet: open and non-manifold edges, vertices
// whose faces form more than one fan. Edges and vertices of non-manifold and non-conforming
// faces are left out (reported there already).
void checkBoundarySurface(const std::vector<FaceVertices>& faces,
                          const std::vector<FaceVertices>& excludedFaces, MeshReport& r) {
  std::vector<uint64_t> excludedEdges;
  std::vector<uint32_t> excludedVertices;
  auto edgeKey = [](uint32_t a, uint32_t b) {
    return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
  };
  for (const FaceVertices& v : excludedFaces) {
    excludedEdges.insert(excludedEdges.end(),
                         {edgeKey(v[0], v[1]), edgeKey(v[1], v[2]), edgeKey(v[0], v[2])});
    excludedVertices.insert(excludedVertices.end(), v.begin(), v.end());
  }
  std::vector<uint64_t> edges;
  edges.reserve(3 * faces.size());
  for (const FaceVertices& f : faces)
    edges.insert(edges.end(), {edgeKey(f[0], f[1]), edgeKey(f[1], f[2]), edgeKey(f[0], f[2])});
  tbb::parallel_sort(edges.begin(), edges.end());
  tbb::parallel_sort(excludedEdges.begin(), excludedEdges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i + 1;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    const size_t uses = j - i;
    if (!std::binary_search(excludedEdges.begin(), excludedEdges.end(), edges[i])) {
      if (uses % 2 == 1 || uses > 2) {
        if (uses % 2 == 1)
          ++r.openBoundaryEdges;
        else
          ++r.nonManifoldBoundaryEdges;
        excludedVertices.push_back(uint32_t(edges[i] >> 32));
        excludedVertices.push_back(uint32_t(edges[i]));
      }
    }
    i = j;
  }
  tbb::parallel_sort(excludedVertices.begin(), excludedVertices.end());

  // (vertex, the face's other two vertices) for every corner of every boundary face.
  struct Corner {
    uint32_t v, w1, w2;
    bool operator<(const Corner& o) const {
      return std::tie(v, w1, w2) < std::tie(o.v, o.w1, o.w2);
    }
  };
  std::vector<Corner> corners;
  corners.reserve(3 * faces.size());
  for (const FaceVertices& f : faces) {
    corners.push_back({f[0], f[1], f[2]});
    corners.push_back({f[1], f[0], f[2]});
    corners.push_back({f[2], f[0], f[1]});
  }
  tbb::parallel_sort(corners.begin(), corners.end());
  std::vector<std::pair<uint32_t, uint32_t>> spokes;  // (other vertex, local face)
  for (size_t i = 0; i < corners.size();) {
    size_t j = i + 1;
    while (j < corners.size() && corners[j].v == corners[i].v) ++j;
    if (!std::binary_search(excludedVertices.begin(), excludedVertices.end(), corners[i].v)) {
      // Faces around the vertex are linked through the edges they share; more than one
      // group is a pinch (two surfaces touching at a point).
      spokes.clear();
      for (size_t k = i; k < j; ++k) {
        spokes.emplace_back(corners[k].w1, uint32_t(k - i));
        spokes.emplace_back(corners[k].w2, uint32_t(k - i));
      }
      std::sort(spokes.begin(), spokes.end());
      DisjointSets fans(j - i);
      for (size_t k = 1; k < spokes.size(); ++k)
        if (spokes[k].first == spokes[k - 1].first)
          fans.unite(spokes[k].second, spokes[k - 1].second);
      size_t groups = 0;
      for (uint32_t k = 0; k < j - i; ++k)
        if (fans.find(k) == k) ++groups;
      if (groups > 1) ++r.nonManifoldBoundaryVertices;
    }
    i = j;
  }
}

struct BoundaryTriangle {
  std::array<glm::dvec3, 3> p;
  glm::dvec3 lo, hi;
  FaceVertices vertices;
  uint32_t topoTet;  // index into the topology's tets
  uint32_t tet;      // index into the original mesh
  uint64_t code;     // 4·tet + face
};

// Boundary faces that overlap another boundary face in the same plane. A grid hash on
// the faces' bounding boxes keeps this near linear; each candidate pair is tested once, in
// the cell that holds the lower corner of the two boxes' intersection.
std::vector<uint8_t> checkNonConforming(const std::vector<BoundaryTriangle>& faces,
                                        size_t maxExamples, DefectList& out,
                                        DisjointSets& components) {
  std::vector<uint8_t> flagged(faces.size(), 0);
  if (faces.size() < 2) return flagged;
  double extentSum = 0.0;
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  for (const auto& f : faces) {
    const glm::dvec3 e = f.hi - f.lo;
    extentSum += std::max({e.x, e.y, e.z});
    lo = glm::min(lo, f.lo);
    hi = glm::max(hi, f.hi);
  }
  const double diag = glm::length(hi - lo);
  if (!(diag > 0.0)) return flagged;
  double cell = extentSum / double(faces.size());
  cell = std::max(cell, diag / double(1 << 20));
  auto cellOf = [&](const glm::dvec3& p) {
    const glm::dvec3 q = (p - lo) / cell;
    return std::array<int32_t, 3>{int32_t(q.x), int32_t(q.y), int32_t(q.z)};
  };
  struct Entry {
    std::array<int32_t, 3> c;
    uint32_t face;
    bool operator<(const Entry& o) const { return std::tie(c, face) < std::tie(o.c, o.face); }
  };
  std::vector<Entry> entries;
  {
    size_t total = 0;
    for (const auto& f : faces) {
      const auto a = cellOf(f.lo), b = cellOf(f.hi);
      total += size_t(b[0] - a[0] + 1) * size_t(b[1] - a[1] + 1) * size_t(b[2] - a[2] + 1);
    }
    entries.reserve(total);
  }
  for (uint32_t i = 0; i < faces.size(); ++i) {
    const auto a = cellOf(faces[i].lo), b = cellOf(faces[i].hi);
    for (int32_t z = a[2]; z <= b[2]; ++z)
      for (int32_t y = a[1]; y <= b[1]; ++y)
        for (int32_t x = a[0]; x <= b[0]; ++x) entries.push_back({{x, y, z}, i});
  }
  tbb::parallel_sort(entries.begin(), entries.end());
  std::vector<size_t> groups;  // start of each cell's run, and the end
  for (size_t i = 0; i < entries.size(); ++i)
    if (i == 0 || entries[i].c != entries[i - 1].c) groups.push_back(i);
  groups.push_back(entries.size());

  tbb::enumerable_thread_specific<std::vector<std::pair<uint32_t, uint32_t>>> overlaps;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, groups.size() - 1, 64),
                    [&](const tbb::blocked_range<size_t>& range) {
                      auto& found = overlaps.local();
                      for (size_t g = range.begin(); g != range.end(); ++g) {
                        const size_t i = groups[g], j = groups[g + 1];
                        for (size_t a = i; a < j; ++a) {
                          const BoundaryTriangle& fa = faces[entries[a].face];
                          for (size_t b = a + 1; b < j; ++b) {
                            const BoundaryTriangle& fb = faces[entries[b].face];
                            if (fa.tet == fb.tet) continue;
                            // Triangles that overlap with positive area in one plane share a region
                            // whose bounding box is thick in at least two axes; touching along an
                            // edge or at a point, or lying in different planes of a box, gives a
                            // thinner box.
                            const glm::dvec3 ilo = glm::max(fa.lo, fb.lo),
                                             ihi = glm::min(fa.hi, fb.hi);
                            if (ilo.x > ihi.x || ilo.y > ihi.y || ilo.z > ihi.z) continue;
                            if (int(ilo.x < ihi.x) + int(ilo.y < ihi.y) + int(ilo.z < ihi.z) < 2)
                              continue;
                            if (cellOf(ilo) != entries[i].c) continue;  // tested in another cell
                            if (exact::coplanarTrianglesOverlap(fa.p, fb.p))
                              found.emplace_back(entries[a].face, entries[b].face);
                          }
                        }
                      }
                    });
  for (const auto& found : overlaps) {
    for (const auto& [a, b] : found) {
      flagged[a] = 1;
      flagged[b] = 1;
      components.unite(faces[a].topoTet, faces[b].topoTet);
    }
  }
  std::vector<uint64_t> codes;
  for (size_t i = 0; i < faces.size(); ++i)
    if (flagged[i]) codes.push_back(faces[i].code);
  addSorted(out, std::move(codes), maxExamples);
  return flagged;
}

}  // namespace

std::array<double, 6> dihedralAnglesDeg(const std::array<glm::dvec3, 4>& p) {
  // Outward normal of the face opposite each corner.
  std::array<glm::dvec3, 4> n;
  for (int k = 0; k < 4; ++k) {
    std::array<glm::dvec3, 3> q;
    for (int j = 0, m = 0; j < 4; ++j)
      if (j != k) q[m++] = p[j];
    glm::dvec3 nk = glm::cross(q[1] - q[0], q[2] - q[0]);
    if (glm::dot(nk, p[k] - q[0]) > 0.0) nk = -nk;
    n[k] = glm::normalize(nk);
  }
  std::array<double, 6> angles{};
  for (int e = 0; e < 6; ++e) {
    // The two faces meeting at edge (i,j) are those opposite the other two corners; the
    // interior angle between them is π minus the angle between their outward normals.
    int other[2], m = 0;
    for (int k = 0; k < 4; ++k)
      if (k != kEdges[e][0] && k != kEdges[e][1]) other[m++] = k;
    const double c = std::clamp(glm::dot(n[other[0]], n[other[1]]), -1.0, 1.0);
    angles[e] = 180.0 - std::acos(c) * 180.0 / kPi;
  }
  return angles;
}

double radiusEdgeRatio(const std::array<glm::dvec3, 4>& p) {
  const glm::dvec3 a = p[1] - p[0], b = p[2] - p[0], c = p[3] - p[0];
  const double det = glm::dot(a, glm::cross(b, c));
  // Circumcentre relative to p0: (|a|²(b×c) + |b|²(c×a) + |c|²(a×b)) / (2 det).
  const glm::dvec3 centre = (glm::dot(a, a) * glm::cross(b, c) + glm::dot(b, b) * glm::cross(c, a) +
                             glm::dot(c, c) * glm::cross(a, b)) /
                            (2.0 * det);
  double shortest = std::numeric_limits<double>::infinity();
  for (const auto& e : kEdges) shortest = std::min(shortest, glm::length(p[e[1]] - p[e[0]]));
  return glm::length(centre) / shortest;
}

TetShape classifyShape(const std::array<glm::dvec3, 4>& p) {
  return classifyShape(p, dihedralAnglesDeg(p));
}

TetShape classifyShape(const std::array<glm::dvec3, 4>& p, const std::array<double, 6>& angles) {
  std::array<double, 6> length{};
  double longest = 0.0;
  for (int e = 0; e < 6; ++e) {
    length[e] = glm::length(p[kEdges[e][1]] - p[kEdges[e][0]]);
    longest = std::max(longest, length[e]);
  }
  const double minAngle = *std::min_element(angles.begin(), angles.end());
  const double maxAngle = *std::max_element(angles.begin(), angles.end());
  DisjointSets clusters(4);
  bool shortEdge = false;
  for (int e = 0; e < 6; ++e) {
    if (length[e] < kShortEdgeRatio * longest) {
      shortEdge = true;
      clusters.unite(uint32_t(kEdges[e][0]), uint32_t(kEdges[e][1]));
    }
  }
  if (!shortEdge && minAngle >= kSmallDihedralDeg && maxAngle <= kLargeDihedralDeg)
    return TetShape::kGood;
  int groups = 0;
  for (uint32_t k = 0; k < 4; ++k)
    if (clusters.find(k) == k) ++groups;
  if (groups == 2) return TetShape::kNeedle;
  if (groups == 3) return TetShape::kWedge;
  for (int v = 0; v < 4; ++v) {
    bool allObtuse = true;
    for (int e = 0; e < 6; ++e)
      if ((kEdges[e][0] == v || kEdges[e][1] == v) && angles[e] <= 90.0) allObtuse = false;
    if (allObtuse) return TetShape::kCap;
  }
  return TetShape::kSliver;
}

size_t MeshReport::defectCount() const {
  return (tetCount == 0 ? 1 : 0) + invertedTets.count + zeroVolumeTets.count +
         duplicateVertices.count + nearDuplicateVertices.count + unusedVertices.count +
         duplicateTets.count + nonManifoldFaces.count + nonConformingFaces.count +
         openBoundaryEdges + nonManifoldBoundaryEdges + nonManifoldBoundaryVertices +
         (components > 1 ? components - 1 : 0) + nonFiniteScalars.count;
}

MeshReport checkMesh(const TetMesh& mesh, const CheckOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const size_t maxEx = options.maxExamples;
  const auto& P = mesh.positions();
  const auto& T = mesh.tets();
  const size_t nv = P.size(), nt = T.size();
  MeshReport r;
  r.vertexCount = nv;
  r.tetCount = nt;
  r.tolerance = effectiveTolerance(mesh, options);

  // Orientation as read: the constructor swapped the last two vertices of the tets it
  // lists in reorientedTets(), which negates their orientation.
  std::vector<int8_t> sign = exact::tetOrientations(P, T);
  std::vector<int8_t> fileSign = sign;
  for (uint32_t t : mesh.reorientedTets()) fileSign[t] = int8_t(-fileSign[t]);
  for (size_t t = 0; t < nt; ++t) {
    if (fileSign[t] > 0) {
      ++r.positiveTets;
    } else if (fileSign[t] < 0) {
      r.invertedTets.add(t, maxEx);
    } else {
      r.zeroVolumeTets.add(t, maxEx);
      const Degeneracy d =
          hasRepeatedVertex(T[t]) ? Degeneracy::kCoincident : exact::degeneracy(mesh.tetPoints(t));
      if (d == Degeneracy::kCoincident) ++r.coincidentTets;
      if (d == Degeneracy::kCollinear) ++r.collinearTets;
      if (d == Degeneracy::kCoplanar) ++r.coplanarTets;
    }
  }

  r.quality = tbb::parallel_reduce(
                  tbb::blocked_range<size_t>(0, nt, 1 << 13), QualityAccumulator{},
                  [&](const tbb::blocked_range<size_t>& range, QualityAccumulator acc) {
                    for (size_t t = range.begin(); t != range.end(); ++t)
                      if (sign[t] != 0) acc.add(mesh.tetPoints(t));
                    return acc;
                  },
                  [](QualityAccumulator a, const QualityAccumulator& b) {
                    a.join(b);
                    return a;
                  })
                  .finish();

  // Vertices: exact duplicates, near duplicates, unused.
  const std::vector<uint32_t> rep = exactRepresentatives(P);
  {
    std::vector<uint64_t> dup;
    for (uint32_t v = 0; v < nv; ++v)
      if (rep[v] != v) dup.push_back(v);
    addSorted(r.duplicateVertices, std::move(dup), maxEx);
  }
  if (r.tolerance > 0.0 && nv > 1) {
    const VertexGrid grid(P, mesh.bounds(), r.tolerance);
    std::vector<uint8_t> near(nv, 0);
    const double tol2 = r.tolerance * r.tolerance;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 1 << 12),
                      [&](const tbb::blocked_range<size_t>& range) {
                        for (size_t v = range.begin(); v != range.end(); ++v) {
                          if (rep[v] != v) continue;  // an exact duplicate already
                          grid.forNear(P[v], [&](uint32_t u) {
                            if (u < v && P[u] != P[v] && distance2(P[u], P[v]) <= tol2) near[v] = 1;
                          });
                        }
                      });
    for (uint32_t v = 0; v < nv; ++v)
      if (near[v]) r.nearDuplicateVertices.add(v, maxEx);
  }
  {
    std::vector<uint8_t> used(nv, 0);
    for (const Tet& t : T)
      for (uint32_t v : t) used[v] = 1;
    for (uint32_t v = 0; v < nv; ++v)
      if (!used[v]) r.unusedVertices.add(v, maxEx);
  }

  // Tets on merged vertices: drop repeated-vertex tets (zero volume, coincident) and later
  // copies of duplicates; the rest is the topology.
  std::vector<Tet> merged(nt);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 4; ++k) merged[t][k] = rep[T[t][k]];
  std::vector<std::pair<std::array<uint32_t, 4>, uint32_t>> keys;
  keys.reserve(nt);
  for (size_t t = 0; t < nt; ++t)
    if (!hasRepeatedVertex(merged[t])) keys.emplace_back(sortedTet(merged[t]), uint32_t(t));
  tbb::parallel_sort(keys.begin(), keys.end());
  std::vector<uint8_t> inTopology(nt, 0);
  {
    std::vector<uint64_t> dup;
    for (size_t i = 0; i < keys.size(); ++i) {
      if (i > 0 && keys[i].first == keys[i - 1].first)
        dup.push_back(keys[i].second);
      else
        inTopology[keys[i].second] = 1;
    }
    addSorted(r.duplicateTets, std::move(dup), maxEx);
  }
  keys = {};
  std::vector<Tet> topo;
  std::vector<uint32_t> topoOrigin;
  for (size_t t = 0; t < nt; ++t) {
    if (!inTopology[t]) continue;
    topo.push_back(merged[t]);
    topoOrigin.push_back(uint32_t(t));
  }
  merged = {};
  const FaceNeighbours neighbours(topo, nv);
  r.boundaryFaces = neighbours.boundaryFaceCount();
  r.interiorFaces = neighbours.interiorFaceCount();
  {
    std::vector<uint64_t> first;
    for (const NonManifoldFace& f : neighbours.nonManifoldFaces())
      first.push_back(topoOrigin[f.firstTet]);
    addSorted(r.nonManifoldFaces, std::move(first), maxEx);
  }

  // Components through shared faces, non-manifold ones included.
  DisjointSets components(topo.size());
  std::vector<std::pair<FaceVertices, uint32_t>> crowded;  // faces of non-manifold faces
  std::vector<FaceVertices> boundary;
  std::vector<BoundaryTriangle> triangles;
  boundary.reserve(neighbours.boundaryFaceCount());
  triangles.reserve(neighbours.boundaryFaceCount());
  for (uint32_t t = 0; t < topo.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      const uint32_t c = neighbours.code(t, f);
      FaceVertices v = tetFace(topo[t], f);
      if (c == FaceNeighbours::kNonManifold) {
        std::sort(v.begin(), v.end());
        crowded.emplace_back(v, t);
        continue;
      }
      if (c != FaceNeighbours::kBoundary) {
        components.unite(t, c >> 2);
        continue;
      }
      boundary.push_back(v);
      const uint32_t orig = topoOrigin[t];
      if (sign[orig] == 0) continue;  // faces of flat tets overlap each other trivially
      BoundaryTriangle tri{{P[v[0]], P[v[1]], P[v[2]]}, {}, {}, v, t, orig, 4 * uint64_t(orig) + f};
      tri.lo = glm::min(glm::min(tri.p[0], tri.p[1]), tri.p[2]);
      tri.hi = glm::max(glm::max(tri.p[0], tri.p[1]), tri.p[2]);
      triangles.push_back(tri);
    }
  }
  std::sort(crowded.begin(), crowded.end());
  for (size_t i = 1; i < crowded.size(); ++i)
    if (crowded[i].first == crowded[i - 1].first)
      components.unite(crowded[i].second, crowded[i - 1].second);
  // Non-conforming contacts join components too: the pieces touch, only their faces
  // disagree (reported as non-conforming faces, not again as extra components).
  const std::vector<uint8_t> hanging =
      checkNonConforming(triangles, maxEx, r.nonConformingFaces, components);
  for (uint32_t t = 0; t < topo.size(); ++t)
    if (components.find(t) == t) ++r.components;
  std::vector<FaceVertices> excluded;
  for (const NonManifoldFace& f : neighbours.nonManifoldFaces()) excluded.push_back(f.vertices);
  for (size_t i = 0; i < triangles.size(); ++i)
    if (hanging[i]) excluded.push_back(triangles[i].vertices);
  checkBoundarySurface(boundary, excluded, r);

  for (uint32_t v = 0; v < nv; ++v)
    if (!std::isfinite(mesh.scalars()[v])) r.nonFiniteScalars.add(v, maxEx);

  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

FixResult fixMesh(const TetMesh& mesh, const CheckOptions& options) {
  const auto& P = mesh.positions();
  const auto& T = mesh.tets();
  const size_t nv = P.size(), nt = T.size();
  const double tolerance = effectiveTolerance(mesh, options);
  FixResult result;
  FixSummary& s = result.summary;

  // Clusters of exact and near duplicates; each keeps its lowest-numbered vertex.
  DisjointSets clusters(nv);
  const std::vector<uint32_t> exactRep = exactRepresentatives(P);
  for (uint32_t v = 0; v < nv; ++v) clusters.unite(v, exactRep[v]);
  if (tolerance > 0.0 && nv > 1) {
    const VertexGrid grid(P, mesh.bounds(), tolerance);
    const double tol2 = tolerance * tolerance;
    for (uint32_t v = 0; v < nv; ++v) {
      grid.forNear(P[v], [&](uint32_t u) {
        if (u < v && distance2(P[u], P[v]) <= tol2) clusters.unite(u, v);
      });
    }
  }
  std::vector<uint32_t> rep(nv);
  for (uint32_t v = 0; v < nv; ++v) {
    rep[v] = clusters.find(v);
    if (rep[v] != v) ++s.mergedVertices;
  }

  std::vector<uint8_t> flipped(nt, 0);
  for (uint32_t t : mesh.reorientedTets()) flipped[t] = 1;
  std::vector<Tet> kept;
  std::vector<std::pair<std::array<uint32_t, 4>, uint32_t>> keys;
  for (size_t t = 0; t < nt; ++t) {
    Tet m{rep[T[t][0]], rep[T[t][1]], rep[T[t][2]], rep[T[t][3]]};
    const int o = hasRepeatedVertex(m) ? 0 : exact::orientation(P[m[0]], P[m[1]], P[m[2]], P[m[3]]);
    if (o == 0) {
      ++s.droppedZeroVolumeTets;
      continue;
    }
    // The file's orientation of this tet: the stored one, negated if the reader swapped it.
    if ((o < 0) != bool(flipped[t])) ++s.reorientedTets;
    if (o < 0) std::swap(m[2], m[3]);
    keys.emplace_back(sortedTet(m), uint32_t(kept.size()));
    kept.push_back(m);
  }
  std::sort(keys.begin(), keys.end());
  std::vector<uint8_t> keep(kept.size(), 1);
  for (size_t i = 1; i < keys.size(); ++i) {
    if (keys[i].first == keys[i - 1].first) {
      keep[keys[i].second] = 0;
      ++s.droppedDuplicateTets;
    }
  }

  // Compact the used vertices, keeping their order.
  std::vector<uint32_t> newIndex(nv, 0xFFFFFFFFu);
  for (size_t t = 0; t < kept.size(); ++t)
    if (keep[t])
      for (uint32_t v : kept[t]) newIndex[v] = 0;
  std::vector<glm::dvec3> positions;
  std::vector<double> scalars;
  for (uint32_t v = 0; v < nv; ++v) {
    if (newIndex[v] == 0xFFFFFFFFu) continue;
    newIndex[v] = uint32_t(positions.size());
    positions.push_back(P[v]);
    scalars.push_back(mesh.scalars()[v]);
  }
  std::vector<Tet> tets;
  for (size_t t = 0; t < kept.size(); ++t) {
    if (!keep[t]) continue;
    const Tet& m = kept[t];
    tets.push_back({newIndex[m[0]], newIndex[m[1]], newIndex[m[2]], newIndex[m[3]]});
  }
  s.droppedUnusedVertices = nv - s.mergedVertices - positions.size();
  result.mesh =
      TetMesh(std::move(positions), std::move(tets), std::move(scalars), mesh.scalarName());
  return result;
}

}  // namespace tet
