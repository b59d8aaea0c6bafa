# SPDX-License-Identifier: AGPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)
project(tetrender VERSION 0.1.0 LANGUAGES CXX)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# ccache (installed by scripts/install-deps.sh), when present: a rebuild compiles only what
# changed. Paths are hashed relative to the source folder, so another clone of the
# repository on the same machine shares the cache (its folder is ccache's default, outside
# the clone). TET_CCACHE=OFF, or a launcher of one's own, turns it off.
option(TET_CCACHE "Compile through ccache when it is installed" ON)
find_program(TET_CCACHE_PROGRAM ccache)
if(TET_CCACHE AND TET_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CMAKE_COMMAND};-E;env;CCACHE_BASEDIR=${CMAKE_SOURCE_DIR};CCACHE_NOHASHDIR=1;${TET_CCACHE_PROGRAM}")
endif()

option(TET_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TET_BUILD_BENCH "Build the benchmarks" ON)
option(TET_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(TET_SANITIZE "Instrument everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TET_BUILD_PYTHON "Build the Python module tetrender (needs pybind11 and Python 3)" ON)
# The libraries are static, and linked into the shared libtetrender.so (package/) and the
# Python module (python/): position-independent code everywhere.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_package(glm REQUIRED)
find_package(TBB 2021 REQUIRED COMPONENTS tbb)
find_package(CGAL 5.5 REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(TetGen REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(pugixml REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenImageIO 2.4 REQUIRED)
# OpenImageIO's exported target names /usr/include/opencv4 even when OpenCV is absent
# (CMake then fails at generate time): drop include directories that do not exist.
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_kept "")
foreach(_dir IN LISTS _oiio_inc)
  if(EXISTS "${_dir}")
    list(APPEND _oiio_kept "${_dir}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_kept}")

# Compiler flags live in one INTERFACE target.
add_library(tet_flags INTERFACE)
target_compile_features(tet_flags INTERFACE cxx_std_20)
target_compile_options(tet_flags INTERFACE -Wall -Wextra -Wpedantic
  # Watertightness rests on evaluating each face plane with the same operations in every
  # translation unit: no contraction into fused multiply-adds, whatever -march says.
  -ffp-contract=off)
target_include_directories(tet_flags INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(tet_flags INTERFACE GLM_FORCE_CXX17)
# ASan + UBSan for every library, app and test (the "sanitize" preset, scripts/ci.sh: clang
# 14, the fuzzers built in the same tree). Any undefined behaviour aborts instead of
# printing and going on, so a report fails its test. TET_ASAN tells the code it is under
# ASan: clang 14 does not define GCC's __SANITIZE_ADDRESS__.
if(TET_SANITIZE)
  target_compile_options(tet_flags INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(tet_flags INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(tet_flags INTERFACE TET_ASAN)
endif()

add_subdirectory(mesh)
add_subdirectory(render)
add_subdirectory(io)
add_subdirectory(tetrender)
# MPI (Open MPI from Debian) for sort-last rendering: tet_parallel and tetrender-mpi are
# built only when it is found; everything else builds without it.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_subdirectory(parallel)
endif()
add_subdirectory(apps)
add_subdirectory(package)
if(TET_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(TET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TET_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TET_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
