// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/render.h"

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
  result.source = prepared.source->stats();
  result.backend = prepared.source->name();
  return result;
}

nlohmann::json renderStatsJson(const Scene& scene, const RenderResult& r, uint64_t processBytes) {
  const SourceStats& s = r.source;
  const TraceStats& t = r.trace;
  nlohmann::json memory = nlohmann::json::object();
  uint64_t total = 0;
  const auto count = [&](const std::string& name, uint64_t bytes) {
    memory[name] = bytes;
    total += bytes;
  };
  if (processBytes > 0) count("process_at_start", processBytes);
  for (const auto& [name, bytes] : scene.mesh.memory()) count(name, bytes);
  for (const auto& [name, bytes] : s.memory) count(name, bytes);
  count("image", r.image.rgba.capacity() * sizeof(float));
  return {
      {"memory", memory},
      {"memory_mb", double(total) / (1024.0 * 1024.0)},
      {"mesh", scene.meshLabel},
      {"vertices", scene.mesh.vertexCount()},
      {"tets", scene.mesh.tetCount()},
      {"width", r.image.width},
      {"height", r.image.height},
      {"backend", r.backend},
      {"integrator", integratorName(scene.integrator.kind)},
      {"samples", scene.integrator.samples},
      {"threads", r.threads},
      {"load_s", scene.loadSeconds},
      {"prepare_s", r.prepareSeconds},
      {"trace_s", t.traceSeconds},
      {"rays", t.rays},
      {"segments", t.segments},
      {"segments_integrated", t.integrated},
      {"walk_steps", t.steps},
      {"walk_entries", t.entries},
      {"walk_face_entries", t.faceEntries},
      {"walk_fallbacks", t.fallbacks},
      {"walk_abandoned", t.abandoned},
      // The kernel's instruction set: the walk is scalar double code built for the
      // baseline x86-64 target (SSE2); ray packets on wider units are not built yet.
      {"simd", "sse2"},
      {"rays_per_s", t.traceSeconds > 0 ? t.rays / t.traceSeconds : 0.0},
      {"segments_per_s", t.traceSeconds > 0 ? t.segments / t.traceSeconds : 0.0},
      {"build_s", s.buildSeconds},
      {"tets_kept", s.tetsKept},
      {"tets_culled_opacity", s.tetsCulledOpacity},
      {"tets_culled_degenerate", s.tetsCulledDegenerate},
      {"tets_culled_view", s.tetsCulledView},
      {"structure_mb", double(s.memoryBytes()) / (1024.0 * 1024.0)},
      {"unit_distance", scene.integrator.unitDistance},
  };
}

}  // namespace tet
