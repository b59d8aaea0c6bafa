// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/kd_partition.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "mesh/cell_split.h"

namespace tet {
namespace {

bool lexLess(const glm::dvec3& a, const glm::dvec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

// A convex piece of a cut tet: its corners, split into tets by mesh/cell_split's rule with
// the corners ranked lexicographically (a rank is the same in every tet sharing a face).
struct Piece {
  glm::dvec3 p[6];
  double s[6];
  int n = 0;
  void add(const glm::dvec3& q, double v) {
    p[n] = q;
    s[n] = v;
    ++n;
  }
  std::array<uint32_t, 6> ranks() const {
    std::array<uint32_t, 6> r{};
    for (int i = 0; i < n; ++i) {
      r[i] = 0;
      for (int j = 0; j < n; ++j)
        if (lexLess(p[j], p[i])) ++r[i];
    }
    return r;
  }
};

// At most 3 tets on each side of one cut: a fixed buffer, no allocation per tet.
struct LocalTets {
  std::array<std::array<glm::dvec3, 4>, 3> p;
  std::array<std::array<double, 4>, 3> s;
  int n = 0;
  void append(const std::array<glm::dvec3, 4>& q, const std::array<double, 4>& v) {
    p[n] = q;
    s[n] = v;
    ++n;
  }
};

template <class Sink>
void emit(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d,
          double sa, double sb, double sc, double sd, Sink& out) {
  if (orient3d(a, b, c, d) < 0.0) {
    out.append({a, b, d, c}, {sa, sb, sd, sc});
  } else {
    out.append({a, b, c, d}, {sa, sb, sc, sd});
  }
}

// Splits `piece` (a wedge of 6 corners in VTK order, or a pyramid of 5) into tets.
template <class Sink>
void emitPiece(const Piece& piece, Sink& out) {
  const auto rank = piece.ranks();
  thread_local std::vector<Tet> tets;
  tets.clear();
  if (piece.n == 6) {
    splitWedge({rank[0], rank[1], rank[2], rank[3], rank[4], rank[5]}, tets);
  } else {
    splitPyramid({rank[0], rank[1], rank[2], rank[3], rank[4]}, tets);
  }
  int byRank[6];
  for (int i = 0; i < piece.n; ++i) byRank[rank[i]] = i;
  for (const Tet& t : tets) {
    const int a = byRank[t[0]], b = byRank[t[1]], c = byRank[t[2]], d = byRank[t[3]];
    emit(piece.p[a], piece.p[b], piece.p[c], piece.p[d], piece.s[a], piece.s[b], piece.s[c],
         piece.s[d], out);
  }
}

// The tet's part on one side: `keep` the corners strictly on that side, `on` those on the
// plane, `other` those strictly on the other side; cut[i][j] is the point on edge
// keep[i]–other[j].
struct Corners {
  int index[4];
  int n = 0;
  bool empty() const { return n == 0; }
  size_t size() const { return size_t(n); }
  int operator[](int i) const { return index[i]; }
  void push_back(int i) { index[n++] = i; }
  const int* begin() const { return index; }
  const int* end() const { return index + n; }
};

template <class Sink>
void emitSide(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
              const Corners& keep, const Corners& on, const Corners& other,
              const glm::dvec3 (&cutP)[4][4], const double (&cutS)[4][4], Sink& out) {
  if (keep.empty()) return;
  if (keep.size() == 1) {  // a tet: the corner, the plane corners and the cut points
    Piece t;
    t.add(p[keep[0]], s[keep[0]]);
    for (int o : on) t.add(p[o], s[o]);
    for (int j = 0; j < int(other.size()); ++j)
      t.add(cutP[keep[0]][other[j]], cutS[keep[0]][other[j]]);
    emit(t.p[0], t.p[1], t.p[2], t.p[3], t.s[0], t.s[1], t.s[2], t.s[3], out);
    return;
  }
  Piece w;
  const int k0 = keep[0], k1 = keep[1];
  if (keep.size() == 2 && other.size() == 2) {
    // Wedge: triangles (k0, c00, c01) and (k1, c10, c11).
    const int o0 = other[0], o1 = other[1];
    w.add(p[k0], s[k0]);
    w.add(cutP[k0][o0], cutS[k0][o0]);
    w.add(cutP[k0][o1], cutS[k0][o1]);
    w.add(p[k1], s[k1]);
    w.add(cutP[k1][o0], cutS[k1][o0]);
    w.add(cutP[k1][o1], cutS[k1][o1]);
  } else if (keep.size() == 2) {
    // Pyramid: base (k0, k1, c1, c0) in the face holding the far corner, apex on the plane.
    const int o = other[0];
    w.add(p[k0], s[k0]);
    w.add(p[k1], s[k1]);
    w.add(cutP[k1][o], cutS[k1][o]);
    w.add(cutP[k0][o], cutS[k0][o]);
    w.add(p[on[0]], s[on[0]]);
  } else {
    // Wedge: the three kept corners and their three cut points.
    const int o = other[0], k2 = keep[2];
    w.add(p[k0], s[k0]);
    w.add(p[k1], s[k1]);
    w.add(p[k2], s[k2]);
    w.add(cutP[k0][o], cutS[k0][o]);
    w.add(cutP[k1][o], cutS[k1][o]);
    w.add(cutP[k2][o], cutS[k2][o]);
  }
  emitPiece(w, out);
}

template <class Sink>
void cutInto(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
             const AxisPlane& plane, Sink& below, Sink& above) {
  Corners lo, hi, on;
  for (int i = 0; i < 4; ++i) {
    const double d = p[i][plane.axis] - plane.position;
    (d < 0.0 ? lo : d > 0.0 ? hi : on).push_back(i);
  }
  if (hi.empty()) return below.append(p, s);
  if (lo.empty()) return above.append(p, s);
  glm::dvec3 cutP[4][4];
  double cutS[4][4];
  for (int a : lo) {
    for (int b : hi) {
      // The edge point from its below end a to its above end b, the same in every tet.
      const double t = (plane.position - p[a][plane.axis]) / (p[b][plane.axis] - p[a][plane.axis]);
      glm::dvec3 q = p[a] + t * (p[b] - p[a]);
      q[plane.axis] = plane.position;
      const double v = s[a] + t * (s[b] - s[a]);
      cutP[a][b] = cutP[b][a] = q;
      cutS[a][b] = cutS[b][a] = v;
    }
  }
  emitSide(p, s, lo, on, hi, cutP, cutS, below);
  emitSide(p, s, hi, on, lo, cutP, cutS, above);
}

// Open-addressing table from (position, scalar) bits to a vertex number.
class WeldTable {
 public:
  explicit WeldTable(size_t expected) {
    size_t cap = 1024;
    while (cap < 2 * expected) cap *= 2;
    m_slots.assign(cap, kEmpty);
  }
  uint32_t insert(const glm::dvec3& p, double s, std::vector<glm::dvec3>& positions,
                  std::vector<double>& scalars) {
    if (2 * (positions.size() + 1) > m_slots.size()) grow(positions, scalars);
    size_t i = hash(p, s) & (m_slots.size() - 1);
    while (m_slots[i] != kEmpty) {
      const uint32_t v = m_slots[i];
      if (same(positions[v], scalars[v], p, s)) return v;
      i = (i + 1) & (m_slots.size() - 1);
    }
    if (positions.size() >= kEmpty) throw std::runtime_error("weld: more than 2^32-1 vertices");
    const uint32_t v = uint32_t(positions.size());
    positions.push_back(p);
    scalars.push_back(s);
    m_slots[i] = v;
    return v;
  }

 private:
  static constexpr uint32_t kEmpty = std::numeric_limits<uint32_t>::max();
  static uint64_t bits(double d) { return std::bit_cast<uint64_t>(d); }
  static bool same(const glm::dvec3& a, double sa, const glm::dvec3& b, double sb) {
    return bits(a.x) == bits(b.x) && bits(a.y) == bits(b.y) && bits(a.z) == bits(b.z) &&
           bits(sa) == bits(sb);
  }
  static uint64_t mix(uint64_t h) {  // MurmurHash3's fmix64: every input bit reaches the low bits
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    return h ^ (h >> 33);
  }
  static size_t hash(const glm::dvec3& p, double s) {
    uint64_t h = 0;
    for (uint64_t b : {bits(p.x), bits(p.y), bits(p.z), bits(s)})
      h = mix(h ^ b) + 0x9e3779b97f4a7c15ull;
    return size_t(h);
  }
  void grow(const std::vector<glm::dvec3>& positions, const std::vector<double>& scalars) {
    m_slots.assign(m_slots.size() * 2, kEmpty);
    for (uint32_t v = 0; v < positions.size(); ++v) {
      size_t i = hash(positions[v], scalars[v]) & (m_slots.size() - 1);
      while (m_slots[i] != kEmpty) i = (i + 1) & (m_slots.size() - 1);
      m_slots[i] = v;
    }
  }
  std::vector<uint32_t> m_slots;
};

}  // namespace

void TetSoup::append(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s) {
  points.insert(points.end(), p.begin(), p.end());
  scalars.insert(scalars.end(), s.begin(), s.end());
}

void cutTet(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
            const AxisPlane& plane, TetSoup& below, TetSoup& above) {
  cutInto(p, s, plane, below, above);
}

double TetSoup::volume() const {
  double sum = 0.0;
  for (size_t t = 0; t < tetCount(); ++t) {
    const glm::dvec3* q = &points[4 * t];
    sum += std::abs(orient3d(q[0], q[1], q[2], q[3])) / 6.0;
  }
  return sum;
}

double TetSoup::scalarIntegral() const {
  double sum = 0.0;
  for (size_t t = 0; t < tetCount(); ++t) {
    const glm::dvec3* q = &points[4 * t];
    const double* v = &scalars[4 * t];
    sum += std::abs(orient3d(q[0], q[1], q[2], q[3])) / 6.0 * 0.25 * (v[0] + v[1] + v[2] + v[3]);
  }
  return sum;
}

KdPartition::KdPartition(const Bounds& bounds, std::vector<glm::dvec3> centroids, int regions)
    : m_regions(regions) {
  if (regions < 1)
    throw std::invalid_argument("k-d partition: " + std::to_string(regions) + " regions");
  int nextRegion = 0;
  m_nodes.reserve(size_t(2 * regions));
  build(bounds, centroids.begin(), centroids.end(), regions, nextRegion);
}

int KdPartition::build(const Bounds& box, std::vector<glm::dvec3>::iterator first,
                       std::vector<glm::dvec3>::iterator last, int regions, int& nextRegion) {
  const int index = int(m_nodes.size());
  m_nodes.push_back({});
  m_nodes[index].box = box;
  if (regions == 1) {
    m_nodes[index].region = nextRegion++;
    return index;
  }
  const glm::dvec3 extent = box.extent();
  const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
  const int regionsBelow = regions / 2;
  double position = box.center()[axis];
  auto middle = first;
  if (last - first > 0) {
    // The quantile that gives the children tets in proportion to their regions.
    middle = first + (last - first) * regionsBelow / regions;
    std::nth_element(first, middle, last, [axis](const glm::dvec3& a, const glm::dvec3& b) {
      return a[axis] < b[axis];
    });
    if (middle != last) position = std::clamp((*middle)[axis], box.lo[axis], box.hi[axis]);
  }
  Bounds lowBox = box, highBox = box;
  lowBox.hi[axis] = position;
  highBox.lo[axis] = position;
  m_nodes[index].plane = {axis, position};
  const int below = build(lowBox, first, middle, regionsBelow, nextRegion);
  const int above = build(highBox, middle, last, regions - regionsBelow, nextRegion);
  m_nodes[index].below = below;
  m_nodes[index].above = above;
  return index;
}

Bounds KdPartition::regionBox(int r) const {
  for (const Node& n : m_nodes)
    if (n.region == r) return n.box;
  throw std::invalid_argument("k-d partition: no region " + std::to_string(r));
}

std::vector<int> KdPartition::visibilityOrder(const glm::dvec3& eye) const {
  std::vector<int> order;
  auto visit = [&](auto&& self, int n) -> void {
    const Node& node = m_nodes[n];
    if (node.below < 0) {
      order.push_back(node.region);
      return;
    }
    const bool eyeBelow = eye[node.plane.axis] <= node.plane.position;
    self(self, eyeBelow ? node.below : node.above);
    self(self, eyeBelow ? node.above : node.below);
  };
  if (!m_nodes.empty()) visit(visit, 0);
  return order;
}

std::vector<int> KdPartition::visibilityOrderAlong(const glm::dvec3& direction) const {
  std::vector<int> order;
  auto visit = [&](auto&& self, int n) -> void {
    const Node& node = m_nodes[n];
    if (node.below < 0) {
      order.push_back(node.region);
      return;
    }
    // Looking towards +axis, the side below the plane is nearer.
    const bool belowFirst = direction[node.plane.axis] >= 0.0;
    self(self, belowFirst ? node.below : node.above);
    self(self, belowFirst ? node.above : node.below);
  };
  if (!m_nodes.empty()) visit(visit, 0);
  return order;
}

namespace {

// A region's mesh as it grows: corners welded on insertion.
struct RegionBuilder {
  std::vector<glm::dvec3> positions;
  std::vector<double> scalars;
  std::vector<Tet> tets;
  WeldTable table{1024};
  void append(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s) {
    Tet t;
    for (int k = 0; k < 4; ++k) t[k] = table.insert(p[k], s[k], positions, scalars);
    tets.push_back(t);
  }
};

void cutDown(const std::vector<KdPartition::Node>& nodes, int n, const std::array<glm::dvec3, 4>& p,
             const std::array<double, 4>& s, std::vector<RegionBuilder>& out) {
  const KdPartition::Node& node = nodes[size_t(n)];
  if (node.below < 0) return out[size_t(node.region)].append(p, s);
  LocalTets below, above;
  cutInto(p, s, node.plane, below, above);
  for (int t = 0; t < below.n; ++t) cutDown(nodes, node.below, below.p[t], below.s[t], out);
  for (int t = 0; t < above.n; ++t) cutDown(nodes, node.above, above.p[t], above.s[t], out);
}

}  // namespace

std::vector<TetMesh> KdPartition::cut(const TetMesh& mesh) const {
  std::vector<RegionBuilder> regions(size_t(std::max(m_regions, 1)));
  if (!m_nodes.empty()) {
    // Each region's share and a tenth for the cut pieces: fewer reallocations of big arrays.
    const size_t share = mesh.tetCount() / regions.size() + mesh.tetCount() / (10 * regions.size());
    for (RegionBuilder& r : regions) r.tets.reserve(share);
    for (size_t t = 0; t < mesh.tetCount(); ++t)
      cutDown(m_nodes, 0, mesh.tetPoints(t), mesh.tetScalars(t), regions);
  }
  std::vector<TetMesh> out;
  out.reserve(regions.size());
  for (RegionBuilder& r : regions) {
    r.table = WeldTable(0);
    out.emplace_back(std::move(r.positions), std::move(r.tets), std::move(r.scalars),
                     mesh.scalarName());
    r = RegionBuilder();
  }
  return out;
}

int KdPartition::regionOf(const glm::dvec3& p) const {
  if (m_nodes.empty()) return 0;
  int n = 0;
  while (m_nodes[n].below >= 0) {
    const Node& node = m_nodes[n];
    n = p[node.plane.axis] <= node.plane.position ? node.below : node.above;
  }
  return m_nodes[n].region;
}

std::vector<TetMesh> KdPartition::pieces(const TetMesh& mesh) const {
  const int count = std::max(m_regions, 1);
  std::vector<std::vector<Tet>> tets(static_cast<size_t>(count));
  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const auto q = mesh.tetPoints(t);
    tets[size_t(regionOf(0.25 * (q[0] + q[1] + q[2] + q[3])))].push_back(mesh.tets()[t]);
  }
  std::vector<TetMesh> out;
  constexpr uint32_t kUnused = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> local(mesh.vertexCount(), kUnused);
  for (auto& group : tets) {
    std::vector<glm::dvec3> positions;
    std::vector<double> scalars;
    std::vector<uint32_t> used;
    for (Tet& t : group) {
      for (uint32_t& v : t) {
        if (local[v] == kUnused) {
          local[v] = uint32_t(positions.size());
          positions.push_back(mesh.positions()[v]);
          scalars.push_back(mesh.scalars()[v]);
          used.push_back(v);
        }
        v = local[v];
      }
    }
    for (uint32_t v : used) local[v] = kUnused;
    out.emplace_back(std::move(positions), std::move(group), std::move(scalars), mesh.scalarName());
    group = {};
  }
  return out;
}

std::vector<glm::dvec3> sampleCentroids(const TetMesh& mesh, size_t stride) {
  stride = std::max<size_t>(stride, 1);
  std::vector<glm::dvec3> out;
  out.reserve(mesh.tetCount() / stride + 1);
  for (size_t t = 0; t < mesh.tetCount(); t += stride) {
    const auto q = mesh.tetPoints(t);
    out.push_back(0.25 * (q[0] + q[1] + q[2] + q[3]));
  }
  return out;
}

TetMesh weldTetSoup(const TetSoup& soup, std::string scalarName) {
  std::vector<glm::dvec3> positions;
  std::vector<double> scalars;
  std::vector<Tet> tets(soup.tetCount());
  WeldTable table(soup.points.size() / 4);
  for (size_t t = 0; t < tets.size(); ++t) {
    for (int k = 0; k < 4; ++k)
      tets[t][k] =
          table.insert(soup.points[4 * t + k], soup.scalars[4 * t + k], positions, scalars);
  }
  return TetMesh(std::move(positions), std::move(tets), std::move(scalars), std::move(scalarName));
}

TetMesh mergeMeshes(const std::vector<TetMesh>& meshes) {
  if (meshes.size() == 1) return meshes[0];
  size_t vertexCount = 0, tetCount = 0;
  for (const TetMesh& m : meshes) {
    vertexCount += m.vertexCount();
    tetCount += m.tetCount();
  }
  std::vector<glm::dvec3> positions;
  std::vector<double> scalars;
  std::vector<Tet> tets;
  tets.reserve(tetCount);
  WeldTable table(vertexCount);
  std::vector<uint32_t> remap;
  for (const TetMesh& m : meshes) {
    remap.resize(m.vertexCount());
    for (size_t v = 0; v < m.vertexCount(); ++v)
      remap[v] = table.insert(m.positions()[v], m.scalars()[v], positions, scalars);
    for (const Tet& t : m.tets())
      tets.push_back({remap[t[0]], remap[t[1]], remap[t[2]], remap[t[3]]});
  }
  return TetMesh(std::move(positions), std::move(tets), std::move(scalars),
                 meshes.empty() ? "scalar" : meshes[0].scalarName());
}

}  // namespace tet
