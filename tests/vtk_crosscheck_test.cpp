// SPDX-License-Identifier: AGPL-3.0-or-later
// The VTK readers against files written by VTK itself (Debian's python3-vtk9 running
// tests/write_with_vtk.py), not only by this project's own test encoder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "io/mesh_reader.h"
#include "io/mesh_writer.h"
#include "test_paths.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

const std::string kBluntFin = std::string(TET_MESHES_DIR) + "/bluntfin.vts";

/// What the VTK helper printed and how it ended.
struct HelperRun {
  int status = -1;  ///< std::system's status; 0 on success
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Runs tests/write_with_vtk.py with `arguments`, stdout and stderr captured in `dir`.
/// python3-vtk9 is installed by scripts/install-deps.sh, so a failure here is a failure.
HelperRun runHelper(const std::string& arguments, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path out = dir / "helper_stdout.txt", err = dir / "helper_stderr.txt";
  const std::string command = "/usr/bin/python3 '" + std::string(TET_SOURCE_DIR) +
                              "/tests/write_with_vtk.py' " + arguments + " >'" + out.string() +
                              "' 2>'" + err.string() + "'";
  HelperRun run;
  run.status = std::system(command.c_str());
  run.out = slurp(out);
  run.err = slurp(err);
  return run;
}

class VtkCrossCheck : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    s_dir = fs::temp_directory_path() / ("tet_vtk_cross_" + std::to_string(::getpid()));
    s_helper = runHelper("'" + kBluntFin + "' '" + (s_dir / "files").string() + "'", s_dir);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(s_dir, ec);
  }
  void SetUp() override {
    // No skip: VTK is a declared dependency, so a helper that fails fails the test.
    ASSERT_EQ(s_helper.status, 0) << "tests/write_with_vtk.py failed (exit status "
                                  << s_helper.status << "); its stderr:\n"
                                  << s_helper.err;
  }
  static TetMesh read(const std::string& name, const std::string& field = "") {
    MeshReadOptions options;
    options.field = field;
    return readMesh((s_dir / "files" / name).string(), options);
  }
  static std::vector<std::string> xmlModes() {
    std::vector<std::string> modes{"ascii-u32"};
    for (const char* m : {"binary", "appended-raw", "appended-base64"})
      for (const char* z : {"", "-zlib"})
        for (const char* h : {"-u32", "-u64"}) modes.push_back(std::string(m) + z + h);
    return modes;
  }
  static inline fs::path s_dir;
  static inline HelperRun s_helper;
};

// Tets as vertex sets: printed (ASCII) coordinates may flip the computed orientation of the
// grid's zero-volume tets, and with it the order TetMesh normalises them to.
std::vector<Tet> unorderedTets(const TetMesh& mesh) {
  std::vector<Tet> tets = mesh.tets();
  for (Tet& t : tets) std::sort(t.begin(), t.end());
  return tets;
}

void expectNear(const TetMesh& a, const TetMesh& b, double relative) {
  ASSERT_EQ(a.vertexCount(), b.vertexCount());
  EXPECT_EQ(unorderedTets(a), unorderedTets(b));
  const double scale = std::max(1.0, b.bounds().diagonal());
  for (size_t i = 0; i < a.vertexCount(); ++i) {
    ASSERT_LE(glm::length(a.positions()[i] - b.positions()[i]), relative * scale) << i;
    ASSERT_NEAR(a.scalars()[i], b.scalars()[i], relative * std::abs(b.scalars()[i]) + 1e-30) << i;
  }
}

// Every interior face in exactly two tets, none in more.
void expectConforming(const TetMesh& mesh) {
  std::map<std::array<uint32_t, 3>, int> use;
  for (const Tet& t : mesh.tets())
    for (int skip = 0; skip < 4; ++skip) {
      std::array<uint32_t, 3> f{};
      for (int k = 0, n = 0; k < 4; ++k)
        if (k != skip) f[n++] = t[k];
      std::sort(f.begin(), f.end());
      ++use[f];
    }
  size_t over = 0;
  for (const auto& [face, n] : use) over += n > 2;
  EXPECT_EQ(over, 0u);
}

TEST_F(VtkCrossCheck, StructuredGridInEveryVtkEncodingEqualsTheOriginal) {
  MeshReadOptions options;
  options.field = "Density";
  const TetMesh original = readMesh(kBluntFin, options);
  for (const auto& mode : xmlModes()) {
    SCOPED_TRACE(mode);
    const TetMesh mesh = read("bluntfin_" + mode + ".vts", "Density");
    EXPECT_EQ(mesh.positions(), original.positions());
    EXPECT_EQ(mesh.tets(), original.tets());
    EXPECT_EQ(mesh.scalars(), original.scalars());
  }
  const TetMesh binary = read("grid_binary.vtk", "Density");
  EXPECT_EQ(binary.positions(), original.positions());
  EXPECT_EQ(binary.scalars(), original.scalars());
  expectNear(read("grid_ascii.vtk", "Density"), original, 1e-5);
  // Momentum is VECTORS in legacy files and a 3-component DataArray in XML.
  EXPECT_EQ(read("grid_binary.vtk", "Momentum:1").scalars(),
            read("bluntfin_appended-raw-zlib-u64.vts", "Momentum:1").scalars());
  EXPECT_EQ(read("grid_binary.vtk", "StagnationEnergy").scalars(),
            read("bluntfin_binary-zlib-u32.vts", "StagnationEnergy").scalars());
}

