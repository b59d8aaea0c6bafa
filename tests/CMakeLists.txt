# SPDX-License-Identifier: AGPL-3.0-or-later
# One *_test.cpp per unit; GoogleTest, discovered by CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

# tet_test(NAME LIBS...): builds NAME.cpp into a test executable linked with LIBS.
# Asset folders reach tests as compile definitions.
function(tet_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    TET_MESHES_DIR="${PROJECT_SOURCE_DIR}/meshes"
    TET_BINARY="$<TARGET_FILE:tetrender>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

tet_test(grid_test tet_mesh)
tet_test(camera_test tet_render)
tet_test(transfer_function_test tet_render)
tet_test(ray_tet_test tet_render)
tet_test(footprint_test tet_render)
tet_test(watertight_test tet_render)
tet_test(renderer_test tet_render)
tet_test(io_test tet_io)
tet_test(cli_test tet_mesh)
add_dependencies(cli_test tetrender)
tet_test(exact_intersection_test tet_render)
tet_test(embree_source_test tet_render)
tet_test(compare_test tet_app)
add_dependencies(compare_test tetrender)
tet_test(neighbours_test tet_mesh TBB::tbb)
tet_test(mesh_check_test tet_mesh)
tet_test(check_cmd_test nlohmann_json::nlohmann_json)
add_dependencies(check_cmd_test tetrender)
tet_test(tetgen_files_test tet_io)
tet_test(surface_files_test tet_io)
tet_test(tetgen_mesher_test tet_io)
tet_test(fields_test tet_io)
tet_test(mesh_cmd_test tet_io)
tet_test(cell_split_test tet_mesh)
tet_test(kd_partition_test tet_render)
tet_test(vtk_legacy_test tet_io)
tet_test(vtk_xml_test tet_io ZLIB::ZLIB)
tet_test(vtk_crosscheck_test tet_io)
tet_test(pvtu_test tet_io nlohmann_json::nlohmann_json)
target_compile_definitions(pvtu_test PRIVATE TET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(pvtu_test tetrender)
tet_test(streaming_readers_test tet_io)
target_compile_definitions(vtk_crosscheck_test PRIVATE TET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
tet_test(special_functions_test tet_render)
tet_test(exact_integrator_test tet_render)
tet_test(preintegrated_integrator_test tet_render)
tet_test(sampling_convergence_test tet_render)
tet_test(image_metrics_test tet_render)
tet_test(image_test tet_render)
tet_test(progress_test tet_app)
tet_test(self_contained_test tet_flags)
target_compile_definitions(self_contained_test PRIVATE TET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The performance suite's quick mode (wave_16 and wave_32, one run, VTK included), so that
# the script cannot rot: it must run against the built binary and write complete rows.
add_test(NAME perf_suite_quick
  COMMAND /usr/bin/python3 "${PROJECT_SOURCE_DIR}/bench/perf_suite.py" --quick --check
    --tetrender "$<TARGET_FILE:tetrender>" --work "${CMAKE_BINARY_DIR}/perf_suite"
    --csv "${CMAKE_CURRENT_BINARY_DIR}/perf_suite_quick.csv"
    --svg "${CMAKE_CURRENT_BINARY_DIR}/perf_suite_quick.svg")
set_tests_properties(perf_suite_quick PROPERTIES TIMEOUT 300 LABELS perf)

# Every libFuzzer target for a short, bounded time (scripts/fuzz.sh builds them with
# clang++-14 in build-fuzz/, a cold build of its own: hence the long timeout). clang-14 is
# installed by scripts/install-deps.sh, so the test is always there and fails, saying so,
# when clang++-14 is missing. Label "fuzz": the sanitizer run leaves it out (the fuzzers
# are ASan + UBSan builds already).
add_test(NAME fuzz_readers_briefly COMMAND bash "${PROJECT_SOURCE_DIR}/scripts/fuzz.sh" 10)
# COST: started first under ctest -j2, so its cold build overlaps the other tests.
set_tests_properties(fuzz_readers_briefly PROPERTIES TIMEOUT 900 LABELS fuzz COST 10000)

tet_test(walk_source_test tet_render)

# The adversarial ray suite (issue 9): TET_ADVERSARIAL_RAYS rays per mesh class.
tet_test(adversarial_rays_test tet_io TBB::tbb)
tet_test(ray_tet_robustness_test tet_io)
tet_test(hostile_inputs_test tet_app)

# tetrender-mpi under Open MPI (issue 13): registered only when MPI was found. The
# environment lets mpirun run as root in the test and keeps every byte on this machine
# (shared memory and the loopback interface); TIMEOUT turns a hang into a failure.
if(TARGET tetrender-mpi)
  tet_test(mpi_render_test tet_io nlohmann_json::nlohmann_json)
  add_dependencies(mpi_render_test tetrender tetrender-mpi)
  target_compile_definitions(mpi_render_test PRIVATE
    TET_MPI_BINARY="$<TARGET_FILE:tetrender-mpi>" TET_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
    "${CMAKE_CURRENT_BINARY_DIR}/mpi_render_test_env.cmake")
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/mpi_render_test_env.cmake"
    "foreach(t IN LISTS mpi_render_test_TESTS)\n"
    "  set_tests_properties(\${t} PROPERTIES TIMEOUT 300 LABELS mpi ENVIRONMENT \"OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_btl_tcp_if_include=lo;OMPI_MCA_oob_tcp_if_include=lo;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/mpi_lsan.supp\")\n"
    "endforeach()\n")
endif()
