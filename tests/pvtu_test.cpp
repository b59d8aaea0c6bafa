// SPDX-License-Identifier: AGPL-3.0-or-later
// ParaView's parallel unstructured grid: pieces written by tetrender come back bit for bit,
// VTK's own reader (vtkXMLPUnstructuredGridReader, python3-vtk9) opens them with the same
// cells, volume and ∫scalar, and broken indices fail with one line naming the file.
#include "io/pvtu.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "io/mesh_reader.h"
#include "mesh/kd_partition.h"
#include "test_paths.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

class Pvtu : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("tet_pvtu_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }
  std::string path(const std::string& name) const { return (m_dir / name).string(); }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
  }
  static std::string errorOf(const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  }
  fs::path m_dir;
};

TetMesh bluntFin() {
  MeshReadOptions read;
  read.field = "Density";
  return readMesh(std::string(TET_MESHES_DIR) + "/bluntfin.vts", read);
}

double scalarIntegral(const TetMesh& mesh) {
  double sum = 0.0;
  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const auto s = mesh.tetScalars(t);
    sum += mesh.tetVolume(t) * 0.25 * (s[0] + s[1] + s[2] + s[3]);
  }
  return sum;
}

TEST_F(Pvtu, PiecesRoundTripBitForBit) {
  const TetMesh mesh = bluntFin();
  const KdPartition kd(mesh.bounds(), sampleCentroids(mesh, 1), 4);
  const std::vector<TetMesh> pieces = kd.pieces(mesh);
  size_t tets = 0;
  for (const TetMesh& p : pieces) tets += p.tetCount();
  EXPECT_EQ(tets, mesh.tetCount());  // every tet in exactly one piece
  writePvtu(path("fin.pvtu"), pieces);
  const auto index = readPvtuIndex(path("fin.pvtu"));
  ASSERT_EQ(index.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(fs::path(index[k]).filename(), "fin_" + std::to_string(k) + ".vtu");
    const TetMesh back = readVtuPieces({index[k]}, "");
    EXPECT_EQ(back.positions(), pieces[k].positions());
    EXPECT_EQ(back.tets(), pieces[k].tets());
    EXPECT_EQ(back.scalars(), pieces[k].scalars());
    EXPECT_EQ(back.scalarName(), "Density");
  }
  const TetMesh whole = readMesh(path("fin.pvtu"), {});
  EXPECT_EQ(whole.tetCount(), mesh.tetCount());
  EXPECT_NEAR(whole.totalVolume(), mesh.totalVolume(), 1e-12 * mesh.totalVolume());
  EXPECT_NEAR(scalarIntegral(whole), scalarIntegral(mesh), 1e-12 * scalarIntegral(mesh));
}

TEST_F(Pvtu, VtkReadsWhatWeWrite) {
  const TetMesh mesh = bluntFin();
  const KdPartition kd(mesh.bounds(), sampleCentroids(mesh, 1), 3);
  writePvtu(path("fin.pvtu"), kd.pieces(mesh));
  const std::string cmd = "/usr/bin/python3 " + std::string(TET_SOURCE_DIR) +
                          "/tests/read_pvtu_with_vtk.py " + path("fin.pvtu") + " >" +
                          path("vtk.json");
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(path("vtk.json"));
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["pieces"], 3);
  EXPECT_EQ(j["cells"], mesh.tetCount());
  EXPECT_EQ(j["cell_types"], nlohmann::json::array({10}));
  EXPECT_EQ(j["scalar"], "Density");
  EXPECT_DOUBLE_EQ(j["range"][0].get<double>(), mesh.scalarMin());
  EXPECT_DOUBLE_EQ(j["range"][1].get<double>(), mesh.scalarMax());
  EXPECT_NEAR(j["volume"].get<double>(), mesh.totalVolume(), 1e-9 * mesh.totalVolume());
  EXPECT_NEAR(j["integral"].get<double>(), scalarIntegral(mesh), 1e-9 * scalarIntegral(mesh));
}

TEST_F(Pvtu, BrokenIndicesFailNamingTheFile) {
  write("none.pvtu",
        "<VTKFile type=\"PUnstructuredGrid\"><PUnstructuredGrid></PUnstructuredGrid></VTKFile>");
  EXPECT_EQ(errorOf([&] { readPvtuIndex(path("none.pvtu")); }),
            path("none.pvtu") + ": lists no Piece");
  write("grid.pvtu", "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid/></VTKFile>");
  EXPECT_NE(errorOf([&] {
              readPvtuIndex(path("grid.pvtu"));
            }).find("not a VTKFile of type PUnstructuredGrid"),
            std::string::npos);
  write("nosource.pvtu",
        "<VTKFile type=\"PUnstructuredGrid\"><PUnstructuredGrid><Piece Source=\"a.vtu\"/>"
        "<Piece/></PUnstructuredGrid></VTKFile>");
  EXPECT_EQ(errorOf([&] { readPvtuIndex(path("nosource.pvtu")); }),
            path("nosource.pvtu") + ": Piece 1 has no Source");
  write("missing.pvtu",
        "<VTKFile type=\"PUnstructuredGrid\"><PUnstructuredGrid><Piece Source=\"gone.vtu\"/>"
        "</PUnstructuredGrid></VTKFile>");
  EXPECT_EQ(errorOf([&] { readMesh(path("missing.pvtu"), {}); }),
            path("gone.vtu") + ": no such file");
  write("cut.pvtu", "<VTKFile type=\"PUnstructuredGrid\"><PUnstr");
  EXPECT_NE(errorOf([&] { readPvtuIndex(path("cut.pvtu")); }).find(path("cut.pvtu") + ": byte "),
            std::string::npos);
}

TEST_F(Pvtu, WritingIntoAMissingFolderWritesNothing) {
  const TetMesh mesh = bluntFin();
  EXPECT_NE(errorOf([&] { writePvtu(path("no/such/fin.pvtu"), {mesh}); }).find("does not exist"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(path("no")));
}

TEST_F(Pvtu, PartitionCommandWritesPiecesOrFailsWritingNothing) {
  auto run = [&](const std::string& args) {
    const int status = std::system((std::string(TET_BINARY) + " partition " + args + " >" +
                                    path("out.txt") + " 2>" + path("err.txt"))
                                       .c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  auto err = [&] {
    std::ifstream in(path("err.txt"));
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string fin = std::string(TET_MESHES_DIR) + "/bluntfin.vts --field Density";
  EXPECT_NE(run(fin + " --pieces 3 --out " + path("fin.vtu")), 0);
  EXPECT_EQ(err(), "tetrender: --out: '" + path("fin.vtu") + "' does not end in .pvtu\n");
  EXPECT_NE(run(fin + " --pieces 0 --out " + path("fin.pvtu")), 0);
  EXPECT_NE(err().find("--pieces"), std::string::npos);
  EXPECT_NE(run(fin + " --out " + path("fin.pvtu")), 0);
  EXPECT_EQ(err(), "tetrender: partition: --pieces K is required\n");
  EXPECT_FALSE(fs::exists(path("fin.pvtu")));
  EXPECT_FALSE(fs::exists(path("fin")));
  ASSERT_EQ(run(fin + " --pieces 6 --quiet --out " + path("fin.pvtu")), 0) << err();
  const auto index = readPvtuIndex(path("fin.pvtu"));
  ASSERT_EQ(index.size(), 6u);
  size_t tets = 0;
  for (const auto& piece : index) tets += readVtuPieces({piece}, "").tetCount();
  EXPECT_EQ(tets, bluntFin().tetCount());
}

}  // namespace
}  // namespace tet
