// SPDX-License-Identifier: AGPL-3.0-or-later
// The one translation unit that includes Embree (heavy dependencies stay behind one file):
// the bvh backend and the walk's entry BVH.
#include "render/bvh_source.h"

#include <embree3/rtcore.h>
#include <oneapi/tbb/parallel_for.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include "mesh/fresh_memory.h"
#include "render/entry_bvh.h"

namespace tet {
namespace {

// Records Embree's first error message; checked after every building call.
struct ErrorSink {
  std::mutex mutex;
  std::string message;
};

void onEmbreeError(void* user, RTCError code, const char* text) {
  auto* sink = static_cast<ErrorSink*>(user);
  std::lock_guard<std::mutex> lock(sink->mutex);
  if (sink->message.empty())
    sink->message = "Embree error " + std::to_string(int(code)) + ": " + (text ? text : "");
}

bool onEmbreeMemory(void* user, ssize_t bytes, bool /*post*/) {
  static_cast<std::atomic<int64_t>*>(user)->fetch_add(int64_t(bytes));
  return true;  // never refuse an allocation
}

// FTZ/DAZ as Embree asks, only around its traversal: the double-precision segment
// arithmetic outside must stay identical to the projection backend's.
class FlushDenormals {
 public:
  FlushDenormals() : m_saved(_mm_getcsr()) { _mm_setcsr(m_saved | 0x8040); }
  ~FlushDenormals() { _mm_setcsr(m_saved); }

