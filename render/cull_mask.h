// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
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
  uint64_t memoryBytes = 0;           ///< size of the structure
};

/// The tets that can contribute under `tf`: positive volume, finite scalars, and a
/// positive opacity somewhere over their scalar range. With `cull` false, every tet.
/// Counts what it left out into `stats`.
std::vector<uint32_t> contributingTets(const TetMesh& mesh, const TransferFunction& tf, bool cull,
                                       SourceStats& stats);

/// The same decision as one flag per tet (1: can contribute), for a source that visits
/// every tet and must know cheaply which ones to integrate (the walk). Rebuilt per
/// transfer function; one byte per tet. Counts into `stats` like contributingTets().
std::vector<uint8_t> contributionMask(const TetMesh& mesh, const TransferFunction& tf, bool cull,
                                      SourceStats& stats);

}  // namespace tet
