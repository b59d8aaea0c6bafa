// SPDX-License-Identifier: AGPL-3.0-or-later
// tetrender-mpi end to end under real Open MPI (mpirun --oversubscribe, shared memory and
// loopback only; see tests/CMakeLists.txt): N = 1 … 4 processes render the same image as
// one `tetrender render` process, within 1e-4 per channel (exact integrator, no early
// termination); a .pvtu read in parallel renders as the file it came from; a rank that
// cannot read its piece, a rank killed while rendering, an output on a full or read-only
// file system stop every rank with one message.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "address_limit.h"
#include "io/image_io.h"
#include "test_paths.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

const std::string kMeshes = TET_MESHES_DIR;

// `mpirun -n N tetrender-mpi render ARGS`.
std::string mpiCommand(int n, const std::string& args) {
  return std::string(TET_MPIEXEC) + " -q --oversubscribe -n " + std::to_string(n) + " " +
         TET_MPI_BINARY + " render " + args;
}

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
    return shell(mpiCommand(n, args + " --alpha --quiet --out " + path(name)));
  }
  // The lines of stderr that tetrender-mpi wrote (not its progress lines).
  std::vector<std::string> errorLines() const {
    std::vector<std::string> lines;
    std::istringstream in(m_err);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("tetrender-mpi: ", 0) == 0) lines.push_back(line);
    return lines;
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

TEST_F(MpiRender, LegendAndTheSceneTheImageKeepsMatchOneProcess) {
  // Rank 0 draws the legend on the composited image and stores the scene in it: one process
  // renders the same picture, legend included, from the flags and from the image alone.
  const std::string args = kMeshes + "/bluntfin.vts --field Density" + kExact + " --legend";
  const Image one = renderOne(args, "one.exr");
  const Image many = renderMpi(2, args, "n2.exr");
  EXPECT_LE(maxDifference(one, many), 1e-4);
  const Image again = renderOne("--scene " + path("n2.exr"), "again.exr");
  EXPECT_LE(maxDifference(many, again), 1e-4);
  EXPECT_EQ(one.rgba, again.rgba);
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

using Clock = std::chrono::steady_clock;

// The process of rank `rank` of the job mpirun `parent` started: its child whose
// environment holds OMPI_COMM_WORLD_RANK=rank; -1 if there is none.
pid_t rankProcess(pid_t parent, int rank) {
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string text;
    std::getline(stat, text);
    const size_t paren = text.rfind(')');
    if (paren == std::string::npos) continue;
    std::istringstream fields(text.substr(paren + 2));
    char state;
    pid_t ppid = 0;
    fields >> state >> ppid;
    if (ppid != parent) continue;
    std::ifstream environ(entry.path() / "environ");
    for (std::string var; std::getline(environ, var, '\0');)
      if (var == want) return pid_t(std::stol(name));
  }
  return -1;
}

