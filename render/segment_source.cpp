// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/segment_source.h"

#include <cmath>
#include <stdexcept>

#include "render/embree_source.h"
#include "render/projection_source.h"
#include "render/ray_tet.h"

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

std::optional<BackendKind> parseBackendKind(std::string_view name) {
  if (name == "projection") return BackendKind::kProjection;
  if (name == "bvh") return BackendKind::kBvh;
  if (name == "walk") return BackendKind::kWalk;
  return std::nullopt;
}

const char* backendName(BackendKind kind) {
  switch (kind) {
    case BackendKind::kProjection:
      return "projection";
    case BackendKind::kBvh:
      return "bvh";
    case BackendKind::kWalk:
      return "walk";
  }
  return "?";
}

std::unique_ptr<SegmentSource> makeSegmentSource(BackendKind kind, const TetMesh& mesh,
                                                 const Camera& camera, const TransferFunction& tf,
                                                 const SourceOptions& options) {
  switch (kind) {
    case BackendKind::kProjection:
      return std::make_unique<ProjectionSource>(mesh, camera, tf, options);
    case BackendKind::kBvh:
      return std::make_unique<EmbreeSource>(mesh, camera, tf, options);
    default:
      break;
  }
  throw BackendUnavailable(std::string("backend '") + backendName(kind) +
                              "' is not available in this build");
}

std::vector<uint32_t> contributingTets(const TetMesh& mesh, const TransferFunction& tf, bool cull,
                                       SourceStats& stats) {
  std::vector<uint32_t> kept;
  kept.reserve(mesh.tetCount());
  stats.tetsTotal = mesh.tetCount();
  const auto& positions = mesh.positions();
  for (uint32_t i = 0; i < mesh.tetCount(); ++i) {
    if (!cull) {
      kept.push_back(i);
      continue;
    }
    const Tet& t = mesh.tets()[i];
    if (!(orient3d(positions[t[0]], positions[t[1]], positions[t[2]], positions[t[3]]) > 0.0)) {
      ++stats.tetsCulledDegenerate;
      continue;
    }
    const auto s = mesh.tetScalars(i);
    if (!std::isfinite(s[0] + s[1] + s[2] + s[3])) {
      ++stats.tetsCulledOpacity;
      continue;
    }
    const double lo = std::min(std::min(s[0], s[1]), std::min(s[2], s[3]));
    const double hi = std::max(std::max(s[0], s[1]), std::max(s[2], s[3]));
    if (!(tf.maxOpacity(lo, hi) > 0.0)) {
      ++stats.tetsCulledOpacity;
      continue;
    }
    kept.push_back(i);
  }
  return kept;
}

std::optional<Segment> crossTet(const TetMesh& mesh, uint32_t tet, const Ray& ray) {
  const auto crossing = intersectTet(ray, mesh.tetPoints(tet), mesh.tets()[tet]);
  if (!crossing) return std::nullopt;
  const auto s = mesh.tetScalars(tet);
  return Segment{tet, crossing->tEnter, crossing->tExit, interpolateScalar(crossing->baryEnter, s),
                 interpolateScalar(crossing->baryExit, s)};
}

}  // namespace tet
