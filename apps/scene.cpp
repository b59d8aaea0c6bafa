// SPDX-License-Identifier: AGPL-3.0-or-later
#include "apps/scene.h"

#include <stdexcept>

#include "tetrender/scene_file.h"

namespace tet {

std::vector<cli::OptionSpec> sceneOptionSpecs() {
  return {
      {"scene", "FILE.json", "every render setting from a scene file; flags override it", ""},
      {"save-scene", "FILE.json", "write the scene file of the render as done", ""},
      {"field", "NAME", "point array used as the scalar (a surface: its analytic field)",
       "the first (a surface: boundary-distance)"},
      {"tf", "FILE.json", "transfer function, ParaView preset JSON (docs/conventions.md §4)",
       "Cool to Warm, opacity ramp over the scalar range"},
      {"view", enumChoices<ViewPreset>(kViewPresetNames, "|", "|"),
       "camera preset around the bounds, as ParaView's view directions (+x: looking along +X)",
       "-z"},
      {"eye", "X,Y,Z", "camera position", "fits the whole mesh in view"},
      {"target", "X,Y,Z", "point the camera looks at", "centre of the bounding box"},
      {"up", "X,Y,Z", "camera up vector", "0,1,0"},
      {"fov", "DEG", "vertical field of view in degrees", "30"},
      {"ortho-height", "H", "orthographic camera with this world height of the image", ""},
      {"size", "WxH", "image size in pixels", "512x512"},
      {"unit-distance", "U", "world length over which opacity α gives extinction α/U",
       "bounding-box diagonal / 100"},
      {"background", "R,G,B", "background colour, linear", "0,0,0"},
      {"backend", "NAME",
       "how rays find their tetrahedra: " + enumChoices<BackendKind>(kBackendNames, " | ", " | "),
       "walk"},
      {"integrator", "NAME", enumChoices<IntegratorKind>(kIntegratorNames, " | ", " | "), "exact"},
      {"samples", "N", "samples per tetrahedron for the samples integrator", "8"},
      {"table-size", "N", "preintegrated: scalar nodes per pre-integration table axis", "128"},
      {"termination", "EPS", "early ray termination once transmittance < EPS (0 = off)",
       "0.001953125 (1/512)"},
      {"no-cull", "", "keep tetrahedra that cannot contribute (for checking culling)", ""},
      {"threads", "N", "worker threads", "all cores"},
      {"dims", "NXxNYxNZ", ".raw volume: grid points", "from the file name"},
      {"type", "T", ".raw volume: " + enumChoices<RawType>(kRawTypeNames, " | ", " | "),
       "from the file name"},
      {"split", "NAME",
       "structured grids: " + enumChoices<GridSplit>(kGridSplitNames, " | ", " | ") +
           " (docs/conventions.md §2)",
       "alt5"},
      {"spacing", "X,Y,Z", ".raw volume: grid spacing", "1,1,1"},
      {"origin", "X,Y,Z", ".raw volume: grid origin", "0,0,0"},
  };
}

std::string flagForSetting(const std::string& setting) {
  std::string flag = "--" + setting;
  for (char& c : flag)
    if (c == '_') c = '-';
  if (flag == "--cull") return "--no-cull";
  if (flag == "--camera") return "camera";  // not one flag: eye, target, up, fov together
  return flag;
}

namespace {

template <class E>
E choiceOption(const cli::Args& args, const char* name, std::span<const EnumName<E>> table,
               E fallback) {
  const auto text = args.get(name);
  if (!text) return fallback;
  const auto value = parseEnum<E>(table, *text);
  if (!value)
    throw std::runtime_error(std::string("--") + name + ": '" + *text + "' is not " +
                             enumChoices<E>(table));
  return *value;
}

}  // namespace

MeshReadOptions meshReadOptions(const cli::Args& args, MeshReadOptions read) {
  if (auto f = args.get("field")) read.field = *f;
  if (auto d = args.get("dims")) {
    read.raw.dims = parseDims(*d);
    if (!read.raw.dims) throw std::runtime_error("--dims: '" + *d + "' is not NXxNYxNZ");
  }
  if (args.has("type"))
    read.raw.type = choiceOption<RawType>(args, "type", kRawTypeNames, RawType::kUint8);
  read.raw.split = choiceOption<GridSplit>(args, "split", kGridSplitNames, read.raw.split);
  if (auto v = args.getVec3("spacing")) read.raw.spacing = *v;
  if (auto v = args.getVec3("origin")) read.raw.origin = *v;
  return read;
}

std::pair<int, int> imageSizeOption(const cli::Args& args) {
  const auto size = args.getSize("size").value_or(std::make_pair(512, 512));
  withFlagNames([&] { checkImageSize(size.first, size.second); });
  return size;
}

SceneSpec sceneSpec(const cli::Args& args) {
  SceneSpec spec;
  if (auto path = args.get("scene")) spec = readSceneFile(*path);
  if (!args.positional().empty()) spec.mesh = args.positional()[0];
  spec.read = meshReadOptions(args, spec.read);
  if (auto tf = args.get("tf")) {
    spec.tf.reset();
    spec.tfPath = *tf;
  }
  if (args.has("view")) {
    spec.view = choiceOption<ViewPreset>(args, "view", kViewPresetNames, ViewPreset::kMinusZ);
    // A preset on the command line replaces the scene file's camera position.
    if (args.has("scene") && !args.has("eye")) spec.eye.reset();
    if (args.has("scene") && !args.has("target")) spec.target.reset();
    if (args.has("scene") && !args.has("up")) spec.up.reset();
  }
  if (auto v = args.getVec3("eye")) spec.eye = *v;
  if (auto v = args.getVec3("target")) spec.target = *v;
  if (auto v = args.getVec3("up")) spec.up = *v;
  if (auto v = args.getDouble("fov")) spec.fovDeg = *v;
  if (auto v = args.getDouble("ortho-height")) spec.orthoHeight = *v;
  if (auto s = args.getSize("size")) std::tie(spec.width, spec.height) = *s;
  spec.backend = choiceOption<BackendKind>(args, "backend", kBackendNames, spec.backend);
  spec.integrator =
      choiceOption<IntegratorKind>(args, "integrator", kIntegratorNames, spec.integrator);
  if (auto n = args.getInt("samples", 1, 1 << 20)) spec.samples = *n;
  if (auto n = args.getInt("table-size", 2, PreintegratedIntegrator::kMaxTableSize))
    spec.tableSize = *n;
  if (auto u = args.getDouble("unit-distance")) spec.unitDistance = *u;
  if (auto bg = args.getVec3("background")) spec.background = *bg;
  if (auto eps = args.getDouble("termination")) spec.termination = *eps;
  if (args.has("no-cull")) spec.cull = false;
  if (auto n = args.getInt("threads", 1, 1024)) spec.threads = *n;
  withFlagNames([&] { validateSceneSpec(spec); });
  return spec;
}

Scene loadScene(const cli::Args& args) {
  const SceneSpec spec = sceneSpec(args);
  const auto savePath = args.get("save-scene");
  Scene scene = withFlagNames([&] { return tet::loadScene(spec); });
  if (savePath) writeSceneFile(*savePath, spec, scene);
  return scene;
}

}  // namespace tet
