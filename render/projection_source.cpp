// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/projection_source.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "render/ray_tet.h"

namespace tet {
namespace {

// Candidate tolerance in pixels: generous against rounding in the projection (~1e-12 px),
// harmless because the ray–tet intersection makes the final decision.
constexpr double kCoverTolerance = 1e-6;

// Clipped footprints can reach far off-screen (1e9 px): widen the tolerance with the
// coordinates' magnitude so rounding in the edge functions stays inside it.
double coverTolerance(const Footprint& f) {
  double m = 0.0;
  for (int v = 0; v < f.count; ++v) m = std::max({m, std::abs(f.hull[v].x), std::abs(f.hull[v].y)});
  return kCoverTolerance + 1e-12 * m;
}

}  // namespace

ProjectionSource::ProjectionSource(const TetMesh& mesh, const Camera& camera,
                                   const TransferFunction& tf, const SourceOptions& options)
    : m_mesh(mesh), m_camera(camera) {
  const auto start = std::chrono::steady_clock::now();
  // Points closer to the eye plane than this are clipped away; a ray can lose at most a
  // segment of about this length (relative 1e-9 of the mesh), nothing visible.
  m_nearDepth = camera.orthographic() ? 0.0 : 1e-9 * std::max(mesh.bounds().diagonal(), 1e-300);

  // Paper §2.2: the screen-space coordinate of every vertex.
  m_screen.resize(mesh.vertexCount());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.vertexCount(), 4096), [&](auto r) {
    for (size_t i = r.begin(); i != r.end(); ++i) m_screen[i] = camera.project(mesh.positions()[i]);
  });

  const auto tets = contributingTets(mesh, tf, options.cull, m_stats);
  const int width = camera.width();
  const int height = camera.height();
  m_tilesX = (width + kTileSize - 1) / kTileSize;
  m_tilesY = (height + kTileSize - 1) / kTileSize;

  // Pixel box of each candidate tet's footprint; culled when empty.
  std::vector<Box> boxes(tets.size());
  std::vector<uint8_t> onScreen(tets.size(), 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tets.size(), 4096), [&](auto r) {
    for (size_t n = r.begin(); n != r.end(); ++n) {
      const Footprint f = footprint(tets[n]);
      if (f.count == 0) continue;
      double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
      for (int v = 0; v < f.count; ++v) {
        lo[0] = std::min(lo[0], f.hull[v].x), hi[0] = std::max(hi[0], f.hull[v].x);
        lo[1] = std::min(lo[1], f.hull[v].y), hi[1] = std::max(hi[1], f.hull[v].y);
      }
      // Pixel x covers centre x + 0.5: the centres inside [lo, hi] (widened by the
      // tolerance) are ceil(lo − 0.5 − tol) .. floor(hi − 0.5 + tol).
      const double tol = coverTolerance(f);
      const double x0 = std::ceil(lo[0] - 0.5 - tol);
      const double x1 = std::floor(hi[0] - 0.5 + tol);
      const double y0 = std::ceil(lo[1] - 0.5 - tol);
      const double y1 = std::floor(hi[1] - 0.5 + tol);
      if (!(x1 >= 0.0 && y1 >= 0.0 && x0 <= width - 1.0 && y0 <= height - 1.0 && x0 <= x1 &&
            y0 <= y1))
        continue;
      boxes[n] = Box{int(std::max(x0, 0.0)), int(std::max(y0, 0.0)), int(std::min(x1, width - 1.0)),
                     int(std::min(y1, height - 1.0))};
      onScreen[n] = 1;
    }
  });

  // Bin by tile: count, prefix sum, fill (serial, in tet order: deterministic lists).
  std::vector<uint32_t> counts(size_t(m_tilesX) * m_tilesY + 1, 0);
  for (size_t n = 0; n < tets.size(); ++n) {
    if (!onScreen[n]) {
      ++m_stats.tetsCulledView;
      continue;
    }
    ++m_stats.tetsKept;
    const Box& b = boxes[n];
    for (int ty = b.y0 / kTileSize; ty <= b.y1 / kTileSize; ++ty)
      for (int tx = b.x0 / kTileSize; tx <= b.x1 / kTileSize; ++tx)
        ++counts[size_t(ty) * m_tilesX + tx + 1];
  }
  for (size_t i = 1; i < counts.size(); ++i) counts[i] += counts[i - 1];
  m_binStart = counts;
  m_binTets.resize(counts.back());
  m_binBoxes.resize(counts.back());
  for (size_t n = 0; n < tets.size(); ++n) {
    if (!onScreen[n]) continue;
    const Box& b = boxes[n];
    for (int ty = b.y0 / kTileSize; ty <= b.y1 / kTileSize; ++ty) {
      for (int tx = b.x0 / kTileSize; tx <= b.x1 / kTileSize; ++tx) {
        const uint32_t slot = counts[size_t(ty) * m_tilesX + tx]++;
        m_binTets[slot] = tets[n];
        m_binBoxes[slot] = b;
      }
    }
  }
  m_stats.memory = {{"projection_screen", m_screen.capacity() * sizeof(ScreenPoint)},
                     {"projection_bins", m_binStart.capacity() * sizeof(uint32_t) +
                                             m_binTets.capacity() * sizeof(uint32_t) +
                                             m_binBoxes.capacity() * sizeof(Box)}};
  m_stats.buildSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Footprint ProjectionSource::footprint(uint32_t tet) const {
  const Tet& t = m_mesh.tets()[tet];
  const ScreenPoint s[4] = {m_screen[t[0]], m_screen[t[1]], m_screen[t[2]], m_screen[t[3]]};
  const double minDepth = std::min({s[0].depth, s[1].depth, s[2].depth, s[3].depth});
  const double maxDepth = std::max({s[0].depth, s[1].depth, s[2].depth, s[3].depth});
  if (!(maxDepth > m_nearDepth)) return Footprint{};  // wholly behind the camera
  if (minDepth >= m_nearDepth) {
    return classifyFootprint({glm::dvec2(s[0].px, s[0].py), glm::dvec2(s[1].px, s[1].py),
                              glm::dvec2(s[2].px, s[2].py), glm::dvec2(s[3].px, s[3].py)});
  }
  // The tet crosses the near plane (camera inside or beside it): keep the vertices in
  // front and the points where its six edges cross the plane, then take their hull.
  const auto p = m_mesh.tetPoints(tet);
  glm::dvec2 pts[8];
  int n = 0;
  for (int i = 0; i < 4; ++i)
    if (s[i].depth >= m_nearDepth) pts[n++] = {s[i].px, s[i].py};
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      if ((s[i].depth < m_nearDepth) == (s[j].depth < m_nearDepth)) continue;
      const double w = (m_nearDepth - s[i].depth) / (s[j].depth - s[i].depth);
      const ScreenPoint c = m_camera.project(p[i] + w * (p[j] - p[i]));
      if (n < 8) pts[n++] = {c.px, c.py};
    }
  }
  return hullFootprint(pts, n);
}

