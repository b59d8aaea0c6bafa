// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/render.h"

#include "tetrender/legend.h"
#include "tetrender/prepared_scene.h"

namespace tet {

RenderResult renderScene(const Scene& scene, std::function<void(size_t, size_t)> progress) {
  return renderScene(scene, scene.mesh, std::move(progress));
}

RenderResult renderScene(const Scene& scene, const TetMesh& mesh,
                         std::function<void(size_t, size_t)> progress) {
  const ThreadLimit limit(scene.threads);
  RenderResult result;
  result.threads = limit.threads();
  const PreparedScene prepared = prepare(scene, mesh);
  result.prepareSeconds = prepared.prepareSeconds;
  RenderSettings settings = scene.render;
  settings.progress = std::move(progress);
  result.image =
      render(prepared.camera, *prepared.source, prepared.integrator(), settings, &result.trace);
  if (scene.legend) drawLegend(result.image, scene.tf, scene.fieldName, scene.background);
  result.source = prepared.source->stats();
  result.backend = prepared.source->name();
  return result;
}

}  // namespace tet
