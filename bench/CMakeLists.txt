# SPDX-License-Identifier: AGPL-3.0-or-later
find_package(benchmark REQUIRED)

add_executable(neighbours_bench neighbours_bench.cpp)
target_link_libraries(neighbours_bench PRIVATE tet_mesh benchmark::benchmark TBB::tbb)