 private:
  unsigned int m_saved;
};

// The intersect context Embree hands back to the callback, extended with where to record
// candidates (the documented way to pass per-query data through rtcIntersect1).
struct GatherContext {
  RTCIntersectContext base;
  std::vector<uint32_t>* candidates;
};

float floatBelow(double x) {
  float f = float(x);
  return double(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float floatAbove(double x) {
  float f = float(x);
  return double(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

// What the bounds callback reads during the build.
struct BoxInput {
  const TetMesh* mesh = nullptr;
  const std::vector<uint32_t>* kept = nullptr;
  double padding = 0.0;
};

}  // namespace

namespace {

// An Embree device and scene, released in reverse; errors collected and rethrown by check()
// with `owner` naming who built it.
struct EmbreeScene {
  ErrorSink errors;
  std::atomic<int64_t> bytes{0};
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  const char* owner;

  explicit EmbreeScene(const char* who) : owner(who) {
    device = rtcNewDevice(nullptr);
    if (!device)
      throw std::runtime_error("Embree: cannot create a device (error " +
                               std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(device, onEmbreeError, &errors);
    rtcSetDeviceMemoryMonitorFunction(device, onEmbreeMemory, &bytes);
  }
  ~EmbreeScene() {
    if (scene) rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  void check(const char* what) {
    std::lock_guard<std::mutex> lock(errors.mutex);
    if (!errors.message.empty())
      throw std::runtime_error(std::string(owner) + ", " + what + ": " + errors.message);
  }
};

}  // namespace

struct BvhSource::Embree : EmbreeScene {
  BoxInput boxes;
  Embree() : EmbreeScene("bvh backend") {}
};

namespace {

void tetBounds(const RTCBoundsFunctionArguments* args) {
  const auto* e = static_cast<const BoxInput*>(args->geometryUserPtr);
  const auto p = e->mesh->tetPoints((*e->kept)[args->primID]);
  glm::dvec3 lo = p[0], hi = p[0];
  for (int i = 1; i < 4; ++i) lo = glm::min(lo, p[i]), hi = glm::max(hi, p[i]);
  RTCBounds* b = args->bounds_o;
  b->lower_x = floatBelow(lo.x - e->padding);
  b->lower_y = floatBelow(lo.y - e->padding);
  b->lower_z = floatBelow(lo.z - e->padding);
  b->upper_x = floatAbove(hi.x + e->padding);
  b->upper_y = floatAbove(hi.y + e->padding);
  b->upper_z = floatAbove(hi.z + e->padding);
}

// Embree reports a primitive whose box the ray meets: record it, commit nothing, so the ray
// keeps its full length and traversal goes on to every other box (Embree 3's way to collect all
// hits).
void recordCandidate(const RTCIntersectFunctionNArguments* args) {
  if (!args->valid[0]) return;
  reinterpret_cast<GatherContext*>(args->context)->candidates->push_back(args->primID);
}

}  // namespace

BvhSource::BvhSource(const TetMesh& mesh, const Camera& camera, const TransferFunction& tf,
                           const SourceOptions& options)
    : RaySegmentSource(camera), m_mesh(mesh) {
  const auto start = std::chrono::steady_clock::now();
  const auto candidates = contributingTets(mesh, tf, options.cull, m_stats);
  std::vector<uint8_t> inView(candidates.size(), 1);
  if (options.cull) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, candidates.size(), 4096), [&](auto r) {
      for (size_t n = r.begin(); n != r.end(); ++n)
        inView[n] = !tetOutsideView(camera, mesh.tetPoints(candidates[n]));
    });
  }
  m_kept.reserve(candidates.size());
  for (size_t n = 0; n < candidates.size(); ++n) {
    if (inView[n])
      m_kept.push_back(candidates[n]);
    else
      ++m_stats.tetsCulledView;
  }
  m_stats.tetsKept = m_kept.size();

  // How far Embree's float ray may stray from the double pixel ray within the scene: the
  // origin and direction are each rounded to float (relative 2^-24 per component), so at
  // parameter t the point moves by at most 2^-24·(|origin|∞ + t) per axis; doubled for
  // Embree's own rounding in traversal and the box conversion.
  const Bounds& bounds = mesh.bounds();
  double reach = 0.0, origin = 0.0;
  if (!bounds.empty()) {
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 corner((c & 1) ? bounds.hi.x : bounds.lo.x,
                              (c & 2) ? bounds.hi.y : bounds.lo.y,
                              (c & 4) ? bounds.hi.z : bounds.lo.z);
      reach = std::max(reach, glm::length(corner - camera.eye()));
    }
  }
  double shift = 0.0;  // orthographic: how far a ray's origin lies from the eye
  for (int c = 0; c < 4; ++c) {
    const Ray r = camera.rayThrough((c & 1) ? camera.width() : 0, (c & 2) ? camera.height() : 0);
    origin = std::max({origin, std::abs(r.origin.x), std::abs(r.origin.y), std::abs(r.origin.z)});
    shift = std::max(shift, glm::length(r.origin - camera.eye()));
  }
  reach += shift;  // t from any ray origin to any point of the mesh
  m_padding = 4.0 * std::ldexp(origin + 2.0 * reach, -24);

  m_embree = std::make_unique<Embree>();
  Embree& e = *m_embree;
  e.check("creating the device");
  e.boxes = BoxInput{&mesh, &m_kept, m_padding};
  e.scene = rtcNewScene(e.device);
  rtcSetSceneFlags(e.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(e.scene, RTC_BUILD_QUALITY_MEDIUM);
  if (!m_kept.empty()) {
    RTCGeometry geometry = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(geometry, unsigned(m_kept.size()));
    rtcSetGeometryUserData(geometry, &e.boxes);
    rtcSetGeometryBoundsFunction(geometry, tetBounds, &e.boxes);
    rtcSetGeometryIntersectFunction(geometry, recordCandidate);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(e.scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  {
    FlushDenormals ftz;
    rtcCommitScene(e.scene);
  }
  e.check("building the BVH");
  m_stats.memory = {{"bvh_embree", uint64_t(std::max<int64_t>(0, e.bytes.load()))},
                     {"bvh_tets", m_kept.capacity() * sizeof(uint32_t)}};
  m_stats.buildSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

BvhSource::~BvhSource() = default;

void BvhSource::raySegments(const Ray& ray, std::vector<Segment>& out) const {
  if (m_kept.empty()) return;
  // Per-thread scratch, grown once to the largest candidate count and then reused.
  thread_local std::vector<uint32_t> candidates;
  candidates.clear();
  GatherContext context;
  rtcInitIntersectContext(&context.base);
  context.candidates = &candidates;
  RTCRayHit query{};
  query.ray.org_x = float(ray.origin.x);
  query.ray.org_y = float(ray.origin.y);
  query.ray.org_z = float(ray.origin.z);
  query.ray.dir_x = float(ray.dir.x);
  query.ray.dir_y = float(ray.dir.y);
  query.ray.dir_z = float(ray.dir.z);
  query.ray.tnear = 0.0f;
  query.ray.tfar = std::numeric_limits<float>::infinity();
  query.ray.mask = 0xFFFFFFFFu;
  query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  {
    FlushDenormals ftz;
    rtcIntersect1(m_embree->scene, &context.base, &query);
  }
  // A primitive is reported once per BVH leaf that references it: once with this build
  // quality (no spatial splits), but sorting also makes the order independent of traversal.
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  for (const uint32_t prim : candidates) {
    if (auto seg = crossTet(m_mesh, m_kept[prim], ray)) out.push_back(*seg);
  }
}

// ---- EntryBvh: the neighbour walk's first hit ---------------------------------------------

namespace {

// What the entry BVH's bounds callback reads during the build: each group's widened box
// as six floats (lower x, y, z, upper x, y, z), relative to the mesh's centre.
struct EntryInput {
  std::vector<float> boxes;
};

// A group of the entry BVH: at most this many consecutive tets of the list share one box.
// Embree's build of user primitives costs ~0.4 µs each on this machine (most of a
// transfer function's prepare), a group hit a few more double tests of the tets it holds.
constexpr uint32_t kGroupTets = 8;
// ... and only while the group's box stays within this many times the extent of its
// largest tet's box on every axis: the list is in the walk's order, where consecutive tets
// mostly touch, but it jumps where the region's boundary leaves a row of the mesh.
constexpr double kGroupGrowth = 2.0;
// Tets grouped by one task: groups never straddle two chunks, so the grouping does not
// depend on the thread count.
constexpr size_t kGroupChunk = size_t(1) << 12;

}  // namespace

struct EntryBvh::Embree : EmbreeScene {
  EntryInput input;
  Embree() : EmbreeScene("walk entry BVH") {}
};

namespace {

// The boundary faces as Embree reads them: float vertices relative to the mesh's centre
// (only those the faces use), three indices a face, in the order whose right-handed normal
// points out of the tet behind it.
struct TriangleData {
  std::vector<float> vertices;  // x, y, z each, and one float more: Embree loads 16 bytes
  std::vector<uint32_t> indices;
};

// Keeps only the hits where the ray comes in through the face (against its outward
// normal), so that the closest hit is the closest entry. Float: a hint like the rest.
void frontFacesOnly(const RTCFilterFunctionNArguments* args) {
  const auto* d = static_cast<const TriangleData*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const uint32_t* v = &d->indices[3 * size_t(RTCHitN_primID(args->hit, args->N, i))];
    const float* a = &d->vertices[3 * size_t(v[0])];
    const float* b = &d->vertices[3 * size_t(v[1])];
    const float* c = &d->vertices[3 * size_t(v[2])];
    const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const float e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                        e1[0] * e2[1] - e1[1] * e2[0]};
    const float facing = n[0] * RTCRayN_dir_x(args->ray, args->N, i) +
                         n[1] * RTCRayN_dir_y(args->ray, args->N, i) +
                         n[2] * RTCRayN_dir_z(args->ray, args->N, i);
    if (!(facing < 0.0f)) args->valid[i] = 0;
  }
}

}  // namespace

struct EntryBvh::Triangles : EmbreeScene {
  std::vector<Face> faces;
  TriangleData data;
  std::vector<uint32_t> meshVertex;  // per vertex of data.vertices: the mesh's
  Triangles() : EmbreeScene("walk entry triangles") {}
};

namespace {

void entryBounds(const RTCBoundsFunctionArguments* args) {
  const auto* e = static_cast<const EntryInput*>(args->geometryUserPtr);
  const float* box = &e->boxes[6 * size_t(args->primID)];
  RTCBounds* b = args->bounds_o;
  b->lower_x = box[0];
  b->lower_y = box[1];
  b->lower_z = box[2];
  b->upper_x = box[3];
  b->upper_y = box[4];
  b->upper_z = box[5];
}

// Per query: the caller's test, and how to turn its answer into Embree's tfar.
struct EntryContext {
  RTCIntersectContext base;
  EntryBvh::Test test;
  void* user;
  const uint32_t* tets;
  const uint32_t* groups;  // group g holds tets[groups[g] .. groups[g + 1])
  const float* boxes;      // each tet's widened box, six floats
  glm::dvec3 origin{0.0};  // the double ray relative to the centre, at world t = 0 ...
  glm::dvec3 inverse{0.0}; // ... and 1 / its direction, per axis
  double tOffset;   // world t of the float ray's origin
  double tPadding;  // how far Embree's t may lag behind the double one
  double limit;     // the test's last answer (world t), +∞ before any
};

// Whether the double ray meets the widened box within [tNear, tFar]: the slab test, where a
// NaN (a zero direction component on a box face) never narrows the span, so that it can
// only keep a box, never lose one.
bool meetsBox(const EntryContext& ctx, const float* box, double tNear, double tFar) {
  for (int a = 0; a < 3; ++a) {
    double t0 = (double(box[a]) - ctx.origin[a]) * ctx.inverse[a];
    double t1 = (double(box[a + 3]) - ctx.origin[a]) * ctx.inverse[a];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > tNear) tNear = t0;
    if (t1 < tFar) tFar = t1;
  }
  return !(tNear > tFar);
}

// Calls the caller's test on each tet of the group whose own box the double ray meets
// before the best entry so far (a tet whose box it misses has no crossing there: the boxes
// are widened far beyond double rounding); when that reports a segment, commits a hit
// just beyond its entry so that traversal skips the boxes behind it (the decision itself
// stays in double).
void testEntryCandidate(const RTCIntersectFunctionNArguments* args) {
  if (!args->valid[0]) return;
  auto* ctx = reinterpret_cast<EntryContext*>(args->context);
  for (uint32_t i = ctx->groups[args->primID], end = ctx->groups[args->primID + 1]; i < end; ++i)
    if (meetsBox(*ctx, &ctx->boxes[6 * size_t(i)], ctx->tOffset - ctx->tPadding,
                 ctx->limit + ctx->tPadding))
      ctx->limit = ctx->test(ctx->user, ctx->tets[i]);
  const double limit = ctx->limit;
  if (!(limit < std::numeric_limits<double>::infinity())) return;
  auto* rayhit = reinterpret_cast<RTCRayHit*>(args->rayhit);
  const float tfar = floatAbove(limit - ctx->tOffset + ctx->tPadding);
  if (tfar < rayhit->ray.tfar) {
    rayhit->ray.tfar = tfar;
    rayhit->hit.geomID = args->geomID;
    rayhit->hit.primID = args->primID;
  }
}

}  // namespace

void EntryBvh::groupTets(const TetMesh& mesh, std::vector<float>& boxes) {
  const size_t count = m_tets.size();
  // Each tet's box, relative to the centre, widened by the padding and rounded outwards.
  m_boxes.resize(6 * count);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 1 << 12), [&](auto r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      Bounds box;
      for (const glm::dvec3& p : mesh.tetPoints(m_tets[i])) box.extend(p - m_centre);
      float* out = &m_boxes[6 * i];
      for (int a = 0; a < 3; ++a) {
        out[a] = floatBelow(box.lo[a] - m_padding);
        out[a + 3] = floatAbove(box.hi[a] + m_padding);
      }
    }
  });
  // Per chunk: where each of its groups starts, and the groups' boxes (the union of their
  // tets' boxes).
  const size_t chunks = (count + kGroupChunk - 1) / kGroupChunk;
  struct Chunk {
    std::vector<uint32_t> starts;
    std::vector<float> boxes;
  };
  std::vector<Chunk> perChunk(chunks);
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    Chunk& out = perChunk[c];
    float group[6] = {};
    float largest = 0.0f;  // the largest extent of a tet box in the group
    uint32_t size = 0;
    for (size_t i = c * kGroupChunk, end = std::min(count, i + kGroupChunk); i < end; ++i) {
      const float* box = &m_boxes[6 * i];
      float own = 0.0f, grown = 0.0f, joined[6];
      for (int a = 0; a < 3; ++a) {
        own = std::max(own, box[a + 3] - box[a]);
        joined[a] = std::min(group[a], box[a]);
        joined[a + 3] = std::max(group[a + 3], box[a + 3]);
        grown = std::max(grown, joined[a + 3] - joined[a]);
      }
      if (size == 0 || size == kGroupTets ||
          double(grown) > kGroupGrowth * double(std::max(largest, own))) {
        if (size > 0) out.boxes.insert(out.boxes.end(), group, group + 6);
        out.starts.push_back(uint32_t(i));
        std::copy(box, box + 6, group);
        largest = own;
        size = 1;
        continue;
      }
      std::copy(joined, joined + 6, group);
      largest = std::max(largest, own);
      ++size;
    }
    if (size > 0) out.boxes.insert(out.boxes.end(), group, group + 6);
  });
  size_t groups = 0;
  for (const Chunk& c : perChunk) groups += c.starts.size();
  m_groups.reserve(groups + 1);
  boxes.reserve(6 * groups);
  for (Chunk& c : perChunk) {
    m_groups.insert(m_groups.end(), c.starts.begin(), c.starts.end());
    boxes.insert(boxes.end(), c.boxes.begin(), c.boxes.end());
    c = Chunk();
  }
  m_groups.push_back(uint32_t(count));
}

