// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mesh/exact_intersection.h"
#include "mesh/tet_mesh.h"
#include "render/camera.h"
#include "render/ray.h"
#include "render/segment_source.h"

// The segment checks: backends' segment sets compared with each other and with the
// exhaustive exact reference, every disagreement settled by the exact ray-tet test of the
// mesh layer (mesh/exact_intersection.h, CGAL behind it). `tetrender compare`, the viewer's
// pixel inspector and the tests run them.

namespace tet {

/// One tet that some backends found on a pixel's ray and others did not, settled by the
/// exact intersection.
struct SegmentDisagreement {
  int x = 0, y = 0;
  uint32_t tet = 0;
  uint32_t foundBy = 0;         ///< bit k set: backend k found it
  std::vector<double> lengths;  ///< per backend: the segment length it reported (0 if absent)
  ExactTetIntersection exact;   ///< the referee's verdict for this ray and tet
  /// Class "rounding": a zero-length touch (the ray within a face or along an edge, the
  /// grazing limit), or every length involved (exact and reported) within roundingBound():
  /// a decision at an edge or vertex within rounding. Else "real".
  bool rounding = false;
  /// The exact segment length in world units: |dir|·(tExit − tEnter) for a segment,
  /// 0 for a touch or a miss.
  double exactLength() const { return exact.crosses() ? exact.tLength : 0.0; }
};

/// What comparing the segment sets of several backends found, pixel by pixel.
struct SegmentComparison {
  std::vector<std::string> backends;
  uint64_t pixels = 0;
  uint64_t pixelsWithDisagreement = 0;
  uint64_t disagreements = 0;          ///< (pixel, tet) pairs not found by every backend
  uint64_t zeroLengthTouches = 0;      ///< ... of which the exact test says: touch, no volume
  uint64_t roundingDisagreements = 0;  ///< ... of class "rounding" (see SegmentDisagreement)
  uint64_t realDisagreements = 0;      ///< ... of class "real": the goal is none
  /// Per backend: real segments (exact: positive length) it did not report, and their
  /// total exact length.
  std::vector<uint64_t> missedCount;
  std::vector<double> missedLength;
  std::vector<double> missedMaxLength;
  /// Per backend: segments it reported where the exact test says the ray misses the tet.
  std::vector<uint64_t> spuriousCount;
  std::vector<double> spuriousLength;
  /// Over the segments every backend reported: the largest |length difference| relative to
  /// max(1, length).
  double maxCommonLengthDifference = 0.0;
  uint64_t commonSegments = 0;
  /// The first disagreements in pixel order (row by row, then tet), at most the cap given.
  std::vector<SegmentDisagreement> listed;

  /// True when no disagreement is of class "real".
  bool agrees() const;
  /// "projection missed N segments of total length L; bvh missed M of length K; zero-length
  /// touches: Z".
  std::string summary() const;
};

/// The walk's accuracy contract's rounding bound for a segment of `tet` on `ray` (README
/// "The walk's accuracy contract"): 16·ε·(R + L)/max(g, 10⁻³), ε = 2⁻⁵³, R the radius of
/// the mesh's box, L the ray's length through the mesh (`chord`), g the smallest |n̂·d| over
/// the tet's faces (a side decided wrongly within δ of an edge gives a segment up to δ/g
/// long). A disagreement no longer than this is of class "rounding".
double roundingBound(const TetMesh& mesh, const Ray& ray, uint32_t tet, double chord);

/// Compares the per-pixel segment sets of `sources` (all built for `camera`) over the whole
/// image, tile by tile on the renderer's tile loop (forEachTile(); memory is bounded by the
/// tiles in flight), and settles every disagreement with intersectTetExact(). Lists at most
/// `maxListed`.
SegmentComparison compareSegments(const TetMesh& mesh, const Camera& camera,
                                    const std::vector<const SegmentSource*>& sources,
                                    size_t maxListed);

/// The same restricted to the pixels of `rect` (e.g. one pixel for --pixel).
SegmentComparison compareSegments(const TetMesh& mesh, const Camera& camera,
                                    const std::vector<const SegmentSource*>& sources,
                                    size_t maxListed, const TileRect& rect);

/// The exhaustive reference for one ray: every tet of `tets` that the exact test says the
/// ray crosses (positive length), with its exact verdict. Brute force over all of `tets`.
std::vector<std::pair<uint32_t, ExactTetIntersection>> exactSegments(
    const TetMesh& mesh, const std::vector<uint32_t>& tets, const Ray& ray);

/// Every backend checked against the exhaustive exact reference (exactSegments() over all
/// contributing tets) on a sample of pixels: catches a segment that every backend misses,
/// which comparing backends with each other cannot.
struct ReferenceCheck {
  uint64_t pixels = 0;          ///< pixels sampled
  uint64_t exactSegments = 0;  ///< segments of positive length the reference found
  double exactLength = 0.0;
  std::vector<uint64_t> missedCount;  ///< per backend: reference segments it did not report
  std::vector<double> missedLength;
  std::vector<uint64_t> missedRounding;  ///< ... of them within roundingBound()
  std::vector<uint64_t> extraCount;      ///< per backend: reported, but not a reference segment
  std::vector<uint64_t> extraTouches;    ///< ... of which the exact test says: a touch
  std::vector<uint64_t> extraRounding;   ///< ... the others within roundingBound()
  int stride = 0;                        ///< the sampling stride it was run with
  uint64_t contributingTets = 0;         ///< the tets the reference goes through on every ray
  double seconds = 0.0;                  ///< the check's wall time
  bool agrees() const;
};

/// Samples pixel (x, y) with x ≡ y ≡ stride/2 (mod stride), tile by tile on the renderer's
/// tile loop.
ReferenceCheck referenceCheck(const TetMesh& mesh, const Camera& camera,
                              const std::vector<uint32_t>& tets,
                              const std::vector<const SegmentSource*>& sources, int stride);

}  // namespace tet
