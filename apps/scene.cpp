// SPDX-License-Identifier: AGPL-3.0-or-later
#include "apps/scene.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "apps/default_scene.h"
#include "io/mesh_reader.h"
#include "io/transfer_function_json.h"

namespace tet {

std::vector<cli::OptionSpec> sceneOptionSpecs() {
  return {
      {"field", "NAME", "point array used as the scalar (a surface: its analytic field)",
       "the first (a surface: boundary-distance)"},
      {"tf", "FILE.json", "transfer function, ParaView preset JSON (docs/conventions.md §4)",
       "Cool to Warm, opacity ramp over the scalar range"},
      {"eye", "X,Y,Z", "camera position", "fits the whole mesh in view"},
      {"target", "X,Y,Z", "point the camera looks at", "centre of the bounding box"},
      {"up", "X,Y,Z", "camera up vector", "0,1,0"},
      {"fov", "DEG", "vertical field of view in degrees", "30"},
      {"ortho-height", "H", "orthographic camera with this world height of the image", ""},
      {"size", "WxH", "image size in pixels", "512x512"},
      {"unit-distance", "U", "world length over which opacity α gives extinction α/U",
       "bounding-box diagonal / 100"},
      {"background", "R,G,B", "background colour, linear", "0,0,0"},
      {"backend", "NAME", "how rays find their tetrahedra: walk | projection | bvh", "walk"},
      {"integrator", "NAME", "samples | exact | preintegrated", "exact"},
      {"samples", "N", "samples per tetrahedron for the samples integrator", "8"},
      {"table-size", "N", "preintegrated: scalar nodes per pre-integration table axis", "128"},
      {"termination", "EPS", "early ray termination once transmittance < EPS (0 = off)",
       "0.001953125 (1/512)"},
      {"no-cull", "", "keep tetrahedra that cannot contribute (for checking culling)", ""},
      {"threads", "N", "worker threads", "all cores"},
      {"dims", "NXxNYxNZ", ".raw volume: grid points", "from the file name"},
      {"type", "T", ".raw volume: uint8 | uint16 | float32", "from the file name"},
      {"split", "NAME", "structured grids: paper5 | alt5 | kuhn6 (docs/conventions.md §2)", "alt5"},
      {"spacing", "X,Y,Z", ".raw volume: grid spacing", "1,1,1"},
      {"origin", "X,Y,Z", ".raw volume: grid origin", "0,0,0"},
  };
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

MeshReadOptions meshReadOptions(const cli::Args& args) {
  MeshReadOptions read;
  if (auto f = args.get("field")) read.field = *f;
  if (auto d = args.get("dims")) {
    read.raw.dims = parseDims(*d);
    if (!read.raw.dims) throw std::runtime_error("--dims: '" + *d + "' is not NXxNYxNZ");
  }
  if (auto t = args.get("type")) {
    read.raw.type = parseRawType(*t);
    if (!read.raw.type)
      throw std::runtime_error("--type: '" + *t + "' is not uint8, uint16 or float32");
  }
  if (auto s = args.get("split")) {
    auto split = parseGridSplit(*s);
    if (!split) throw std::runtime_error("--split: '" + *s + "' is not paper5, alt5 or kuhn6");
    read.raw.split = *split;
  }
  if (auto v = args.getVec3("spacing")) read.raw.spacing = *v;
  if (auto v = args.getVec3("origin")) read.raw.origin = *v;
  return read;
}

std::pair<int, int> imageSizeOption(const cli::Args& args) {
  const auto size = args.getSize("size").value_or(std::make_pair(512, 512));
  requireMemory(uint64_t(size.first) * uint64_t(size.second) * kRenderBytesPerPixel,
                "--size " + std::to_string(size.first) + "x" + std::to_string(size.second) +
                    ": a render of " + std::to_string(kRenderBytesPerPixel) + " bytes per pixel");
  return size;
}

Scene loadScene(const cli::Args& args) {
  Scene scene;
  imageSizeOption(args);  // before any work
  const auto start = std::chrono::steady_clock::now();
  const bool isDefault = args.positional().empty();
  if (isDefault) {
    scene.meshLabel = "default scene (fuel 64³, alt5)";
    scene.mesh = defaultSceneMesh();
  } else {
    const std::string& path = args.positional()[0];
    scene.meshLabel = path;
    scene.mesh = readMesh(path, meshReadOptions(args));
  }
  scene.loadSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  applySceneOptions(args, isDefault, scene.mesh.bounds(), scene.mesh.scalarMin(),
                    scene.mesh.scalarMax(), scene);
  return scene;
}

void applySceneOptions(const cli::Args& args, bool isDefault, const Bounds& bounds,
                       double scalarMin, double scalarMax, Scene& scene) {
  const auto [width, height] = imageSizeOption(args);
  scene.tf = isDefault ? defaultSceneTransferFunction()
                       : TransferFunction::ramp(scalarMin, scalarMax);
  if (auto tf = args.get("tf")) scene.tf = readTransferFunction(*tf);

  const double fov = args.getDouble("fov").value_or(30.0);
  const glm::dvec3 up = args.getVec3("up").value_or(glm::dvec3(0.0, 1.0, 0.0));
  // ParaView's default view: down −Z with +Y up, the whole bounding box in view.
  scene.camera = isDefault
                     ? defaultSceneCamera(width, height, fov)
                     : fitCamera(bounds, glm::dvec3(0, 0, 1), up, fov, width, height);
  if (isDefault && args.has("up")) scene.camera.up = up;
  const glm::dvec3 defaultTarget = scene.camera.target;
  const auto eye = args.getVec3("eye");
  const auto target = args.getVec3("target");
  if (target) scene.camera.target = *target;
  if (eye) {
    scene.camera.eye = *eye;
  } else if (target) {
    scene.camera.eye = *target + (scene.camera.eye - defaultTarget);
  }
  if (auto h = args.getDouble("ortho-height")) {
    scene.camera.orthographic = true;
    scene.camera.heightWorld = *h;
  }
  try {
    Camera check(scene.camera);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("camera: ") + e.what());
  }

  if (auto b = args.get("backend")) {
    auto kind = parseBackendKind(*b);
    if (!kind) throw std::runtime_error("--backend: '" + *b + "' is not projection, bvh or walk");
    scene.backend = *kind;
  }
  if (auto i = args.get("integrator")) {
    auto kind = parseIntegratorKind(*i);
    if (!kind)
      throw std::runtime_error("--integrator: '" + *i + "' is not samples, exact or preintegrated");
    scene.integrator.kind = *kind;
  }
  scene.integrator.samples = args.getInt("samples", 1, 1 << 20).value_or(8);
  scene.integrator.tableSize =
      args.getInt("table-size", 2, PreintegratedIntegrator::kMaxTableSize).value_or(128);
  const double diag = bounds.diagonal();
  scene.integrator.unitDistance = diag > 0.0 ? diag / 100.0 : 1.0;
  if (auto u = args.getDouble("unit-distance")) {
    if (!(*u > 0.0))
      throw std::runtime_error("--unit-distance: " + *args.get("unit-distance") +
                               " must be positive");
    scene.integrator.unitDistance = *u;
  }
  if (auto bg = args.getVec3("background")) scene.background = *bg;
  if (auto eps = args.getDouble("termination")) {
    if (!(*eps >= 0.0 && *eps <= 1.0))
      throw std::runtime_error("--termination: " + *args.get("termination") + " is outside [0, 1]");
    scene.render.termination = *eps;
  }
  scene.source.cull = !args.has("no-cull");
  scene.threads = args.getInt("threads", 1, 1024).value_or(0);
}

}  // namespace tet
