// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/segment_checks.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "render/renderer.h"

namespace tet {
namespace {

struct Found {
  uint32_t tet;
  uint32_t backend;
  double length;
};

// One worker's buffers, a cache line apart from the next worker's.
struct alignas(64) Scratch {
  std::vector<std::vector<std::vector<Segment>>> lists;  // per backend, per tile pixel
  std::vector<Found> found;
};

void resetCounts(SegmentComparison& c, size_t k) {
  c.missedCount.assign(k, 0);
  c.missedLength.assign(k, 0.0);
  c.missedMaxLength.assign(k, 0.0);
  c.spuriousCount.assign(k, 0);
  c.spuriousLength.assign(k, 0.0);
}

// Merges one pixel's lists of every backend: tets found by all are compared by length, the
// others are disagreements for the exact referee.
bool pixelOrder(const SegmentDisagreement& a, const SegmentDisagreement& b) {
  return a.y != b.y ? a.y < b.y : a.x != b.x ? a.x < b.x : a.tet < b.tet;
}

// Keeps the first `n` in pixel order (called once a list holds over 2n).
void keepFirst(std::vector<SegmentDisagreement>& list, size_t n) {
  std::sort(list.begin(), list.end(), pixelOrder);
  if (list.size() > n) list.resize(n);
}

}  // namespace

double roundingBound(const TetMesh& mesh, const Ray& ray, uint32_t tet, double chord) {
  const double base = 16.0 * 0x1p-53 * (0.5 * mesh.bounds().diagonal() + chord);
  // A side decided wrongly within δ of an edge gives a segment up to δ/|n̂·d| long, n̂ the
  // unit normal of the face the ray grazes.
  const auto p = mesh.tetPoints(tet);
  double graze = 1.0;
  for (int i = 0; i < 4; ++i) {
    const glm::dvec3& a = p[(i + 1) % 4];
    const glm::dvec3 n = glm::cross(p[(i + 2) % 4] - a, p[(i + 3) % 4] - a);
    const double len = glm::length(n);
    if (len > 0.0) graze = std::min(graze, std::abs(glm::dot(n, ray.dir)) / len);
  }
  return base / std::max(graze, 1e-3);
}

namespace {

void comparePixel(const TetMesh& mesh, const Ray& ray, int x, int y, size_t k, Scratch& s,
                  SegmentComparison& c, size_t maxListed) {
  // L of the rounding bound: the ray's length through the mesh, as the backends saw it.
  double chords[32] = {};
  for (const Found& f : s.found) chords[f.backend] += f.length;
  const double chord = *std::max_element(chords, chords + k);
  std::sort(s.found.begin(), s.found.end(), [](const Found& a, const Found& b) {
    return a.tet < b.tet || (a.tet == b.tet && a.backend < b.backend);
  });
  const uint32_t all = (1u << k) - 1u;
  bool any = false;
  for (size_t i = 0; i < s.found.size();) {
    size_t j = i;
    uint32_t mask = 0;
    while (j < s.found.size() && s.found[j].tet == s.found[i].tet)
      mask |= 1u << s.found[j++].backend;
    if (mask == all) {
      for (size_t m = i + 1; m < j; ++m) {
        const double d = std::abs(s.found[m].length - s.found[i].length) /
                         std::max(1.0, std::abs(s.found[i].length));
        c.maxCommonLengthDifference = std::max(c.maxCommonLengthDifference, d);
      }
      ++c.commonSegments;
      i = j;
      continue;
    }
    any = true;
    SegmentDisagreement d;
    d.x = x, d.y = y, d.tet = s.found[i].tet, d.foundBy = mask;
    d.lengths.assign(k, 0.0);
    for (size_t m = i; m < j; ++m) d.lengths[s.found[m].backend] = s.found[m].length;
    d.exact = intersectTetExact(ray.origin, ray.dir, mesh.tetPoints(d.tet));
    ++c.disagreements;
    for (size_t b = 0; b < k; ++b) {
      const bool has = mask & (1u << b);
      if (d.exact.crosses() && !has) {
        ++c.missedCount[b];
        c.missedLength[b] += d.exact.tLength;
        c.missedMaxLength[b] = std::max(c.missedMaxLength[b], d.exact.tLength);
      }
      if (has && (d.exact.contact == ExactContact::kMisses ||
                  d.exact.contact == ExactContact::kDegenerate)) {
        ++c.spuriousCount[b];
        c.spuriousLength[b] += d.lengths[b];
      }
    }
    if (!d.exact.crosses() && d.exact.contact != ExactContact::kMisses &&
        d.exact.contact != ExactContact::kDegenerate)
      ++c.zeroLengthTouches;
    double longest = d.exactLength();
    for (const double l : d.lengths) longest = std::max(longest, l);
    // A touch (the ray within a face or along an edge: the grazing limit, given to one tet
    // by simulation of simplicity) or lengths within the rounding bound: "rounding".
    const bool touch = !d.exact.crosses() && d.exact.contact != ExactContact::kMisses &&
                       d.exact.contact != ExactContact::kDegenerate;
    d.rounding = touch || longest <= roundingBound(mesh, ray, d.tet, chord);
    ++(d.rounding ? c.roundingDisagreements : c.realDisagreements);
    if (maxListed > 0) c.listed.push_back(std::move(d));
    i = j;
  }
  if (any) ++c.pixelsWithDisagreement;
  ++c.pixels;
}

}  // namespace

bool SegmentComparison::agrees() const { return realDisagreements == 0; }

std::string SegmentComparison::summary() const {
  std::string text;
  char buf[256];
  for (size_t b = 0; b < backends.size(); ++b) {
    std::snprintf(buf, sizeof buf, "%s%s missed %llu segments of total length %.6g", b ? "; " : "",
                  backends[b].c_str(), (unsigned long long)missedCount[b], missedLength[b]);
    text += buf;
    if (spuriousCount[b]) {
      std::snprintf(buf, sizeof buf, " and reported %llu false ones of length %.6g",
                    (unsigned long long)spuriousCount[b], spuriousLength[b]);
      text += buf;
    }
  }
  std::snprintf(buf, sizeof buf, "; zero-length touches: %llu; rounding: %llu, real: %llu",
                (unsigned long long)zeroLengthTouches, (unsigned long long)roundingDisagreements,
                (unsigned long long)realDisagreements);
  return text + buf;
}

SegmentComparison compareSegments(const TetMesh& mesh, const Camera& camera,
                                    const std::vector<const SegmentSource*>& sources,
                                    size_t maxListed) {
  return compareSegments(mesh, camera, sources, maxListed,
                          TileRect{0, 0, camera.width(), camera.height()});
}

SegmentComparison compareSegments(const TetMesh& mesh, const Camera& camera,
                                    const std::vector<const SegmentSource*>& sources,
                                    size_t maxListed, const TileRect& rect) {
  const size_t k = sources.size();
  if (k == 0 || k > 31) throw std::invalid_argument("compare: need 1 to 31 backends");
  SegmentComparison result;
  for (const SegmentSource* s : sources) result.backends.push_back(s->name());
  resetCounts(result, k);
  std::vector<Scratch> scratch(tileWorkers());
  for (Scratch& s : scratch)
    s.lists.assign(k, std::vector<std::vector<Segment>>(kTileSize * kTileSize));
  // Counts per tile, combined in tile order below: the sums of lengths do not depend on
  // which thread took which tile.
  std::vector<SegmentComparison> perTile(tileCount(rect));
  forEachTile(rect, [&](const TileJob& job) {
    Scratch& s = scratch[job.worker];
    SegmentComparison& c = perTile[job.index];
    resetCounts(c, k);
    const TileRect& tile = job.rect;
    for (size_t b = 0; b < k; ++b) sources[b]->tileSegments(tile, s.lists[b]);
    for (int y = tile.y0; y < tile.y1; ++y) {
      for (int x = tile.x0; x < tile.x1; ++x) {
        const size_t p = size_t(y - tile.y0) * tile.width() + (x - tile.x0);
        s.found.clear();
        for (size_t b = 0; b < k; ++b)
          for (const Segment& seg : s.lists[b][p])
            s.found.push_back(Found{seg.tet, uint32_t(b), seg.length()});
        comparePixel(mesh, camera.pixelRay(x, y), x, y, k, s, c, maxListed);
      }
    }
    // Each tile keeps its first maxListed, so the merge below holds the first overall.
    if (c.listed.size() > maxListed) keepFirst(c.listed, maxListed);
  });
  // The tiles in order; the listed disagreements in pixel order.
  for (const SegmentComparison& c : perTile) {
    result.pixels += c.pixels;
    result.pixelsWithDisagreement += c.pixelsWithDisagreement;
    result.disagreements += c.disagreements;
    result.zeroLengthTouches += c.zeroLengthTouches;
    result.roundingDisagreements += c.roundingDisagreements;
    result.realDisagreements += c.realDisagreements;
    result.commonSegments += c.commonSegments;
    result.maxCommonLengthDifference =
        std::max(result.maxCommonLengthDifference, c.maxCommonLengthDifference);
    for (size_t b = 0; b < k; ++b) {
      result.missedCount[b] += c.missedCount[b];
      result.missedLength[b] += c.missedLength[b];
      result.missedMaxLength[b] = std::max(result.missedMaxLength[b], c.missedMaxLength[b]);
      result.spuriousCount[b] += c.spuriousCount[b];
      result.spuriousLength[b] += c.spuriousLength[b];
    }
    result.listed.insert(result.listed.end(), c.listed.begin(), c.listed.end());
  }
  keepFirst(result.listed, maxListed);
  return result;
}

std::vector<std::pair<uint32_t, ExactTetIntersection>> exactSegments(
    const TetMesh& mesh, const std::vector<uint32_t>& tets, const Ray& ray) {
  std::vector<std::pair<uint32_t, ExactTetIntersection>> out;
  for (const uint32_t t : tets) {
    const auto p = mesh.tetPoints(t);
    // A generous slab test against the tet's box first; the exact test decides.
    glm::dvec3 lo = p[0], hi = p[0];
    for (const auto& v : p) lo = glm::min(lo, v), hi = glm::max(hi, v);
    double t0 = 0.0, t1 = INFINITY;
    for (int a = 0; a < 3 && t0 <= t1; ++a) {
      const double pad = 1e-9 * (1.0 + std::abs(lo[a]) + std::abs(hi[a]));
      if (ray.dir[a] == 0.0) {
        if (ray.origin[a] < lo[a] - pad || ray.origin[a] > hi[a] + pad) t1 = -1.0;
        continue;
      }
      double ta = (lo[a] - pad - ray.origin[a]) / ray.dir[a];
      double tb = (hi[a] + pad - ray.origin[a]) / ray.dir[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta - 1e-9 * std::abs(ta)), t1 = std::min(t1, tb + 1e-9 * std::abs(tb));
    }
    if (t0 > t1) continue;
    const auto e = intersectTetExact(ray.origin, ray.dir, p);
    if (e.crosses()) out.emplace_back(t, e);
  }
  return out;
}

bool ReferenceCheck::agrees() const {
  for (size_t b = 0; b < missedCount.size(); ++b)
    if (missedCount[b] != missedRounding[b] || extraCount[b] != extraTouches[b] + extraRounding[b])
      return false;
  return true;
}

ReferenceCheck referenceCheck(const TetMesh& mesh, const Camera& camera,
                              const std::vector<uint32_t>& tets,
                              const std::vector<const SegmentSource*>& sources, int stride) {
  if (stride <= 0) throw std::invalid_argument("referenceCheck: stride must be positive");
  const auto start = std::chrono::steady_clock::now();
  const size_t k = sources.size();
  auto fresh = [k] {
    ReferenceCheck r;
    r.missedCount.assign(k, 0), r.missedLength.assign(k, 0.0), r.missedRounding.assign(k, 0);
    r.extraCount.assign(k, 0), r.extraTouches.assign(k, 0), r.extraRounding.assign(k, 0);
    return r;
  };
  std::vector<std::vector<std::vector<Segment>>> lists(
      tileWorkers(), std::vector<std::vector<Segment>>(1));  // per worker
  const TileRect image{0, 0, camera.width(), camera.height()};
  // Counts per tile, combined in tile order below, as in compareSegments().
  std::vector<ReferenceCheck> perTile(tileCount(image));
  // The first sampled coordinate at or after `from`.
  const int phase = stride / 2;
  const auto firstSample = [&](int from) {
    return from <= phase ? phase : phase + (from - phase + stride - 1) / stride * stride;
  };
  forEachTile(image, [&](const TileJob& job) {
    ReferenceCheck& r = perTile[job.index];
    r = fresh();
    std::vector<std::vector<Segment>>& segments = lists[job.worker];
    for (int y = firstSample(job.rect.y0); y < job.rect.y1; y += stride) {
      for (int x = firstSample(job.rect.x0); x < job.rect.x1; x += stride) {
        const Ray ray = camera.pixelRay(x, y);
        const auto reference = exactSegments(mesh, tets, ray);  // sorted by tet
        ++r.pixels;
        r.exactSegments += reference.size();
        for (const auto& [tet, e] : reference) r.exactLength += e.tLength;
        for (size_t b = 0; b < k; ++b) {
          sources[b]->tileSegments(TileRect{x, y, x + 1, y + 1}, segments);
          std::vector<std::pair<uint32_t, double>> found;  // tet, length
          double chord = 0.0;
          for (const Segment& seg : segments[0]) {
            found.emplace_back(seg.tet, seg.length());
            chord += seg.length();
          }
          std::sort(found.begin(), found.end());
          for (const auto& [tet, e] : reference) {
            const auto it =
                std::lower_bound(found.begin(), found.end(),
                                 std::pair(tet, -std::numeric_limits<double>::infinity()));
            if (it != found.end() && it->first == tet) continue;
            ++r.missedCount[b], r.missedLength[b] += e.tLength;
            r.missedRounding[b] += e.tLength <= roundingBound(mesh, ray, tet, chord);
          }
          for (const auto& [tet, length] : found) {
            const auto it =
                std::lower_bound(reference.begin(), reference.end(), tet,
                                 [](const auto& entry, uint32_t t) { return entry.first < t; });
            if (it != reference.end() && it->first == tet) continue;
            ++r.extraCount[b];
            const auto e = intersectTetExact(ray.origin, ray.dir, mesh.tetPoints(tet));
            if (e.contact == ExactContact::kTouchesFace ||
                e.contact == ExactContact::kTouchesEdge || e.contact == ExactContact::kTouchesPoint)
              ++r.extraTouches[b];
            else
              r.extraRounding[b] += length <= roundingBound(mesh, ray, tet, chord);
          }
        }
      }
    }
  });
  ReferenceCheck total = fresh();
  for (const ReferenceCheck& r : perTile) {
    total.pixels += r.pixels;
    total.exactSegments += r.exactSegments;
    total.exactLength += r.exactLength;
    for (size_t b = 0; b < k; ++b) {
      total.missedCount[b] += r.missedCount[b];
      total.missedLength[b] += r.missedLength[b];
      total.extraCount[b] += r.extraCount[b];
      total.extraTouches[b] += r.extraTouches[b];
      total.missedRounding[b] += r.missedRounding[b];
      total.extraRounding[b] += r.extraRounding[b];
    }
  }
  total.stride = stride;
  total.contributingTets = tets.size();
  total.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return total;
}

}  // namespace tet
