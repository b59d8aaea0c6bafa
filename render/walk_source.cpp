// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/walk_source.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <functional>
#include <limits>
#include <optional>
#include <type_traits>

#include "mesh/fresh_memory.h"
#include "render/compositor.h"
#include "render/cull_mask.h"
#include "render/entry_bvh.h"
#include "render/orient2d.h"
#include "render/ray_tet.h"
#include "render/sampling_batch.h"
#include "render/walk_packet.h"

// A packet kernel is built (render/CMakeLists.txt): AVX-512, AVX2, or both.
#if defined(TET_WALK_AVX512) || defined(TET_WALK_AVX2)
#define TET_WALK_PACKETS
#endif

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
// Most invisible tets one run walks through between visible ones before it asks the entry
// structure instead (bench/perf_suite.py, wave_64: see README "Gaps in the visible region").
constexpr uint32_t kDarkSteps = 32;

// For every rank code (WalkMesh::rankCode()), face i's three local vertices in ascending
// rank: the same order canonicalFace() gives for the ids.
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

// Per vertex, what opacityReaches() needs of its scalar s under `tf`, so that a tet's
// visibility is decided from four words and not four scalars searched in the knots:
// kClassShown when the opacity is positive at s or an opacity knot of positive alpha sits
// at s; kClassExact when s is not finite or so large that a sum of four could overflow
// (opacityReaches() itself decides those tets); else the number of positive knots below s.
// A tet whose four vertices are neither is invisible exactly when the four numbers are
// equal: then its scalar range [lo, hi] holds no positive knot and both ends have opacity
// 0, which is maxOpacity(lo, hi) == 0; unequal numbers put a positive knot strictly inside.
constexpr uint32_t kClassShown = 0xFFFFFFFFu, kClassExact = 0xFFFFFFFEu;
UninitVector<uint32_t> opacityClasses(const TransferFunction& tf, const double* scalars,
                                      size_t count) {
  std::vector<double> positive;  // knots of positive alpha, ascending
  for (const OpacityKnot& k : tf.opacityKnots())
    if (k.alpha > 0.0) positive.push_back(k.s);
  UninitVector<uint32_t> classes(count);  // every vertex's written below
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 1 << 14), [&](auto r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      const double s = scalars[v];
      if (!std::isfinite(s) || std::abs(s) > 0x1p1020) {
        classes[v] = kClassExact;
        continue;
      }
      const auto at = std::lower_bound(positive.begin(), positive.end(), s);
      classes[v] = tf.opacity(s) > 0.0 || (at != positive.end() && *at == s)
                       ? kClassShown
                       : uint32_t(at - positive.begin());
    }
  });
  return classes;
}

// opacityReaches() of the tet's scalars, from the classes of its vertices.
bool tetShown(const TransferFunction& tf, const WalkMesh& wm, const uint32_t* classes,
              const Tet& v) {
  const uint32_t a = classes[v[0]], b = classes[v[1]], c = classes[v[2]], d = classes[v[3]];
  if (a == kClassExact || b == kClassExact || c == kClassExact || d == kClassExact)
    return opacityReaches(tf, {wm.scalar(v[0]), wm.scalar(v[1]), wm.scalar(v[2]), wm.scalar(v[3])});
  if (a == kClassShown || b == kClassShown || c == kClassShown || d == kClassShown) return true;
  return !(a == b && a == c && a == d);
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

struct Frame {
  int kx = 0, ky = 1, kz = 2;
  double sx = 0.0, sy = 0.0, sz = 1.0;
  // A point of the ray near the mesh (t = tOrigin + z' there): its coordinates kx, ky, kz.
  double ox = 0.0, oy = 0.0, oz = 0.0;
  double tOrigin = 0.0;
  double slack = 0.0;      // how far an exit may fall before its entry by rounding
};
struct Slots {
  uint32_t id[3];
  double x[3], y[3], z[3], s[3], w[3];
};

// Where the ray (t >= 0) is inside the box: [lo, hi], false when it misses it (slabs).
bool boxSpan(const Ray& ray, const Bounds& box, double& lo, double& hi) {
  lo = 0.0, hi = std::numeric_limits<double>::infinity();
  if (box.empty()) return false;
  for (int k = 0; k < 3; ++k) {
    if (ray.dir[k] == 0.0) {
      if (ray.origin[k] < box.lo[k] || ray.origin[k] > box.hi[k]) return false;
      continue;
    }
    const double inv = 1.0 / ray.dir[k];
    double ta = (box.lo[k] - ray.origin[k]) * inv, tb = (box.hi[k] - ray.origin[k]) * inv;
    if (ta > tb) std::swap(ta, tb);
    lo = std::max(lo, ta);
    hi = std::min(hi, tb);
  }
  return lo <= hi;
}

// The ray parameter where the ray leaves the box, −∞ when it misses it.
double boxExit(const Ray& ray, const Bounds& box) {
  double lo, hi;
  return boxSpan(ray, box, lo, hi) ? hi : -std::numeric_limits<double>::infinity();
}

Frame makeFrame(const Ray& ray, const Bounds& bounds, double scale) {
  Frame f;
  const glm::dvec3 a = glm::abs(ray.dir);
  f.kz = a.x > a.y ? (a.x > a.z ? 0 : 2) : (a.y > a.z ? 1 : 2);
  f.kx = (f.kz + 1) % 3;
  f.ky = (f.kz + 2) % 3;
  f.sx = ray.dir[f.kx] / ray.dir[f.kz];
  f.sy = ray.dir[f.ky] / ray.dir[f.kz];
  f.sz = 1.0 / ray.dir[f.kz];
  // The frame's origin where the ray enters the mesh's box (or the ray's own origin when
  // that is inside or the box is missed): coordinates relative to it stay of the mesh's
  // size, so rounding scales with the mesh, not with its offset or the eye's distance.
  double t0 = 0.0, t1;
  if (!boxSpan(ray, bounds, t0, t1) || !std::isfinite(t0)) t0 = 0.0;
  f.tOrigin = t0;
  const glm::dvec3 origin = ray.origin + t0 * ray.dir;
  f.ox = origin[f.kx];
  f.oy = origin[f.ky];
  f.oz = origin[f.kz];
  f.slack = 64.0 * 0x1p-53 * (scale + std::abs(t0));
  return f;
}

}  // namespace

struct WalkSource::Walker {
  const WalkSource& source;
  const WalkMesh& walk;
  const Ray& ray;
  bool probe;        // a point-location probe: starts outside the mesh whatever the camera
  double nearScale;  // kNear × the coordinates' magnitude, world units
  Frame frame;
  uint64_t steps = 0;
  uint64_t entries = 0;    // entry-structure queries
  uint64_t faceEntries = 0;  // ... answered by the triangles
  uint64_t fallbacks = 0;  // tets stepped by the double path around an edge or vertex
  bool abandoned = false;  // the step bound stopped the ray
  double emitted = -std::numeric_limits<double>::infinity();  // the last crossing's exit
  double regionExit;   // where the ray leaves the visible region's box (−∞: it misses it)
  double regionScale;  // that box's size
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
      : Walker(s, r, isProbe, boxExit(r, *s.m_entryBounds)) {}
  // With the ray's exit from the visible region's box already known.
  Walker(const WalkSource& s, const Ray& r, bool isProbe, double exitOfRegion)
      : source(s),
        walk(*s.m_walk),
        ray(r),
        probe(isProbe),
        nearScale(kNear * (s.m_walk->coordinateScale() + maxAbs(r.origin))),
        frame(makeFrame(r, s.m_walk->mesh().bounds(), s.m_walk->mesh().bounds().diagonal())),
        regionExit(exitOfRegion),
        regionScale(s.m_entryBounds->diagonal()) {}

  std::array<glm::dvec3, 4> points(const Tet& v) const {
    return {walk.position(v[0]), walk.position(v[1]), walk.position(v[2]), walk.position(v[3])};
  }

