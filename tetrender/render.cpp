// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/render.h"

#include <chrono>

namespace tet {

RenderResult renderScene(const Scene& scene, std::function<void(size_t, size_t)> progress) {
  return renderScene(scene, scene.mesh, std::move(progress));
}

RenderResult renderScene(const Scene& scene, const TetMesh& mesh,
                         std::function<void(size_t, size_t)> progress) {
  const ThreadLimit limit(scene.threads);
  RenderResult result;
  result.threads = limit.threads();
  const auto start = std::chrono::steady_clock::now();
  const Camera camera(scene.camera);
  checkMeshMemory(mesh, scene.meshLabel);
  const auto source = makeSegmentSource(scene.backend, mesh, camera, scene.tf, scene.source);
  const Integrator integrator = makeIntegrator(scene.integrator, scene.tf);
  result.prepareSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RenderSettings settings = scene.render;
  settings.progress = std::move(progress);
  result.image = render(camera, *source, integrator, settings, &result.trace);
  result.source = source->stats();
  result.backend = source->name();
  return result;
}

}  // namespace tet