EntryBvh::EntryBvh(const TetMesh& mesh, std::vector<uint32_t> tets, std::vector<Face> faces)
    : m_tets(std::move(tets)) {
  const Bounds& bounds = mesh.bounds();
  double radius = 0.0;
  if (!bounds.empty()) {
    m_centre = 0.5 * (bounds.lo + bounds.hi);
    radius = glm::length(bounds.hi - bounds.lo) * 0.5;
    m_lo = bounds.lo - m_centre;
    m_hi = bounds.hi - m_centre;
  }
  // Float ray from a point within the padded bounds (the query starts it there), t up to
  // the bounds' diagonal: each coordinate within radius of the centre, rounded to 2^-24
  // relative per component; doubled for Embree's own rounding in traversal.
  m_padding = 16.0 * std::ldexp(radius + 1e-300, -24);
  m_embree = std::make_unique<Embree>();
  Embree& e = *m_embree;
  e.check("creating the device");
  groupTets(mesh, e.input.boxes);
  e.scene = rtcNewScene(e.device);
  rtcSetSceneFlags(e.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(e.scene, RTC_BUILD_QUALITY_MEDIUM);
  if (!m_tets.empty()) {
    RTCGeometry geometry = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(geometry, unsigned(groupCount()));
    rtcSetGeometryUserData(geometry, &e.input);
    rtcSetGeometryBoundsFunction(geometry, entryBounds, &e.input);
    rtcSetGeometryIntersectFunction(geometry, testEntryCandidate);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(e.scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  {
    FlushDenormals ftz;
    rtcCommitScene(e.scene);
  }
  e.check("building");
  std::vector<float>().swap(e.input.boxes);  // read only by the build
  if (faces.empty()) return;

  m_triangles = std::make_unique<Triangles>();
  Triangles& t = *m_triangles;
  t.faces = std::move(faces);
  // Each face's three vertices, ordered so that the normal points away from the fourth
  // (decided in double; the face of a tet of no volume, kept only when culling is off, may
  // get either order, which misleads only the hint the planes check); then only the
  // vertices the faces use, renumbered in mesh order. In parallel but for one pass over
  // the vertices' marks.
  const size_t faceTotal = t.faces.size();
  std::vector<uint32_t>& indices = t.data.indices;
  std::vector<float>& vertices = t.data.vertices;
  indices.resize(3 * faceTotal);
  std::vector<uint8_t> used(mesh.vertexCount(), 0);
  const auto& positions = mesh.positions();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, faceTotal, 1 << 12), [&](auto r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const Face& f = t.faces[i];
      const Tet& v = mesh.tets()[f.tet];
      uint32_t* ids = &indices[3 * i];
      for (uint32_t k = 0, n = 0; k < 4; ++k)
        if (k != f.face) ids[n++] = v[k];
      const glm::dvec3& a = positions[ids[0]];
      if (glm::dot(glm::cross(positions[ids[1]] - a, positions[ids[2]] - a),
                   positions[v[f.face]] - a) > 0.0)
        std::swap(ids[1], ids[2]);
      for (int k = 0; k < 3; ++k)
        std::atomic_ref<uint8_t>(used[ids[k]]).store(1, std::memory_order_relaxed);
    }
  });
  // The used vertices' new numbers: counted per block, the blocks' first numbers summed in
  // order, then numbered and copied per block.
  constexpr size_t kVertexBlock = size_t(1) << 16;
  const size_t vertexBlocks = (used.size() + kVertexBlock - 1) / kVertexBlock;
  std::vector<uint32_t> blockFirst(vertexBlocks + 1, 0);
  tbb::parallel_for(size_t(0), vertexBlocks, [&](size_t b) {
    uint32_t count = 0;
    for (size_t v = b * kVertexBlock, end = std::min(used.size(), v + kVertexBlock); v < end; ++v)
      count += used[v];
    blockFirst[b + 1] = count;
  });
  for (size_t b = 0; b < vertexBlocks; ++b) blockFirst[b + 1] += blockFirst[b];
  const uint32_t vertexCount = blockFirst[vertexBlocks];
  UninitVector<uint32_t> local(mesh.vertexCount());  // read only where `used`
  vertices.resize(3 * size_t(vertexCount) + 1, 0.0f);  // + 1: Embree loads 16 bytes
  t.meshVertex.resize(vertexCount);
  tbb::parallel_for(size_t(0), vertexBlocks, [&](size_t b) {
    uint32_t next = blockFirst[b];
    for (size_t v = b * kVertexBlock, end = std::min(used.size(), v + kVertexBlock); v < end; ++v) {
      if (!used[v]) continue;
      local[v] = next;
      t.meshVertex[next] = uint32_t(v);
      const glm::dvec3 p = positions[v] - m_centre;
      float* out = &vertices[3 * size_t(next++)];
      out[0] = float(p.x), out[1] = float(p.y), out[2] = float(p.z);
    }
  });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, indices.size(), 1 << 14), [&](auto r) {
    for (size_t i = r.begin(); i != r.end(); ++i) indices[i] = local[indices[i]];
  });
  std::vector<uint8_t>().swap(used);
  UninitVector<uint32_t>().swap(local);
  t.check("creating the device");
  t.scene = rtcNewScene(t.device);
  rtcSetSceneFlags(t.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(t.scene, RTC_BUILD_QUALITY_MEDIUM);
  RTCGeometry geometry = rtcNewGeometry(t.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             vertices.data(), 0, 3 * sizeof(float), size_t(vertexCount));
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                             indices.data(), 0, 3 * sizeof(uint32_t), t.faces.size());
  rtcSetGeometryUserData(geometry, &t.data);
  rtcSetGeometryIntersectFilterFunction(geometry, frontFacesOnly);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(t.scene, geometry);
  rtcReleaseGeometry(geometry);
  {
    FlushDenormals ftz;
    rtcCommitScene(t.scene);
  }
  t.check("building the triangles");
}

