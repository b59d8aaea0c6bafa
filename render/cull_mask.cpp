// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/cull_mask.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace tet {
namespace {

enum class Verdict : uint8_t { kKept, kDegenerate, kInvisible };

// One rule for every backend: positive volume, finite scalars, some opacity over the range.
Verdict judge(const TetMesh& mesh, const TransferFunction& tf, uint32_t i) {
  const auto& positions = mesh.positions();
  const Tet& t = mesh.tets()[i];
  if (!(orient3d(positions[t[0]], positions[t[1]], positions[t[2]], positions[t[3]]) > 0.0))
    return Verdict::kDegenerate;
  const auto s = mesh.tetScalars(i);
  if (!std::isfinite(s[0] + s[1] + s[2] + s[3])) return Verdict::kInvisible;
  const double lo = std::min(std::min(s[0], s[1]), std::min(s[2], s[3]));
  const double hi = std::max(std::max(s[0], s[1]), std::max(s[2], s[3]));
  if (!(tf.maxOpacity(lo, hi) > 0.0)) return Verdict::kInvisible;
  return Verdict::kKept;
}

}  // namespace

std::vector<uint32_t> contributingTets(const TetMesh& mesh, const TransferFunction& tf, bool cull,
                                       SourceStats& stats) {
  std::vector<uint32_t> kept;
  kept.reserve(mesh.tetCount());
  stats.tetsTotal = mesh.tetCount();
  for (uint32_t i = 0; i < mesh.tetCount(); ++i) {
    const Verdict v = cull ? judge(mesh, tf, i) : Verdict::kKept;
    if (v == Verdict::kKept)
      kept.push_back(i);
    else if (v == Verdict::kDegenerate)
      ++stats.tetsCulledDegenerate;
    else
      ++stats.tetsCulledOpacity;
  }
  return kept;
}

std::vector<uint8_t> contributionMask(const TetMesh& mesh, const TransferFunction& tf, bool cull,
                                      SourceStats& stats) {
  std::vector<uint8_t> mask(mesh.tetCount(), 1);
  stats.tetsTotal = mesh.tetCount();
  if (!cull) return mask;
  std::atomic<uint64_t> degenerate{0}, invisible{0};
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(mesh.tetCount()), 1 << 14),
                    [&](auto r) {
                      uint64_t d = 0, n = 0;
                      for (uint32_t i = r.begin(); i != r.end(); ++i) {
                        const Verdict v = judge(mesh, tf, i);
                        mask[i] = v == Verdict::kKept;
                        d += v == Verdict::kDegenerate;
                        n += v == Verdict::kInvisible;
                      }
                      degenerate += d;
                      invisible += n;
                    });
  stats.tetsCulledDegenerate += degenerate;
  stats.tetsCulledOpacity += invisible;
  return mask;
}

}  // namespace tet
