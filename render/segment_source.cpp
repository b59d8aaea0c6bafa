// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/segment_source.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "render/compositor.h"
#include "render/bvh_source.h"
#include "render/projection_source.h"
#include "render/ray_tet.h"
#include "render/walk_mesh.h"
#include "render/walk_source.h"

namespace tet {

void RaySegmentSource::tileSegments(const TileRect& tile,
                                    std::vector<std::vector<Segment>>& out) const {
  for (int y = tile.y0; y < tile.y1; ++y) {
    for (int x = tile.x0; x < tile.x1; ++x) {
      auto& list = out[size_t(y - tile.y0) * tile.width() + (x - tile.x0)];
      list.clear();
      raySegments(m_camera.pixelRay(x, y), list);
    }
  }
}

void SegmentSource::traceTile(const TileRect& tile, const Integrator& integrator,
                              double termination, Image& image, TraceScratch& scratch,
                              TraceCounts& counts) const {
  scratch.lists.resize(size_t(tile.pixelCount()));
  tileSegments(tile, scratch.lists);
  std::visit(
      [&](const auto& integ) {
        for (int y = tile.y0; y < tile.y1; ++y) {
          for (int x = tile.x0; x < tile.x1; ++x) {
            auto& segs = scratch.lists[size_t(y - tile.y0) * tile.width() + (x - tile.x0)];
            // Seed paper §2.5: sort by distance, then composite front to back (§2.6).
            std::sort(segs.begin(), segs.end(), segmentBefore);
            Compositor compositor(integ, termination);
            for (const Segment& seg : segs)
              if (!compositor.add(seg)) break;
            compositor.store(image.pixel(x, y));
            counts.segments += segs.size();
            counts.integrated += compositor.integrated();
          }
        }
      },
      integrator);
}

std::unique_ptr<SegmentSource> makeSegmentSource(BackendKind kind, const TetMesh& mesh,
                                                 const Camera& camera, const TransferFunction& tf,
                                                 const SourceOptions& options) {
  switch (kind) {
    case BackendKind::kProjection:
      return std::make_unique<ProjectionSource>(mesh, camera, tf, options);
    case BackendKind::kBvh:
      return std::make_unique<BvhSource>(mesh, camera, tf, options);
    case BackendKind::kWalk: {
      auto walk = options.walkMesh;
      if (!walk || &walk->mesh() != &mesh) walk = std::make_shared<WalkMesh>(mesh);
      return std::make_unique<WalkSource>(std::move(walk), camera, tf, options);
    }
  }
  throw std::logic_error("makeSegmentSource: no backend " + std::to_string(int(kind)));
}

std::optional<Segment> crossTet(const TetMesh& mesh, uint32_t tet, const Ray& ray) {
  const auto crossing = intersectTet(ray, mesh.tetPoints(tet), mesh.tets()[tet]);
  if (!crossing) return std::nullopt;
  const auto s = mesh.tetScalars(tet);
  return Segment{tet, crossing->tEnter, crossing->tExit, interpolateScalar(crossing->baryEnter, s),
                 interpolateScalar(crossing->baryExit, s)};
}

}  // namespace tet
