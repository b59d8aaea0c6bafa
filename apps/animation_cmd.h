// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include "apps/cli.h"
#include "tetrender/scene.h"

namespace tet {

/// True when the render `spec` describes is an animation: --orbit N, or a `.pvd` mesh.
bool isAnimation(const SceneSpec& spec);

/// `tetrender render` of an animation (tetrender/animation.h): --orbit N frames around the
/// target, or one frame per step of a `.pvd` time series, written as `--out` says — image
/// files by a pattern (DIR/f_%04d.png) or a movie through ffmpeg (.mp4, .webm). Prints the
/// prepare time once and the trace time per frame; --stats as docs/conventions.md §8.
int renderAnimation(const cli::Args& args, const SceneSpec& spec);

}  // namespace tet