EntryBvh::~EntryBvh() = default;

size_t EntryBvh::faceCount() const { return m_triangles ? m_triangles->faces.size() : 0; }

const std::vector<EntryBvh::Face>& EntryBvh::faces() const {
  static const std::vector<Face> none;
  return m_triangles ? m_triangles->faces : none;
}

const std::vector<uint32_t>& EntryBvh::faceCorners() const {
  static const std::vector<uint32_t> none;
  return m_triangles ? m_triangles->data.indices : none;
}

const std::vector<uint32_t>& EntryBvh::cornerVertices() const {
  static const std::vector<uint32_t> none;
  return m_triangles ? m_triangles->meshVertex : none;
}

uint64_t EntryBvh::memoryBytes() const {
  uint64_t bytes = uint64_t(std::max<int64_t>(0, m_embree->bytes.load())) +
                   (m_tets.capacity() + m_groups.capacity()) * sizeof(uint32_t) +
                   m_boxes.capacity() * sizeof(float);
  if (m_triangles) {
    const Triangles& t = *m_triangles;
    bytes += uint64_t(std::max<int64_t>(0, t.bytes.load())) + t.faces.capacity() * sizeof(Face) +
             t.data.vertices.capacity() * sizeof(float) +
             (t.data.indices.capacity() + t.meshVertex.capacity()) * sizeof(uint32_t);
  }
  return bytes;
}