  bool clip(WalkTet& w) const {
    // Asked only for a face parallel to the ray in float (rare): its canonical vertices.
    const auto faceVertices = [&](int i) {
      const uint16_t flags = source.m_flags[w.tet];
      const Tet& v = walk.tet(w.tet);
      const auto& order = faceOrders().order[flags & kOrderMask];
      return std::array<glm::dvec3, 3>{walk.position(v[order[i][0]]),
                                       walk.position(v[order[i][1]]),
                                       walk.position(v[order[i][2]])};
    };
    return w.visible ? clipFromFaces<true>(w.face, ray, w.clip, faceVertices)
                     : clipFromFaces<false>(w.face, ray, w.clip, faceVertices);
  }

  // All four faces of `tet` from scratch: crossTet()'s very numbers.
  bool evalAll(uint32_t tet, WalkTet& w) const {
    const uint16_t flags = source.m_flags[tet];
    if (flags & kFlat) return false;
    const auto p = points(walk.tet(tet));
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

  // The tets around the vertices of `tet` that the ray crosses beyond tCur (or within its
  // rounding reach, and not taken yet), in (entry, tet) order, as far as they follow on
  // from `reach` without a gap.
  void gather(uint32_t tet, double tCur, double reach, std::vector<WalkTet>& out) const {
    // (const: reads the recent list, changes nothing)
    thread_local std::vector<uint32_t> around;
    around.clear();
    const Tet& v = walk.tet(tet);
    for (int k = 0; k < 4; ++k) walk.star(tet, v[k], around, kStarLimit);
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
  void enter(double tFrom, std::vector<WalkTet>& out) {
    struct Best {
      const Walker* walker;
      double tFrom;
      double tEnter = std::numeric_limits<double>::infinity();
      WalkTet found{};
      bool any = false;
    } best{this, tFrom, std::numeric_limits<double>::infinity(), {}, false};
    const EntryBvh::Test test = [](void* user, uint32_t meshTet) {
      auto& b = *static_cast<Best*>(user);
      const uint32_t tet = b.walker->walk.localTet(meshTet);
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
    // First the triangles: the boundary face the float ray comes in through first. Taken
    // when the double planes of the tet behind it agree, cleanly (that face, no tie, away
    // from its edges): then no other tet of the region is entered before it by more than
    // the triangles' float rounding. Anything else (no face met, a face the planes do not
    // confirm) asks the boxes, which decide in double as before.
    EntryBvh::Face face;
    if (source.m_entry->firstFace(ray, tFrom, face)) {
      WalkTet w;
      if (evalAll(walk.localTet(face.tet), w) && w.clip.tExit > tFrom && !w.clip.enterTie &&
          w.clip.enterFace == int(face.face) && !nearEdges(w, w.clip.enterFace, w.clip.tEnter)) {
        ++faceEntries;
        out.push_back(w);
        return;
      }
    }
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

  // ---- The fast step (per-ray shear frame, 2D exit test on the one new vertex) ----------
  //
  // In the ray's shear frame (Woop, Benthin & Wald 2013) the ray is the z axis: a point q
  // (relative to the frame origin) maps to x' = q_kx − S_x·q_kz, y' = q_ky − S_y·q_kz,
  // z' = q_kz/d_kz, and z' is the ray parameter. The face the ray entered a tet through is
  // three slots, counter-clockwise around the ray, with their barycentric weights
  // w_i = det(slot i+1, slot i+2). A step projects only the tet's fourth vertex D and
  // decides the exit face from the signs of c_i = det(D, slot i): the ray leaves through
  // face (D, slot i, slot i+1) when c_i > 0 > c_{i+1} (Maria, Horna & Aveneau 2017; Aman,
  // Demirci & Güdükbay 2022). D takes the dropped slot, two weights are the c's already
  // computed, and t and the scalar at the exit are weighted sums (one division).
  //
  // Watertight: each sign is exact and antisymmetric (orient2d), and every tet of the ray
  // projects each vertex by the same operations, so all tets around an edge see the ray on
  // the same side of it; a face is decided once, by the tet being left, and the next tet
  // starts from its very slots, so t telescopes: a crossing's exit is the next one's entry,
  // bit for bit. What the step cannot decide cleanly (an edge parallel to the ray, a face
  // whose projection has no area, an exit before the entry beyond rounding: a tet whose
  // projection rounding flipped) goes to the double path (gather) and is counted.

  // Vertex v in the frame: (x', y', z') and its scalar. The one projection every step and
  // every face set-up uses, so a vertex has the same 2D position wherever it is met.
  [[gnu::always_inline]] void project(uint32_t v, double& x, double& y, double& z,
                                      double& s) const {
    // (glm's operator[] is a switch: index the four doubles directly.)
    const double* p = &walk.position(v).x;
    const double qx = p[frame.kx] - frame.ox;
    const double qy = p[frame.ky] - frame.oy;
    const double qz = p[frame.kz] - frame.oz;
    x = qx - frame.sx * qz;
    y = qy - frame.sy * qz;
    z = frame.sz * qz;
    s = walk.scalar(v);
  }

  // Face g of tet u (the face opposite its vertex g) as the slots the ray enters u through:
  // false unless the exact 2D test puts the ray strictly inside it (else the double path
  // decides). Gives the scalar where the ray crosses it.
  bool enterSlots(uint32_t u, int g, Slots& sl, double& sAt) const {
    const Tet& v = walk.tet(u);
    for (int i = 0, n = 0; i < 4; ++i) {
      if (i == g) continue;
      sl.id[n] = v[i];
      project(v[i], sl.x[n], sl.y[n], sl.z[n], sl.s[n]);
      ++n;
    }
    int sg[3];
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      sl.w[i] = orient2d(sl.x[j], sl.y[j], sl.x[k], sl.y[k], sg[i]);
    }
    if (sg[0] < 0 && sg[1] < 0 && sg[2] < 0) {  // clockwise: swap slots 1 and 2
      std::swap(sl.id[1], sl.id[2]);
      std::swap(sl.x[1], sl.x[2]);
      std::swap(sl.y[1], sl.y[2]);
      std::swap(sl.z[1], sl.z[2]);
      std::swap(sl.s[1], sl.s[2]);
      for (double& w : sl.w) w = -w;
      std::swap(sl.w[1], sl.w[2]);
    } else if (!(sg[0] > 0 && sg[1] > 0 && sg[2] > 0)) {
      return false;
    }
    for (double& w : sl.w) w = std::max(w, 0.0);
    const double total = sl.w[0] + sl.w[1] + sl.w[2];
    if (!(total > 0.0)) return false;
    sAt = (sl.w[0] * sl.s[0] + sl.w[1] * sl.s[1] + sl.w[2] * sl.s[2]) / total;
    return true;
  }

  // How a fast step or run ended: kContinue, the fast walk goes on (only from a step);
  // kStopped, visit() returned false or the step bound was reached; kLeft, the run left the
  // visible region at tCur (through the inside of a face, the last exit computed by the
  // double planes, or at the end of an invisible run); kFallback, the double path must go
  // on from the tets around `last`.
  enum class RunEnd { kContinue, kStopped, kLeft, kFallback };

  // What the walk does with the tet behind face code `code`, the walk position at `t`,
  // `dark` invisible tets walked since the last visible one.
  enum class Ahead { kVisible, kDark, kStop };
  Ahead ahead(uint32_t code, uint32_t dark, double t) const {
    if (code >= WalkMesh::kNoNeighbour) return Ahead::kStop;
    const uint16_t flags = source.m_flags[code >> 2];
    if (flags & kFlat) return Ahead::kStop;
    if (flags & kVisible) return Ahead::kVisible;
    // An invisible tet: walked through (nothing integrated) for up to kDarkSteps tets, as
    // long as the visible region's box lies ahead; past that the entry structure finds
    // where the ray comes back.
    return dark < kDarkSteps && t < regionExit ? Ahead::kDark : Ahead::kStop;
  }

  // The fast walk's state between two steps: the tet being entered (u, through its face
  // opposite local vertex g), what lies there, the entry face's three slots counter-
  // clockwise around the ray (A, B, C: frame coordinates, scalar, weight, vertex id), and
  // where and with what scalar the ray entered. Kept in the walker, not in a loop's locals,
  // so that a ray can leave the walk between two steps: the packet kernel (walk_packet.h)
  // takes its common steps and hands it back (tracePackets).
  struct FastState {
    double ax, ay, az, as, aw;
    double bx, by, bz, bs, bw;
    double cx, cy, cz, cs, cw;
    uint32_t aId, bId, cId;
    uint32_t u;
    int g;
    Ahead next;
    uint32_t dark;
    int fresh;  // steps since the double path handed over
    double tIn, sIn;
  };
  FastState fast{};
  double tCur = 0.0;  // the walk position
  uint32_t last = 0;  // the tet the last fast run ended in (the fallback's start)

  // Starts a fast run from `from` (a tet the double path found, its crossing already
  // visited) through its exit face: kContinue when the next tet can be stepped into, else
  // how the run ended at once. Between visible tets the walk goes on through short runs of
  // invisible ones (ahead()): a gap of a few tets costs less than an entry query.
  RunEnd startFast(const WalkTet& from) {
    last = from.tet;
    if (from.clip.exitTie || from.clip.exitFace < 0) return RunEnd::kFallback;
    const uint32_t code = walk.next(from.tet)[from.clip.exitFace];
    FastState& f = fast;
    f.dark = from.visible ? 0 : 1;
    f.next = ahead(code, f.dark, tCur);
    if (f.next == Ahead::kStop)
      return nearEdges(from, from.clip.exitFace, from.clip.tExit) ? RunEnd::kFallback
                                                                  : RunEnd::kLeft;
    f.u = code >> 2;
    f.g = int(code & 3u);
    Slots sl;
    if (visited(f.u) || !enterSlots(f.u, f.g, sl, f.sIn)) return RunEnd::kFallback;
    f.tIn = tCur;  // the double path's exit of `from`: contiguous
    f.ax = sl.x[0], f.ay = sl.y[0], f.az = sl.z[0], f.as = sl.s[0], f.aw = sl.w[0];
    f.bx = sl.x[1], f.by = sl.y[1], f.bz = sl.z[1], f.bs = sl.s[1], f.bw = sl.w[1];
    f.cx = sl.x[2], f.cy = sl.y[2], f.cz = sl.z[2], f.cs = sl.s[2], f.cw = sl.w[2];
    f.aId = sl.id[0], f.bId = sl.id[1], f.cId = sl.id[2];
    f.fresh = 0;
    return RunEnd::kContinue;
  }

  // One step of the fast walk: through tet fast.u, visiting its crossing if it is visible
  // (every crossing when kAll). kContinue while the fast step decides cleanly.
  template <bool kAll, class Visit>
  [[gnu::always_inline]] RunEnd stepFast(Visit&& visit) {
    FastState& f = fast;
    const uint32_t u = f.u;
    last = u;
    const bool shown = f.next == Ahead::kVisible;
    f.dark = shown ? 0 : f.dark + 1;
    const Tet& ids = walk.tet(u);
    const uint32_t d = ids[f.g];
    double dx, dy, dz, ds;
    project(d, dx, dy, dz, ds);
    int sa, sb, sc;
    const double ca = orient2d(dx, dy, f.ax, f.ay, sa);  // c_A = det(D, A)
    const double cb = orient2d(dx, dy, f.bx, f.by, sb);
    const double cc = orient2d(dx, dy, f.cx, f.cy, sc);
    // The exit face is (X, Y, D) with X, Y the slots where the signs turn from + to −:
    // (A, B) when c_A > 0 > c_B, (B, C) when c_B > 0 > c_C, else (C, A). D goes to the
    // third slot, so the face stays counter-clockwise, and its weights are
    // det(Y, D) = −c_Y, det(D, X) = c_X and det(X, Y), the dropped slot's own.
    bool dropC = (sa > 0) & (sb < 0);
    bool dropA = (!dropC) & (((sa > 0) & (sb > 0)) | ((sa < 0) & (sc < 0)));
    if (__builtin_expect((sa == 0) | (sb == 0) | (sc == 0), 0)) {
      // D projects onto a slot: their edge is parallel to the ray (a grid seen along an
      // axis). The two faces holding that edge project to segments, which the ray (off
      // every edge, by simulation of simplicity) does not meet: it leaves through the
      // face opposite that slot, which projects onto the entry face itself.
      if (int(sa == 0) + int(sb == 0) + int(sc == 0) != 1) return RunEnd::kFallback;
      dropC = sc == 0;
      dropA = sa == 0;
    }
    const uint32_t dropped = dropC ? f.cId : dropA ? f.aId : f.bId;
    const double wD = dropC ? f.cw : dropA ? f.aw : f.bw;
    const double cX = dropC ? ca : dropA ? cb : cc, cY = dropC ? cb : dropA ? cc : ca;
    const double nax = dropC ? f.ax : dropA ? f.bx : f.cx, nbx = dropC ? f.bx : dropA ? f.cx : f.ax;
    const double nay = dropC ? f.ay : dropA ? f.by : f.cy, nby = dropC ? f.by : dropA ? f.cy : f.ay;
    const double naz = dropC ? f.az : dropA ? f.bz : f.cz, nbz = dropC ? f.bz : dropA ? f.cz : f.az;
    const double nas = dropC ? f.as : dropA ? f.bs : f.cs, nbs = dropC ? f.bs : dropA ? f.cs : f.as;
    const uint32_t naId = dropC ? f.aId : dropA ? f.bId : f.cId;
    const uint32_t nbId = dropC ? f.bId : dropA ? f.cId : f.aId;
    f.ax = nax, f.ay = nay, f.az = naz, f.as = nas, f.aId = naId, f.aw = std::max(-cY, 0.0);
    f.bx = nbx, f.by = nby, f.bz = nbz, f.bs = nbs, f.bId = nbId, f.bw = std::max(cX, 0.0);
    f.cx = dx, f.cy = dy, f.cz = dz, f.cs = ds, f.cId = d, f.cw = wD;
    const double total = f.aw + f.bw + f.cw;
    if (!(total > 0.0)) return RunEnd::kFallback;
    const double inv = 1.0 / total;
    double tOut = frame.tOrigin + (f.aw * f.az + f.bw * f.bz + f.cw * f.cz) * inv;
    const double sOut = (f.aw * f.as + f.bw * f.bs + f.cw * f.cs) * inv;
    const double tIn = f.tIn;
    if (tOut < tIn) {
      if (tIn - tOut > frame.slack + 0x1p-50 * tIn) return RunEnd::kFallback;  // flipped
      tOut = tIn;
    }
    // The exit face is the one opposite the dropped vertex (exactly one of the four ids).
    const int j =
        int(ids[1] == dropped) + 2 * int(ids[2] == dropped) + 3 * int(ids[3] == dropped);
    const uint32_t code = walk.next(u)[j];
    f.next = ahead(code, f.dark, tOut);
    if (f.next == Ahead::kStop && shown) {
      // The visible run's last exit, in double by the planes (the chord keeps their
      // accuracy), when they agree on the face; else the double path looks around.
      WalkTet w;
      if (!evalAll(u, w) || w.clip.exitFace != j || w.clip.exitTie ||
          nearEdges(w, j, w.clip.tExit))
        return RunEnd::kFallback;
      if (++steps > source.m_stepBound) return abandon();
      remember(u);
      const double tLast = std::max(w.clip.tExit, tIn);
      if (tLast > tIn && !visit(Segment{walk.meshTet(u), tIn, tLast, f.sIn,
                                        interpolateScalar(clipBary(w.clip, tLast), scalars(u))}))
        return RunEnd::kStopped;
      tCur = tLast;
      emitted = tLast;
      return RunEnd::kLeft;
    }
    if (++steps > source.m_stepBound) return abandon();
    remember(u);
    // A crossing of zero length (through an edge or vertex) is no crossing.
    if ((kAll || shown) && tOut > tIn) {
      if (!visit(Segment{walk.meshTet(u), tIn, tOut, f.sIn, sOut})) return RunEnd::kStopped;
      emitted = tOut;
    }
    tCur = f.tIn = tOut;
    if (f.next == Ahead::kStop) return RunEnd::kLeft;  // the end of an invisible run
    f.sIn = sOut;
    f.u = code >> 2;
    f.g = int(code & 3u);
    __builtin_prefetch(&walk.tet(f.u));
    __builtin_prefetch(&walk.next(f.u));
    // Around where the double path handed over, its crossings and the fast ones may
    // differ on which tets an edge's neighbours are: never take one twice.
    if (f.fresh++ < 4 && visited(f.u)) return RunEnd::kFallback;
    return RunEnd::kContinue;
  }
  void addCounts(TraceCounts& counts) const {
    counts.steps += steps;
    counts.entries += entries;
    counts.fallbacks += fallbacks;
    counts.faceEntries += faceEntries;
    counts.abandoned += abandoned;
  }
  RunEnd abandon() {
    abandoned = true;
    return RunEnd::kStopped;
  }

  // Walks the whole ray, calling visit(segment) for each crossed tet in front-to-back order
  // (only the visible ones unless kAll: a probe) until it returns false. Crossings are
  // contiguous and never overlap: where the double path's crossings overlap the last one
  // by rounding, they are clipped to start where it ended.
  template <bool kAll, class Visit>
  void run(Visit&& visit) {
    if (!begin<kAll>(visit)) return;
    for (;;) {
      const RunEnd end = stepFast<kAll>(visit);
      if (end != RunEnd::kContinue && !resume<kAll>(end, visit)) return;
    }
  }

  // The ray's first crossings, then on until the fast walk can take over: true when it
  // can (stepFast() goes on), false when the ray is done.
  template <bool kAll, class Visit>
  bool begin(Visit&& visit) {
    std::vector<WalkTet>& queue = scratchQueue();
    if (probe) {
      queue.clear();
    } else if (source.m_sharedOrigin) {
      startIn(source.m_eyeTets, queue);
    } else {
      const std::vector<uint32_t> holders = source.locateLocal(ray.origin);
      startIn(holders, queue);
    }
    if (queue.empty()) enterCounted(0.0, queue);
    tCur = 0.0;
    lastEnter = -std::numeric_limits<double>::infinity();
    fromGather = false;
    return drain<kAll>(visit);
  }

  // After a fast run ended with `end` (not kContinue): the double path or the entry
  // structure finds the next crossings. True when the fast walk goes on, false when the
  // ray is done.
  template <bool kAll, class Visit>
  bool resume(RunEnd end, Visit&& visit) {
    if (end == RunEnd::kStopped) return false;
    followRun(end);
    return drain<kAll>(visit);
  }

  // The queue after a fast run that ended with kLeft or kFallback.
  void followRun(RunEnd end) {
    std::vector<WalkTet>& queue = scratchQueue();
    if (end == RunEnd::kLeft) {
      enterCounted(tCur, queue);  // out of the visible region through the inside of a face
      fromGather = false;
    } else {
      gather(last, tCur, tCur, queue);
      fromGather = true;
      if (queue.empty()) {
        enterCounted(tCur, queue);
        fromGather = false;
      }
    }
  }

  // Visits the queued crossings (the double path's) and starts a fast run from the last
  // of them, until one starts (true) or the ray is done (false). The queue is a per-thread
  // scratch vector: it is empty whenever this returns, so rays stepped in turn share it.
  template <bool kAll, class Visit>
  bool drain(Visit&& visit) {
    std::vector<WalkTet>& queue = scratchQueue();
    while (!queue.empty()) {
      int frontier = -1;
      for (size_t k = 0; k < queue.size(); ++k) {
        const WalkTet& w = queue[k];
        if (visited(w.tet)) continue;  // never counted twice
        if (++steps > source.m_stepBound) {  // the step bound: give up on this ray
          abandoned = true;
          return false;
        }
        fallbacks += fromGather;
        remember(w.tet);
        if (kAll || w.visible) {
          Segment seg = segment(w);
          seg.tEnter = std::max(seg.tEnter, emitted);
          if (seg.tExit > seg.tEnter) {
            if (!visit(seg)) return false;
            emitted = seg.tExit;
          }
        }
        if (w.clip.tExit > tCur || frontier < 0) {
          tCur = std::max(tCur, w.clip.tExit);
          frontier = int(k);
        }
      }
      if (frontier < 0) {
        // Every tet found was taken already (by the fast walk, whose t differs from the
        // planes' by rounding): go on past them, so that the ray always moves forward
        // (enter() finds only crossings ending after tCur).
        for (const WalkTet& w : queue) tCur = std::max(tCur, w.clip.tExit);
        if (!(tCur > lastEnter)) {
          abandoned = true;  // cannot happen; a guard against a loop all the same
          return false;
        }
        lastEnter = tCur;
        enterCounted(tCur, queue);
        fromGather = false;
        continue;
      }
      // (By reference: startFast() reads `from` and leaves the queue alone; a copy of the
      // 296-byte record was 5% of the per-lane refill's samples, perf on the default scene.)
      const RunEnd end = startFast(queue[size_t(frontier)]);
      if (end == RunEnd::kContinue) {
        queue.clear();
        return true;
      }
      followRun(end);
    }
    return false;
  }
  double lastEnter = -std::numeric_limits<double>::infinity();
  bool fromGather = false;
  static std::vector<WalkTet>& scratchQueue() {
    thread_local std::vector<WalkTet> queue;
    return queue;
  }

  // enter(), unless the ray is past the visible region's box: every tet the entry
  // structure holds lies in that box, so a ray leaving it never comes back. A crossing
  // that could start after tFrom within the slack (rounding of the exit) is shorter than
  // the contract's bound.
  void enterCounted(double tFrom, std::vector<WalkTet>& out) {
    if (tFrom >= regionExit - 16.0 * 0x1p-53 * (regionScale + std::abs(tFrom))) {
      out.clear();
      return;
    }
    ++entries;
    enter(tFrom, out);
  }

  // The scalars at the (local) tet's vertices.
  std::array<double, 4> scalars(uint32_t tet) const {
    const Tet& v = walk.tet(tet);
    return {walk.scalar(v[0]), walk.scalar(v[1]), walk.scalar(v[2]), walk.scalar(v[3])};
  }

  // The crossing record, with the mesh's tet index.
  Segment segment(const WalkTet& w) const {
    const auto s = scalars(w.tet);
    return Segment{walk.meshTet(w.tet), w.clip.tEnter, w.clip.tExit,
                   interpolateScalar(clipBary(w.clip, w.clip.tEnter), s),
                   interpolateScalar(clipBary(w.clip, w.clip.tExit), s)};
  }
};

namespace walk_packet {
bool supported() {
#ifdef TET_WALK_AVX512
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl");
#else
  return false;
#endif
}
bool supportedAvx2() {
#ifdef TET_WALK_AVX2
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}
}  // namespace walk_packet

WalkSource::WalkSource(std::shared_ptr<const WalkMesh> walk, const Camera& camera,
                       const TransferFunction& tf, const SourceOptions& options)
    : RaySegmentSource(camera), m_walk(std::move(walk)) {
  const auto start = std::chrono::steady_clock::now();
  const TetMesh& mesh = m_walk->mesh();
  const WalkMesh& wm = *m_walk;
  const uint32_t n = uint32_t(mesh.tetCount());
  // The packet kernel where the CPU has it and `simd` lets it: AVX-512, else AVX2 (it
  // indexes tets and vertex coordinates by 32-bit lanes: meshes below 500 M tets and 700 M
  // vertices). Cell data goes through the scalar walk, which puts each tet's value on its
  // crossings.
  if (options.simd == SimdChoice::kAvx512 && !walk_packet::supported())
    throw std::invalid_argument(
        "simd avx512: this CPU cannot run AVX-512 (avx512f, avx512dq and avx512vl)");
  if (options.simd == SimdChoice::kAvx2 && !walk_packet::supportedAvx2())
    throw std::invalid_argument("simd avx2: this CPU cannot run AVX2");
  const bool fits = n > 0 && uint64_t(n) * 4 < (1ull << 31) &&
                    uint64_t(mesh.vertexCount()) * 3 < (1ull << 31) && !mesh.cellData();
  const bool widest = options.simd == SimdChoice::kAuto;
  m_wide = fits && (widest || options.simd == SimdChoice::kAvx512) && walk_packet::supported();
  m_packets = m_wide || (fits && (widest || options.simd == SimdChoice::kAvx2) &&
                         walk_packet::supportedAvx2());
  m_stats.simd = m_wide ? "avx512" : m_packets ? "avx2" : "sse2";
  const auto blocks = [](uint32_t count) { return tbb::blocked_range<uint32_t>(0, count, 1 << 14); };
  auto visibility = std::make_shared<Visibility>();
  UninitVector<uint16_t>& flags = visibility->flags;
  // Only what the transfer function changes is decided here: whether each tet's scalar
  // range has opacity. The rest of each flag (the face order, flatness) and the volume test
  // are the walk mesh's, per mesh.
  struct Counts {
    uint64_t kept = 0, degenerate = 0, invisible = 0;
    Counts operator+(const Counts& o) const {
      return {kept + o.kept, degenerate + o.degenerate, invisible + o.invisible};
    }
  };
  // By WalkMesh::shape(): face order and flatness (rank indices 24–31 never occur; they
  // are filled only to keep the table whole).
  std::array<uint16_t, 128> shapeFlags{};
  for (size_t s = 0; s < shapeFlags.size(); ++s)
    shapeFlags[s] = uint16_t(WalkMesh::rankCodes()[std::min<size_t>(s & WalkMesh::kRankMask, 23)] |
                             ((s & WalkMesh::kFlatShape) ? kFlat : 0));
  const UninitVector<uint32_t> classes =
      options.cull && !mesh.cellData() ? opacityClasses(tf, wm.scalars(), mesh.vertexCount())
                                       : UninitVector<uint32_t>();
  flags.resize(n);  // not zeroed: the pass below writes every tet's flag
  const Counts counts = tbb::parallel_reduce(
      blocks(n), Counts{},
      [&](auto r, Counts c) {
        for (uint32_t t = r.begin(); t != r.end(); ++t) {
          const uint8_t shape = wm.shape(t);
          bool shown = true;
          if (options.cull) {
            const bool solid = (shape & WalkMesh::kNoVolume) == 0;
            // Cell data: the tet's own value (TetMesh::tetScalars gives it four times).
            shown = solid && (mesh.cellData() ? opacityReaches(tf, mesh.tetScalars(wm.meshTet(t)))
                                              : tetShown(tf, wm, classes.data(), wm.tet(t)));
            c.degenerate += !solid;
            c.invisible += solid && !shown;
          }
          c.kept += shown;
          flags[t] = uint16_t(shapeFlags[shape] | (shown ? kVisible : 0));
        }
        return c;
      },
      std::plus<>());
  m_stats.tetsTotal = n;
  m_stats.tetsKept = counts.kept;
  m_stats.tetsCulledDegenerate = counts.degenerate;
  m_stats.tetsCulledOpacity = counts.invisible;
  // Where a ray comes into the visible region: visible tets with a vertex on a face that
  // separates it from the rest (no tet across, or an invisible or zero-volume one). A ray
  // reaching a visible tet from outside that region, through a face, an edge or a vertex,
  // enters one of these. The separating faces themselves (the region's boundary, which
  // the entry structure also holds as triangles) are gathered in the same pass, then the
  // entry tets and their box (the visible region's) in a second one, once every
  // separating vertex is known; both per block in parallel and joined in the walk's order.
  std::vector<uint8_t> separating(mesh.vertexCount(), 0);
  const auto inRegion = [&](uint32_t t) { return (flags[t] & (kFlat | kVisible)) == kVisible; };
  constexpr uint32_t kBlock = 1 << 16;
  std::vector<std::vector<uint32_t>> perBlock((n + kBlock - 1) / kBlock);
  std::vector<std::vector<EntryBvh::Face>> facesPerBlock(perBlock.size());
  std::vector<Bounds> boundsPerBlock(perBlock.size());  // of the block's entry tets
  // The same pass notes, for the packet kernels, what lies behind each tet's faces
  // (walk_packet::Mesh::faceAhead; three bytes more: they read each as 32 bits). The scalar
  // walk reads the flags instead.
  UninitVector<uint8_t>& faceAhead = visibility->faceAhead;
  if (m_packets) {
    faceAhead.resize(size_t(n) + 3);
    faceAhead[n] = faceAhead[n + 1] = faceAhead[n + 2] = 0;
  }
  tbb::parallel_for(uint32_t(0), uint32_t(perBlock.size()), [&](uint32_t b) {
    for (uint32_t t = b * kBlock, end = std::min(n, t + kBlock); t < end; ++t) {
      const WalkMesh::Codes& next = wm.next(t);
      uint8_t behind = 0;
      for (uint32_t f = 0; f < 4; ++f) {
        const uint16_t across = next[f] < WalkMesh::kNoNeighbour ? flags[next[f] >> 2] : kFlat;
        behind |= uint8_t((across & kFlat) ? 16u << f : (across & kVisible) ? 1u << f : 0u);
      }
      if (m_packets) faceAhead[t] = behind;
      if (!inRegion(t)) continue;
      const Tet& v = wm.tet(t);
      for (uint32_t f = 0; f < 4; ++f) {
        if (behind & (1u << f)) continue;  // a visible tet across
        facesPerBlock[b].push_back({wm.meshTet(t), f});
        for (uint32_t k = 0; k < 4; ++k)
          if (k != f) std::atomic_ref<uint8_t>(separating[v[k]]).store(1, std::memory_order_relaxed);
      }
    }
  });
  tbb::parallel_for(uint32_t(0), uint32_t(perBlock.size()), [&](uint32_t b) {
    for (uint32_t t = b * kBlock, end = std::min(n, t + kBlock); t < end; ++t) {
      if (!inRegion(t)) continue;
      const Tet& v = wm.tet(t);
      if (separating[v[0]] || separating[v[1]] || separating[v[2]] || separating[v[3]]) {
        perBlock[b].push_back(wm.meshTet(t));  // the BVH holds the mesh's tets
        for (const uint32_t k : v) boundsPerBlock[b].extend(wm.position(k));
      }
    }
  });
  size_t entryCount = 0, faceCount = 0;
  for (const auto& block : perBlock) entryCount += block.size();
  for (const auto& block : facesPerBlock) faceCount += block.size();
  std::vector<uint32_t> entryTets;
  std::vector<EntryBvh::Face> entryFaces;
  entryTets.reserve(entryCount);
  entryFaces.reserve(faceCount);
  for (auto& block : perBlock) {
    entryTets.insert(entryTets.end(), block.begin(), block.end());
    std::vector<uint32_t>().swap(block);
  }
  for (auto& block : facesPerBlock) {
    entryFaces.insert(entryFaces.end(), block.begin(), block.end());
    std::vector<EntryBvh::Face>().swap(block);
  }
  for (const Bounds& box : boundsPerBlock) {
    if (box.empty()) continue;
    visibility->entryBounds.extend(box.lo);
    visibility->entryBounds.extend(box.hi);
  }
  visibility->entry = std::make_unique<EntryBvh>(mesh, std::move(entryTets), std::move(entryFaces));
  m_visibility = std::move(visibility);
  m_flags = m_visibility->flags.data();
  m_entry = m_visibility->entry.get();
  m_entryBounds = &m_visibility->entryBounds;
  m_stepBound = uint64_t(mesh.tetCount()) * 2 + 1024;
  auto arrays = m_walk->memory();
  arrays.emplace_back("walk_flags", m_visibility->flags.capacity() * sizeof(uint16_t));
  arrays.emplace_back("walk_face_ahead", m_visibility->faceAhead.capacity());
  arrays.emplace_back("walk_entry_bvh", m_entry->memoryBytes());
  m_stats.memory = std::move(arrays);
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
      m_entryBounds(sameTf.m_entryBounds),
      m_stepBound(sameTf.m_stepBound),
      m_packets(sameTf.m_packets),
      m_wide(sameTf.m_wide),
      m_stats(sameTf.m_stats) {
  const auto start = std::chrono::steady_clock::now();
  startView(camera);
  m_stats.buildSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void WalkSource::startView(const Camera& camera) {
  m_sharedOrigin = !camera.orthographic();
  m_eyeTets.clear();
  if (m_sharedOrigin) m_eyeTets = locateLocal(camera.eye());
  buildTileExits(camera);
}

// pixelExit() per tile. A ray that comes into the visible region from outside it crosses
// its boundary, the entry BVH's faces (closed: their edges and vertices included), at a
// point p, at t = |p − eye| (perspective: the rays start at the eye, unit directions) or
// t = depth(p) (orthographic: they start on the eye's plane, along the forward axis). Both
// are convex in p, so t is at most the largest of the face's three vertices'. And p
// projects to the ray's pixel centre, which then lies in the triangle of the vertices'
// projections when the face is wholly in front of the eye's plane (a perspective
// projection maps a triangle there to a triangle), so in the box of their pixel
// coordinates. All of it is computed in double, rounding ~1e-16 of the coordinates: a
// pixel of widening and a margin of 1e-6 of the distances cover that many times over,
// and the entry BVH's float padding (~1e-7 of the mesh) too.
void WalkSource::buildTileExits(const Camera& camera) {
  m_tileExit.clear();
  m_tileColumns = 0;
  const std::vector<EntryBvh::Face>& faces = m_entry->faces();
  if (faces.empty()) return;  // no visible region: its box is empty, no ray enters it
  const TetMesh& mesh = m_walk->mesh();
  const int width = camera.width(), height = camera.height();
  const int columns = (width + kExitTile - 1) / kExitTile;
  const int rows = (height + kExitTile - 1) / kExitTile;
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  // A face whose footprint spans more tiles than this raises every tile instead.
  constexpr int64_t kMaxTiles = 1024;
  const double scale = m_entryBounds->diagonal();
  const double minDepth = 1e-6 * scale;
  const bool ortho = camera.orthographic();
  // Each corner once: its pixel coordinates and distance (NaN: at or behind the eye's plane).
  const std::vector<uint32_t>& vertex = m_entry->cornerVertices();
  const std::vector<uint32_t>& corners = m_entry->faceCorners();
  struct Corner {
    double px, py, far;
  };
  std::vector<Corner> corner(vertex.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, vertex.size(), 1 << 12), [&](auto r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const glm::dvec3& p = mesh.positions()[vertex[i]];
      const ScreenPoint q = camera.project(p);
      const bool usable = q.depth > minDepth && std::isfinite(q.px) && std::isfinite(q.py);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      corner[i] = usable ? Corner{q.px, q.py, ortho ? q.depth : glm::length(p - camera.eye())}
                         : Corner{nan, nan, nan};
    }
  });
  struct Tiles {
    std::vector<double> exit;
    double floor = kNone;  // under every tile
    bool unbounded = false;
  };
  tbb::enumerable_thread_specific<Tiles> perThread([&] {
    Tiles t;
    t.exit.assign(size_t(columns) * size_t(rows), kNone);
    return t;
  });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, faces.size(), 1 << 12), [&](auto r) {
    Tiles& tiles = perThread.local();
    for (size_t i = r.begin(); i != r.end() && !tiles.unbounded; ++i) {
      const Corner& a = corner[corners[3 * i]];
      const Corner& b = corner[corners[3 * i + 1]];
      const Corner& c = corner[corners[3 * i + 2]];
      if (std::isnan(a.far) || std::isnan(b.far) || std::isnan(c.far)) {
        tiles.unbounded = true;
        break;
      }
      const double xLo = std::min({a.px, b.px, c.px}), xHi = std::max({a.px, b.px, c.px});
      const double yLo = std::min({a.py, b.py, c.py}), yHi = std::max({a.py, b.py, c.py});
      const double far = std::max({a.far, b.far, c.far});
      // Pixels whose centre x + 0.5 lies in [xLo − 1, xHi + 1], clamped to the image.
      const double x0 = std::max(0.0, std::ceil(xLo - 1.5));
      const double x1 = std::min(double(width - 1), std::floor(xHi + 0.5));
      const double y0 = std::max(0.0, std::ceil(yLo - 1.5));
      const double y1 = std::min(double(height - 1), std::floor(yHi + 0.5));
      if (!(x0 <= x1) || !(y0 <= y1)) continue;  // off the image
      const double exit = far + 1e-6 * (far + scale);
      const int c0 = int(x0) / kExitTile, c1 = int(x1) / kExitTile;
      const int r0 = int(y0) / kExitTile, r1 = int(y1) / kExitTile;
      if (int64_t(c1 - c0 + 1) * (r1 - r0 + 1) > kMaxTiles) {
        tiles.floor = std::max(tiles.floor, exit);
        continue;
      }
      for (int row = r0; row <= r1; ++row)
        for (int c = c0; c <= c1; ++c) {
          double& e = tiles.exit[size_t(row) * size_t(columns) + size_t(c)];
          e = std::max(e, exit);
        }
    }
  });
  std::vector<double> exits(size_t(columns) * size_t(rows), kNone);
  double floor = kNone;
  for (const Tiles& tiles : perThread) {
    if (tiles.unbounded) return;  // +∞ everywhere
    floor = std::max(floor, tiles.floor);
    for (size_t k = 0; k < exits.size(); ++k) exits[k] = std::max(exits[k], tiles.exit[k]);
  }
  for (double& e : exits) e = std::max(e, floor);
  m_tileExit = std::move(exits);
  m_tileColumns = columns;
  auto& memory = m_stats.memory;
  memory.erase(std::remove_if(memory.begin(), memory.end(),
                              [](const auto& a) { return a.first == "walk_tile_exits"; }),
               memory.end());
  memory.emplace_back("walk_tile_exits", m_tileExit.capacity() * sizeof(double));
}

double WalkSource::pixelExit(int x, int y) const {
  if (m_tileExit.empty()) return std::numeric_limits<double>::infinity();
  return m_tileExit[size_t(y / kExitTile) * size_t(m_tileColumns) + size_t(x / kExitTile)];
}

double WalkSource::pixelRayExit(int x, int y, Ray& ray) const {
  const double tileExit = pixelExit(x, y);
  if (tileExit == -std::numeric_limits<double>::infinity()) return tileExit;
  ray = camera().pixelRay(x, y);
  return std::min(boxExit(ray, *m_entryBounds), tileExit);
}

WalkSource::~WalkSource() = default;

std::vector<uint32_t> WalkSource::locate(const glm::dvec3& q) const {
  std::vector<uint32_t> tets = locateLocal(q);
  for (uint32_t& t : tets) t = m_walk->meshTet(t);
  return tets;
}

std::vector<uint32_t> WalkSource::locateLocal(const glm::dvec3& q) const {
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
  walker.run<true>([&](const Segment& w) {
    if (w.tEnter > reach) return false;
    if (w.tExit >= reach) found.push_back(m_walk->localTet(w.tet));
    return w.tExit <= reach;
  });
  if (found.empty()) return holders;
  // Every tet whose closure holds q shares a vertex with the one found: keep those that
  // hold q up to a generous tolerance (the per-ray crossing test decides exactly).
  std::vector<uint32_t> around;
  for (const uint32_t t : found)
    for (int k = 0; k < 4; ++k) m_walk->star(t, m_walk->tet(t)[k], around, kStarLimit);
  std::sort(around.begin(), around.end());
  around.erase(std::unique(around.begin(), around.end()), around.end());
  const Ray at{q, dir};
  for (const uint32_t t : around) {
    if (m_flags[t] & kFlat) continue;
    const Tet& v = m_walk->tet(t);
    const auto& order = faceOrders().order[m_flags[t] & kOrderMask];
    std::array<glm::dvec3, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = m_walk->position(v[k]);
    bool inside = true;
    for (int i = 0; i < 4 && inside; ++i) {
      const FaceEval e = evalFace(p[order[i][0]], p[order[i][1]], p[order[i][2]], p[i], at);
      inside = e.dist / e.height >= -1e-7;
    }
    if (inside) holders.push_back(t);
  }
  return holders;
}

namespace {
// Cell data: a crossing's scalar is its tet's value at entry and exit (constant over the
// tet); the walk's own interpolation of the (zero) vertex scalars is replaced. Point data
// never comes here: its crossings go to the consumer untouched, on their own instantiation.
template <class Consume>
auto withCellValues(const double* cellValues, Consume& consume) {
  return [cellValues, &consume](Segment seg) {
    seg.sEnter = seg.sExit = cellValues[seg.tet];
    return consume(seg);
  };
}
}  // namespace

void WalkSource::raySegments(const Ray& ray, std::vector<Segment>& out) const {
  Walker walker(*this, ray);
  auto consume = [&](const Segment& seg) {
    out.push_back(seg);
    return true;
  };
  const TetMesh& mesh = m_walk->mesh();
  if (mesh.cellData())
    walker.run<false>(withCellValues(mesh.cellScalars().data(), consume));
  else
    walker.run<false>(consume);
}

void WalkSource::traceTile(const TileRect& tile, const Integrator& integrator, double termination,
                           Image& image, TraceScratch& /*scratch*/, TraceCounts& counts) const {
#ifdef TET_WALK_PACKETS
  if (m_packets) {
    std::visit([&](const auto& integ) { tracePackets(tile, integ, termination, image, counts); },
               integrator);
    return;
  }
#endif
  const double* cellValues =
      m_walk->mesh().cellData() ? m_walk->mesh().cellScalars().data() : nullptr;
  std::visit(
      [&](const auto& integ) {
        for (int y = tile.y0; y < tile.y1; ++y) {
          for (int x = tile.x0; x < tile.x1; ++x) {
            Compositor compositor(integ, termination);
            // A ray that crosses nothing visible needs no walker (its frame and bounds cost
            // more than the rest of such a pixel).
            Ray ray;
            const double exitOfRegion = pixelRayExit(x, y, ray);
            if (exitOfRegion == -std::numeric_limits<double>::infinity()) {
              compositor.store(image.pixel(x, y));
              continue;
            }
            Walker walker(*this, ray, false, exitOfRegion);
            uint64_t produced = 0;
            if (compositor.wantsMore()) {
              auto consume = [&](const Segment& seg) {
                ++produced;
                return compositor.add(seg);
              };
              if (cellValues)
                walker.run<false>(withCellValues(cellValues, consume));
              else
                walker.run<false>(consume);
            }
            compositor.store(image.pixel(x, y));
            counts.segments += produced;
            counts.integrated += compositor.integrated();
            walker.addCounts(counts);
          }
        }
      },
      integrator);
}

#ifdef TET_WALK_PACKETS
namespace {
// What the packets' integrate call reads: the integrator, whether the kernel is AVX-512's
// (`wide`: then the integrators' AVX-512 batches run; with AVX2 packets, their AVX2 ones, as
// on a CPU without AVX-512), and for `samples` with N = 1 its knots as the batch kernels
// want them (rows null otherwise).
template <class Integ>
struct PacketIntegrator {
  const Integ* integ;
  bool wide;
  sampling_batch::Knots knots;
  std::vector<double> rows;
  PacketIntegrator(const Integ& i, bool isWide) : integ(&i), wide(isWide) {
    if constexpr (std::is_same_v<Integ, SamplingIntegrator>) {
      if (i.samples() != 1) return;
      using R = sampling_batch::Knots::Row;
      const TransferFunction& tf = i.transferFunction();
      const auto& opacity = tf.opacityKnots();
      const auto& color = tf.colorKnots();
      knots.opacityCount = uint32_t(opacity.size());
      knots.colorCount = uint32_t(color.size());
      knots.stride = (std::max(knots.opacityCount, knots.colorCount) + 15) / 16 * 16;
      knots.invUnit = i.inverseUnit();
      rows.assign(size_t(R::kRows) * knots.stride, 0.0);
      auto row = [&](R r) { return rows.data() + size_t(r) * knots.stride; };
      for (size_t k = 0; k < opacity.size(); ++k)
        row(R::kOpacityS)[k] = opacity[k].s, row(R::kAlpha)[k] = opacity[k].alpha;
      for (size_t k = 0; k < color.size(); ++k) {
        row(R::kColorS)[k] = color[k].s;
        row(R::kRed)[k] = color[k].rgb.r, row(R::kGreen)[k] = color[k].rgb.g;
        row(R::kBlue)[k] = color[k].rgb.b;
      }
      knots.rows = rows.data();
    }
  }
};

// walk_packet::Mesh::integrate for `Integ`: ExactIntegrator's batch kernel for `exact`, the
// `samples` N = 1 batch kernel, and the scalar integrator lane by lane for the rest and for
// the lanes the kernels leave (Compositor::add()'s own call: the same bits).
template <class Integ>
void integrateLanes(const void* context, const ExactIntegrator::BatchLanes& in, uint32_t lanes,
                    void* cursors, ExactIntegrator::BatchResult& out) {
  const auto& packet = *static_cast<const PacketIntegrator<Integ>*>(context);
  const Integ& integ = *packet.integ;
  using Cursor = typename IntegratorCursor<Integ>::type;
  Cursor* cursor = static_cast<Cursor*>(cursors);
  if constexpr (std::is_same_v<Integ, ExactIntegrator>) {
    // The kernel takes every lane; the ones not in `lanes` are empty crossings there.
    // AVX2 packets take at most the AVX2 batch, as on a CPU without AVX-512.
    if (packet.wide || integ.batchIsa() != BatchIsa::kAvx512)
      integ.integrateBatch(in, cursor, out);
    else
      integ.integrateBatch(BatchIsa::kAvx2, in, cursor, out);
  } else {
    if constexpr (std::is_same_v<Integ, SamplingIntegrator>) {
      static_assert(sizeof(Cursor) == 8 && offsetof(Cursor, color) == 0 &&
                        offsetof(Cursor, opacity) == 4,
                    "the batch reads a lane's cursor as (colour, opacity)");
      const auto* pairs = reinterpret_cast<const uint32_t*>(cursor);
      if (packet.knots.rows) {
#ifdef TET_WALK_AVX512
        if (packet.wide) lanes = sampling_batch::avx512(packet.knots, in, lanes, pairs, out);
#endif
#ifdef TET_WALK_AVX2
        if (!packet.wide) lanes = sampling_batch::avx2(packet.knots, in, lanes, pairs, out);
#endif
      }
    }
    for (; lanes != 0; lanes &= lanes - 1) {
      const int i = __builtin_ctz(lanes);
      Segment seg;
      seg.tEnter = in.tEnter[i], seg.tExit = in.tExit[i];
      seg.sEnter = in.sEnter[i], seg.sExit = in.sExit[i];
      const SegmentRadiance r = integrateSegment(integ, seg, cursor[i]);
      out.red[i] = r.color.r, out.green[i] = r.color.g, out.blue[i] = r.color.b;
      out.transmittance[i] = r.transmittance;
    }
  }
}
}  // namespace

// Eight rays in flight, stepped together by the AVX-512 kernel (render/walk_packet.h) for as
// long as each takes the common step, and one at a time by the scalar walk otherwise: after
// the double path hands over (the first steps of a fast run), and for the step the kernel
// sent back. A ray's crossings are integrated and composited where they are found, by the
// same operations either way, so the image is the scalar walk's, bit for bit.
template <class Integ>
void WalkSource::tracePackets(const TileRect& tile, const Integ& integ, double termination,
                              Image& image, TraceCounts& counts) const {
  using Comp = Compositor<Integ>;
  using Cursor = typename IntegratorCursor<Integ>::type;
  static_assert(sizeof(Cursor) <= walk_packet::kCursorBytes && alignof(Cursor) <= 8,
                "a lane's cursor fits its room in the packet");
  struct Lane {
    int x = 0, y = 0;
    Ray ray;
    std::optional<Comp> compositor;
    std::optional<Walker> walker;
    uint64_t produced = 0;
    uint64_t integratedAtJoin = 0;
    uint64_t stepsAtJoin = 0;
    uint32_t rowAtJoin = 0;
  };
  struct Visit {
    Lane* lane;
    bool operator()(const Segment& seg) const {
      ++lane->produced;
      return lane->compositor->add(seg);
    }
  };
  const WalkMesh& wm = *m_walk;
  walk_packet::Mesh mesh;
  mesh.tets = wm.tet(0).data();
  mesh.next = wm.next(0).data();
  mesh.positions = &wm.position(0).x;
  mesh.scalars = wm.scalars();
  mesh.faceAhead = m_visibility->faceAhead.data();
  mesh.darkSteps = kDarkSteps;
  mesh.stepBound = m_stepBound;
  const PacketIntegrator<Integ> packetIntegrator(integ, m_wide);
  mesh.integrate = &integrateLanes<Integ>;
  mesh.context = &packetIntegrator;
  mesh.termination = termination;
  // The AVX-512 kernel or the AVX2 one (m_packets says one of them is built and runs here).
  walk_packet::Results (*kernel)(const walk_packet::Mesh&, walk_packet::Packet*, uint32_t) =
#ifdef TET_WALK_AVX512
      m_wide ? &walk_packet::run :
#endif
#ifdef TET_WALK_AVX2
             &walk_packet::runAvx2;
#else
             nullptr;
#endif
  constexpr int kPerPacket = walk_packet::kLanes;
  walk_packet::Packet packets[walk_packet::kPackets];
  for (auto& p : packets) p.row = 0;
  std::array<Lane, walk_packet::kPackets * kPerPacket> lanes;

  uint32_t active = 0;
  int nextX = tile.x0, nextY = tile.y0;

  const auto finish = [&](Lane& lane) {
    lane.compositor->store(image.pixel(lane.x, lane.y));
    counts.segments += lane.produced;
    counts.integrated += lane.compositor->integrated();
    lane.walker->addCounts(counts);
    lane.walker.reset();
  };
  // Gives `lane` the tile's next pixel whose ray reaches the fast walk (those done before
  // are finished here); false when the tile has none left.
  const auto fill = [&](Lane& lane) {
    while (nextY < tile.y1) {
      lane.x = nextX, lane.y = nextY;
      if (++nextX == tile.x1) nextX = tile.x0, ++nextY;
      lane.compositor.emplace(integ, termination);
      const double exitOfRegion = pixelRayExit(lane.x, lane.y, lane.ray);
      if (exitOfRegion == -std::numeric_limits<double>::infinity()) {
        lane.compositor->store(image.pixel(lane.x, lane.y));
        continue;
      }
      lane.walker.emplace(*this, lane.ray, false, exitOfRegion);
      lane.produced = 0;
      if (lane.compositor->wantsMore() && lane.walker->template begin<false>(Visit{&lane})) return true;
      finish(lane);
    }
    return false;
  };
  // The lane's walker into the packet's lane i, and back.
  const auto join = [&](int i) {
    Lane& lane = lanes[size_t(i)];
    Walker& w = *lane.walker;
    const auto& f = w.fast;
    walk_packet::Packet& p = packets[i / kPerPacket];
    const int l = i % kPerPacket;
    p.ax[l] = f.ax, p.ay[l] = f.ay, p.az[l] = f.az, p.as[l] = f.as, p.aw[l] = f.aw;
    p.bx[l] = f.bx, p.by[l] = f.by, p.bz[l] = f.bz, p.bs[l] = f.bs, p.bw[l] = f.bw;
    p.cx[l] = f.cx, p.cy[l] = f.cy, p.cz[l] = f.cz, p.cs[l] = f.cs, p.cw[l] = f.cw;
    p.aId[l] = f.aId, p.bId[l] = f.bId, p.cId[l] = f.cId;
    p.u[l] = f.u, p.g[l] = uint32_t(f.g), p.dark[l] = f.dark;
    p.shown[l] = f.next == Walker::Ahead::kVisible;
    p.tIn[l] = f.tIn, p.sIn[l] = f.sIn;
    const Frame& fr = w.frame;
    p.kx[l] = fr.kx, p.ky[l] = fr.ky, p.kz[l] = fr.kz;
    p.sx[l] = fr.sx, p.sy[l] = fr.sy, p.sz[l] = fr.sz;
    p.ox[l] = fr.ox, p.oy[l] = fr.oy, p.oz[l] = fr.oz;
    p.tOrigin[l] = fr.tOrigin, p.slack[l] = fr.slack, p.regionExit[l] = w.regionExit;
    p.steps[l] = w.steps;
    lane.stepsAtJoin = w.steps;
    lane.rowAtJoin = p.row;
    p.emitted[l] = w.emitted;
    Comp& c = *lane.compositor;
    p.red[l] = c.color().r, p.green[l] = c.color().g, p.blue[l] = c.color().b;
    p.transmittance[l] = c.transmittance();
    std::memcpy(p.cursors + l * sizeof(Cursor), &c.cursor(), sizeof(Cursor));
    p.integrated[l] = lane.integratedAtJoin = c.integrated();
    active |= 1u << i;
  };
  const auto leave = [&](int i) {
    Lane& lane = lanes[size_t(i)];
    Walker& w = *lane.walker;
    auto& f = w.fast;
    const walk_packet::Packet& p = packets[i / kPerPacket];
    const int l = i % kPerPacket;
    f.ax = p.ax[l], f.ay = p.ay[l], f.az = p.az[l], f.as = p.as[l], f.aw = p.aw[l];
    f.bx = p.bx[l], f.by = p.by[l], f.bz = p.bz[l], f.bs = p.bs[l], f.bw = p.bw[l];
    f.cx = p.cx[l], f.cy = p.cy[l], f.cz = p.cz[l], f.cs = p.cs[l], f.cw = p.cw[l];
    f.aId = p.aId[l], f.bId = p.bId[l], f.cId = p.cId[l];
    f.u = p.u[l], f.g = int(p.g[l]), f.dark = p.dark[l];
    f.next = p.shown[l] ? Walker::Ahead::kVisible : Walker::Ahead::kDark;
    f.tIn = p.tIn[l], f.sIn = p.sIn[l];
    w.tCur = p.tIn[l];
    // The tets the lane took in the packet into the walker's ring: the rows before the
    // packet's current one, one per step since it joined.
    const uint64_t taken = p.steps[l] - lane.stepsAtJoin;
    for (uint64_t k = taken - std::min<uint64_t>(taken, walk_packet::kRecent); k < taken; ++k)
      w.remember(p.ring[(lane.rowAtJoin + k) % walk_packet::kRecent][l]);
    w.steps = p.steps[l];
    w.emitted = p.emitted[l];
    Comp& c = *lane.compositor;
    std::memcpy(&c.cursor(), p.cursors + l * sizeof(Cursor), sizeof(Cursor));
    c.restore(glm::dvec3(p.red[l], p.green[l], p.blue[l]), p.transmittance[l], p.integrated[l]);
    lane.produced += p.integrated[l] - lane.integratedAtJoin;
    active &= ~(1u << i);
  };
  // Steps lane i by the scalar walk (at least once when `forced`: the kernel sent its step
  // back) until it can join the packet, moving on to the tile's next pixels as rays end.
  const auto settle = [&](int i, bool forced) {
    Lane& lane = lanes[size_t(i)];
    for (;;) {
      if (!lane.walker && !fill(lane)) return;
      bool more = true;
      while (more && (forced || lane.walker->fast.fresh < 4)) {
        forced = false;
        const auto end = lane.walker->template stepFast<false>(Visit{&lane});
        more = end == Walker::RunEnd::kContinue || lane.walker->template resume<false>(end, Visit{&lane});
      }
      if (more) {
        join(i);
        return;
      }
      finish(lane);
    }
  };
  for (int i = 0; i < int(lanes.size()); ++i) settle(i, false);
  while (active != 0) {
    const walk_packet::Results r = kernel(mesh, packets, active);
    uint32_t done = 0, redo = 0;
    for (int k = 0; k < walk_packet::kPackets; ++k) {
      done |= r.packet[k].done << (kPerPacket * k);
      redo |= r.packet[k].redo << (kPerPacket * k);
    }
    for (uint32_t bits = done; bits != 0; bits &= bits - 1) {
      const int i = __builtin_ctz(bits);
      leave(i);
      finish(lanes[size_t(i)]);
      settle(i, false);
    }
    for (uint32_t bits = redo; bits != 0; bits &= bits - 1) {
      const int i = __builtin_ctz(bits);
      leave(i);
      settle(i, true);
    }
  }
}
#endif

}  // namespace tet
