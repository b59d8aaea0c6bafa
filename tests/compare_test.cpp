// SPDX-License-Identifier: AGPL-3.0-or-later
// The backend comparison behind `tetrender compare`: disagreements are found, settled by the
// exact intersection and added up correctly. Checked with deliberately broken backends whose
// losses are known, and on the command line.
#include "tetrender/compare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mesh/grid.h"
#include "test_paths.h"

namespace tet {
namespace {

TetMesh gridMesh(GridSplit split, uint32_t n = 5) {
  const GridDims dims{n, n, n};
  auto points = regularGridPoints(dims, {0, 0, 0}, {1, 1, 1});
  std::vector<double> scalars;
  for (const auto& p : points)
    scalars.push_back(std::fmod(0.13 * p.x + 0.29 * p.y + 0.07 * p.z, 1.0));
  return gridToTetMesh(dims, std::move(points), std::move(scalars), split);
}

TransferFunction visible() {
  return TransferFunction({{0.0, {1, 1, 1}}, {1.0, {1, 0, 0}}}, {{0.0, 0.5}, {1.0, 0.5}});
}

Camera obliqueCamera(double fovDeg = 40.0) {
  CameraSpec spec;
  spec.eye = {9.0, 7.5, 11.0};
  spec.target = {2.0, 2.1, 1.9};
  spec.fovDeg = fovDeg;
  spec.width = 27;
  spec.height = 21;
  return Camera(spec);
}

// A broken backend: forwards another's segments, minus (or plus) something known.
class AlteredSource final : public SegmentSource {
 public:
  enum class Change { kDropLongest, kDropAll, kAddFalse };
  AlteredSource(const SegmentSource& inner, Change change, uint32_t falseTet = 0)
      : m_inner(inner), m_change(change), m_falseTet(falseTet) {}
  const char* name() const override { return "altered"; }
  const SourceStats& stats() const override { return m_inner.stats(); }
  void tileSegments(const TileRect& tile, std::vector<std::vector<Segment>>& out) const override {
    m_inner.tileSegments(tile, out);
    for (int i = 0; i < tile.pixelCount(); ++i) {
      auto& list = out[i];
      if (m_change == Change::kDropAll) list.clear();
      if (m_change == Change::kAddFalse) list.push_back(Segment{m_falseTet, 1.0, 2.0, 0.0, 0.0});
      if (m_change == Change::kDropLongest && !list.empty()) {
        auto longest = std::max_element(list.begin(), list.end(),
                                        [](auto& a, auto& b) { return a.length() < b.length(); });
        list.erase(longest);
      }
    }
  }