namespace {

// The float ray an entry query traverses: from `o` (relative to the mesh's centre) along
// `dir`, as far as `length` (rounded up; +∞ when it is not finite), no hit yet.
RTCRayHit floatRay(const glm::dvec3& o, const glm::dvec3& dir, double length) {
  RTCRayHit query{};
  query.ray.org_x = float(o.x);
  query.ray.org_y = float(o.y);
  query.ray.org_z = float(o.z);
  query.ray.dir_x = float(dir.x);
  query.ray.dir_y = float(dir.y);
  query.ray.dir_z = float(dir.z);
  query.ray.tnear = 0.0f;
  query.ray.tfar =
      std::isfinite(length) ? floatAbove(length) : std::numeric_limits<float>::infinity();
  query.ray.mask = 0xFFFFFFFFu;
  query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  return query;
}

}  // namespace

bool EntryBvh::clipToBounds(const Ray& ray, double& tStart, double& tEnd) const {
  const glm::dvec3 rel = ray.origin - m_centre;
  const double margin = 2.0 * m_padding;
  for (int a = 0; a < 3; ++a) {
    const double lo = m_lo[a] - margin, hi = m_hi[a] + margin;
    if (ray.dir[a] == 0.0) {
      if (rel[a] < lo || rel[a] > hi) return false;
      continue;
    }
    double ta = (lo - rel[a]) / ray.dir[a], tb = (hi - rel[a]) / ray.dir[a];
    if (ta > tb) std::swap(ta, tb);
    tStart = std::max(tStart, ta - margin);
    tEnd = std::min(tEnd, tb + margin);
  }
  return tStart <= tEnd;
}

