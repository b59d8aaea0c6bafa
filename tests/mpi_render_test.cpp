// SPDX-License-Identifier: AGPL-3.0-or-later
// tetrender-mpi end to end under real Open MPI (mpirun --oversubscribe, shared memory and
// loopback only; see tests/CMakeLists.txt): N = 1 … 4 processes render the same image as
// one `tetrender render` process, within 1e-4 per channel (exact integrator, no early
// termination); a .pvtu read in parallel renders as the file it came from; a rank that
// cannot read its piece stops every rank with one message.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "io/image_io.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

const std::string kMeshes = TET_MESHES_DIR;

class MpiRender : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("tet_mpi_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }

  std::string path(const std::string& name) const { return (m_dir / name).string(); }

  static std::string slurp(const std::string& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  int shell(const std::string& cmd) {
    const int status =
        std::system((cmd + " >" + path("out.txt") + " 2>" + path("err.txt")).c_str());
    m_out = slurp(path("out.txt"));
    m_err = slurp(path("err.txt"));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // One process: `tetrender render ARGS --alpha --out NAME` (premultiplied C, A in an EXR).
  Image renderOne(const std::string& args, const std::string& name) {
    const int rc =
        shell(std::string(TET_BINARY) + " render " + args + " --alpha --quiet --out " + path(name));
    EXPECT_EQ(rc, 0) << m_err;
    return rc == 0 ? readImage(path(name)) : Image();
  }
  // N processes: `mpirun -n N tetrender-mpi render ARGS --alpha --out NAME`.
  int runMpi(int n, const std::string& args, const std::string& name) {
    return shell(std::string(TET_MPIEXEC) + " -q --oversubscribe -n " + std::to_string(n) + " " +
                 TET_MPI_BINARY + " render " + args + " --alpha --quiet --out " + path(name));
  }
  Image renderMpi(int n, const std::string& args, const std::string& name) {
    const int rc = runMpi(n, args, name);
    EXPECT_EQ(rc, 0) << "N = " << n << ": " << m_err;
    return rc == 0 ? readImage(path(name)) : Image();
  }
  static double maxDifference(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size()) return 1e9;
    double d = 0.0;
    for (size_t i = 0; i < a.rgba.size(); ++i)
      d = std::max(d, double(std::abs(a.rgba[i] - b.rgba[i])));
    return d;
  }
  static double meanAlpha(const Image& a) {
    double sum = 0.0;
    for (size_t i = 3; i < a.rgba.size(); i += 4) sum += a.rgba[i];
    return a.rgba.empty() ? 0.0 : sum / double(a.rgba.size() / 4);
  }
  // Every N of 1 … 4 against one process.
  void expectSameForEveryN(const std::string& args) {
    const Image one = renderOne(args, "one.exr");
    ASSERT_GT(meanAlpha(one), 0.01) << "the view shows nothing: " << args;
    for (int n = 1; n <= 4; ++n) {
      const Image many = renderMpi(n, args, "n" + std::to_string(n) + ".exr");
      EXPECT_LE(maxDifference(one, many), 1e-4) << "N = " << n << ", " << args;
    }
  }

  fs::path m_dir;
  std::string m_out, m_err;
};

constexpr const char* kExact = " --integrator exact --termination 0 --size 64x64";

TEST_F(MpiRender, DefaultSceneEqualsOneProcess) { expectSameForEveryN(kExact); }

TEST_F(MpiRender, BluntFinEqualsOneProcess) {
  expectSameForEveryN(kMeshes + "/bluntfin.vts --field Density" + kExact);
}

TEST_F(MpiRender, NonConvexMeshEqualsOneProcess) {
  // star.off: a non-convex star meshed by TetGen; rays leave and re-enter it and its regions.
  expectSameForEveryN(kMeshes + "/star.off" + kExact + " --eye 1.5,2,3.5");
}

TEST_F(MpiRender, EyeInsideTheMeshEqualsOneProcess) {
  // The eye inside Blunt Fin's flow volume, looking across the split planes.
  expectSameForEveryN(kMeshes + "/bluntfin.vts --field Density" + kExact +
                      " --eye 3,4,2.5 --target 14,2,1 --fov 70 --unit-distance 0.5");
}

TEST_F(MpiRender, OrthographicAndGatherCompositingEqualOneProcess) {
  const std::string args = kMeshes + "/bluntfin.vts --field Density" + kExact +
                           " --ortho-height 14 --eye=-20,15,12 --target 3,4,3";
  const Image one = renderOne(args, "one.exr");
  ASSERT_GT(meanAlpha(one), 0.01);
  const Image gather = renderMpi(3, args + " --composite gather", "gather.exr");
  EXPECT_LE(maxDifference(one, gather), 1e-4);
}

TEST_F(MpiRender, PvtuReadInParallelEqualsTheFileItCameFrom) {
  ASSERT_EQ(shell(std::string(TET_BINARY) + " partition " + kMeshes +
                  "/bluntfin.vts --field Density --pieces 5 --quiet --out " + path("fin.pvtu")),
            0)
      << m_err;
  const std::string view = std::string(kExact) + " --unit-distance 0.2";
  const Image one = renderOne(kMeshes + "/bluntfin.vts --field Density" + view, "one.exr");
  // One process reading the .pvtu (every piece), and 2 and 3 reading 2 or 3 pieces each.
  EXPECT_LE(maxDifference(one, renderOne(path("fin.pvtu") + view, "pvtu.exr")), 1e-4);
  for (int n : {2, 3}) {
    const Image many = renderMpi(n, path("fin.pvtu") + view + " --stats " + path("s.json"),
                                 "n" + std::to_string(n) + ".exr");
    EXPECT_LE(maxDifference(one, many), 1e-4) << "N = " << n;
    const auto stats = nlohmann::json::parse(slurp(path("s.json")));
    EXPECT_EQ(stats["ranks"], n);
    EXPECT_EQ(stats["tets"], 187395);
    ASSERT_EQ(stats["per_rank"].size(), size_t(n));
    for (const auto& r : stats["per_rank"]) {
      EXPECT_GT(r["tets"].get<uint64_t>(), 187395u / (2 * n));  // balanced regions
      EXPECT_GT(r["peak_rss_mb"].get<double>(), 0.0);
      EXPECT_TRUE(r.contains("read_s") && r.contains("redistribute_s") && r.contains("render_s") &&
                  r.contains("composite_s") && r.contains("bytes_sent_redistribute"));
    }
  }
}

TEST_F(MpiRender, ARankThatCannotReadItsPieceStopsEveryRankWithOneMessage) {
  ASSERT_EQ(shell(std::string(TET_BINARY) + " partition " + kMeshes +
                  "/bluntfin.vts --field Density --pieces 3 --quiet --out " + path("fin.pvtu")),
            0)
      << m_err;
  // Piece 1, read by rank 1 of 3, cut short in its appended data.
  const fs::path piece = m_dir / "fin" / "fin_1.vtu";
  fs::resize_file(piece, fs::file_size(piece) / 2);
  const int rc = runMpi(3, path("fin.pvtu") + kExact, "never.png");
  EXPECT_NE(rc, 0);
  EXPECT_FALSE(fs::exists(path("never.png")));
  // One line from tetrender-mpi, naming the rank and the piece.
  EXPECT_NE(m_err.find("tetrender-mpi: rank 1: "), std::string::npos) << m_err;
  EXPECT_NE(m_err.find("fin_1.vtu"), std::string::npos) << m_err;
  EXPECT_EQ(std::count(m_err.begin(), m_err.end(), '\n'), 1) << m_err;
}

TEST_F(MpiRender, BadOptionStopsEveryRankWithOneMessage) {
  const int rc = runMpi(2, " --backend nonsense --size 32x32", "never.png");
  EXPECT_NE(rc, 0);
  EXPECT_NE(m_err.find("--backend: 'nonsense'"), std::string::npos) << m_err;
  EXPECT_EQ(std::count(m_err.begin(), m_err.end(), '\n'), 1) << m_err;
  EXPECT_FALSE(fs::exists(path("never.png")));
}

}  // namespace
}  // namespace tet
