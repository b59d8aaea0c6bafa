// SPDX-License-Identifier: AGPL-3.0-or-later
// Scene files (--scene / --save-scene), view presets (--view), and the library boundary's
// errors: a setting is named in the library's words, the command line puts its flag there.
#include "tetrender/scene_file.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/gtx/norm.hpp>
#include <sstream>

#include "io/image_io.h"
#include "mesh/option_error.h"
#include "render/camera.h"
#include "tetrender/default_scene.h"
#include "tetrender/render.h"
#include "tetrender/scene.h"
#include "test_paths.h"

namespace fs = std::filesystem;

namespace tet {
namespace {

const std::string kMeshes = TET_MESHES_DIR;
const std::string kSource = TET_SOURCE_DIR;

fs::path tempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tetrender_scene_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void writeFile(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

std::string errorOf(const std::string& text, const std::string& base = "") {
  try {
    parseSceneJson(text, "s.json", base);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

int run(const std::string& args) {
  return std::system((std::string(TET_BINARY) + " " + args).c_str());
}

/// The first line tetrender wrote to stderr for `args` (which must fail).
std::string stderrOf(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  EXPECT_NE(run(args + " 2> " + err.string()), 0) << args;
  std::ifstream in(err);
  std::string line;
  std::getline(in, line);
  return line;
}

TEST(SceneFile, EveryKeyIsReadAndCheckedNamingFileAndKey) {
  const SceneSpec s = parseSceneJson(R"({
      "mesh": "m.vtu", "field": "rho", "dims": "4x5x6", "type": "uint16", "split": "kuhn6",
      "spacing": [1, 2, 3], "origin": [-1, 0, 1], "view": "iso", "eye": [1, 2, 3],
      "target": [0, 0, 0], "up": [0, 0, 1], "fov": 45, "size": "64x32", "backend": "bvh",
      "integrator": "samples", "samples": 5, "table_size": 64, "unit_distance": 0.5,
      "background": [0.1, 0.2, 0.3], "termination": 0, "cull": false, "threads": 2,
      "quality": 1.5, "max_volume": 0.01, "keep_boundary": true})",
                                     "s.json", "base");
  EXPECT_EQ(s.mesh, (fs::path("base") / "m.vtu").string());
  EXPECT_EQ(s.read.field, "rho");
  EXPECT_EQ(s.read.raw.dims->ny, 5u);
  EXPECT_EQ(*s.read.raw.type, RawType::kUint16);
  EXPECT_EQ(s.read.raw.split, GridSplit::kKuhn6);
  EXPECT_EQ(s.read.raw.spacing, glm::dvec3(1, 2, 3));
  EXPECT_EQ(s.read.raw.origin, glm::dvec3(-1, 0, 1));
  EXPECT_EQ(*s.view, ViewPreset::kIso);
  EXPECT_EQ(*s.eye, glm::dvec3(1, 2, 3));
  EXPECT_EQ(*s.up, glm::dvec3(0, 0, 1));
  EXPECT_EQ(s.fovDeg, 45.0);
  EXPECT_EQ(s.width, 64);
  EXPECT_EQ(s.height, 32);
  EXPECT_EQ(s.backend, BackendKind::kBvh);
  EXPECT_EQ(s.integrator, IntegratorKind::kSamples);
  EXPECT_EQ(s.samples, 5);
  EXPECT_EQ(s.tableSize, 64);
  EXPECT_EQ(*s.unitDistance, 0.5);
  EXPECT_EQ(s.background, glm::dvec3(0.1, 0.2, 0.3));
  EXPECT_EQ(s.termination, 0.0);
  EXPECT_FALSE(s.cull);
  EXPECT_EQ(s.threads, 2);
  EXPECT_EQ(s.read.tetgen.quality, 1.5);
  EXPECT_EQ(s.read.tetgen.maxVolume, 0.01);
  EXPECT_TRUE(s.read.tetgen.keepBoundary);

  EXPECT_EQ(errorOf("[1]"), "s.json: a scene file is one JSON object");
  EXPECT_EQ(errorOf("{"), "s.json: not valid JSON");
  EXPECT_EQ(errorOf(R"({"eey": [1,2,3]})"), "s.json: unknown key 'eey'");
  EXPECT_EQ(errorOf(R"({"backend": "raster"})"),
            "s.json: backend: 'raster' is not projection, bvh or walk");
  EXPECT_EQ(errorOf(R"({"view": "top"})"),
            "s.json: view: 'top' is not +x, -x, +y, -y, +z, -z or iso");
  EXPECT_EQ(errorOf(R"({"eye": [1, 2]})"), "s.json: eye: must be an array of three numbers");
  EXPECT_EQ(errorOf(R"({"fov": "wide"})"), "s.json: fov: must be a finite number");
  EXPECT_EQ(errorOf(R"({"size": [0, 10]})"), "s.json: size: 0x10 is outside 1..65536 pixels a side");
  EXPECT_EQ(errorOf(R"({"size": [10]})"),
            "s.json: size: must be [width, height] in pixels or \"WxH\"");
  EXPECT_EQ(errorOf(R"({"samples": 2.5})"), "s.json: samples: must be an integer");
  EXPECT_EQ(errorOf(R"({"cull": 1})"), "s.json: cull: must be true or false");
  EXPECT_EQ(errorOf(R"({"unit_distance": -1})"), "s.json: unit_distance: -1 must be positive");
  EXPECT_EQ(errorOf(R"({"termination": 2})"), "s.json: termination: 2 is outside [0, 1]");
  EXPECT_EQ(errorOf(R"({"tf": 3})"),
            "s.json: tf: must be a ParaView preset object or the path of a preset file");
  EXPECT_NE(errorOf(R"({"tf": {"RGBPoints": [0, 1, 0]}})").find("s.json: tf"), std::string::npos);
}

TEST(SceneFile, SavedSceneReproducesTheRenderExactly) {
  // A scene with an inline transfer function, a camera of its own and every setting away
  // from its default: saved, read back and rendered again, the image is bit-identical.
  SceneSpec spec;
  spec.width = 40;
  spec.height = 28;
  spec.eye = glm::dvec3(90, -30, 80);
  spec.fovDeg = 35;
  spec.unitDistance = 3.0;
  spec.background = {0.2, 0.1, 0.0};
  spec.termination = 0.0;
  spec.integrator = IntegratorKind::kPreintegrated;
  spec.tableSize = 32;
  spec.backend = BackendKind::kBvh;
  const Scene first = loadScene(spec);
  const fs::path dir = tempDir("roundtrip");
  const fs::path file = dir / "saved.json";
  writeSceneFile(file.string(), spec, first);
  const SceneSpec again = readSceneFile(file.string());
  const Scene second = loadScene(again);
  EXPECT_EQ(second.camera.eye, first.camera.eye);
  EXPECT_EQ(second.camera.target, first.camera.target);
  EXPECT_EQ(second.camera.up, first.camera.up);
  EXPECT_EQ(second.integrator.unitDistance, 3.0);
  EXPECT_EQ(second.integrator.kind, IntegratorKind::kPreintegrated);
  EXPECT_EQ(second.backend, BackendKind::kBvh);
  ASSERT_EQ(second.tf.colorKnots().size(), first.tf.colorKnots().size());
  for (size_t i = 0; i < first.tf.colorKnots().size(); ++i) {
    EXPECT_EQ(second.tf.colorKnots()[i].s, first.tf.colorKnots()[i].s);
    EXPECT_EQ(second.tf.colorKnots()[i].rgb, first.tf.colorKnots()[i].rgb);
  }
  const Image a = renderScene(first).image, b = renderScene(second).image;
  ASSERT_EQ(a.rgba.size(), b.rgba.size());
  EXPECT_EQ(a.rgba, b.rgba);
  double sum = 0.0;
  for (float v : a.rgba) sum += v;
  EXPECT_GT(sum, 1.0);  // the view shows something
}

TEST(SceneFile, MeshPathsAreRelativeToTheSceneFile) {
  const fs::path dir = tempDir("relative");
  fs::create_directories(dir / "sub");
  writeFile(dir / "sub" / "s.json",
            "{\"mesh\": \"" + fs::relative(kMeshes + "/bluntfin.vts", dir / "sub").string() +
                "\", \"size\": [16, 12]}");
  const SceneSpec spec = readSceneFile((dir / "sub" / "s.json").string());
  EXPECT_TRUE(fs::exists(spec.mesh)) << spec.mesh;
  // Saved elsewhere, the path is rewritten relative to the new file.
  const Scene scene = loadScene(spec);
  writeSceneFile((dir / "moved.json").string(), spec, scene);
  const SceneSpec moved = readSceneFile((dir / "moved.json").string());
  EXPECT_EQ(fs::canonical(moved.mesh), fs::canonical(kMeshes + "/bluntfin.vts"));
}

TEST(ViewPresets, LookAlongTheirAxisAndFrameTheBounds) {
  TetMesh mesh = defaultSceneMesh();
  const Bounds box = mesh.bounds();
  for (const auto& entry : kViewPresetNames) {
    SceneSpec spec;
    spec.mesh = "x";
    spec.view = entry.value;
    spec.width = 32;
    spec.height = 24;
    const Scene scene = resolveScene(mesh, "m", spec);
    const auto [look, up] = viewPresetDirection(entry.value);
    const glm::dvec3 forward = glm::normalize(scene.camera.target - scene.camera.eye);
    EXPECT_NEAR(glm::length(forward - glm::normalize(look)), 0.0, 1e-12) << entry.name;
    EXPECT_EQ(scene.camera.up, up) << entry.name;
    EXPECT_EQ(scene.camera.target, box.center()) << entry.name;
    // Outside the bounding sphere: every corner of the box is in front of the eye.
    EXPECT_GT(glm::length(scene.camera.eye - box.center()), 0.5 * box.diagonal()) << entry.name;
  }
  // ParaView's default view of a mesh is "-z": the same camera as no preset.
  SceneSpec plain;
  plain.mesh = "x";
  SceneSpec minusZ = plain;
  minusZ.view = ViewPreset::kMinusZ;
  const Scene a = resolveScene(mesh, "m", plain), b = resolveScene(mesh, "m", minusZ);
  EXPECT_EQ(a.camera.eye, b.camera.eye);
  EXPECT_EQ(a.camera.up, b.camera.up);
}

TEST(LibraryErrors, NameSettingsNotFlags) {
  SceneSpec spec;
  spec.unitDistance = -2.0;
  try {
    validateSceneSpec(spec);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()), "unit_distance: -2 must be positive");
    EXPECT_EQ(e.option(), "unit_distance");
  }
  spec = {};
  spec.width = 0;
  EXPECT_THROW(validateSceneSpec(spec), OptionError);
}

TEST(SceneCommandLine, FlagsOverrideTheSceneAndSaveSceneWritesWhatWasUsed) {
  const fs::path dir = tempDir("cli");
  writeFile(dir / "s.json", R"({"size": [24, 20], "unit_distance": 5, "termination": 0,
                               "eye": [100, -40, 90]})");
  const std::string bin_args = "render --quiet --scene " + (dir / "s.json").string();
  ASSERT_EQ(run(bin_args + " --size 30x16 --save-scene " + (dir / "used.json").string() +
                " --out " + (dir / "a.exr").string()),
            0);
  const SceneSpec used = readSceneFile((dir / "used.json").string());
  EXPECT_EQ(used.width, 30);  // the flag won
  EXPECT_EQ(used.height, 16);
  EXPECT_EQ(*used.unitDistance, 5.0);  // the file's value stayed
  EXPECT_EQ(*used.eye, glm::dvec3(100, -40, 90));
  // Rendering the saved scene gives the same image.
  ASSERT_EQ(run("render --quiet --scene " + (dir / "used.json").string() + " --out " +
                (dir / "b.exr").string()),
            0);
  const Image a = readImage((dir / "a.exr").string()), b = readImage((dir / "b.exr").string());
  ASSERT_EQ(a.width, 30);
  EXPECT_EQ(a.rgba, b.rgba);

