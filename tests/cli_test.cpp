// SPDX-License-Identifier: AGPL-3.0-or-later
// The tetrender executable on bad input: one line on stderr naming the problem, a non-zero
// exit, and no output file.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "address_limit.h"
#include "test_paths.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

struct RunResult {
  int exitCode = -1;
  std::string out;
  std::string err;
};

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("tetrender_cli_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }

  std::string path(const std::string& name) const { return (m_dir / name).string(); }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
  }

  // `prefix` goes before the command in the same shell (e.g. "ulimit -v N && ").
  RunResult run(const std::string& args, const std::string& prefix = "") const {
    const std::string cmd = "cd '" + m_dir.string() + "' && " + prefix + "'" + TET_BINARY + "' " +
                            args + " >'" + path("stdout.txt") + "' 2>'" + path("stderr.txt") + "'";
    const int status = std::system(cmd.c_str());
    RunResult r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream o(path("stdout.txt")), e(path("stderr.txt"));
    std::stringstream so, se;
    so << o.rdbuf();
    se << e.rdbuf();
    r.out = so.str();
    r.err = se.str();
    return r;
  }

  // A bad run: non-zero exit, exactly one line on stderr containing `needle`, no image.
  void expectCleanFailure(const std::string& args, const std::string& needle) const {
    const RunResult r = run(args + " --out out.png");
    EXPECT_NE(r.exitCode, 0) << args;
    EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr: " << r.err;
    EXPECT_FALSE(fs::exists(path("out.png"))) << args;
  }

  fs::path m_dir;
};

