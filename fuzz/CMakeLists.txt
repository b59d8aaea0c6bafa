# SPDX-License-Identifier: AGPL-3.0-or-later
# libFuzzer targets: configure with clang, e.g.
#   CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DTET_BUILD_FUZZERS=ON
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TET_BUILD_FUZZERS needs clang (CXX=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/tetgen.cmake)
