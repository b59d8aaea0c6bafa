// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "mesh/fresh_memory.h"
#include "render/entry_bvh.h"
#include "render/exact_integrator.h"
#include "render/segment_source.h"
#include "render/walk_mesh.h"

namespace tet {

/// The fast path (`--backend walk`): each ray walks from tet to tet through shared faces,
/// in front-to-back order, and hands every segment straight to the compositor, so that
/// nothing past early termination is ever computed (Garrity 1990; Marmitt & Slusallek 2006;
/// Aman, Demirci & Güdükbay 2022).
///
/// The segments of the other backends within the walk's accuracy contract (README, "The
/// walk's accuracy contract"): a step is decided in the ray's shear frame by exact 2D
/// orientation signs on the one new vertex (walk_source.cpp says how), so t telescopes from
/// one tet to the next; the entry and the last exit of each run through the mesh come from
/// the double-precision face planes that crossTet() uses. Where the fast step cannot decide
/// (a face with no projected area, a flipped projection, boundary and non-manifold faces)
/// the double path tests every tet around the vertices of the current one and goes on with
/// those the ray crosses next, in (entry, tet) order; when none is there the ray has left
/// the mesh (or a hole) and the entry BVH finds where it comes back in. The walk position
/// only moves forward, and a tet taken recently is never taken again, so no segment is
/// counted twice and no ray loops; a step bound per ray guards the rest. A camera inside
/// the mesh starts in the tets that hold the eye, found once per view by walking a ray from
/// outside to the eye (point location).
///
/// Empty space costs little: only tets visible under the transfer function are integrated.
/// Where the next tet is invisible the walk goes on through it, integrating nothing, for up
/// to 32 tets (a step costs a few percent of an entry query); where the gap is longer, or
/// there is no next tet, the ray has left the visible region, and an EntryBvh — built per
/// transfer function, with the one-word-per-tet visibility flags — finds where it comes back
/// in: first the region's boundary faces as float triangles (the face met first, taken when
/// the double planes of the tet behind it confirm a clean entry through it), else the boxes
/// of the visible tets that touch the boundary, each candidate clipped in double. A traced
/// pixel's ray ends at pixelExit(), past which it can cross no boundary face: the last
/// query of most rays, which would find nothing, is never asked.
class WalkSource final : public RaySegmentSource {
 public:
  /// `walk` may be shared between views; the mesh and transfer function must outlive it.
  WalkSource(std::shared_ptr<const WalkMesh> walk, const Camera& camera, const TransferFunction& tf,
             const SourceOptions& options);
  /// Another view of `sameTf`'s mesh under the same transfer function and culling: shares
  /// its per-transfer-function part (the visibility flags and the entry BVH, most of the
  /// build time) and redoes only the per-view part (the tets that hold the eye). For an
  /// interactive viewer, where the camera moves far more often than the transfer function.
  WalkSource(const WalkSource& sameTf, const Camera& camera);
  ~WalkSource() override;
  WalkSource(const WalkSource&) = delete;
  WalkSource& operator=(const WalkSource&) = delete;

  const char* name() const override { return "walk"; }
  /// Every visible segment of `ray`, front to back.
  void raySegments(const Ray& ray, std::vector<Segment>& out) const override;
  void traceTile(const TileRect& tile, const Integrator& integrator, double termination,
                 Image& image, TraceScratch& scratch, TraceCounts& counts) const override;
  const SourceStats& stats() const override { return m_stats; }

  /// Tets whose closure may hold point `q` (empty when q lies outside the mesh): the
  /// point location the walk starts a camera inside the mesh with.
  std::vector<uint32_t> locate(const glm::dvec3& q) const;

  /// Most tets one ray may step through before the walk gives up on it.
  uint64_t stepBound() const { return m_stepBound; }

  /// Beyond this ray parameter the ray through the centre of pixel (x, y) enters no visible
  /// tet: the largest distance (along the ray) of a vertex of any boundary face of the
  /// visible region whose screen footprint, widened by a pixel, meets the pixel's tile of
  /// kExitTile² pixels, plus a margin; −∞ where no face does, +∞ for every pixel when the
  /// view cannot bound it (a face at or behind the eye's plane: the eye in or near the
  /// region). Per view; the walk ends a ray there instead of asking the entry BVH.
  double pixelExit(int x, int y) const;
  static constexpr int kExitTile = 8;

 private:
  struct Walker;
  /// What depends on the mesh and the transfer function only.
  struct Visibility {
    UninitVector<uint16_t> flags;  // per tet: face-order code, visible, flat
    // Per tet, for the packet kernels: what lies behind each face (walk_packet::Mesh).
    UninitVector<uint8_t> faceAhead;  // empty when no packet kernel runs
    std::unique_ptr<EntryBvh> entry;
    Bounds entryBounds;  // the box of the entry tets' vertices: the visible region's box
  };
  void startView(const Camera& camera);
  void buildTileExits(const Camera& camera);
  /// Where the ray through pixel (x, y) is done with the visible region: the lesser of its
  /// exit from the region's box and pixelExit(); −∞ when it crosses nothing visible. Makes
  /// `ray` only when the pixel's tile has a boundary face (else it is background at once).
  double pixelRayExit(int x, int y, Ray& ray) const;
  /// traceTile() with rays in flight eight to a packet (the AVX-512 or AVX2 packet
  /// kernel), for each alternative of Integrator.
  template <class Integ>
  void tracePackets(const TileRect& tile, const Integ& integ, double termination, Image& image,
                    TraceCounts& counts) const;
  /// locate() in the walk's own numbering (WalkMesh::meshTet()).
  std::vector<uint32_t> locateLocal(const glm::dvec3& q) const;
  std::shared_ptr<const WalkMesh> m_walk;
  std::shared_ptr<const Visibility> m_visibility;
  const uint16_t* m_flags = nullptr;  // m_visibility->flags
  const EntryBvh* m_entry = nullptr;  // m_visibility->entry
  const Bounds* m_entryBounds = nullptr;  // m_visibility->entryBounds
  bool m_sharedOrigin = false;        // perspective: every ray starts at the eye
  std::vector<double> m_tileExit;     // pixelExit() per tile, row-major; empty: +∞
  int m_tileColumns = 0;
  std::vector<uint32_t> m_eyeTets;    // ... and these (local) tets may hold it
  uint64_t m_stepBound = 0;
  bool m_packets = false;  // traceTile() runs a packet kernel ...
  bool m_wide = false;     // ... AVX-512's (else AVX2's)
  SourceStats m_stats;
};

}  // namespace tet
