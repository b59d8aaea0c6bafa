// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/walk_source.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "render/compositor.h"
#include "render/entry_bvh.h"
#include "render/ray_tet.h"

namespace tet {
namespace {

constexpr uint16_t kOrderMask = 0xFF;
constexpr uint16_t kVisible = 1u << 8;
constexpr uint16_t kFlat = 1u << 9;
// How close (relative to the coordinates' magnitude) the exit point may come to another
// face plane before the step is treated as passing an edge or vertex: a million times the
// rounding of the plane evaluations, so the fast path never decides within their reach.
constexpr double kNear = 1e-9;
// Largest vertex star the fallback gathers (a star is ~20–100 tets in a sane mesh).
constexpr size_t kStarLimit = 4096;

// The rank of each of a tet's vertex ids among the four (ties by position), 2 bits each:
// canonicalFace()'s order without sorting on the hot path.
uint8_t rankCode(const Tet& v) {
  uint8_t code = 0;
  for (int k = 0; k < 4; ++k) {
    int rank = 0;
    for (int j = 0; j < 4; ++j) rank += v[j] < v[k] || (v[j] == v[k] && j < k);
    code |= uint8_t(rank << (2 * k));
  }
  return code;
}

// For every rank code, face i's three local vertices in ascending rank: the same order
// canonicalFace() gives for the ids.
struct FaceOrders {
  std::array<std::array<std::array<uint8_t, 3>, 4>, 256> order{};
  FaceOrders() {
    for (int code = 0; code < 256; ++code) {
      const std::array<uint32_t, 4> rank{uint32_t(code & 3), uint32_t((code >> 2) & 3),
                                         uint32_t((code >> 4) & 3), uint32_t((code >> 6) & 3)};
      for (int i = 0; i < 4; ++i) {
        const auto f = canonicalFace(rank, i);
        order[code][i] = {uint8_t(f[0]), uint8_t(f[1]), uint8_t(f[2])};
      }
    }
  }
};
const FaceOrders& faceOrders() {
  static const FaceOrders table;
  return table;
}

// One tet as the walk holds it: its four evaluated faces and the clip they give.
struct WalkTet {
  uint32_t tet = 0;
  bool visible = false;
  std::array<FaceEval, 4> face;
  TetClip clip;
};

bool walkBefore(const WalkTet& a, const WalkTet& b) {
  return a.clip.tEnter < b.clip.tEnter || (a.clip.tEnter == b.clip.tEnter && a.tet < b.tet);
}

double maxAbs(const glm::dvec3& v) {
  return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

}  // namespace

struct WalkSource::Walker {
  const WalkSource& source;
  const WalkMesh& walk;
  const Ray& ray;
  bool probe;        // a point-location probe: starts outside the mesh whatever the camera
  double nearScale;  // kNear × the coordinates' magnitude, world units
  uint64_t steps = 0;
  // The last tets visited: around an edge or vertex, float crossings of neighbouring tets
  // may overlap by a rounding error, so "ends before the walk position" cannot tell a tet
  // already taken from one still to take; these can.
  static constexpr size_t kRecent = 64;
  std::array<uint32_t, kRecent> recent{};
  size_t recentCount = 0;

  void remember(uint32_t tet) { recent[recentCount++ % kRecent] = tet; }
  bool visited(uint32_t tet) const {
    const size_t n = std::min(recentCount, kRecent);
    for (size_t i = 0; i < n; ++i)
      if (recent[i] == tet) return true;
    return false;
  }
  // Rounding reach of the walk position t, world units.
  double window(double t) const { return nearScale + kNear * std::abs(t); }

  Walker(const WalkSource& s, const Ray& r, bool isProbe = false)
      : source(s),
        walk(*s.m_walk),
        ray(r),
        probe(isProbe),
        nearScale(kNear * (s.m_walk->coordinateScale() + maxAbs(r.origin))) {}

  std::array<glm::dvec3, 4> points(const WalkMesh::TetRecord& rec) const {
    return {glm::dvec3(walk.vertex(rec.v[0])), glm::dvec3(walk.vertex(rec.v[1])),
            glm::dvec3(walk.vertex(rec.v[2])), glm::dvec3(walk.vertex(rec.v[3]))};
  }

