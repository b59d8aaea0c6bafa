// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <functional>
#include <string>

#include "render/image.h"
#include "render/renderer.h"
#include "tetrender/scene.h"

namespace tet {

/// What renderScene() made and measured.
struct RenderResult {
  Image image;  ///< premultiplied C and A = 1 − T(∞); compose with Image::composited()
  TraceStats trace;
  SourceStats source;   ///< the backend's culling counts, build time and memory
  std::string backend;  ///< the backend's name
  double prepareSeconds = 0.0;
  int threads = 0;  ///< worker threads used
};

/// Builds the scene's backend for its view and its integrator, and renders, with at most
/// `scene.threads` worker threads; then draws the colour legend when `scene.legend`. `progress` is called as RenderSettings::progress is.
RenderResult renderScene(const Scene& scene,
                         std::function<void(size_t, size_t)> progress = nullptr);

/// The same for a mesh held elsewhere (a Scene from resolveSceneFor()); `mesh` must be the
/// one the scene was resolved for.
RenderResult renderScene(const Scene& scene, const TetMesh& mesh,
                         std::function<void(size_t, size_t)> progress = nullptr);

}  // namespace tet
