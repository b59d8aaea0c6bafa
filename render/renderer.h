// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "render/camera.h"
#include "render/image.h"
#include "render/integrator.h"
#include "render/segment_source.h"

namespace tet {

/// Settings of the compositing loop.
struct RenderSettings {
  /// Early ray termination once T < termination (docs/conventions.md §5); 0 turns it off.
  double termination = 1.0 / 512.0;
  /// Called after each finished tile with (tiles done, tiles in all), from whichever worker
  /// finished it; may be empty. Must be thread-safe.
  std::function<void(size_t, size_t)> progress;
  /// Polled before each tile; once it reads true, the tiles not yet started are skipped
  /// (left transparent, C = 0, T = 1) and TraceStats::cancelled is set. May be null. Lets
  /// an interactive caller drop a frame that a newer request has made stale.
  const std::atomic<bool>* cancel = nullptr;
};

/// What a trace did.
struct TraceStats {
  uint64_t rays = 0;
  uint64_t segments = 0;    ///< segments found by the backend
  uint64_t integrated = 0;  ///< segments integrated before early termination stopped a ray
  uint64_t steps = 0;       ///< tets a walk stepped through, visible or not (0 for lists)
  uint64_t entries = 0;     ///< walk: entry-structure queries
  uint64_t fallbacks = 0;   ///< walk: tets stepped by the double path
  uint64_t faceEntries = 0; ///< walk: entry queries answered by the boundary triangles
  uint64_t abandoned = 0;   ///< walk: rays stopped by the step bound
  double traceSeconds = 0.0;
  bool cancelled = false;  ///< RenderSettings::cancel stopped the render: the image is partial
};

/// Side of the square tiles forEachTile() hands out, in pixels.
constexpr int kTileSize = 16;

/// One tile of forEachTile(): its pixels, its place and the worker slot running it.
struct TileJob {
  TileRect rect;
  /// Row-major among the tiles of the loop's rectangle, in [0, tileCount(rect)): per-tile
  /// results stored by it combine in the same order whatever the thread count.
  size_t index = 0;
  /// In [0, tileWorkers()): no two tiles in flight share a slot, so per-worker scratch
  /// indexed by it needs no lock.
  size_t worker = 0;
};

/// The tiles forEachTile() cuts `rect` into.
size_t tileCount(const TileRect& rect);

/// The worker slots forEachTile() may use when called from this thread (its oneTBB arena's
/// concurrency): the size of a caller's per-worker scratch.
size_t tileWorkers();

/// The renderer's one parallel loop, for render() and for the segment checks
/// (render/segment_checks.h): the kTileSize × kTileSize tiles of `rect` (clipped at its
/// edges) handed out by one oneTBB parallel_for, in any order, on any thread; `body` is
/// called once per tile. `progress` and `cancel` as in RenderSettings. Returns false when
/// `cancel` stopped it before every tile ran.
bool forEachTile(const TileRect& rect, const std::function<void(const TileJob&)>& body,
                 const std::function<void(size_t, size_t)>& progress = nullptr,
                 const std::atomic<bool>* cancel = nullptr);

/// Traces every pixel: streams its segments from `source` front to back (a list source
/// sorts them first, seed paper §2.5), integrates each and composites (§2.6) until
/// T < termination.
/// Image tiles of 16×16 pixels are handed out by forEachTile(); each pixel is computed by
/// one thread from the same inputs, so the image does not depend on the thread count.
Image render(const Camera& camera, const SegmentSource& source, const Integrator& integrator,
             const RenderSettings& settings, TraceStats* stats = nullptr);

/// One pixel traced in full, for debugging (--pixel, the viewer's pixel inspector) and for
/// cross-checking backends: every segment, and what compositing made of each.
struct PixelTrace {
  std::vector<Segment> segments;          ///< sorted front to back, all of them
  std::vector<SegmentRadiance> radiance;  ///< per segment, as integrated
  /// Per segment: T in front of it as composited, so that it added
  /// transmittanceBefore[i]·radiance[i].color to C when composited.
  std::vector<double> transmittanceBefore;
  /// The first `composited` segments were composited; early termination (T < termination)
  /// left the rest out, and T no longer changes behind them.
  size_t composited = 0;
  glm::dvec3 color{0.0};       ///< C, premultiplied
  double transmittance = 1.0;  ///< T(∞), after early termination
};
PixelTrace tracePixel(const SegmentSource& source, const Integrator& integrator,
                      const RenderSettings& settings, int x, int y);

}  // namespace tet
