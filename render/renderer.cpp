// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/renderer.h"

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>

namespace tet {
namespace {

constexpr int kTile = 16;

struct Scratch {
  TraceScratch trace;
  TraceCounts counts;
};

}  // namespace

Image render(const Camera& camera, const SegmentSource& source, const Integrator& integrator,
             const RenderSettings& settings, TraceStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const int width = camera.width(), height = camera.height();
  Image image(width, height);
  const int tilesX = (width + kTile - 1) / kTile, tilesY = (height + kTile - 1) / kTile;
  const size_t tileCount = size_t(tilesX) * tilesY;
  tbb::enumerable_thread_specific<Scratch> scratch;
  std::atomic<size_t> done{0};
  std::atomic<bool> skipped{false};
  // The one parallel loop of the renderer: tiles, in any order, on any thread; one virtual
  // call per tile into the source, which streams each ray into its compositor.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tileCount, 1), [&](auto range) {
    Scratch& s = scratch.local();
    for (size_t t = range.begin(); t != range.end(); ++t) {
      if (settings.cancel && settings.cancel->load(std::memory_order_relaxed)) {
        skipped.store(true, std::memory_order_relaxed);
        return;
      }
      const int tx = int(t % tilesX), ty = int(t / tilesX);
      const TileRect tile{tx * kTile, ty * kTile, std::min(width, (tx + 1) * kTile),
                          std::min(height, (ty + 1) * kTile)};
      source.traceTile(tile, integrator, settings.termination, image, s.trace, s.counts);
      const size_t finished = ++done;
      if (settings.progress) settings.progress(finished, tileCount);
    }
  });
  if (stats) {
    *stats = TraceStats{};
    stats->rays = uint64_t(width) * height;
    stats->cancelled = skipped.load();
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