 private:
  const SegmentSource& m_inner;
  Change m_change;
  uint32_t m_falseTet;
};

// Per pixel, the longest segment of `source`: what kDropLongest loses.
std::pair<uint64_t, double> longestPerPixel(const SegmentSource& source, const Camera& camera) {
  uint64_t count = 0;
  double length = 0.0;
  std::vector<std::vector<Segment>> one(1);
  for (int y = 0; y < camera.height(); ++y) {
    for (int x = 0; x < camera.width(); ++x) {
      source.tileSegments(TileRect{x, y, x + 1, y + 1}, one);
      double longest = 0.0;
      for (const Segment& s : one[0]) longest = std::max(longest, s.length());
      if (!one[0].empty()) ++count, length += longest;
    }
  }
  return {count, length};
}

TEST(CompareSegments, RealBackendsAgreeOnEverySegment) {
  const TetMesh mesh = gridMesh(GridSplit::kAlt5);
  const Camera camera = obliqueCamera();
  const TransferFunction tf = visible();
  const auto proj = makeSegmentSource(BackendKind::kProjection, mesh, camera, tf);
  const auto bvh = makeSegmentSource(BackendKind::kBvh, mesh, camera, tf);
  const auto c = compareSegments(mesh, camera, {proj.get(), bvh.get()}, 10);
  EXPECT_TRUE(c.agrees()) << c.summary();
  EXPECT_EQ(c.disagreements, 0u);
  EXPECT_EQ(c.pixels, uint64_t(camera.width()) * camera.height());
  EXPECT_GT(c.commonSegments, c.pixels);
  EXPECT_EQ(c.maxCommonLengthDifference, 0.0);  // the same crossTet: bit for bit
}

TEST(CompareSegments, DroppedSegmentsAreMissedWithTheirExactLength) {
  const TetMesh mesh = gridMesh(GridSplit::kKuhn6);
  const Camera camera = obliqueCamera();
  const TransferFunction tf = visible();
  const auto proj = makeSegmentSource(BackendKind::kProjection, mesh, camera, tf);
  const AlteredSource lossy(*proj, AlteredSource::Change::kDropLongest);
  const auto [count, length] = longestPerPixel(*proj, camera);
  ASSERT_GT(count, 100u);
  const auto c = compareSegments(mesh, camera, {proj.get(), &lossy}, 5);
  EXPECT_FALSE(c.agrees());
  EXPECT_EQ(c.missedCount[0], 0u);
  EXPECT_EQ(c.missedCount[1], count);
  EXPECT_NEAR(c.missedLength[1], length, 1e-9 * length);
  EXPECT_EQ(c.spuriousCount[0] + c.spuriousCount[1], 0u);
  EXPECT_EQ(c.zeroLengthTouches, 0u);
  EXPECT_EQ(c.pixelsWithDisagreement, count);
  ASSERT_EQ(c.listed.size(), 5u);  // capped, the first in pixel order
  for (size_t i = 1; i < c.listed.size(); ++i)
    EXPECT_TRUE(c.listed[i - 1].y < c.listed[i].y ||
                (c.listed[i - 1].y == c.listed[i].y && c.listed[i - 1].x <= c.listed[i].x));
  EXPECT_EQ(c.listed[0].foundBy, 1u);
  EXPECT_NE(c.summary().find("altered missed " + std::to_string(count)), std::string::npos);
  // The exhaustive reference sees the same losses on its sample, and none for projection.
  std::vector<uint32_t> all(mesh.tetCount());
  for (uint32_t t = 0; t < all.size(); ++t) all[t] = t;
  const auto ref = referenceCheck(mesh, camera, all, {proj.get(), &lossy}, 4);
  EXPECT_EQ(ref.missedCount[0], 0u);
  EXPECT_EQ(ref.extraCount[0], 0u);
  EXPECT_GT(ref.missedCount[1], 0u);
  EXPECT_LE(ref.missedCount[1], ref.pixels);
  EXPECT_FALSE(ref.agrees());
}

TEST(CompareSegments, CrossingOfATetTheRayMissesIsFalse) {
  const TetMesh mesh = gridMesh(GridSplit::kAlt5);
  const Camera camera = obliqueCamera(8.0);  // narrow: some tets are out of view
  const TransferFunction tf = visible();
  const auto bvh = makeSegmentSource(BackendKind::kBvh, mesh, camera, tf);
  // A tet no pixel ray of this camera meets, by the exact test.
  uint32_t hidden = 0;
  bool hiddenFound = false;
  for (uint32_t t = 0; t < mesh.tetCount(); ++t) {
    bool crossed = false;
    for (int y = 0; y < camera.height() && !crossed; ++y)
      for (int x = 0; x < camera.width() && !crossed; ++x) {
        const Ray r = camera.pixelRay(x, y);
        crossed =
            intersectTetExact(r.origin, r.dir, mesh.tetPoints(t)).contact != ExactContact::kMisses;
      }
    if (!crossed) {
      hidden = t, hiddenFound = true;
      break;
    }
  }
  ASSERT_TRUE(hiddenFound);
  const AlteredSource liar(*bvh, AlteredSource::Change::kAddFalse, hidden);
  const auto c = compareSegments(mesh, camera, {bvh.get(), &liar}, 0);
  EXPECT_EQ(c.spuriousCount[1], c.pixels);
  EXPECT_DOUBLE_EQ(c.spuriousLength[1], double(c.pixels));  // each false segment has length 1
  EXPECT_EQ(c.missedCount[0] + c.missedCount[1], 0u);
  EXPECT_TRUE(c.listed.empty());
  EXPECT_FALSE(c.agrees());
}

TEST(CompareSegments, RayWithinFacesGivesOnlyZeroLengthTouches) {
  // An orthographic 1×1 camera looking along +z at x = 2, y = 1.3: the ray runs inside the
  // cell faces of plane x = 2, crossing no tet's interior. The watertight rule gives each
  // piece to one tet; a backend that reports nothing disagrees only by touches.
  const TetMesh mesh = gridMesh(GridSplit::kAlt5);
  CameraSpec spec;
  spec.eye = {2.0, 1.3, -1.0};
  spec.target = {2.0, 1.3, 0.0};
  spec.orthographic = true;
  spec.heightWorld = 1.0;
  spec.width = spec.height = 1;
  const Camera camera(spec);
  ASSERT_EQ(camera.pixelRay(0, 0).origin.x, 2.0);
  const TransferFunction tf = visible();
  const auto proj = makeSegmentSource(BackendKind::kProjection, mesh, camera, tf);
  const AlteredSource none(*proj, AlteredSource::Change::kDropAll);
  std::vector<std::vector<Segment>> one(1);
  proj->tileSegments(TileRect{0, 0, 1, 1}, one);
  double total = 0.0;
  for (const Segment& s : one[0]) total += s.length();
  EXPECT_NEAR(total, 4.0, 1e-12);  // the chord through the mesh, counted once
  const auto c = compareSegments(mesh, camera, {proj.get(), &none}, 100);
  EXPECT_EQ(c.disagreements, one[0].size());
  EXPECT_EQ(c.zeroLengthTouches, one[0].size());
  EXPECT_EQ(c.missedCount[1], 0u);
  EXPECT_TRUE(c.agrees());
  for (const auto& d : c.listed) EXPECT_EQ(d.exact.contact, ExactContact::kTouchesFace);
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(CompareCommand, DefaultSceneHasNoDisagreements) {
  const std::string json = testing::TempDir() + "compare_test.json";
  const std::string cmd = std::string(TET_BINARY) +
                          " compare --size 96x80 --reference-stride 12 --quiet --json " + json +
                          " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto report = nlohmann::json::parse(readFile(json));
  EXPECT_EQ(report["width"], 96);
  EXPECT_EQ(report["segment_sets"]["disagreements"], 0);
  EXPECT_TRUE(report["segment_sets"]["agree"].get<bool>());
  EXPECT_TRUE(report["exact_reference"]["agree"].get<bool>());
  EXPECT_GT(report["exact_reference"]["exact_segments"].get<int>(), 0);
  ASSERT_EQ(report["backends"].size(), 3u);
  EXPECT_EQ(report["backends"][1]["backend"], "bvh");
  EXPECT_EQ(report["backends"][2]["backend"], "walk");
  EXPECT_EQ(report["backends"][0]["segments"], report["backends"][1]["segments"]);
  // The walk stops at early termination: it produces at most the others' segments.
  EXPECT_LE(report["backends"][2]["segments"], report["backends"][0]["segments"]);
  EXPECT_LE(report["image_difference"][0]["max_abs"].get<double>(), 1e-5);
  EXPECT_LE(report["image_difference"][1]["max_abs"].get<double>(), 1e-5);
}

// The keys that said "crossing" before issue 21 are still written, for one release, with
// the same values as their new names (docs/conventions.md §8).
TEST(CompareCommand, WritesTheOldCrossingKeysAsAliases) {
  const std::string json = testing::TempDir() + "compare_alias_test.json";
  const std::string pixelJson = testing::TempDir() + "compare_alias_pixel_test.json";
  const std::string compare = std::string(TET_BINARY) + " compare --size 48x40 --quiet ";
  const std::string image = compare + "--reference-stride 12 --json " + json + " > /dev/null";
  const std::string onePixel = compare + "--pixel 24,20 --json " + pixelJson + " > /dev/null";
  ASSERT_EQ(std::system(image.c_str()), 0);
  ASSERT_EQ(std::system(onePixel.c_str()), 0);
  const auto report = nlohmann::json::parse(readFile(json));
  ASSERT_TRUE(report.contains("segment_sets"));
  EXPECT_EQ(report["crossing_sets"], report["segment_sets"]);
  EXPECT_GT(report["segment_sets"]["common_segments"].get<uint64_t>(), 0u);
  EXPECT_EQ(report["segment_sets"]["common_crossings"], report["segment_sets"]["common_segments"]);
  EXPECT_EQ(report["exact_reference"]["exact_crossings"],
            report["exact_reference"]["exact_segments"]);
  for (const auto& b : report["backends"]) {
    // segments per ray is segments / rays, the old key the same number.
    EXPECT_DOUBLE_EQ(b["segments_per_ray"].get<double>(),
                     b["segments"].get<double>() / b["rays"].get<double>());
    EXPECT_EQ(b["crossings_per_ray"], b["segments_per_ray"]) << b["backend"];
  }
  const auto pixel = nlohmann::json::parse(readFile(pixelJson))["pixel"];
  EXPECT_GT(pixel["exact_segments"].get<uint64_t>(), 0u);
  EXPECT_EQ(pixel["exact_crossings"], pixel["exact_segments"]);
  for (const auto& [name, b] : pixel["backends"].items())
    EXPECT_EQ(b["crossings"], b["segments"]) << name;
}

TEST(CompareCommand, RejectsABackendOptionAndABadPixel) {
  const std::string bin = std::string(TET_BINARY);
  EXPECT_NE(std::system((bin + " compare --backend bvh 2> /dev/null").c_str()), 0);
  EXPECT_NE(std::system((bin + " compare --size 8x8 --pixel 8,0 2> /dev/null").c_str()), 0);
}

}  // namespace
}  // namespace tet
