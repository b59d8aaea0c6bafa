// SPDX-License-Identifier: AGPL-3.0-or-later
// Where a test or a benchmark finds the repository's files and the built programs:
// TET_MESHES_DIR, TET_SOURCE_DIR, TET_BINARY (tetrender), TET_MPI_BINARY (tetrender-mpi),
// each a std::string. The build gives each as a path relative to the executable's folder
// (TET_*_FROM_TEST, tests/CMakeLists.txt), resolved here at run time against /proc/self/exe:
// no clone's absolute path is compiled in, so every clone of the repository with its build
// folder inside it compiles these sources with the same command line, and ccache serves a
// second clone's tests from the first's.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace tet::test_paths {

/// `relative`, a path from the folder of the running executable, made absolute and
/// lexically normal (no "." or ".." left, no trailing separator).
inline std::string besideThisExecutable(const char* relative) {
  static const std::filesystem::path folder = [] {
    std::error_code error;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
    if (error) throw std::runtime_error("/proc/self/exe: " + error.message());
    return exe.parent_path();
  }();
  std::string path = (folder / relative).lexically_normal().string();
  if (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

}  // namespace tet::test_paths

#ifdef TET_MESHES_DIR_FROM_TEST
#define TET_MESHES_DIR ::tet::test_paths::besideThisExecutable(TET_MESHES_DIR_FROM_TEST)
#endif
#ifdef TET_SOURCE_DIR_FROM_TEST
#define TET_SOURCE_DIR ::tet::test_paths::besideThisExecutable(TET_SOURCE_DIR_FROM_TEST)
#endif
#ifdef TET_BINARY_FROM_TEST
#define TET_BINARY ::tet::test_paths::besideThisExecutable(TET_BINARY_FROM_TEST)
#endif
#ifdef TET_MPI_BINARY_FROM_TEST
#define TET_MPI_BINARY ::tet::test_paths::besideThisExecutable(TET_MPI_BINARY_FROM_TEST)
#endif