void ProjectionSource::tileSegments(const TileRect& tile,
                                    std::vector<std::vector<Segment>>& out) const {
  for (int i = 0; i < tile.pixelCount(); ++i) out[i].clear();
  // Per-thread scratch: the tile's pixel rays, computed once rather than once per tet.
  thread_local std::vector<Ray> rays;
  rays.resize(size_t(tile.pixelCount()));
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      rays[size_t(y - tile.y0) * tile.width() + (x - tile.x0)] = m_camera.pixelRay(x, y);
  const int tx = tile.x0 / kTileSize;
  const int ty = tile.y0 / kTileSize;
  // A tile of the caller need not be one of ours (e.g. a single pixel): walk every bin it
  // overlaps, and keep a tet once per pixel by only handling it in the bin that holds the
  // pixel.
  const int tx1 = (tile.x1 - 1) / kTileSize;
  const int ty1 = (tile.y1 - 1) / kTileSize;
  for (int by = ty; by <= ty1; ++by) {
    for (int bx = tx; bx <= tx1; ++bx) {
      const size_t bin = size_t(by) * m_tilesX + bx;
      const int binX0 = std::max(tile.x0, bx * kTileSize);
      const int binY0 = std::max(tile.y0, by * kTileSize);
      const int binX1 = std::min(tile.x1, (bx + 1) * kTileSize);
      const int binY1 = std::min(tile.y1, (by + 1) * kTileSize);
      for (uint32_t slot = m_binStart[bin]; slot < m_binStart[bin + 1]; ++slot) {
        const uint32_t tet = m_binTets[slot];
        const Box& b = m_binBoxes[slot];
        const int x0 = std::max(b.x0, binX0), x1 = std::min(b.x1 + 1, binX1);
        const int y0 = std::max(b.y0, binY0), y1 = std::min(b.y1 + 1, binY1);
        if (x0 >= x1 || y0 >= y1) continue;
        const Footprint f = footprint(tet);
        const double tol = coverTolerance(f);
        for (int y = y0; y < y1; ++y) {
          for (int x = x0; x < x1; ++x) {
            if (!footprintCovers(f, glm::dvec2(x + 0.5, y + 0.5), tol)) continue;
            const size_t pixel = size_t(y - tile.y0) * tile.width() + (x - tile.x0);
            if (auto seg = crossTet(m_mesh, tet, rays[pixel])) out[pixel].push_back(*seg);
          }
        }
      }
    }
  }
}

}  // namespace tet