  bool clip(WalkTet& w) const {
    // Asked only for a face parallel to the ray in float (rare): its canonical vertices.
    const auto faceVertices = [&](int i) {
      const uint16_t flags = source.m_flags[w.tet];
      const auto& rec = walk.record(w.tet);
      const auto& order = faceOrders().order[flags & kOrderMask];
      return std::array<glm::dvec3, 3>{glm::dvec3(walk.vertex(rec.v[order[i][0]])),
                                       glm::dvec3(walk.vertex(rec.v[order[i][1]])),
                                       glm::dvec3(walk.vertex(rec.v[order[i][2]]))};
    };
    return w.visible ? clipFromFaces<true>(w.face, ray, w.clip, faceVertices)
                     : clipFromFaces<false>(w.face, ray, w.clip, faceVertices);
  }

  // All four faces of `tet` from scratch: crossTet()'s very numbers.
  bool evalAll(uint32_t tet, WalkTet& w) const {
    const uint16_t flags = source.m_flags[tet];
    if (flags & kFlat) return false;
    const auto& rec = walk.record(tet);
    const auto p = points(rec);
    const auto& order = faceOrders().order[flags & kOrderMask];
    for (int i = 0; i < 4; ++i)
      w.face[i] = evalFace(p[order[i][0]], p[order[i][1]], p[order[i][2]], p[i], ray);
    w.tet = tet;
    w.visible = flags & kVisible;
    return clip(w);
  }

  // True when the point at `t` lies within rounding reach of face plane j of `w`: the ray
  // passes (near) an edge or vertex there, where float decisions of neighbouring tets may
  // disagree, so the fast path must not decide.
  bool nearPlane(const WalkTet& w, int j, double t) const {
    const FaceEval& f = w.face[j];
    const double side = (f.dist + t * f.rate) * (f.height > 0.0 ? 1.0 : -1.0);
    const double n1 = std::abs(f.n.x) + std::abs(f.n.y) + std::abs(f.n.z);
    return side < (nearScale + kNear * std::abs(t)) * n1;
  }
  bool nearEdges(const WalkTet& w, int face, double t) const {
    for (int j = 0; j < 4; ++j)
      if (j != face && nearPlane(w, j, t)) return true;
    return false;
  }

  // The fast step: into the neighbour across cur's exit face, when that is unambiguous.
  bool stepFast(const WalkTet& cur, WalkTet& next, double tCur) const {
    const TetClip& c = cur.clip;
    if (c.exitTie) return false;
    const int e = c.exitFace;
    const uint32_t code = walk.record(cur.tet).next[e];
    if (code >= WalkMesh::kNoNeighbour) return false;
    if (nearEdges(cur, e, c.tExit)) return false;
    const uint32_t u = code >> 2;
    const int g = int(code & 3u);
    const uint16_t flags = source.m_flags[u];
    if ((flags & kFlat) || !(flags & kVisible)) return false;  // out of the visible region
    const auto& rec = walk.record(u);
    const auto p = points(rec);
    const auto& order = faceOrders().order[flags & kOrderMask];
    for (int i = 0; i < 4; ++i) {
      if (i == g) continue;
      next.face[i] = evalFace(p[order[i][0]], p[order[i][1]], p[order[i][2]], p[i], ray);
    }
    // The shared face: the same canonical plane, so the same n, dist and rate; only the
    // height is this tet's own (evalFace's expression, with its operands).
    next.face[g] = cur.face[e];
    next.face[g].height = glm::dot(next.face[g].n, p[g] - p[order[g][0]]);
    next.tet = u;
    next.visible = flags & kVisible;
    if (!clip(next)) return false;
    // The step after this one reads the tet across next's exit face: start fetching its
    // record, flags and the vertex it adds while this crossing is integrated (the walk is
    // bound by these dependent loads, not by arithmetic, once the mesh leaves the cache).
    const uint32_t ahead = rec.next[next.clip.exitFace];
    if (ahead < WalkMesh::kNoNeighbour) {
      const uint32_t t = ahead >> 2;
      __builtin_prefetch(&walk.record(t));
      __builtin_prefetch(&source.m_flags[t]);
    }
    return next.clip.enterFace == g && !next.clip.enterTie && next.clip.tEnter == c.tExit &&
           next.clip.tExit > tCur;
  }

