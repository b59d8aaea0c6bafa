// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <memory>
#include <vector>

#include "render/segment_source.h"
#include "render/view_cull.h"

namespace tet {

/// The Embree 3 backend (`--backend bvh`): a BVH over the bounding box of every tet that can
/// contribute, as one user geometry. Per ray, Embree's traversal reports every tet whose box
/// the ray meets (the intersect callback records it and never commits a hit, so traversal
/// never shortens the ray), and the same crossTet() as the projection backend keeps those the
/// ray really crosses: identical Segment records for the same integrators and compositor.
///
/// Embree traces single-precision rays; every box is widened by a bound on the distance
/// between that float ray and the double-precision pixel ray over the whole scene, so no
/// candidate is lost to rounding (the double-precision crossTet decides). Left out of the
/// BVH: what contributingTets() culls and what tetOutsideView() puts outside the view.
/// Embree headers appear only in bvh_source.cpp.
class BvhSource final : public RaySegmentSource {
 public:
  /// Builds the BVH. Throws std::runtime_error with Embree's message if Embree fails.
  BvhSource(const TetMesh& mesh, const Camera& camera, const TransferFunction& tf,
               const SourceOptions& options);
  ~BvhSource() override;
  BvhSource(const BvhSource&) = delete;
  BvhSource& operator=(const BvhSource&) = delete;

  const char* name() const override { return "bvh"; }
  void raySegments(const Ray& ray, std::vector<Segment>& out) const override;
  const SourceStats& stats() const override { return m_stats; }
  /// The world distance each box was widened by (exposed for tests and reports).
  double boxPadding() const { return m_padding; }

 private:
  struct Embree;  // device and scene handles, behind the pimpl so no Embree header leaks
  const TetMesh& m_mesh;
  std::vector<uint32_t> m_kept;  // BVH primitive id → tet index
  double m_padding = 0.0;
  std::unique_ptr<Embree> m_embree;
  SourceStats m_stats;
};

}  // namespace tet
