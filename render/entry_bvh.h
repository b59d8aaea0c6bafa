// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "mesh/tet_mesh.h"
#include "render/ray.h"

namespace tet {

/// First hit for the neighbour walk: an Embree BVH over the boxes of the tets where a ray
/// can enter the mesh (those touching its boundary), so that a ray coming from outside, or
/// leaving a non-convex mesh, finds the tet it enters next. Consecutive tets of the list
/// whose boxes lie close share one box in Embree (groupCount()): its build is per box.
///
/// Embree only prunes: every box is widened by a bound on the gap between Embree's float
/// ray and the double ray, and the caller's double-precision test decides (the same
/// crossTet() rules as every backend), so no entry is lost to rounding. Boxes are stored
/// relative to the centre of the mesh's bounds, which keeps float precision tied to the
/// mesh's size, not to its distance from the origin. Built once per mesh; immutable and
/// safe to query from many threads. Embree headers appear only in bvh_source.cpp.
///
/// Beside the boxes, the faces through which a ray comes into the region — its boundary —
/// as float triangles in Embree's own closest-hit BVH (robust mode): a query there costs a
/// fraction of one over the boxes, but its answer is a float one, so it is a hint that the
/// caller confirms in double and, where it cannot, asks the boxes (firstFace()).
class EntryBvh {
 public:
  /// The caller's test of candidate `tet`: returns the ray parameter beyond which no
  /// better candidate can lie (the entry of the best segment so far), +∞ to go on.
  using Test = double (*)(void* user, uint32_t tet);
  /// Face `face` (the one opposite vertex `face`) of mesh tet `tet`, which lies behind it.
  struct Face {
    uint32_t tet = 0;
    uint32_t face = 0;
  };

  /// Indexes `tets` of `mesh` by their boxes and `faces` as triangles. Throws
  /// std::runtime_error with Embree's message if it fails.
  EntryBvh(const TetMesh& mesh, std::vector<uint32_t> tets, std::vector<Face> faces = {});
  ~EntryBvh();
  EntryBvh(const EntryBvh&) = delete;
  EntryBvh& operator=(const EntryBvh&) = delete;

  /// Calls `test` for every indexed tet whose widened box the ray meets within
  /// [tStart, tEnd], in roughly front-to-back order, skipping boxes beyond the parameter
  /// the last call returned (Embree traverses the groups' boxes, groupCount(), each the
  /// union of its tets' boxes; a group met, its tets' own boxes are tested in double).
  void query(const Ray& ray, double tStart, double tEnd, Test test, void* user) const;

  /// The face the float ray meets first from a little before tStart (so that a face at
  /// tStart itself is met), among those it meets from the front (entering the tet behind);
  /// false when it meets none or there are no faces. A hint, decided in float.
  bool firstFace(const Ray& ray, double tStart, Face& hit) const;

  size_t tetCount() const { return m_tets.size(); }
  /// How many boxes the BVH holds: runs of up to eight consecutive tets of the list whose
  /// boxes lie close together share one (the union of theirs).
  size_t groupCount() const { return m_groups.empty() ? 0 : m_groups.size() - 1; }
  size_t faceCount() const;
  /// The faces it holds as triangles (empty without faces).
  const std::vector<Face>& faces() const;
  /// Their corners, three per face in faces()'s order, as indices into cornerVertices():
  /// the mesh vertices the faces use, each once.
  const std::vector<uint32_t>& faceCorners() const;
  const std::vector<uint32_t>& cornerVertices() const;
  uint64_t memoryBytes() const;

 private:
  struct Embree;
  struct Triangles;
  // The ray clipped to the padded bounds: false when it misses them; else [tStart, tEnd]
  // narrowed to them and the float ray's origin at tStart.
  bool clipToBounds(const Ray& ray, double& tStart, double& tEnd) const;
  // Gives each tet its widened float box (m_boxes), splits m_tets into the groups
  // (m_groups) and gives each group's box, the union of its tets', in `boxes`.
  void groupTets(const TetMesh& mesh, std::vector<float>& boxes);
  std::vector<uint32_t> m_tets;
  std::vector<uint32_t> m_groups;  // group g: m_tets[m_groups[g] .. m_groups[g + 1])
  std::vector<float> m_boxes;      // per tet of m_tets: its widened box, lower x, y, z, upper
  glm::dvec3 m_centre{0.0};
  glm::dvec3 m_lo{0.0}, m_hi{0.0};  // the mesh's bounds, relative to m_centre
  double m_padding = 0.0;
  std::unique_ptr<Embree> m_embree;
  std::unique_ptr<Triangles> m_triangles;  // null without faces
};

}  // namespace tet
