// SPDX-License-Identifier: AGPL-3.0-or-later
// The layers as the includes say them (README, *Architecture*): arrows one way,
// apps → tetrender → io/render → mesh, and no front end (apps/, python/) including a
// backend's header — front ends name backends by BackendKind and prepare them through
// tetrender/prepared_scene.h. Read from the source files themselves.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "test_paths.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

/// The project headers `file` includes ("folder/name.h"), with their line numbers.
std::vector<std::pair<int, std::string>> projectIncludes(const fs::path& file) {
  static const std::regex kInclude(R"(^\s*#\s*include\s*"([^"]+)\")");
  std::vector<std::pair<int, std::string>> out;
  std::ifstream in(file);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::smatch m;
    if (std::regex_search(line, m, kInclude)) out.emplace_back(n, m[1].str());
  }
  return out;
}

std::vector<fs::path> sourcesUnder(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const auto ext = e.path().extension();
    if (e.is_regular_file() && (ext == ".h" || ext == ".cpp")) files.push_back(e.path());
  }
  return files;
}

bool isBackendHeader(const std::string& header) {
  for (const char* prefix : {"render/walk_", "render/bvh_", "render/projection_"})
    if (header.rfind(prefix, 0) == 0) return true;
  return false;
}

TEST(Layers, IncludesPointDownOnly) {
  // Each folder and the folders of project headers it may include.
  const std::map<std::string, std::set<std::string>> allowed = {
      {"mesh", {"mesh"}},
      {"render", {"render", "mesh"}},
      {"io", {"io", "render", "mesh"}},
      {"tetrender", {"tetrender", "io", "render", "mesh"}},
      {"apps", {"apps", "tetrender", "io", "render", "mesh", "parallel"}},
      {"python", {"tetrender", "io", "render", "mesh"}},
  };
  const fs::path root = TET_SOURCE_DIR;
  size_t checked = 0;
  for (const auto& [folder, may] : allowed) {
    for (const fs::path& file : sourcesUnder(root / folder)) {
      for (const auto& [line, header] : projectIncludes(file)) {
        const std::string top = header.substr(0, header.find('/'));
        if (header.find('/') == std::string::npos) continue;  // a local or system header
        ++checked;
        EXPECT_TRUE(may.count(top)) << fs::relative(file, root).string() << ":" << line
                                    << " includes " << header << ", above its layer";
        if (folder == "apps" || folder == "python") {
          EXPECT_FALSE(isBackendHeader(header))
              << fs::relative(file, root).string() << ":" << line << " includes the backend "
              << header << "; a front end prepares backends through tetrender/";
        }
      }
    }
  }
  EXPECT_GT(checked, 100u) << "the sources were not found under " << root;
}

TEST(Layers, TheCheckSeesABackendHeader) {
  EXPECT_TRUE(isBackendHeader("render/walk_source.h"));
  EXPECT_TRUE(isBackendHeader("render/projection_source.h"));
  EXPECT_FALSE(isBackendHeader("render/segment_source.h"));
}

}  // namespace
}  // namespace tet
