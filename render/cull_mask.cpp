// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/cull_mask.h"

#include <algorithm>
#include <cmath>

namespace tet {
namespace {

enum class Verdict : uint8_t { kKept, kDegenerate, kInvisible };

// One rule for every backend: positive volume, finite scalars, some opacity over the range.
Verdict judge(const TetMesh& mesh, const TransferFunction& tf, uint32_t i) {
  if (!occupiesSpace(mesh, i)) return Verdict::kDegenerate;
  return opacityReaches(tf, mesh.tetScalars(i)) ? Verdict::kKept : Verdict::kInvisible;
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

bool occupiesSpace(const TetMesh& mesh, uint32_t i) {
  const auto& positions = mesh.positions();
  const Tet& t = mesh.tets()[i];
  return orient3d(positions[t[0]], positions[t[1]], positions[t[2]], positions[t[3]]) > 0.0;
}

bool opacityReaches(const TransferFunction& tf, const std::array<double, 4>& s) {
  if (!std::isfinite(s[0] + s[1] + s[2] + s[3])) return false;
  const double lo = std::min(std::min(s[0], s[1]), std::min(s[2], s[3]));
  const double hi = std::max(std::max(s[0], s[1]), std::max(s[2], s[3]));
  return tf.maxOpacity(lo, hi) > 0.0;
}

}  // namespace tet
