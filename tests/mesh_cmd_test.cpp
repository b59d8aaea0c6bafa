// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender mesh` and `tetrender render SURFACE` end to end, through the real binary.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "io/surface_files.h"
#include "io/tetgen_files.h"
#include "mesh/fields.h"
#include "test_paths.h"

namespace tet {
namespace {

namespace fs = std::filesystem;
const std::string kData = TET_MESHES_DIR + "/";

fs::path scratchDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tetrender_mesh_cmd_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int run(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(TET_BINARY) + " " + args + " >" + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(MeshCommand, WritesANodeFileWithTheRequestedField) {
  const fs::path dir = scratchDir("write");
  const fs::path out = dir / "sphere.node";
  ASSERT_EQ(run("mesh " + kData + "sphere.off --max-volume 0.002 --keep-boundary --field z --out " +
                    out.string(),
                dir / "log"),
            0)
      << slurp(dir / "log");
  const TetMesh m = readTetGenMesh(out.string(), "");
  EXPECT_GT(m.tetCount(), 200u);
  for (size_t i = 0; i < m.vertexCount(); ++i) ASSERT_EQ(m.scalars()[i], m.positions()[i].z);
  EXPECT_NE(slurp(dir / "log").find("TetGen -pzQq2a0.002Y"), std::string::npos);
}

TEST(MeshCommand, SamplesARawVolumeAtTheVertices) {
  const fs::path dir = scratchDir("volume");
  // A 2×2×2 float32 volume whose value is 1 + x + 2y + 4z over [0,1]³.
  const fs::path raw = dir / "ramp_2x2x2_float32.raw";
  {
    std::ofstream f(raw, std::ios::binary);
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          const float v = 1.0f + i + 2.0f * j + 4.0f * k;
          f.write(reinterpret_cast<const char*>(&v), 4);
        }
  }
  const fs::path out = dir / "star.node";
  ASSERT_EQ(run("mesh " + kData + "star.off --max-volume 0.0005 --volume " + raw.string() +
                    " --origin=-0.5,-0.5,-0.5 --out " + out.string(),
                dir / "log"),
            0)
      << slurp(dir / "log");
  const TetMesh m = readTetGenMesh(out.string(), "");
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const glm::dvec3 q = m.positions()[i] + glm::dvec3(0.5);  // star.off lies in [-0.5, 0.5]³
    ASSERT_NEAR(m.scalars()[i], 1 + q.x + 2 * q.y + 4 * q.z, 1e-5);
  }
}

TEST(MeshCommand, BadSurfaceWritesNothingAndSaysWhy) {
  const fs::path dir = scratchDir("bad");
  const std::string lines = slurp(kData + "sphere.off");
  {
    std::ofstream f(dir / "open.off");
    f << "OFF\n162 319 0\n" << lines.substr(lines.find('\n', lines.find("320")) + 1);
  }
  // The last face line is now surplus: the reader, not TetGen, must reject it.
  EXPECT_EQ(run("mesh " + (dir / "open.off").string() + " --out " + (dir / "o.node").string(),
                dir / "log"),
            1);
  EXPECT_NE(slurp(dir / "log").find("open.off:"), std::string::npos) << slurp(dir / "log");
  EXPECT_FALSE(fs::exists(dir / "o.node"));
  EXPECT_FALSE(fs::exists(dir / "o.ele"));
  EXPECT_EQ(run("mesh " + kData + "sphere.off --field Density --out " + (dir / "d.node").string(),
                dir / "log2"),
            1);
  EXPECT_NE(slurp(dir / "log2").find("'Density' is not an analytic field"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "d.node"));
}

TEST(MeshCommand, RenderAcceptsASurfaceDirectly) {
  const fs::path dir = scratchDir("render");
  const fs::path png = dir / "star.png";
  ASSERT_EQ(run("render " + kData + "star.off --field radius --size 32x32 --out " + png.string() +
                    " --stats " + (dir / "s.json").string(),
                dir / "log"),
            0)
      << slurp(dir / "log");
  EXPECT_TRUE(fs::exists(png));
  EXPECT_NE(slurp(dir / "s.json").find("\"tets\""), std::string::npos);
}

}  // namespace
}  // namespace tet
