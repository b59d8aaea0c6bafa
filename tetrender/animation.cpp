// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/animation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "mesh/kd_partition.h"
#include "mesh/option_error.h"
#include "tetrender/legend.h"

namespace tet {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Traces one prepared frame and hands it on; its pixels are [offset, offset + w·h) of the
// animation's `total`.
void traceFrame(const Scene& scene, const PreparedScene& prepared, AnimationFrame& frame,
                AnimationStats& stats, const FrameSink& sink, const FrameProgress& progress,
                size_t offset, size_t total) {
  RenderSettings settings = scene.render;
  if (progress)
    settings.progress = [&progress, offset, total](size_t done, size_t) {
      progress(offset + done, total);
    };
  frame.camera = CameraSpec(prepared.camera.spec());
  frame.image =
      render(prepared.camera, *prepared.source, prepared.integrator(), settings, &frame.trace);
  if (scene.legend) drawLegend(frame.image, scene.tf, scene.fieldName, scene.background);
  frame.source = prepared.source->stats();
  frame.backend = prepared.source->name();
  frame.prepareSeconds = prepared.prepareSeconds;
  stats.frameTraceSeconds.push_back(frame.trace.traceSeconds);
  stats.framePrepareSeconds.push_back(prepared.prepareSeconds);
  stats.prepareSeconds += prepared.prepareSeconds;
  stats.rays += frame.trace.rays;
  stats.segments += frame.trace.segments;
  ++stats.frames;
  sink(frame);
}

// A step's mesh: its one file, or its parts merged (the points they share welded).
TetMesh readStep(const PvdStep& step, const MeshReadOptions& options) {
  if (step.files.size() == 1) return readSceneMesh(step.files[0], options);
  std::vector<TetMesh> parts;
  for (const std::string& file : step.files) parts.push_back(readSceneMesh(file, options));
  return mergeMeshes(parts);
}

uint64_t meshBytes(const TetMesh& mesh) {
  uint64_t bytes = 0;
  for (const auto& [name, n] : mesh.memory()) bytes += n;
  return bytes;
}

}  // namespace

std::vector<CameraSpec> orbitCameras(const CameraSpec& first, int frames) {
  std::vector<CameraSpec> cameras;
  const glm::dvec3 axis = glm::normalize(first.up);
  const glm::dvec3 arm = first.eye - first.target;
  for (int k = 0; k < frames; ++k) {
    CameraSpec c = first;
    if (k > 0) {
      // Rodrigues' rotation of the arm (target → eye) about the axis by θ.
      const double theta = 2.0 * std::numbers::pi * double(k) / double(frames);
      const double cs = std::cos(theta), sn = std::sin(theta);
      const glm::dvec3 turned =
          arm * cs + glm::cross(axis, arm) * sn + axis * (glm::dot(axis, arm) * (1.0 - cs));
      c.eye = first.target + turned;
    }
    cameras.push_back(c);
  }
  return cameras;
}

AnimationStats renderOrbit(const Scene& scene, const TetMesh& mesh, int frames,
                           const FrameSink& sink, const FrameProgress& progress) {
  const ThreadLimit limit(scene.threads);
  AnimationStats stats;
  stats.loadSeconds = scene.loadSeconds;
  const std::vector<CameraSpec> cameras = orbitCameras(scene.camera, frames);
  const size_t pixels = size_t(scene.camera.width) * size_t(scene.camera.height);
  const size_t total = pixels * size_t(frames);
  // Frame 0 builds the three parts; every later frame only its per-view part over the
  // same look (and so the same mesh part).
  std::shared_ptr<const PreparedLook> look;
  for (int k = 0; k < frames; ++k) {
    const PreparedScene prepared =
        k == 0 ? prepare(scene, mesh) : prepareView(look, cameras[size_t(k)]);
    if (k == 0) look = prepared.look;
    AnimationFrame frame;
    frame.index = k;
    frame.mesh = &mesh;
    traceFrame(scene, prepared, frame, stats, sink, progress, pixels * size_t(k), total);
  }
  return stats;
}

bool isTimeSeriesPath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".pvd";
}

TimeSeries loadTimeSeries(const SceneSpec& spec) {
  validateSceneSpec(spec);  // before any work
  TimeSeries series;
  series.steps = readPvd(spec.mesh);
  const auto start = std::chrono::steady_clock::now();
  // Meshes are kept from this pass for the render while they take at most a quarter of
  // the memory available; the rest are read again, one at a time.
  const uint64_t budget = availableMemoryBytes().value_or(0) / 4;
  uint64_t keptBytes = 0;
  Bounds bounds;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::string field;
  for (const PvdStep& step : series.steps) {
    TetMesh mesh = readStep(step, spec.read);
    if (!mesh.bounds().empty()) {
      bounds.extend(mesh.bounds().lo);
      bounds.extend(mesh.bounds().hi);
    }
    if (mesh.vertexCount() > 0) {
      lo = std::min(lo, mesh.scalarMin());
      hi = std::max(hi, mesh.scalarMax());
    }
    if (field.empty()) field = mesh.scalarName();
    const uint64_t bytes = meshBytes(mesh);
    if (keptBytes + bytes <= budget) {
      keptBytes += bytes;
      series.kept.push_back(std::move(mesh));
    } else {
      series.kept.emplace_back();
    }
  }
  if (!(lo <= hi)) lo = hi = 0.0;
  series.loadSeconds = secondsSince(start);
  series.scene = resolveSceneForExtent(bounds, lo, hi, spec.mesh, spec);
  series.scene.fieldName = field;
  series.scene.loadSeconds = series.loadSeconds;
  return series;
}

AnimationStats renderTimeSeries(TimeSeries& series, const SceneSpec& spec, const FrameSink& sink,
                                const FrameProgress& progress) {
  const Scene& scene = series.scene;
  const ThreadLimit limit(scene.threads);
  AnimationStats stats;
  stats.loadSeconds = series.loadSeconds;
  const int frames = int(series.steps.size());
  const size_t pixels = size_t(scene.camera.width) * size_t(scene.camera.height);
  for (int k = 0; k < frames; ++k) {
    const PvdStep& step = series.steps[size_t(k)];
    TetMesh mesh;
    if (series.kept[size_t(k)].vertexCount() > 0 || series.kept[size_t(k)].tetCount() > 0) {
      mesh = std::move(series.kept[size_t(k)]);
    } else {
      const auto start = std::chrono::steady_clock::now();
      mesh = readStep(step, spec.read);
      stats.loadSeconds += secondsSince(start);
    }
    {
      auto meshPart = std::make_shared<const PreparedMesh>(mesh, step.files[0], scene.source);
      const PreparedScene prepared =
          prepare(std::move(meshPart), scene.backend, scene.tf, scene.integrator, scene.camera);
      AnimationFrame frame;
      frame.index = k;
      frame.step = &step;
      frame.mesh = &mesh;
      traceFrame(scene, prepared, frame, stats, sink, progress, pixels * size_t(k),
                 pixels * size_t(frames));
    }
  }
  return stats;
}

}  // namespace tet
