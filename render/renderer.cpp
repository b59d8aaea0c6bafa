// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/renderer.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>

namespace tet {
namespace {

// A cache line each, so that workers counting into neighbouring slots do not share one.
struct alignas(64) Scratch {
  TraceScratch trace;
  TraceCounts counts;
};

}  // namespace

size_t tileCount(const TileRect& rect) {
  const int tilesX = (rect.width() + kTileSize - 1) / kTileSize;
  const int tilesY = (rect.height() + kTileSize - 1) / kTileSize;
  return size_t(std::max(tilesX, 0)) * size_t(std::max(tilesY, 0));
}

size_t tileWorkers() { return size_t(tbb::this_task_arena::max_concurrency()); }

bool forEachTile(const TileRect& rect, const std::function<void(const TileJob&)>& body,
                 const std::function<void(size_t, size_t)>& progress,
                 const std::atomic<bool>* cancel) {
  const int tilesX = (rect.width() + kTileSize - 1) / kTileSize;
  const size_t tiles = tileCount(rect);
  const size_t workers = tileWorkers();
  std::atomic<size_t> done{0};
  std::atomic<bool> skipped{false};
  // Tiles in any order, on any thread; one virtual call per tile into the source (in
  // `body`), which streams each ray into its compositor.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles, 1), [&](auto range) {
    // oneTBB numbers the threads of an arena 0 .. max_concurrency − 1.
    const size_t worker = size_t(tbb::this_task_arena::current_thread_index());
    if (worker >= workers) std::abort();
    for (size_t t = range.begin(); t != range.end(); ++t) {
      if (cancel && cancel->load(std::memory_order_relaxed)) {
        skipped.store(true, std::memory_order_relaxed);
        return;
      }
      const int x0 = rect.x0 + int(t % tilesX) * kTileSize;
      const int y0 = rect.y0 + int(t / tilesX) * kTileSize;
      body(TileJob{
          TileRect{x0, y0, std::min(rect.x1, x0 + kTileSize), std::min(rect.y1, y0 + kTileSize)}, t,
          worker});
      const size_t finished = ++done;
      if (progress) progress(finished, tiles);
    }
  });
  return !skipped.load();
}

Image render(const Camera& camera, const SegmentSource& source, const Integrator& integrator,
             const RenderSettings& settings, TraceStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const int width = camera.width(), height = camera.height();
  Image image(width, height);
  std::vector<Scratch> scratch(tileWorkers());
  const bool finished = forEachTile(
      TileRect{0, 0, width, height},
      [&](const TileJob& job) {
        Scratch& s = scratch[job.worker];
        source.traceTile(job.rect, integrator, settings.termination, image, s.trace, s.counts);
      },
      settings.progress, settings.cancel);
  if (stats) {
    *stats = TraceStats{};
    stats->rays = uint64_t(width) * height;
    stats->cancelled = !finished;
    for (const Scratch& s : scratch) {
      stats->segments += s.counts.segments;
      stats->integrated += s.counts.integrated;
      stats->steps += s.counts.steps;
      stats->entries += s.counts.entries;
      stats->fallbacks += s.counts.fallbacks;
      stats->faceEntries += s.counts.faceEntries;
      stats->abandoned += s.counts.abandoned;
    }
    stats->traceSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return image;
}

PixelTrace tracePixel(const SegmentSource& source, const Integrator& integrator,
                      const RenderSettings& settings, int x, int y) {
  PixelTrace trace;
  std::vector<std::vector<Segment>> lists(1);
  source.tileSegments(TileRect{x, y, x + 1, y + 1}, lists);
  trace.segments = std::move(lists[0]);
  std::sort(trace.segments.begin(), trace.segments.end(), segmentBefore);
  std::visit(
      [&](const auto& integ) {
        for (const Segment& seg : trace.segments) {
          const SegmentRadiance r = integ.integrate(seg);
          trace.radiance.push_back(r);
          trace.transmittanceBefore.push_back(trace.transmittance);
          if (trace.transmittance < settings.termination) continue;
          trace.color += trace.transmittance * r.color;
          trace.transmittance *= r.transmittance;
          ++trace.composited;
        }
      },
      integrator);
  return trace;
}

}  // namespace tet