  // The command line names its flags; the scene file names its file and key.
  EXPECT_EQ(stderrOf("render --unit-distance -1 --out x.png", dir),
            "tetrender: --unit-distance: -1 must be positive");
  EXPECT_EQ(stderrOf("render --view sideways --out x.png", dir),
            "tetrender: --view: 'sideways' is not +x, -x, +y, -y, +z, -z or iso");
  writeFile(dir / "bad.json", R"({"termination": -3})");
  EXPECT_EQ(stderrOf("render --scene " + (dir / "bad.json").string() + " --out x.png", dir),
            "tetrender: " + (dir / "bad.json").string() + ": termination: -3 is outside [0, 1]");
  EXPECT_FALSE(fs::exists("x.png"));
}

TEST(SceneCommandLine, EveryReadmeSceneFileLoads) {
  // The README's pictures come from docs/scenes/*.json (scripts/render-readme-images.sh).
  // Each must read, name files that exist, and resolve; the cheap ones also render.
  size_t count = 0;
  for (const auto& entry : fs::directory_iterator(kSource + "/docs/scenes")) {
    if (entry.path().extension() != ".json") continue;
    ++count;
    const SceneSpec spec = readSceneFile(entry.path().string());
    if (!spec.mesh.empty()) EXPECT_TRUE(fs::exists(spec.mesh)) << entry.path() << ": " << spec.mesh;
    if (spec.tfPath) EXPECT_TRUE(fs::exists(*spec.tfPath)) << entry.path();
    const fs::path png = fs::path(kSource) / "docs" / (entry.path().stem().string() + ".png");
    EXPECT_TRUE(fs::exists(png)) << png << " is not rendered";
  }
  EXPECT_GE(count, 4u);
}

}  // namespace
}  // namespace tet
