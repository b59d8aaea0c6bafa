// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <vector>

#include "render/footprint.h"
#include "render/segment_source.h"

namespace tet {

/// The seed paper's backend (§2.2–2.3): every vertex is projected to the screen, each
/// tet's footprint (triangle or quadrilateral) is rasterised into per-pixel lists, and
/// each listed tet is intersected with the pixel's ray.
///
/// Memory stays bounded for any image size: tets are first binned by the 16×16 tiles
/// their footprint's bounding box overlaps (one index per tet and tile), and per-pixel
/// lists exist only for the tile being traced, in the tracing thread's scratch. Tets
/// behind the camera or off-screen never enter a bin. Tets that cross the camera's plane
/// (a camera inside the mesh) are clipped to the part in front of it before projection.
class ProjectionSource final : public SegmentSource {
 public:
  static constexpr int kTileSize = 16;

  ProjectionSource(const TetMesh& mesh, const Camera& camera, const TransferFunction& tf,
                   const SourceOptions& options);
  const char* name() const override { return "projection"; }
  void tileSegments(const TileRect& tile, std::vector<std::vector<Segment>>& out) const override;
  const SourceStats& stats() const override { return m_stats; }

  /// The footprint of tet `tet` as this backend rasterises it (exposed for tests).
  Footprint footprint(uint32_t tet) const;

 private:
  struct Box {
    int x0, y0, x1, y1;  // inclusive pixel range
  };

  const TetMesh& m_mesh;
  Camera m_camera;
  double m_nearDepth = 0.0;           // perspective: depth below which points are clipped
  std::vector<ScreenPoint> m_screen;  // per vertex
  std::vector<uint32_t> m_binStart;   // per tile, CSR offsets into m_binTets
  std::vector<uint32_t> m_binTets;    // tet indices
  std::vector<Box> m_binBoxes;        // the tet's pixel box, parallel to m_binTets
  int m_tilesX = 0;
  int m_tilesY = 0;
  SourceStats m_stats;
};

}  // namespace tet
