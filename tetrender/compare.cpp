// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/compare.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "mesh/option_error.h"
#include "render/image_metrics.h"
#include "render/renderer.h"
#include "tetrender/prepared_scene.h"
#include "tetrender/reports.h"

namespace tet {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

bool CompareResult::agrees() const {
  return segments.agrees() && (!reference || reference->agrees());
}

CompareResult compareBackends(const Scene& scene, const CompareOptions& options) {
  return compareBackends(scene, scene.mesh, options);
}

CompareResult compareBackends(const Scene& scene, const TetMesh& mesh,
                              const CompareOptions& options) {
  const Camera camera(scene.camera);
  const auto& pixel = options.pixel;
  if (pixel && (pixel->first < 0 || pixel->second < 0 || pixel->first >= camera.width() ||
                pixel->second >= camera.height())) {
    throw OptionError("pixel", std::to_string(pixel->first) + "," + std::to_string(pixel->second) +
                                   " is outside the " + std::to_string(camera.width()) + "x" +
                                   std::to_string(camera.height()) + " image");
  }
  const ThreadLimit threads(scene.threads);
  CompareResult result;
  result.threads = threads.threads();
  // One per-mesh part for every backend (the walk's face pairing counts in its prepare).
  const auto meshPart = std::make_shared<const PreparedMesh>(mesh, scene.meshLabel, scene.source);
  for (const BackendKind kind : kAllBackends) {
    BackendRun run;
    std::optional<PreparedScene> prepared;
    try {
      prepared = prepare(meshPart, kind, scene.tf, scene.integrator, scene.camera);
    } catch (const std::invalid_argument& e) {
      // A backend that refuses this mesh (the walk, on overlapping tets) is reported and
      // left out; the others are still compared.
      result.unavailable.push_back(std::string(backendName(kind)) + ": " + e.what());
      continue;
    }
    run.source = prepared->source;
    run.prepareSeconds = prepared->prepareSeconds;
    const Integrator& integrator = prepared->integrator();
    if (!pixel) {
      RenderSettings settings = scene.render;
      if (options.progress) {
        const char* name = backendName(kind);
        settings.progress = [&options, name](size_t done, size_t total) {
          options.progress(name, done, total);
        };
      }
      run.image = render(camera, *run.source, integrator, settings, &run.trace);
    }
    result.runs.push_back(std::move(run));
  }
  std::vector<const SegmentSource*> sources;
  for (const BackendRun& r : result.runs) sources.push_back(r.source.get());

  const TileRect rect =
      pixel ? TileRect{pixel->first, pixel->second, pixel->first + 1, pixel->second + 1}
            : TileRect{0, 0, camera.width(), camera.height()};
  const auto compareStart = std::chrono::steady_clock::now();
  result.segments =
      compareSegments(mesh, camera, sources, pixel ? size_t(1) << 20 : options.maxListed, rect);
  result.compareSeconds = secondsSince(compareStart);

  if (!pixel)
    for (size_t b = 1; b < result.runs.size(); ++b)
      result.imageDifference.push_back(
          imageError(result.runs[b].image, result.runs[0].image, scene.background));

  if (pixel) {
    PixelComparison& p = result.pixel.emplace();
    p.x = pixel->first, p.y = pixel->second;
    p.ray = camera.pixelRay(p.x, p.y);
    SourceStats ignored;
    const auto tets = contributingTets(mesh, scene.tf, scene.source.cull, ignored);
    const auto reference = exactSegments(mesh, tets, p.ray);
    p.exactSegments = reference.size();
    for (const auto& [tet, e] : reference) p.exactLength += e.tLength;
    for (const SegmentSource* s : sources) {
      std::vector<std::vector<Segment>> lists(1);
      s->tileSegments(rect, lists);
      double total = 0.0;
      for (const Segment& seg : lists[0]) total += seg.length();
      p.segments.push_back(lists[0].size());
      p.length.push_back(total);
    }
  }

  if (!pixel && options.referenceStride > 0 && !result.runs.empty()) {
    SourceStats ignored;
    const auto tets = contributingTets(mesh, scene.tf, scene.source.cull, ignored);
    result.reference = referenceCheck(mesh, camera, tets, sources, options.referenceStride);
  }
  result.report = compareReportJson(scene, mesh, result);
  return result;
}

}  // namespace tet
