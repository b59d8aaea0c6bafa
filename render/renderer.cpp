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

// Composites sorted crossings front to back. Seed paper eq. 4–5 with premultiplied colour:
// C += T·c_seg, T *= T_seg, stopping once T < termination.
template <class Integ>
size_t composite(const Integ& integ, const std::vector<Segment>& segs, double termination,
                 glm::dvec3& color, double& transmittance) {
  size_t used = 0;
  for (const Segment& seg : segs) {
    if (transmittance < termination) break;
    const SegmentRadiance r = integ.integrate(seg);
    color += transmittance * r.color;
    transmittance *= r.transmittance;
    ++used;
  }
  return used;
}

struct Scratch {
  std::vector<std::vector<Segment>> lists;
  uint64_t segments = 0;
  uint64_t integrated = 0;
};

}  // namespace

Image render(const Camera& camera, const SegmentSource& source, const Integrator& integrator,
             const RenderSettings& settings, TraceStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const int width = camera.width(), height = camera.height();
  Image image(width, height);
  const int tilesX = (width + kTile - 1) / kTile, tilesY = (height + kTile - 1) / kTile;
  const size_t tileCount = size_t(tilesX) * tilesY;
  tbb::enumerable_thread_specific<Scratch> scratch([] {
    Scratch s;
    s.lists.resize(kTile * kTile);
    return s;
  });
  std::atomic<size_t> done{0};
  std::visit(
      [&](const auto& integ) {
        // The one parallel loop of the renderer: tiles, in any order, on any thread.
        tbb::parallel_for(tbb::blocked_range<size_t>(0, tileCount, 1), [&](auto range) {
          Scratch& s = scratch.local();
          for (size_t t = range.begin(); t != range.end(); ++t) {
            const int tx = int(t % tilesX), ty = int(t / tilesX);
            const TileRect tile{tx * kTile, ty * kTile, std::min(width, (tx + 1) * kTile),
                                std::min(height, (ty + 1) * kTile)};
            source.tileSegments(tile, s.lists);
            for (int y = tile.y0; y < tile.y1; ++y) {
              for (int x = tile.x0; x < tile.x1; ++x) {
                auto& segs = s.lists[size_t(y - tile.y0) * tile.width() + (x - tile.x0)];
                std::sort(segs.begin(), segs.end(), segmentBefore);
                glm::dvec3 color(0.0);
                double transmittance = 1.0;
                s.integrated += composite(integ, segs, settings.termination, color, transmittance);
                s.segments += segs.size();
                float* px = image.pixel(x, y);
                px[0] = float(color.r), px[1] = float(color.g), px[2] = float(color.b);
                px[3] = float(1.0 - transmittance);
              }
            }
            const size_t finished = ++done;
            if (settings.progress) settings.progress(finished, tileCount);
          }
        });
      },
      integrator);
  if (stats) {
    *stats = TraceStats{};
    stats->rays = uint64_t(width) * height;
    for (const Scratch& s : scratch) {
      stats->segments += s.segments;
      stats->integrated += s.integrated;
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
          if (trace.transmittance < settings.termination) continue;
          trace.color += trace.transmittance * r.color;
          trace.transmittance *= r.transmittance;
        }
      },
      integrator);
  return trace;
}

}  // namespace tet
