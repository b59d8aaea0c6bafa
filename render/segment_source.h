// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "mesh/enum_names.h"
#include "mesh/tet_mesh.h"
#include "render/camera.h"
#include "render/cull_mask.h"
#include "render/image.h"
#include "render/integrator.h"
#include "render/segment.h"
#include "render/transfer_function.h"

namespace tet {

/// A rectangle of pixels [x0, x1) × [y0, y1).
struct TileRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  int pixelCount() const { return width() * height(); }
};

/// What tracing tiles did; each tracing thread adds to its own.
struct TraceCounts {
  uint64_t segments = 0;    ///< segments the source produced (a walk stops at termination)
  uint64_t integrated = 0;  ///< segments integrated and composited
  uint64_t steps = 0;       ///< tets a walk stepped through (visible or not); 0 for lists
  uint64_t entries = 0;     ///< walk: queries of the entry structure (into the visible region)
  uint64_t fallbacks = 0;   ///< walk: tets stepped by the double path (edges, vertices)
  uint64_t faceEntries = 0; ///< walk: entry queries answered by the boundary triangles
  uint64_t abandoned = 0;   ///< walk: rays stopped by the step bound (0 on a sane mesh)
};

/// Working memory of one tracing thread, reused from tile to tile (the per-ray loop never
/// allocates once it has grown).
struct TraceScratch {
  std::vector<std::vector<Segment>> lists;  ///< per pixel of a tile, for list sources
};

/// Finds every tetrahedron a pixel's ray crosses. Implementations: projected footprint
/// lists (the seed paper), an Embree BVH, a neighbour walk. A source is built for one
/// mesh, camera and transfer function, and is then immutable and safe to query from many
/// threads at once. Polymorphism at tile granularity: one virtual call per tile, templates
/// inside.
///
/// The seam is a stream: traceTile() hands each ray's segments front to back to a
/// Compositor (render/compositor.h), which says when the ray is opaque enough. A list
/// source (projection, bvh) gathers, sorts, then streams; an ordered source (the walk)
/// produces segments in order and never computes one past early termination.
class SegmentSource {
 public:
  virtual ~SegmentSource() = default;
  virtual const char* name() const = 0;
  /// Fills out[(y − y0)·width + (x − x0)] with the segments of pixel (x, y)'s ray, in no
  /// particular order; every segment, whatever the termination. `out` holds
  /// tile.pixelCount() vectors; each is cleared first.
  virtual void tileSegments(const TileRect& tile, std::vector<std::vector<Segment>>& out) const = 0;
  /// Renders the tile's pixels into `image`: each ray's segments front to back through
  /// `integrator`, stopping once T < termination. The default gathers with tileSegments(),
  /// sorts by segmentBefore() and composites.
  virtual void traceTile(const TileRect& tile, const Integrator& integrator, double termination,
                         Image& image, TraceScratch& scratch, TraceCounts& counts) const;
  virtual const SourceStats& stats() const = 0;
};

/// A source that answers ray by ray; tileSegments() loops over the tile's pixel rays.
class RaySegmentSource : public SegmentSource {
 public:
  explicit RaySegmentSource(const Camera& camera) : m_camera(camera) {}
  /// Appends every segment of `ray` to `out` (unsorted). Never throws or allocates once
  /// `out` has grown to its working size.
  virtual void raySegments(const Ray& ray, std::vector<Segment>& out) const = 0;
  void tileSegments(const TileRect& tile, std::vector<std::vector<Segment>>& out) const override;

 protected:
  const Camera& camera() const { return m_camera; }

 private:
  Camera m_camera;
};

enum class BackendKind { kProjection, kBvh, kWalk };
/// Every backend there is, in report order (compare takes the first as its reference).
inline constexpr BackendKind kAllBackends[] = {BackendKind::kProjection, BackendKind::kBvh,
                                               BackendKind::kWalk};
/// The one name table of BackendKind, in kAllBackends' order.
inline constexpr EnumName<BackendKind> kBackendNames[] = {{BackendKind::kProjection, "projection"},
                                                          {BackendKind::kBvh, "bvh"},
                                                          {BackendKind::kWalk, "walk"}};
inline std::optional<BackendKind> parseBackendKind(std::string_view name) {
  return parseEnum<BackendKind>(kBackendNames, name);
}
inline const char* backendName(BackendKind kind) {
  return enumName<BackendKind>(kBackendNames, kind);
}

/// Which kernel the walk traces with (`--simd`): the widest this CPU runs (auto), eight-ray
/// packets by AVX-512 or by AVX2 (refused where the CPU lacks it), or one ray at a time in
/// scalar double code (sse2). Every choice gives the same image, bit for bit.
enum class SimdChoice { kAuto, kAvx512, kAvx2, kSse2 };
inline constexpr EnumName<SimdChoice> kSimdNames[] = {{SimdChoice::kAuto, "auto"},
                                                     {SimdChoice::kAvx512, "avx512"},
                                                     {SimdChoice::kAvx2, "avx2"},
                                                     {SimdChoice::kSse2, "sse2"}};

class WalkMesh;

/// Options common to every backend.
struct SourceOptions {
  /// Leave out tets that contribute nothing: invisible under the transfer function over
  /// their scalar range, of zero volume, or outside the view. Never changes the image.
  bool cull = true;
  /// The walk's per-mesh structure, to share between views; built when empty.
  std::shared_ptr<const WalkMesh> walkMesh;
  /// The walk's kernel (SimdChoice); avx512 or avx2 on a CPU without it is refused.
  SimdChoice simd = SimdChoice::kAuto;
};

/// Builds the named backend for one view (every backend is always built: Embree is
/// required). Throws std::invalid_argument for a mesh the backend cannot take (the walk, on
/// a face held by three tets). The mesh and transfer function must outlive the source.
std::unique_ptr<SegmentSource> makeSegmentSource(BackendKind kind, const TetMesh& mesh,
                                                 const Camera& camera, const TransferFunction& tf,
                                                 const SourceOptions& options = {});

/// The segment record for tet `tet` on `ray`, if the ray crosses it with positive length.
std::optional<Segment> crossTet(const TetMesh& mesh, uint32_t tet, const Ray& ray);

}  // namespace tet