// Waits for `pid` until `deadline`; its exit status, or -1 (then it is killed) on timeout.
int waitUntil(pid_t pid, Clock::time_point deadline) {
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (Clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Kills rank `victim` of 3 with SIGKILL once rank 0 reports tracing (its progress lines),
// and expects every rank to stop within 30 s with one line naming the lost rank. 128 samples
// a crossing keep the ranks tracing for seconds, so that the kill lands while they do (with
// 32 the job sometimes ended before the test saw a progress line).
void killRankWhileRendering(int victim, const std::string& out) {
  const std::string command =
      mpiCommand(3, kMeshes + "/bluntfin.vts --field Density --size 512x512 "
                                         "--integrator samples --samples 128 --termination 0 "
                                         "--out " + out) +
      " 2>" + out + ".err";
  // The previous job's stderr goes first: until the shell below truncates the file, its
  // "tracing" would pass for this job's (seen on a loaded machine: no rank 0 yet, 0.18 s in).
  fs::remove(out + ".err");
  const pid_t mpirun = ::fork();
  if (mpirun == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), nullptr);
    ::_exit(127);
  }
  const auto started = Clock::now();
  std::string err;
  int early = 0;
  pid_t ended = 0;
  while (err.find("tracing") == std::string::npos &&
         (ended = ::waitpid(mpirun, &early, WNOHANG)) == 0 &&
         Clock::now() - started < std::chrono::minutes(2)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(out + ".err");
    err.assign(std::istreambuf_iterator<char>(in), {});
  }
  const pid_t pid = ended == 0 ? rankProcess(mpirun, victim) : -1;
  if (pid <= 0 && ended == 0) waitUntil(mpirun, Clock::now());
  ASSERT_GT(pid, 0) << "no process for rank " << victim << " while tracing ("
                    << (ended == 0 ? std::string("mpirun still running")
                                   : "mpirun ended with wait status " + std::to_string(early))
                    << " after " << std::chrono::duration<double>(Clock::now() - started).count()
                    << " s); stderr: " << err;
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  const auto killed = Clock::now();
  const int status = waitUntil(mpirun, killed + std::chrono::seconds(30));
  const double seconds = std::chrono::duration<double>(Clock::now() - killed).count();
  std::printf("rank %d of 3 killed while tracing: mpirun exited with %d after %.2f s\n", victim,
              status, seconds);
  EXPECT_NE(status, -1) << "the job was still running 30 s after rank " << victim << " died";
  EXPECT_NE(status, 0);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(MpiRender, RankKilledWhileRenderingStopsEveryRankWithOneLine) {
  for (int victim : {1, 0}) {
    killRankWhileRendering(victim, path("never.png"));
    m_err = slurp(path("never.png.err"));
    const auto lines = errorLines();
    ASSERT_EQ(lines.size(), 1u) << m_err;
    EXPECT_EQ(lines[0].rfind("tetrender-mpi: rank " + std::to_string(victim) + ": lost (process ", 0),
              0u)
        << lines[0];
  }
}

TEST_F(MpiRender, AMissingPieceOnOneRankStopsEveryRankWithOneMessage) {
  ASSERT_EQ(shell(std::string(TET_BINARY) + " partition " + kMeshes +
                  "/bluntfin.vts --field Density --pieces 3 --quiet --out " + path("fin.pvtu")),
            0)
      << m_err;
  fs::remove(m_dir / "fin" / "fin_2.vtu");  // read by rank 2 of 3 only
  const auto start = Clock::now();
  EXPECT_NE(runMpi(3, path("fin.pvtu") + kExact, "never.png"), 0);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 30.0);
  const auto lines = errorLines();
  ASSERT_EQ(lines.size(), 1u) << m_err;
  EXPECT_EQ(lines[0].rfind("tetrender-mpi: rank 2: ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("fin_2.vtu"), std::string::npos) << lines[0];
  EXPECT_FALSE(fs::exists(path("never.png")));
}

TEST_F(MpiRender, OutputOnDevFullIsOneLineAndNothingWritten) {
  EXPECT_NE(shell(mpiCommand(2, " --size 32x32 --out /dev/full")), 0);
  const auto lines = errorLines();
  ASSERT_EQ(lines.size(), 1u) << m_err;
  EXPECT_EQ(lines[0], "tetrender-mpi: rank 0: /dev/full: no image writer for this file extension");
}

// A small tmpfs mounted on a folder of the test, in a mount namespace of its own (unshare
// -m, so nothing outside sees it): a real full or read-only file system for --out.
class MpiOutputFileSystem : public MpiRender {
 protected:
  void SetUp() override {
    MpiRender::SetUp();
    if (std::system("unshare -m true >/dev/null 2>&1") != 0)
      GTEST_SKIP() << "mounting a tmpfs needs a mount namespace (unshare -m): not permitted here";
    fs::create_directories(m_dir / "disk");
  }
  // mpirun on 2 ranks writing disk/NAME with the tmpfs mounted `-o OPTIONS` on disk/; stdout
  // gets "left: " and the files the folder holds afterwards.
  int runOnTmpfs(const std::string& options, const std::string& name) {
    const std::string disk = path("disk");
    return shell("unshare -m sh -c 'mount -t tmpfs -o " + options + " tmpfs " + disk + " && " +
                 mpiCommand(2, " --size 256x256 --quiet --out " + disk + "/" + name) +
                 "; rc=$?; echo left: $(ls -A " + disk + "); exit $rc'");
  }
};

TEST_F(MpiOutputFileSystem, FullDiskIsOneLineAndNoPartialImage) {
  for (const char* name : {"x.png", "x.exr"}) {
    EXPECT_NE(runOnTmpfs("size=16k", name), 0) << name;
    const auto lines = errorLines();
    ASSERT_EQ(lines.size(), 1u) << m_err;
    EXPECT_NE(lines[0].find(std::string("/disk/") + name + ": write failed: No space left on device"),
              std::string::npos)
        << lines[0];
    EXPECT_EQ(m_out, "left:\n") << "a partial image is left behind";
  }
}

TEST_F(MpiOutputFileSystem, ReadOnlyFolderIsOneLineBeforeAnyWork) {
  EXPECT_NE(runOnTmpfs("ro,size=16k", "x.png"), 0);
  const auto lines = errorLines();
  ASSERT_EQ(lines.size(), 1u) << m_err;
  EXPECT_NE(lines[0].find("/disk/x.png: cannot write in its folder: Read-only file system"),
            std::string::npos)
      << lines[0];
  EXPECT_EQ(m_out, "left:\n");
}

// Rank 1 of 2 under an address-space limit of 0.8 GB (ulimit -v): its region of a 128³
// volume, 5,258,054 tets, fits, but its render structures (708 MB) do not; every rank stops
// with one line from rank 1's check, before any structure is built.
TEST_F(MpiRender, ARegionTooLargeForOneRanksMemoryStopsEveryRankWithOneLine) {
  TET_SKIP_UNDER_ASAN_ADDRESS_LIMIT();
  const std::string volume = testing::rawVolume(128);
  std::ofstream(path("big_128x128x128_uint8.raw"), std::ios::binary) << volume;
  const std::string args = std::string(TET_MPI_BINARY) + " render " +
                           path("big_128x128x128_uint8.raw") + " --size 16x16 --quiet --out " +
                           path("never.png");
  EXPECT_NE(shell(std::string(TET_MPIEXEC) + " -q --oversubscribe -n 1 " + args +
                  " : -n 1 sh -c 'ulimit -v 800000 && exec " + args + "'"),
            0);
  const auto lines = errorLines();
  ASSERT_EQ(lines.size(), 1u) << m_err;
  EXPECT_EQ(lines[0].rfind("tetrender-mpi: rank 1: the region of " +
                               path("big_128x128x128_uint8.raw") +
                               " (5258054 tets, 1097472 vertices; 128 bytes a tet and 32 a vertex "
                               "for its render structures) needs 708150016 bytes",
                           0),
            0u)
      << lines[0];
  EXPECT_FALSE(fs::exists(path("never.png")));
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