  // The tets around the vertices of `tet` that the ray crosses beyond tCur (or within its
  // rounding reach, and not taken yet), in (entry, tet) order, as far as they follow on
  // from `reach` without a gap.
  void gather(uint32_t tet, double tCur, double reach, std::vector<WalkTet>& out) const {
    // (const: reads the recent list, changes nothing)
    thread_local std::vector<uint32_t> around;
    around.clear();
    const auto& rec = walk.record(tet);
    for (int k = 0; k < 4; ++k) walk.star(tet, rec.v[k], around, kStarLimit);
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    out.clear();
    WalkTet w;
    const double low = tCur - window(tCur);
    for (const uint32_t t : around)
      if (!visited(t) && evalAll(t, w) && w.clip.tExit > low) out.push_back(w);
    chain(out, reach);
  }

  // Keeps the prefix of `list` (sorted here) that continues from `reach` without a gap.
  void chain(std::vector<WalkTet>& list, double reach) const {
    std::sort(list.begin(), list.end(), walkBefore);
    size_t kept = 0;
    for (; kept < list.size(); ++kept) {
      if (list[kept].clip.tEnter > reach + window(reach)) break;
      reach = std::max(reach, list[kept].clip.tExit);
    }
    list.resize(kept);
  }

  // Where the ray (re-)enters the mesh after tFrom: the crossing with the least (entry,
  // tet) among the tets touching the boundary, then whatever follows on around it when the
  // entry point is near an edge or vertex.
  void enter(double tFrom, std::vector<WalkTet>& out) const {
    struct Best {
      const Walker* walker;
      double tFrom;
      double tEnter = std::numeric_limits<double>::infinity();
      WalkTet found{};
      bool any = false;
    } best{this, tFrom, std::numeric_limits<double>::infinity(), {}, false};
    const EntryBvh::Test test = [](void* user, uint32_t tet) {
      auto& b = *static_cast<Best*>(user);
      WalkTet w;
      if (b.walker->evalAll(tet, w) && w.clip.tExit > b.tFrom &&
          (w.clip.tEnter < b.tEnter || (w.clip.tEnter == b.tEnter && tet < b.found.tet))) {
        b.tEnter = w.clip.tEnter;
        b.found = w;
        b.any = true;
      }
      return b.tEnter;
    };
    out.clear();
    source.m_entry->query(ray, tFrom, std::numeric_limits<double>::infinity(), test, &best);
    if (!best.any) return;
    const WalkTet& x = best.found;
    if (x.clip.enterTie || x.clip.enterFace < 0 || nearEdges(x, x.clip.enterFace, x.clip.tEnter)) {
      gather(x.tet, tFrom, x.clip.tEnter, out);
      if (!out.empty()) return;
    }
    out.push_back(x);
  }

  // The first crossings of a ray that starts inside the mesh, among the tets that may hold
  // its origin.
  void startIn(const std::vector<uint32_t>& holders, std::vector<WalkTet>& out) const {
    out.clear();
    WalkTet w;
    for (const uint32_t t : holders)
      if (evalAll(t, w) && w.clip.tExit > 0.0) out.push_back(w);
    chain(out, 0.0);
  }