bool EntryBvh::firstFace(const Ray& ray, double tStart, Face& hit) const {
  if (!m_triangles) return false;
  // From a little before tStart: a face through the very point the ray left the region at
  // (a zero-volume tet between two visible ones) is met however Embree rounds.
  double from = tStart - 4.0 * m_padding, to = std::numeric_limits<double>::infinity();
  if (!clipToBounds(ray, from, to)) return false;
  const glm::dvec3 o = ray.origin - m_centre + from * ray.dir;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit query = floatRay(o, ray.dir, to - from + 4.0 * m_padding);
  {
    FlushDenormals ftz;
    rtcIntersect1(m_triangles->scene, &context, &query);
  }
  if (query.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit = m_triangles->faces[query.hit.primID];
  return true;
}

void EntryBvh::query(const Ray& ray, double tStart, double tEnd, Test test, void* user) const {
  if (m_tets.empty() || !(tStart <= tEnd)) return;
  // Clip to the padded bounds (slab test in double, relative to the centre) and start the
  // float ray where it enters them: its rounding is then relative to the mesh's size, which
  // the boxes are padded for, however far the eye.
  if (!clipToBounds(ray, tStart, tEnd)) return;
  const glm::dvec3 o = ray.origin - m_centre + tStart * ray.dir;
  EntryContext context;
  rtcInitIntersectContext(&context.base);
  context.test = test;
  context.user = user;
  context.tets = m_tets.data();
  context.groups = m_groups.data();
  context.boxes = m_boxes.data();
  context.origin = ray.origin - m_centre;
  context.inverse = 1.0 / ray.dir;
  context.tOffset = tStart;
  context.tPadding = 4.0 * m_padding;
  context.limit = std::numeric_limits<double>::infinity();
  RTCRayHit query = floatRay(o, ray.dir, tEnd - tStart + context.tPadding);
  FlushDenormals ftz;
  rtcIntersect1(m_embree->scene, &context.base, &query);
}

}  // namespace tet
