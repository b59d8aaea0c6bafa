// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender check` end to end: the binary on real .raw files, exit codes and JSON.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_paths.h"

namespace {

namespace fs = std::filesystem;

class CheckCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("tet_check_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }

  std::string path(const std::string& name) const { return (m_dir / name).string(); }

  std::string writeRaw(const std::string& name, const std::vector<unsigned char>& bytes) const {
    std::ofstream out(path(name), std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    return path(name);
  }

  // Runs `tetrender check ARGS`, returns the exit code; stdout and stderr kept.
  int run(const std::string& args) {
    const std::string cmd = std::string(TET_BINARY) + " check " + args + " >" + path("out.txt") +
                            " 2>" + path("err.txt");
    const int status = std::system(cmd.c_str());
    m_out = slurp(path("out.txt"));
    m_err = slurp(path("err.txt"));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  static std::string slurp(const std::string& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
  }

  fs::path m_dir;
  std::string m_out, m_err;
};

std::vector<unsigned char> ramp(size_t n) {
  std::vector<unsigned char> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<unsigned char>(i * 7);
  return v;
}

TEST_F(CheckCommand, Alt5VolumeIsValid) {
  const auto raw = writeRaw("cube_4x4x4_uint8.raw", ramp(64));
  EXPECT_EQ(run(raw), 0) << m_out << m_err;
  EXPECT_NE(m_out.find("VALID"), std::string::npos);
  EXPECT_EQ(m_out.find("INVALID"), std::string::npos);
}

TEST_F(CheckCommand, Paper5IsInvalidWith216UnmatchedFaces) {
  const auto raw = writeRaw("cube_4x4x4_uint8.raw", ramp(64));
  EXPECT_EQ(run(raw + " --split paper5 --json -"), 1) << m_err;
  const auto j = nlohmann::json::parse(m_out);
  EXPECT_FALSE(j["valid"].get<bool>());
  EXPECT_EQ(j["topology"]["non_conforming_faces"]["count"].get<int>(), 216);
  EXPECT_EQ(j["tets"].get<int>(), 27 * 5);
}

TEST_F(CheckCommand, JsonFileAndReportTogether) {
  const auto raw = writeRaw("cube_4x4x4_uint8.raw", ramp(64));
  EXPECT_EQ(run(raw + " --json " + path("r.json")), 0);
  EXPECT_NE(m_out.find("VALID"), std::string::npos);
  const auto j = nlohmann::json::parse(slurp(path("r.json")));
  EXPECT_TRUE(j["valid"].get<bool>());
  EXPECT_EQ(j["topology"]["components"].get<int>(), 1);
  EXPECT_EQ(j["topology"]["boundary_faces"].get<int>(), 2 * 2 * 3 * 9);
}

TEST_F(CheckCommand, NonFiniteScalarsMakeItInvalid) {
  std::vector<float> values(8, 1.0f);
  values[5] = std::numeric_limits<float>::quiet_NaN();
  std::vector<unsigned char> bytes(values.size() * sizeof(float));
  std::memcpy(bytes.data(), values.data(), bytes.size());
  const auto raw = writeRaw("nan_2x2x2_float32.raw", bytes);
  EXPECT_EQ(run(raw + " --json -"), 1) << m_err;
  const auto j = nlohmann::json::parse(m_out);
  EXPECT_EQ(j["non_finite_scalars"]["count"].get<int>(), 1);
  EXPECT_EQ(j["non_finite_scalars"]["examples"][0].get<int>(), 5);
}

TEST_F(CheckCommand, FixWritesAMesh) {
  const auto raw = writeRaw("cube_4x4x4_uint8.raw", ramp(64));
  EXPECT_EQ(run(raw + " --fix " + path("fixed.node")), 0) << m_err;
  EXPECT_TRUE(fs::exists(path("fixed.node")));
  EXPECT_TRUE(fs::exists(path("fixed.ele")));
  EXPECT_NE(m_out.find("after fix: VALID"), std::string::npos) << m_out;
}

TEST_F(CheckCommand, UnreadableInputExitsTwoWithOneLine) {
  EXPECT_EQ(run(path("missing_4x4x4_uint8.raw")), 2);
  EXPECT_NE(m_err.find("missing_4x4x4_uint8.raw"), std::string::npos) << m_err;
  EXPECT_EQ(std::count(m_err.begin(), m_err.end(), '\n'), 1);
  EXPECT_TRUE(m_out.empty());

  const auto shortRaw = writeRaw("short_4x4x4_uint8.raw", ramp(63));  // one byte missing
  EXPECT_EQ(run(shortRaw), 2);
  EXPECT_NE(m_err.find("short_4x4x4_uint8.raw"), std::string::npos) << m_err;
}

TEST_F(CheckCommand, BadOptionExitsTwo) {
  const auto raw = writeRaw("cube_4x4x4_uint8.raw", ramp(64));
  EXPECT_EQ(run(raw + " --tolerance=-1"), 2);
  EXPECT_NE(m_err.find("--tolerance"), std::string::npos) << m_err;
}

}  // namespace