  // Walks the whole ray, calling visit(w) for each crossed tet in front-to-back order
  // (only the visible ones unless kAll) until it returns false.
  template <bool kAll, class Visit>
  void run(Visit&& visit) {
    thread_local std::vector<WalkTet> batch;
    std::vector<WalkTet>& queue = batch;
    const uint64_t bound = source.m_stepBound;
    if (probe) {
      queue.clear();
    } else if (source.m_sharedOrigin) {
      startIn(source.m_eyeTets, queue);
    } else {
      const std::vector<uint32_t> holders = source.locate(ray.origin);
      startIn(holders, queue);
    }
    if (queue.empty()) enter(0.0, queue);
    double tCur = 0.0;
    WalkTet slot[2];
    int c = 0;
    while (!queue.empty()) {
      int frontier = -1;
      for (size_t k = 0; k < queue.size(); ++k) {
        const WalkTet& w = queue[k];
        if (visited(w.tet)) continue;  // never counted twice
        if (++steps > bound) return;   // the step bound: give up on this ray
        remember(w.tet);
        if ((kAll || w.visible) && !visit(w)) return;
        if (w.clip.tExit > tCur || frontier < 0) {
          tCur = std::max(tCur, w.clip.tExit);
          frontier = int(k);
        }
      }
      if (frontier < 0) {
        enter(tCur, queue);
        continue;
      }
      slot[c] = queue[size_t(frontier)];
      // The hot loop: find the next crossing, integrate, composite, stop early.
      while (stepFast(slot[c], slot[c ^ 1], tCur)) {
        c ^= 1;
        if (++steps > bound) return;  // the step bound: give up on this ray
        remember(slot[c].tet);
        if ((kAll || slot[c].visible) && !visit(slot[c])) return;
        tCur = slot[c].clip.tExit;
      }
      const WalkTet& last = slot[c];
      const uint32_t across = walk.record(last.tet).next[last.clip.exitFace];
      const bool leaves = across >= WalkMesh::kNoNeighbour ||
                          (source.m_flags[across >> 2] & (kFlat | kVisible)) != kVisible;
      if (leaves && !last.clip.exitTie && !nearEdges(last, last.clip.exitFace, last.clip.tExit)) {
        enter(tCur, queue);  // out of the visible region through the inside of a face
      } else {
        gather(last.tet, tCur, tCur, queue);
        if (queue.empty()) enter(tCur, queue);
      }
    }
  }

