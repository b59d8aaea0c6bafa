// SPDX-License-Identifier: AGPL-3.0-or-later
// Reproducible images: `tetrender render` stores the scene file of the render in the image's
// metadata, `tetrender info IMAGE` prints it and `tetrender render --scene IMAGE` renders it
// again. The checks go through the command line, as a user would, and compare against the
// other path to the same scene (--save-scene) and against a second render.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/image_io.h"
#include "tetrender/scene_file.h"
#include "test_paths.h"

namespace fs = std::filesystem;

namespace tet {
namespace {

using nlohmann::json;

const std::string kMeshes = TET_MESHES_DIR;

fs::path tempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tetrender_image_scene_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int run(const std::string& args) {
  return std::system((std::string(TET_BINARY) + " " + args).c_str());
}

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The first line of a file.
std::string firstLine(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

// Renders `args` to `first`, then `--scene first` to `second`: the two images must be equal
// bit for bit (pixels as read back), and show something.
void expectReRenderedExactly(const std::string& args, const fs::path& first,
                             const fs::path& second) {
  ASSERT_EQ(run("render --quiet " + args + " --out " + first.string()), 0) << args;
  ASSERT_EQ(run("render --quiet --scene " + first.string() + " --out " + second.string()), 0);
  const Image a = readImage(first.string()), b = readImage(second.string());
  ASSERT_GT(a.width, 0);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.rgba, b.rgba) << args << ": " << first.filename() << " rendered again differs";
  double sum = 0.0;
  for (size_t i = 0; i < a.rgba.size(); i += 4) sum += a.rgba[i] + a.rgba[i + 1] + a.rgba[i + 2];
  EXPECT_GT(sum, 1.0) << args << ": the view shows nothing";
}

// Every render here reads its mesh and builds its structures anew (the default scene's
// 1.25 M tets the most): each is counted, the sanitizer build runs them too.
TEST(ImageScene, RenderingTheSceneAnImageKeepsGivesTheSameImageBitForBit) {
  const fs::path dir = tempDir("again");
  const std::string mesh = kMeshes + "/bluntfin.vts";
  // A mesh, a field, a camera and settings away from their defaults, in PNG and in EXR.
  const std::string args = mesh +
                           " --field Density --size 48x36 --view iso --fov 40 "
                           "--unit-distance 0.7 --termination 0 --background 0.1,0.2,0.3";
  expectReRenderedExactly(args, dir / "a.png", dir / "b.png");
  expectReRenderedExactly(args + " --integrator preintegrated --backend bvh", dir / "a.exr",
                          dir / "b.exr");
  // The legend is part of the scene: kept, and drawn again (in TIFF, whose ImageDescription
  // tag keeps the scene).
  expectReRenderedExactly(args + " --legend --size 96x72", dir / "l.tif", dir / "m.tif");
  ASSERT_EQ(run("render --quiet " + args + " --size 96x72 --out " + (dir / "n.tif").string()), 0);
  EXPECT_NE(readImage((dir / "l.tif").string()).rgba, readImage((dir / "n.tif").string()).rgba)
      << "the legend drew nothing";

  // Flags override the image's scene, as they override a scene file.
  ASSERT_EQ(run("render --quiet --scene " + (dir / "a.png").string() + " --size 24x20 --out " +
                (dir / "small.png").string()),
            0);
  const Image small = readImage((dir / "small.png").string());
  EXPECT_EQ(small.width, 24);
  EXPECT_EQ(small.height, 20);
}

TEST(ImageScene, TheDefaultSceneIsRenderedAgainBitForBit) {
  // No MESH: the embedded default scene, which the stored scene names by having no "mesh".
  const fs::path dir = tempDir("default");
  expectReRenderedExactly("--size 40x30", dir / "d.png", dir / "e.png");
  expectReRenderedExactly("--size 40x30", dir / "d.exr", dir / "e.exr");
}

TEST(ImageScene, InfoPrintsTheSceneFileSaveSceneWrites) {
  const fs::path dir = tempDir("info");
  fs::create_directories(dir / "scenes");
  const auto info = [&](const fs::path& image) {
    const fs::path out = dir / "info.json", err = dir / "info.txt";
    EXPECT_EQ(run("info " + image.string() + " > " + out.string() + " 2> " + err.string()), 0);
    EXPECT_EQ(firstLine(err), image.string() + ": rendered by tetrender " + tetrenderVersion());
    return json::parse(readText(out));  // throws unless it is JSON, and JSON alone
  };
  // The default scene: exactly what --save-scene writes.
  ASSERT_EQ(run("render --quiet --size 32x24 --save-scene " + (dir / "scenes" / "d.json").string() +
                " --out " + (dir / "d.png").string()),
            0);
  EXPECT_EQ(info(dir / "d.png"), json::parse(readText(dir / "scenes" / "d.json")));
  EXPECT_FALSE(info(dir / "d.png").contains("legend"));

  // A mesh given by a relative path: --save-scene writes it relative to its own folder, the
  // image keeps it absolute, as it was resolved (against the folder the render ran in).
  const fs::path meshDir = fs::path(kMeshes);
  const std::string relative = fs::relative(meshDir / "bluntfin.vts", dir).string();
  ASSERT_EQ(std::system(("cd " + dir.string() + " && " + TET_BINARY + " render --quiet " +
                         relative + " --size 30x20 --legend --save-scene scenes/m.json --out m.exr")
                            .c_str()),
            0);
  json saved = json::parse(readText(dir / "scenes" / "m.json"));
  json stored = info(dir / "m.exr");
  ASSERT_TRUE(stored.contains("mesh"));
  const fs::path storedMesh = stored["mesh"].get<std::string>();
  EXPECT_TRUE(storedMesh.is_absolute()) << storedMesh;
  EXPECT_EQ(storedMesh, (dir / relative).lexically_normal());
  EXPECT_EQ(storedMesh, (dir / "scenes" / saved["mesh"].get<std::string>()).lexically_normal());
  EXPECT_TRUE(fs::exists(storedMesh));
  EXPECT_EQ(stored.value("legend", false), true);
  saved.erase("mesh");
  stored.erase("mesh");
  EXPECT_EQ(stored, saved);

  // So the image renders again from anywhere: moved to another folder, run from another.
  fs::create_directories(dir / "elsewhere");
  fs::rename(dir / "m.exr", dir / "elsewhere" / "moved.exr");
  ASSERT_EQ(std::system(("cd / && " + std::string(TET_BINARY) + " render --quiet --scene " +
                         (dir / "elsewhere" / "moved.exr").string() + " --out " +
                         (dir / "again.exr").string())
                            .c_str()),
            0);
  EXPECT_EQ(readImage((dir / "again.exr").string()).rgba,
            readImage((dir / "elsewhere" / "moved.exr").string()).rgba);
}

TEST(ImageScene, AnImageWithoutASceneIsRefusedInOneLineNamingTheFile) {
  const fs::path dir = tempDir("none");
  const fs::path plain = dir / "plain.png";
  writeImage(plain.string(), Image(8, 6), glm::dvec3(0.5), false);  // no texts
  const fs::path err = dir / "err.txt", out = dir / "out.png";
  const std::string expected =
      "tetrender: " + plain.string() +
      ": no tetrender scene in the image's metadata (only images written by tetrender render "
      "hold one)";
  EXPECT_NE(run("info " + plain.string() + " > /dev/null 2> " + err.string()), 0);
  EXPECT_EQ(readText(err), expected + "\n");
  EXPECT_NE(
      run("render --scene " + plain.string() + " --out " + out.string() + " 2> " + err.string()),
      0);
  EXPECT_EQ(readText(err), expected + "\n");
  EXPECT_FALSE(fs::exists(out));
  // A file that is neither an image nor a scene file.
  std::ofstream(dir / "notes.txt") << "not a scene\n";
  EXPECT_NE(run("render --scene " + (dir / "notes.txt").string() + " --out " + out.string() +
                " 2> " + err.string()),
            0);
  EXPECT_EQ(readText(err), "tetrender: " + (dir / "notes.txt").string() +
                               ": neither a scene file (JSON) nor an image\n");
  EXPECT_FALSE(fs::exists(out));
}

TEST(ImageScene, TextsSurviveEveryFormatWritten) {
  // The library's own round trip, texts with quotes, newlines and non-ASCII characters.
  const fs::path dir = tempDir("texts");
  const ImageTexts texts = {{"tetrender:scene", "{\n  \"field\": \"Dichte \\\"ρ\\\"\"\n}\n"},
                            {"tetrender:version", "9.8.7"}};
  for (const char* name : {"t.png", "t.exr", "t.tif"}) {
    const fs::path path = dir / name;
    writeImage(path.string(), Image(4, 3), glm::dvec3(0.0), false, texts);
    for (const auto& [key, value] : texts)
      EXPECT_EQ(readImageText(path.string(), key), value) << name;
    EXPECT_EQ(readImageText(path.string(), "tetrender:other"), std::nullopt) << name;
  }
}

}  // namespace
}  // namespace tet
