// SPDX-License-Identifier: AGPL-3.0-or-later
// The recorded-segments fixture of the integrator benchmarks (bench/record_segments.cpp
// writes it, bench/walk_bench.cpp reads it): every segment one frame integrated, ray by
// ray in front-to-back order, with the frame's transfer function and unit distance, so
// that the benchmarks time the integrators on real segments. Little-endian binary:
//   "TETXING1", uint64 colourKnots, {double s, r, g, b}…, uint64 opacityKnots,
//   {double s, α}…, double unitDistance, uint64 rays, uint64 segments,
//   uint32 segmentsPerRay[rays], {double sEnter, sExit, length}[segments].
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/transfer_function.h"

namespace tet::bench {

struct RecordedSegment {
  double sEnter = 0.0, sExit = 0.0, length = 0.0;
};

struct SegmentsFile {
  std::vector<ColorKnot> colour;
  std::vector<OpacityKnot> opacity;
  double unitDistance = 1.0;
  std::vector<uint32_t> perRay;           ///< segments of each ray
  std::vector<RecordedSegment> segments;  ///< all rays' segments, ray after ray
};

inline constexpr char kSegmentsMagic[8] = {'T', 'E', 'T', 'X', 'I', 'N', 'G', '1'};

inline void writeSegmentsFile(const std::string& path, const SegmentsFile& f) {
  FILE* out = std::fopen(path.c_str(), "wb");
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  auto put = [&](const void* p, size_t n) {
    if (n && std::fwrite(p, 1, n, out) != n) throw std::runtime_error(path + ": write failed");
  };
  const uint64_t nc = f.colour.size(), no = f.opacity.size();
  const uint64_t rays = f.perRay.size(), segments = f.segments.size();
  put(kSegmentsMagic, 8);
  put(&nc, 8);
  for (const ColorKnot& k : f.colour) {
    const double v[4] = {k.s, k.rgb.r, k.rgb.g, k.rgb.b};
    put(v, sizeof v);
  }
  put(&no, 8);
  for (const OpacityKnot& k : f.opacity) {
    const double v[2] = {k.s, k.alpha};
    put(v, sizeof v);
  }
  put(&f.unitDistance, 8);
  put(&rays, 8);
  put(&segments, 8);
  put(f.perRay.data(), rays * sizeof(uint32_t));
  put(f.segments.data(), segments * sizeof(RecordedSegment));
  if (std::fclose(out) != 0) throw std::runtime_error(path + ": write failed");
}

inline SegmentsFile readSegmentsFile(const std::string& path) {
  FILE* in = std::fopen(path.c_str(), "rb");
  if (!in) throw std::runtime_error(path + ": cannot open");
  auto get = [&](void* p, size_t n) {
    if (n && std::fread(p, 1, n, in) != n) {
      std::fclose(in);
      throw std::runtime_error(path + ": truncated");
    }
  };
  char magic[8];
  get(magic, 8);
  if (std::memcmp(magic, kSegmentsMagic, 8) != 0) {
    std::fclose(in);
    throw std::runtime_error(path + ": not a segments file");
  }
  SegmentsFile f;
  uint64_t n = 0;
  get(&n, 8);
  for (uint64_t i = 0; i < n; ++i) {
    double v[4];
    get(v, sizeof v);
    f.colour.push_back({v[0], {v[1], v[2], v[3]}});
  }
  get(&n, 8);
  for (uint64_t i = 0; i < n; ++i) {
    double v[2];
    get(v, sizeof v);
    f.opacity.push_back({v[0], v[1]});
  }
  get(&f.unitDistance, 8);
  uint64_t rays = 0, segments = 0;
  get(&rays, 8);
  get(&segments, 8);
  f.perRay.resize(rays);
  f.segments.resize(segments);
  get(f.perRay.data(), rays * sizeof(uint32_t));
  get(f.segments.data(), segments * sizeof(RecordedSegment));
  std::fclose(in);
  uint64_t sum = 0;
  for (const uint32_t c : f.perRay) sum += c;
  if (sum != segments) throw std::runtime_error(path + ": counts do not add up");
  return f;
}

}  // namespace tet::bench