  Segment segment(const WalkTet& w) const {
    const auto s = walk.mesh().tetScalars(w.tet);
    return Segment{w.tet, w.clip.tEnter, w.clip.tExit,
                   interpolateScalar(clipBary(w.clip, w.clip.tEnter), s),
                   interpolateScalar(clipBary(w.clip, w.clip.tExit), s)};
  }
};

WalkSource::WalkSource(std::shared_ptr<const WalkMesh> walk, const Camera& camera,
                       const TransferFunction& tf, const SourceOptions& options)
    : RaySegmentSource(camera), m_walk(std::move(walk)) {
  const auto start = std::chrono::steady_clock::now();
  const TetMesh& mesh = m_walk->mesh();
  auto visibility = std::make_shared<Visibility>();
  std::vector<uint16_t>& flags = visibility->flags;
  const auto visible = contributionMask(mesh, tf, options.cull, m_stats);
  flags.resize(mesh.tetCount());
  uint64_t kept = 0;
  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const bool flat = m_walk->flat(uint32_t(t));
    flags[t] = uint16_t(rankCode(m_walk->record(uint32_t(t)).v) | (visible[t] ? kVisible : 0) |
                        (flat ? kFlat : 0));
    kept += visible[t] != 0;
  }
  m_stats.tetsKept = kept;
  // Where a ray comes into the visible region: visible tets with a vertex on a face that
  // separates it from the rest (no tet across, or an invisible or zero-volume one). A ray
  // reaching a visible tet from outside that region, through a face, an edge or a vertex,
  // enters one of these.
  std::vector<uint8_t> separating(mesh.vertexCount(), 0);
  const auto inRegion = [&](uint32_t t) { return (flags[t] & (kFlat | kVisible)) == kVisible; };
  for (uint32_t t = 0; t < mesh.tetCount(); ++t) {
    if (!inRegion(t)) continue;
    const auto& rec = m_walk->record(t);
    for (int f = 0; f < 4; ++f) {
      const uint32_t across = rec.next[f];
      if (across < WalkMesh::kNoNeighbour && inRegion(across >> 2)) continue;
      for (int k = 0; k < 4; ++k)
        if (k != f) separating[rec.v[k]] = 1;
    }
  }
  std::vector<uint32_t> entryTets;
  for (uint32_t t = 0; t < mesh.tetCount(); ++t) {
    if (!inRegion(t)) continue;
    const Tet& v = m_walk->record(t).v;
    if (separating[v[0]] || separating[v[1]] || separating[v[2]] || separating[v[3]])
      entryTets.push_back(t);
  }
  visibility->entry = std::make_unique<EntryBvh>(mesh, std::move(entryTets));
  m_visibility = std::move(visibility);
  m_flags = m_visibility->flags.data();
  m_entry = m_visibility->entry.get();
  m_stepBound = uint64_t(mesh.tetCount()) * 2 + 1024;
  m_stats.memoryBytes = m_walk->memoryBytes() + m_visibility->flags.capacity() * sizeof(uint16_t) +
                        m_entry->memoryBytes();
  startView(camera);
  m_stats.buildSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

WalkSource::WalkSource(const WalkSource& sameTf, const Camera& camera)
    : RaySegmentSource(camera),
      m_walk(sameTf.m_walk),
      m_visibility(sameTf.m_visibility),
      m_flags(sameTf.m_flags),
      m_entry(sameTf.m_entry),
      m_stepBound(sameTf.m_stepBound),
      m_stats(sameTf.m_stats) {
  const auto start = std::chrono::steady_clock::now();
  startView(camera);
  m_stats.buildSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void WalkSource::startView(const Camera& camera) {
  m_sharedOrigin = !camera.orthographic();
  m_eyeTets.clear();
  if (m_sharedOrigin) m_eyeTets = locate(camera.eye());
}

WalkSource::~WalkSource() = default;

std::vector<uint32_t> WalkSource::locate(const glm::dvec3& q) const {
  const Bounds& bounds = m_walk->mesh().bounds();
  std::vector<uint32_t> holders;
  if (bounds.empty()) return holders;
  for (int a = 0; a < 3; ++a)
    if (!(q[a] >= bounds.lo[a] && q[a] <= bounds.hi[a])) return holders;  // outside the box
  // Walk a ray from outside the bounds to q: the tet whose crossing holds q holds it.
  const glm::dvec3 centre = 0.5 * (bounds.lo + bounds.hi);
  const glm::dvec3 dir =
      glm::normalize(glm::dvec3(0.5772156649015329, 0.6180339887498949, 0.5345224838248488));
  const double reach = glm::length(q - centre) + bounds.diagonal() + 1.0;
  const Ray probe{q - reach * dir, dir};
  Walker walker(*this, probe, true);
  std::vector<uint32_t> found;
  walker.run<true>([&](const WalkTet& w) {
    if (w.clip.tEnter > reach) return false;
    if (w.clip.tExit >= reach) found.push_back(w.tet);
    return w.clip.tExit <= reach;
  });
  if (found.empty()) return holders;
  // Every tet whose closure holds q shares a vertex with the one found: keep those that
  // hold q up to a generous tolerance (the per-ray crossing test decides exactly).
  std::vector<uint32_t> around;
  for (const uint32_t t : found)
    for (int k = 0; k < 4; ++k) m_walk->star(t, m_walk->record(t).v[k], around, kStarLimit);
  std::sort(around.begin(), around.end());
  around.erase(std::unique(around.begin(), around.end()), around.end());
  const Ray at{q, dir};
  for (const uint32_t t : around) {
    if (m_flags[t] & kFlat) continue;
    const auto& rec = m_walk->record(t);
    const auto& order = faceOrders().order[m_flags[t] & kOrderMask];
    std::array<glm::dvec3, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = glm::dvec3(m_walk->vertex(rec.v[k]));
    bool inside = true;
    for (int i = 0; i < 4 && inside; ++i) {
      const FaceEval e = evalFace(p[order[i][0]], p[order[i][1]], p[order[i][2]], p[i], at);
      inside = e.dist / e.height >= -1e-7;
    }
    if (inside) holders.push_back(t);
  }
  return holders;
}

void WalkSource::raySegments(const Ray& ray, std::vector<Segment>& out) const {
  Walker walker(*this, ray);
  walker.run<false>([&](const WalkTet& w) {
    out.push_back(walker.segment(w));
    return true;
  });
}

void WalkSource::traceTile(const TileRect& tile, const Integrator& integrator, double termination,
                           Image& image, TraceScratch& /*scratch*/, TraceCounts& counts) const {
  std::visit(
      [&](const auto& integ) {
        for (int y = tile.y0; y < tile.y1; ++y) {
          for (int x = tile.x0; x < tile.x1; ++x) {
            const Ray ray = camera().pixelRay(x, y);
            Compositor compositor(integ, termination);
            Walker walker(*this, ray);
            uint64_t produced = 0;
            if (compositor.wantsMore()) {
              walker.run<false>([&](const WalkTet& w) {
                ++produced;
                return compositor.add(walker.segment(w));
              });
            }
            compositor.store(image.pixel(x, y));
            counts.segments += produced;
            counts.integrated += compositor.integrated();
            counts.steps += walker.steps;
          }
        }
      },
      integrator);
}

}  // namespace tet