TEST_F(CliTest, DefaultSceneRendersAndSaysWhere) {
  const RunResult r = run("render --size 64x48 --out small.png --stats stats.json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("small.png"), std::string::npos);
  EXPECT_NE(r.out.find("1250235 tets"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(path("small.png")));
  std::ifstream stats(path("stats.json"));
  std::stringstream text;
  text << stats.rdbuf();
  for (const char* key :
       {"\"vertices\"", "\"tets\"", "\"width\"", "\"height\"", "\"backend\"", "\"integrator\"",
        "\"samples\"", "\"threads\"", "\"load_s\"", "\"prepare_s\"", "\"trace_s\"", "\"rays\"",
        "\"segments\"", "\"peak_rss_mb\""})
    EXPECT_NE(text.str().find(key), std::string::npos) << key;
}

// "memory" names every array the render held: the mesh's once (the walk reads it, holds
// no copy of its own), the walk's 16 bytes a tet of neighbours, and what the process held
// before the mesh; their sum is the peak resident memory within 10%.
TEST_F(CliTest, StatsCountEveryArrayOfTheWalk) {
  const RunResult r = run("render --size 64x48 --backend walk --out small.png --stats stats.json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream in(path("stats.json"));
  const auto stats = nlohmann::json::parse(in);
  const auto& memory = stats.at("memory");
  const uint64_t tets = stats.at("tets"), vertices = stats.at("vertices");
  EXPECT_EQ(memory.at("mesh_tets").get<uint64_t>(), 16 * tets);
  EXPECT_EQ(memory.at("mesh_positions").get<uint64_t>(), 24 * vertices);
  EXPECT_EQ(memory.at("walk_neighbours").get<uint64_t>(), 16 * tets);
  EXPECT_FALSE(memory.contains("walk_tets"));
  EXPECT_FALSE(memory.contains("walk_vertices"));
  EXPECT_GT(memory.at("process_at_start").get<uint64_t>(), 0u);
  double sum = 0.0;
  for (const auto& [name, bytes] : memory.items()) sum += bytes.get<double>();
  EXPECT_NEAR(stats.at("memory_mb").get<double>(), sum / (1024.0 * 1024.0), 1e-6);
#if !defined(TET_ASAN)
  // (Not under ASan: its shadow memory and its quarantine of freed blocks are resident too,
  // 13% of the peak here, and are no array of ours.)
  const double peak = stats.at("peak_rss_mb");
  EXPECT_NEAR(peak, stats.at("memory_mb").get<double>(), 0.1 * peak);
#endif
}

TEST_F(CliTest, MissingMeshFile) { expectCleanFailure("render nowhere.raw", "nowhere.raw"); }

TEST_F(CliTest, RawFileSizeDisagreesWithDims) {
  write("vol_4x4x4_uint8.raw", std::string(63, '\1'));
  expectCleanFailure("render vol_4x4x4_uint8.raw", "63 bytes");
  write("plain.raw", std::string(64, '\1'));
  expectCleanFailure("render plain.raw --dims 4x4x4 --type uint16", "needs 128");
  expectCleanFailure("render plain.raw", "needs its grid dimensions NXxNYxNZ");
}

TEST_F(CliTest, MalformedTransferFunction) {
  write("broken.json", "{\"RGBPoints\": [0, 1, 1, 1,");
  expectCleanFailure("render --tf broken.json", "broken.json");
  write("short.json", "{\"RGBPoints\": [0, 1, 1]}");
  expectCleanFailure("render --tf short.json", "multiple of 4");
  write("nonmono.json", "[{\"RGBPoints\": [0, 1, 1, 1, 5, 0, 0, 0, 3, 1, 0, 0]}]");
  expectCleanFailure("render --tf nonmono.json", "knot 2");
  write("midpoint.json", "{\"RGBPoints\": [0,1,1,1], \"Points\": [0, 0, 0.3, 0.0]}");
  expectCleanFailure("render --tf midpoint.json", "midpoint");
  expectCleanFailure("render --tf absent.json", "absent.json");
}

TEST_F(CliTest, UnknownFlagAndNonNumericValues) {
  expectCleanFailure("render --colour red", "--colour");
  expectCleanFailure("render --fov wide", "--fov");
  expectCleanFailure("render --eye 1,2", "--eye");
  expectCleanFailure("render --size 100", "--size");
  expectCleanFailure("render --samples 0", "--samples");
  expectCleanFailure("render --backend magic", "--backend");
  expectCleanFailure("bogus", "bogus");
}

TEST_F(CliTest, UnwritableOutputIsRefusedBeforeRendering) {
  const RunResult r = run("render --out missing_dir/x.png");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("missing_dir"), std::string::npos) << r.err;
  const RunResult ext = run("render --out picture.nosuchformat");
  EXPECT_NE(ext.exitCode, 0);
}

TEST_F(CliTest, NegativeVectorValuesTakeEitherForm) {
  const RunResult spaced = run("render --size 8x8 --eye -60,-50,-40 --target 32,32,32 --out a.png");
  EXPECT_EQ(spaced.exitCode, 0) << spaced.err;
  const RunResult joined = run("render --size 8x8 --eye=-60,-50,-40 --target=32,32,32 --out b.png");
  EXPECT_EQ(joined.exitCode, 0) << joined.err;
}

TEST_F(CliTest, FailedRunLeavesAnExistingImageAlone) {
  write("keep.png", "precious");
  const RunResult r = run("render --tf absent.json --out keep.png");
  EXPECT_NE(r.exitCode, 0);
  std::ifstream in(path("keep.png"));
  std::string text;
  in >> text;
  EXPECT_EQ(text, "precious");
}

TEST_F(CliTest, PixelTraceListsSegments) {
  const RunResult r = run("render --size 64x64 --pixel 32,32");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find(" segments (backend walk)"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("tetrender.png")));
}

// bench's CSV: the column segment_bound_levels, and under its old name
// crossing_bound_levels the same values, for one release (issue 21).
TEST_F(CliTest, BenchCsvWritesTheOldBoundColumnAsAnAlias) {
  const RunResult r = run("bench --size 24x24 --runs 1 --samples-list 2 --table-sizes 16 --csv " +
                          path("bench.csv"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream in(path("bench.csv"));
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream cellsOf(line);
    for (std::string cell; std::getline(cellsOf, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  ASSERT_GE(rows.size(), 4u);  // the header, exact, samples 2, preintegrated 16
  const auto column = [&](const std::string& name) {
    return size_t(std::find(rows[0].begin(), rows[0].end(), name) - rows[0].begin());
  };
  const size_t now = column("segment_bound_levels"), old = column("crossing_bound_levels");
  ASSERT_LT(now, rows[0].size());
  ASSERT_LT(old, rows[0].size());
  bool bounded = false;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), rows[0].size()) << i;
    EXPECT_EQ(rows[i][old], rows[i][now]) << rows[i][0];
    bounded = bounded || (rows[i][0] == "preintegrated" && !rows[i][now].empty());
  }
  EXPECT_TRUE(bounded) << "preintegrated states its bound";
}

// 65536² pixels need about 200 GB: refused before any work, in one line naming the size.
TEST_F(CliTest, ImageTooLargeForMemoryIsRefusedUpFront) {
  expectCleanFailure("render --size 65536x65536", "65536x65536");
  const RunResult r = run("render --size 65536x65536 --out huge.png");
  EXPECT_NE(r.err.find("bytes"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("huge.png")));
  const RunResult compare = run("compare --size 65536x65536");
  EXPECT_NE(compare.exitCode, 0);
  EXPECT_NE(compare.err.find("65536x65536"), std::string::npos) << compare.err;
  EXPECT_EQ(std::count(compare.err.begin(), compare.err.end(), '\n'), 1) << compare.err;
}

// A 128³ volume: 10,241,915 tets whose render structures need 1.4 GB (kStructureBytesPerTet),
// under an address-space limit of 1.4 GB (ulimit -v, a real limit: every mapping counts)
// that the mesh itself (about 300 MB) fits in. Refused after reading and before any
// structure is built, by render and, at its start, by view; not a bad_alloc, not a crash.
TEST_F(CliTest, MeshTooLargeForMemoryIsRefusedUpFront) {
  TET_SKIP_UNDER_ASAN_ADDRESS_LIMIT();
  const std::string volume = testing::rawVolume(128);
  write("big_128x128x128_uint8.raw", volume);
  const std::string limit = "ulimit -v 1400000 && ";
  for (const char* command : {"render big_128x128x128_uint8.raw --size 16x16 --out out.png",
                              "view big_128x128x128_uint8.raw --port 0"}) {
    const RunResult r = run(command, limit);
    EXPECT_NE(r.exitCode, 0) << command;
    EXPECT_NE(r.err.find("big_128x128x128_uint8.raw (10241915 tets, 2097152 vertices; 128 "
                         "bytes a tet and 32 a vertex for its render structures) needs "
                         "1378073984 bytes (1.4 GB) but only "),
              std::string::npos)
        << command << ": " << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("http://"), std::string::npos) << "the viewer started: " << r.out;
  }
  EXPECT_FALSE(fs::exists(path("out.png")));
}

// stderr is a file here, not a terminal: progress comes as plain lines, one per tenth at
// most, never as carriage-return redraws. The render is made to last well over the second
// after which progress shows (one thread, 64 samples per segment).
// The render must outlast the progress line's first second: 512² on one thread takes 2–3 s
// in the release build; the sanitizer build is ~17x slower, so a tenth of the pixels there
// lasts as long (3–5 s, all ten progress lines printed) and spares the suite 15–45 s of a core.
#if defined(TET_ASAN)
constexpr const char* kSlowRenderSize = "160x160";
#else
constexpr const char* kSlowRenderSize = "512x512";
#endif

TEST_F(CliTest, ProgressIntoAFileHasNoRedraws) {
  const RunResult r = run(std::string("render --size ") + kSlowRenderSize +
                          " --threads 1 --integrator samples --samples 64 --out p.png");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\033'), std::string::npos) << r.err;
  EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 10) << r.err;
  std::istringstream lines(r.err);
  for (std::string line; std::getline(lines, line);)
    EXPECT_EQ(line.rfind("tracing ", 0), 0u) << line;
  EXPECT_TRUE(fs::exists(path("p.png")));
}

}  // namespace
}  // namespace tet