TEST_F(VtkCrossCheck, HexahedraSplitConformingWithTheGridsVolume) {
  MeshReadOptions options;
  const double gridVolume = readMesh(kBluntFin, options).totalVolume();
  const TetMesh reference = read("hexes_binary.vtk");
  EXPECT_EQ(reference.vertexCount(), 40960u);
  EXPECT_EQ(reference.tetCount(), 39u * 31 * 31 * 6);
  // Same cells as alt5's, cut along other boundary diagonals: the volumes differ only by
  // the non-planarity of boundary faces (below 5e-9 here, see vtk_xml_test).
  EXPECT_NEAR(reference.totalVolume(), gridVolume, 1e-8 * gridVolume);
  expectConforming(reference);
  for (const auto& mode : xmlModes()) {
    SCOPED_TRACE(mode);
    const TetMesh mesh = read("hexes_" + mode + ".vtu");
    EXPECT_EQ(mesh.positions(), reference.positions());
    EXPECT_EQ(mesh.tets(), reference.tets());
    EXPECT_EQ(mesh.scalars(), reference.scalars());
  }
  expectNear(read("hexes_ascii.vtk"), reference, 1e-5);
}

TEST_F(VtkCrossCheck, ImageAsStructuredPointsAndAsVoxels) {
  const TetMesh points = read("wavelet_binary.vtk");
  EXPECT_EQ(points.vertexCount(), 21u * 21 * 21);
  EXPECT_EQ(points.tetCount(), 20u * 20 * 20 * 5);
  EXPECT_NEAR(points.totalVolume(), (20 * 0.5) * (20 * 0.25) * (20 * 2.0), 1e-9 * 2000.0);
  EXPECT_EQ(points.positions().front(), glm::dvec3(1 - 10 * 0.5, 2 - 10 * 0.25, 3 - 10 * 2.0));
  expectNear(read("wavelet_ascii.vtk"), points, 1e-5);
  for (const auto& mode : xmlModes()) {
    SCOPED_TRACE(mode);
    const TetMesh voxels = read("voxels_" + mode + ".vtu");
    EXPECT_EQ(voxels.positions(), points.positions());
    EXPECT_EQ(voxels.scalars(), points.scalars());
    EXPECT_EQ(voxels.tetCount(), 20u * 20 * 20 * 6);
    EXPECT_NEAR(voxels.totalVolume(), 2000.0, 1e-9 * 2000.0);
    EXPECT_EQ(voxels.zeroVolumeCount(), 0u);
    if (mode == "binary-u32") expectConforming(voxels);
  }
}

TEST_F(VtkCrossCheck, VtkReadsTheFilesWeWrite) {
  MeshReadOptions options;
  options.field = "Momentum:mag";
  const TetMesh mesh = readMesh(kBluntFin, options);
  const std::string path = (s_dir / "files" / "ours.vtk").string();
  writeMesh(path, mesh);
  const HelperRun summary = runHelper("--summary '" + path + "'", s_dir / "summary");
  ASSERT_EQ(summary.status, 0) << "tests/write_with_vtk.py --summary failed; its stderr:\n"
                               << summary.err;
  std::istringstream in(summary.out);
  size_t points = 0, cells = 0, tetra = 0;
  std::string name;
  double scalarSum = 0, coordinateSum = 0;
  in >> points >> cells >> tetra >> name >> scalarSum >> coordinateSum;
  EXPECT_EQ(points, mesh.vertexCount());
  EXPECT_EQ(cells, mesh.tetCount());
  EXPECT_EQ(tetra, mesh.tetCount());
  EXPECT_EQ(name, "Momentum:mag");
  double expectScalars = 0, expectCoordinates = 0;
  for (size_t i = 0; i < mesh.vertexCount(); ++i) {
    expectScalars += mesh.scalars()[i];
    const auto& p = mesh.positions()[i];
    expectCoordinates += p.x + p.y + p.z;
  }
  EXPECT_NEAR(scalarSum, expectScalars, 1e-9 * std::abs(expectScalars));
  EXPECT_NEAR(coordinateSum, expectCoordinates, 1e-9 * std::abs(expectCoordinates));
}

}  // namespace
}  // namespace tet
