// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/scene.h"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "io/transfer_function_json.h"
#include "mesh/option_error.h"
#include "render/image.h"
#include "render/preintegrated_integrator.h"
#include "tetrender/default_scene.h"
#include "tetrender/settings.h"

namespace tet {

std::pair<glm::dvec3, glm::dvec3> viewPresetDirection(ViewPreset preset) {
  const glm::dvec3 zUp(0, 0, 1), yUp(0, 1, 0);
  switch (preset) {
    case ViewPreset::kPlusX:
      return {{1, 0, 0}, zUp};
    case ViewPreset::kMinusX:
      return {{-1, 0, 0}, zUp};
    case ViewPreset::kPlusY:
      return {{0, 1, 0}, zUp};
    case ViewPreset::kMinusY:
      return {{0, -1, 0}, zUp};
    case ViewPreset::kPlusZ:
      return {{0, 0, 1}, yUp};
    case ViewPreset::kMinusZ:
      return {{0, 0, -1}, yUp};
    case ViewPreset::kIso:
      return {{-1, -1, -1}, zUp};
  }
  return {{0, 0, -1}, yUp};
}

void checkImageSize(int width, int height) {
  if (width <= 0 || height <= 0)
    throw OptionError("size",
                      std::to_string(width) + "x" + std::to_string(height) + " must be positive");
  try {
    requireMemory(uint64_t(width) * uint64_t(height) * kRenderBytesPerPixel,
                  "a render of " + std::to_string(kRenderBytesPerPixel) + " bytes per pixel");
  } catch (const std::runtime_error& e) {
    throw OptionError("size",
                      std::to_string(width) + "x" + std::to_string(height) + ": " + e.what());
  }
}

void checkMeshMemory(const TetMesh& mesh, const std::string& label) {
  const uint64_t tets = mesh.tetCount(), vertices = mesh.vertexCount();
  requireMemory(tets * kStructureBytesPerTet + vertices * kStructureBytesPerVertex,
                label + " (" + std::to_string(tets) + " tets, " + std::to_string(vertices) +
                    " vertices; " + std::to_string(kStructureBytesPerTet) + " bytes a tet and " +
                    std::to_string(kStructureBytesPerVertex) +
                    " a vertex for its render structures)");
}

void validateSceneSpec(const SceneSpec& spec) {
  // Every setting's own range (the settings table states each once), then what the
  // settings need together: memory for the image.
  for (const Setting& setting : settings())
    if (setting.held)
      if (const auto value = setting.held(spec)) checkSetting(setting, *value);
  checkImageSize(spec.width, spec.height);
}

CameraSpec fitCamera(const Bounds& bounds, const glm::dvec3& direction, const glm::dvec3& up,
                     double fovDeg, int width, int height) {
  CameraSpec spec;
  spec.target = bounds.empty() ? glm::dvec3(0.0) : bounds.center();
  const double radius = std::max(0.5 * bounds.diagonal(), 1e-12);
  const double halfV = 0.5 * fovDeg * M_PI / 180.0;
  const double halfH = std::atan(std::tan(halfV) * width / height);
  const double dist = 1.05 * radius / std::sin(std::min(halfV, halfH));
  spec.eye = spec.target + dist * glm::normalize(direction);
  spec.up = up;
  spec.fovDeg = fovDeg;
  spec.width = width;
  spec.height = height;
  return spec;
}

Scene resolveScene(TetMesh mesh, std::string label, const SceneSpec& spec, bool isDefaultScene) {
  Scene scene = resolveSceneFor(mesh, std::move(label), spec, isDefaultScene);
  scene.mesh = std::move(mesh);
  return scene;
}

Scene resolveSceneFor(const TetMesh& mesh, std::string label, const SceneSpec& spec,
                      bool isDefaultScene) {
  // A file with no point or cell array (geometry only) holds the constant field 0 named
  // "zero" (io/point_fields.cpp), which the default ramp shows as nothing: refused, rather
  // than a blank image, unless a transfer function of the user's says what 0 looks like. (A
  // real array of that name is refused only when it is 0 everywhere too: blank as well.)
  if (mesh.scalarName() == "zero" && mesh.scalarMin() == 0.0 && mesh.scalarMax() == 0.0 &&
      !spec.tf && !spec.tfPath && !isDefaultScene)
    throw std::runtime_error(label +
                             ": no point or cell array to render (the file holds geometry only: "
                             "the scalar is 0 everywhere, which the default transfer function "
                             "shows as nothing); give a transfer function with opacity at 0");
  Scene scene = resolveSceneForExtent(mesh.bounds(), mesh.scalarMin(), mesh.scalarMax(),
                                      std::move(label), spec, isDefaultScene);
  scene.fieldName = mesh.scalarName();
  return scene;
}

Scene resolveSceneForExtent(const Bounds& bounds, double scalarMin, double scalarMax,
                            std::string label, const SceneSpec& spec, bool isDefaultScene) {
  validateSceneSpec(spec);
  Scene scene;
  scene.meshLabel = std::move(label);
  if (spec.tf)
    scene.tf = *spec.tf;
  else if (spec.tfPath)
    scene.tf = readTransferFunction(*spec.tfPath);
  else if (isDefaultScene)
    scene.tf = defaultSceneTransferFunction();
  else
    scene.tf = TransferFunction::ramp(scalarMin, scalarMax);

  // ParaView's default view of a mesh: down −Z with +Y up, the whole bounding box in view;
  // the default scene has its own oblique camera.
  const int w = spec.width, h = spec.height;
  if (spec.view) {
    const auto [look, up] = viewPresetDirection(*spec.view);
    scene.camera = fitCamera(bounds, -look, spec.up.value_or(up), spec.fovDeg, w, h);
  } else if (isDefaultScene) {
    scene.camera = defaultSceneCamera(w, h, spec.fovDeg);
    if (spec.up) scene.camera.up = *spec.up;
  } else {
    scene.camera = fitCamera(bounds, glm::dvec3(0, 0, 1), spec.up.value_or(glm::dvec3(0, 1, 0)),
                             spec.fovDeg, w, h);
  }
  const glm::dvec3 defaultTarget = scene.camera.target;
  if (spec.target) scene.camera.target = *spec.target;
  if (spec.eye)
    scene.camera.eye = *spec.eye;
  else if (spec.target)
    scene.camera.eye = *spec.target + (scene.camera.eye - defaultTarget);
  if (spec.orthoHeight) {
    scene.camera.orthographic = true;
    scene.camera.heightWorld = *spec.orthoHeight;
  }
  try {
    Camera check(scene.camera);
  } catch (const std::invalid_argument& e) {
    throw OptionError("camera", e.what());
  }

  scene.backend = spec.backend;
  scene.integrator.kind = spec.integrator;
  scene.integrator.samples = spec.samples;
  scene.integrator.tableSize = spec.tableSize;
  const double diag = bounds.diagonal();
  scene.integrator.unitDistance = spec.unitDistance.value_or(diag > 0.0 ? diag / 100.0 : 1.0);
  scene.background = spec.background;
  scene.render.termination = spec.termination;
  scene.source.cull = spec.cull;
  scene.source.simd = spec.simd;
  scene.threads = spec.threads;
  scene.legend = spec.legend;
  scene.fieldName = spec.read.field;  // the mesh's own name when there is a mesh
  return scene;
}

namespace {
std::atomic<uint64_t> g_meshReads{0};
}  // namespace

TetMesh readSceneMesh(const std::string& path, const MeshReadOptions& options) {
  ++g_meshReads;
  return readMesh(path, options);
}

uint64_t meshReadCount() { return g_meshReads.load(); }

Scene loadScene(const SceneSpec& spec) {
  validateSceneSpec(spec);  // before any work
  const auto start = std::chrono::steady_clock::now();
  const bool isDefault = spec.mesh.empty();
  TetMesh mesh = isDefault ? defaultSceneMesh() : readSceneMesh(spec.mesh, spec.read);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Scene scene =
      resolveScene(std::move(mesh), isDefault ? kDefaultSceneLabel : spec.mesh, spec, isDefault);
  scene.loadSeconds = seconds;
  return scene;
}

struct ThreadLimit::Impl {
  tbb::global_control control;
};

ThreadLimit::ThreadLimit(int threads)
    : m_threads(threads > 0 ? threads : tbb::info::default_concurrency()),
      m_impl(new Impl{
          tbb::global_control(tbb::global_control::max_allowed_parallelism, size_t(m_threads))}) {}

ThreadLimit::~ThreadLimit() = default;

}  // namespace tet
