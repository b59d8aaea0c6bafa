// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mesh/tet_mesh.h"
#include "render/transfer_function.h"

namespace tet {

/// What building a backend cost and what it left out ("model only what a scene needs").
struct SourceStats {
  uint64_t tetsTotal = 0;             ///< tets in the mesh
  uint64_t tetsCulledOpacity = 0;     ///< invisible under the transfer function (or NaN scalar)
  uint64_t tetsCulledDegenerate = 0;  ///< zero volume: they occupy no space
  uint64_t tetsCulledView = 0;        ///< behind the camera or off-screen
  uint64_t tetsKept = 0;              ///< entered the backend's structure
  double buildSeconds = 0.0;          ///< time to build the structure (included in "prepare")
  /// The walk's kernel: "avx512" or "avx2" (its ray packets), "sse2" (the scalar walk, and
  /// every other backend).
  const char* simd = "sse2";
  /// The structure's arrays by name and their bytes (beside the mesh's own).
  std::vector<std::pair<std::string, uint64_t>> memory;
  /// Size of the structure: the sum of `memory`.
  uint64_t memoryBytes() const {
    uint64_t total = 0;
    for (const auto& entry : memory) total += entry.second;
    return total;
  }
};

/// The tets that can contribute under `tf`: positive volume, finite scalars, and a
/// positive opacity somewhere over their scalar range. With `cull` false, every tet.
/// Counts what it left out into `stats`.
std::vector<uint32_t> contributingTets(const TetMesh& mesh, const TransferFunction& tf, bool cull,
                                       SourceStats& stats);

/// The two halves of that decision, for a source that keeps the per-mesh half (the walk):
/// whether tet `i` occupies space (exact orientation, positive volume), which holds for
/// every transfer function ...
bool occupiesSpace(const TetMesh& mesh, uint32_t i);
/// ... and whether scalars `s` at a tet's vertices can show under `tf` (finite, with a
/// positive opacity somewhere over their range), which is all a transfer-function edit
/// changes.
bool opacityReaches(const TransferFunction& tf, const std::array<double, 4>& s);

}  // namespace tet
