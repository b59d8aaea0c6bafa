// SPDX-License-Identifier: AGPL-3.0-or-later
// The repository stands on its own: no file of it refers to anything outside it (a folder
// beside the clone, or documents that only exist there). The forbidden strings are built
// from pieces so that this file does not contain them itself.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_paths.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

/// Strings that point outside the repository.
std::vector<std::string> forbiddenStrings() {
  const std::string dots = "..";
  return {dots + "/shared", "SPEC" + std::string(" §"), "SPEC" + std::string(".md"),
          "DEPENDENCIES" + std::string(".md"), "STYLE" + std::string(".md")};
}

/// The files of the tree at `root`: the tracked ones when `root` is a git checkout,
/// otherwise every file outside build folders and .git.
std::vector<fs::path> treeFiles(const fs::path& root) {
  std::vector<fs::path> files;
  if (fs::exists(root / ".git")) {
    const std::string command = "git -C '" + root.string() + "' ls-files -z 2>/dev/null";
    if (FILE* pipe = ::popen(command.c_str(), "r")) {
      std::string name;
      for (int c; (c = std::fgetc(pipe)) != EOF;) {
        if (c == '\0') {
          files.push_back(root / name);
          name.clear();
        } else {
          name += char(c);
        }
      }
      if (::pclose(pipe) == 0 && !files.empty()) return files;
      files.clear();
    }
  }
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && (name == ".git" || name.rfind("build", 0) == 0)) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) files.push_back(it->path());
  }
  return files;
}

/// "path:line: text" for every line of `files` that holds a forbidden string.
std::vector<std::string> forbiddenReferences(const fs::path& root,
                                             const std::vector<fs::path>& files) {
  std::vector<std::string> found;
  for (const fs::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    std::string line;
    for (int number = 1; std::getline(in, line); ++number)
      for (const std::string& bad : forbiddenStrings())
        if (line.find(bad) != std::string::npos)
          found.push_back(fs::relative(file, root).string() + ":" + std::to_string(number) + ": " +
                          bad);
  }
  return found;
}

TEST(SelfContained, NoFileOfTheTreeRefersOutsideIt) {
  const fs::path root = TET_SOURCE_DIR;
  const std::vector<fs::path> files = treeFiles(root);
  ASSERT_GT(files.size(), 50u) << "the source tree at " << root << " was not found";
  const std::vector<std::string> found = forbiddenReferences(root, files);
  std::ostringstream list;
  for (const std::string& f : found) list << "  " << f << "\n";
  EXPECT_TRUE(found.empty()) << found.size() << " reference(s) outside the repository:\n"
                             << list.str();
}

TEST(SelfContained, TheScanFindsAPlantedReference) {
  const fs::path dir = fs::temp_directory_path() / ("tet_self_" + std::to_string(::getpid()));
  fs::create_directories(dir / "docs");
  std::ofstream(dir / "docs" / "a.md") << "fine\nsee " << std::string("..") << "/shared/x\n";
  std::ofstream(dir / "b.cpp") << "// " << std::string("SPEC") << " §5\n";
  std::ofstream(dir / "c.txt") << "nothing to see\n";
  const std::vector<std::string> found = forbiddenReferences(dir, treeFiles(dir));
  fs::remove_all(dir);
  std::vector<std::string> sorted = found;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_EQ(sorted.size(), 2u);
  EXPECT_EQ(sorted[0].rfind("b.cpp:1: ", 0), 0u) << sorted[0];
  EXPECT_EQ(sorted[1].rfind("docs/a.md:2: ", 0), 0u) << sorted[1];
}

}  // namespace
}  // namespace tet
