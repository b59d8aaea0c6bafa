# SPDX-License-Identifier: AGPL-3.0-or-later
find_package(benchmark REQUIRED)

add_executable(neighbours_bench neighbours_bench.cpp)
target_link_libraries(neighbours_bench PRIVATE tet_mesh benchmark::benchmark TBB::tbb)
add_executable(tetgen_bench tetgen_bench.cpp)
target_link_libraries(tetgen_bench PRIVATE tet_io benchmark::benchmark)
# meshes/ relative to the benchmark's folder (tests/test_paths.h): the same in every clone.
file(RELATIVE_PATH _meshes_from_bench "${CMAKE_CURRENT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}/meshes")
target_compile_definitions(tetgen_bench PRIVATE TET_MESHES_DIR_FROM_TEST="${_meshes_from_bench}")
add_executable(walk_bench walk_bench.cpp)
target_link_libraries(walk_bench PRIVATE tet_render benchmark::benchmark TBB::tbb)
add_executable(ray_tet_bench ray_tet_bench.cpp)
target_link_libraries(ray_tet_bench PRIVATE tet_render benchmark::benchmark)
add_executable(load_bench load_bench.cpp)
target_link_libraries(load_bench PRIVATE tet_io)
# The recorded-segments fixture of walk_bench's integrator benchmarks (TET_SEGMENTS).
add_executable(record_segments record_segments.cpp)
target_link_libraries(record_segments PRIVATE tet_api)
# The walk's trace of the perf suite's wave frame, repeated, timed by CPU clock.
add_executable(trace_bench trace_bench.cpp)
target_link_libraries(trace_bench PRIVATE tet_api TBB::tbb)
# The walk's prepare by lifetime: the per-mesh part, a transfer-function edit, a camera move.
add_executable(prepare_bench prepare_bench.cpp)
target_link_libraries(prepare_bench PRIVATE tet_api)
