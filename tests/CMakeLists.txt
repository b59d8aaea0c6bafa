# SPDX-License-Identifier: AGPL-3.0-or-later
# One *_test.cpp per unit; GoogleTest, discovered by CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

# tet_test_paths(TARGET [MPI]): where test TARGET finds meshes/, the source tree, tetrender
# (and tetrender-mpi): paths relative to the folder of the test executable, which
# tests/test_paths.h resolves at run time (TET_MESHES_DIR, TET_SOURCE_DIR, TET_BINARY,
# TET_MPI_BINARY). Relative, so that they are the same in every clone: an absolute path in
# a -D would make every clone compile these tests anew instead of taking them from ccache.
file(RELATIVE_PATH _meshes_from_test "${CMAKE_CURRENT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}/meshes")
file(RELATIVE_PATH _source_from_test "${CMAKE_CURRENT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}")
function(tet_test_paths name)
  target_compile_definitions(${name} PRIVATE
    TET_MESHES_DIR_FROM_TEST="${_meshes_from_test}"
    TET_SOURCE_DIR_FROM_TEST="${_source_from_test}"
    TET_BINARY_FROM_TEST="$<PATH:RELATIVE_PATH,$<TARGET_FILE:tetrender>,${CMAKE_CURRENT_BINARY_DIR}>")
  if(ARGN STREQUAL "MPI")
    target_compile_definitions(${name} PRIVATE
      TET_MPI_BINARY_FROM_TEST="$<PATH:RELATIVE_PATH,$<TARGET_FILE:tetrender-mpi>,${CMAKE_CURRENT_BINARY_DIR}>")
  endif()
endfunction()

# Limits and order, from the times measured on a quiet machine (the README's CI measurements):
#  - every GoogleTest case has a TIMEOUT of 300 s, 10x the longest case measured (28 s,
#    sanitizer build), so a hang fails in 5 minutes and a loaded machine does not;
#  - label "slow": the tests of 5 s and more in the release build (the adversarial rays,
#    MPI, Python, browser, package, Gmsh, viewer-load and fuzz tests), so that
#    `ctest -LE slow` is the quick inner loop;
#  - COST: about their measured seconds, so that a fresh clone (no timings of its own yet)
#    starts the longest tests first under ctest -j2 and no long test is left to run alone.
# tet_test(NAME LIBS... [PROPERTIES PROP VALUE...]): builds NAME.cpp into a test executable
# linked with LIBS; PROPERTIES are given to each of its cases. C++20 is asked for here too:
# a test that only drives the tetrender binary links no library of ours, hence not
# tet_flags, and clang 14 would compile it as C++14 (GCC 12 defaults to C++17).
function(tet_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "PROPERTIES")
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${arg_UNPARSED_ARGUMENTS} GTest::gtest_main
    GTest::gmock)
  target_compile_features(${name} PRIVATE cxx_std_20)
  tet_test_paths(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 ${arg_PROPERTIES})
endfunction()

tet_test(grid_test tet_mesh)
tet_test(camera_test tet_render)
tet_test(transfer_function_test tet_render)
tet_test(ray_tet_test tet_render)
tet_test(footprint_test tet_render)
tet_test(watertight_test tet_render)
tet_test(renderer_test tet_render)
tet_test(io_test tet_io ZLIB::ZLIB)
tet_test(cli_test tet_mesh)
add_dependencies(cli_test tetrender)
tet_test(exact_intersection_test tet_render)
tet_test(bvh_source_test tet_render)
tet_test(compare_test tet_app)
add_dependencies(compare_test tetrender)
tet_test(neighbours_test tet_mesh TBB::tbb)
tet_test(neighbours_reference_test tet_io tet_render TBB::tbb PROPERTIES LABELS slow COST 6)
tet_test(mesh_check_test tet_mesh)
tet_test(check_cmd_test nlohmann_json::nlohmann_json)
add_dependencies(check_cmd_test tetrender)
tet_test(tetgen_files_test tet_io)
tet_test(tetgen_records_test tet_io)
tet_test(surface_files_test tet_io)
tet_test(tetgen_mesher_test tet_io)
tet_test(fields_test tet_io)
tet_test(mesh_cmd_test tet_io)
tet_test(cell_split_test tet_mesh)
tet_test(kd_partition_test tet_render)
tet_test(vtk_legacy_test tet_io)
tet_test(vtk_xml_test tet_io ZLIB::ZLIB)
tet_test(vtk_crosscheck_test tet_io)
tet_test(cell_data_test tet_io tet_api)
tet_test(pvtu_test tet_io nlohmann_json::nlohmann_json)
add_dependencies(pvtu_test tetrender)
tet_test(streaming_readers_test tet_io)
tet_test(special_functions_test tet_render)
tet_test(exact_integrator_test tet_render)
tet_test(preintegrated_integrator_test tet_render)
tet_test(sampling_convergence_test tet_render)
tet_test(image_metrics_test tet_render)
tet_test(image_test tet_render)
tet_test(progress_test tet_app)
tet_test(self_contained_test tet_flags)
# The layers by their includes: arrows one way, no front end including a backend's header
# (issue 21).
tet_test(layers_test tet_flags)

# The performance suite's quick mode (wave_16 and wave_32, one run, VTK included), so that
# the script cannot rot: it must run against the built binary and write complete rows.
add_test(NAME perf_suite_quick
  COMMAND /usr/bin/python3 "${PROJECT_SOURCE_DIR}/bench/perf_suite.py" --quick --check
    --tetrender "$<TARGET_FILE:tetrender>" --work "${CMAKE_BINARY_DIR}/perf_suite"
    --csv "${CMAKE_CURRENT_BINARY_DIR}/perf_suite_quick.csv"
    --svg "${CMAKE_CURRENT_BINARY_DIR}/perf_suite_quick.svg")
set_tests_properties(perf_suite_quick PROPERTIES TIMEOUT 300 LABELS "perf;slow" COST 19)

# Every libFuzzer target for a short, bounded time, in the tree that built them (the
# sanitizer tree: TET_BUILD_FUZZERS needs clang and TET_SANITIZE), so the test builds
# nothing: scripts/fuzz.sh given this build folder only runs the fuzzers, 10 s each.
# COST: started first under ctest -j2, so its ~80 s on one core overlap the other tests.
if(TET_BUILD_FUZZERS)
  add_test(NAME fuzz_readers_briefly
    COMMAND bash "${PROJECT_SOURCE_DIR}/scripts/fuzz.sh" 10 "${PROJECT_BINARY_DIR}")
  set_tests_properties(fuzz_readers_briefly PROPERTIES TIMEOUT 300 LABELS "fuzz;slow" COST 10000)
endif()

tet_test(walk_source_test tet_render)
tet_test(walk_packet_test tet_io)

# The adversarial ray suite (issue 9): TET_ADVERSARIAL_RAYS rays per mesh class.
tet_test(adversarial_rays_test tet_io TBB::tbb PROPERTIES LABELS slow COST 30)
tet_test(ray_tet_robustness_test tet_io)
tet_test(hostile_inputs_test tet_app)

# Scene files, view presets and the library's error words (issue 11).
tet_test(scene_file_test tet_app)
# Reproducible images: the scene kept in the image's metadata (issue 22 part 5).
tet_test(image_scene_test tet_app nlohmann_json::nlohmann_json PROPERTIES LABELS slow COST 8)
add_dependencies(image_scene_test tetrender)
# The colour legend drawn on the image (issue 22 part 3).
tet_test(legend_test tet_api)
# The settings table walked setting by setting: the command line, scene files and the
# viewer's queries accept and refuse the same values for the same reasons (issue 21).
tet_test(settings_test tet_app)
# The prepared scene's per-mesh, per-look and per-view parts (issue 21 part 2).
tet_test(prepared_scene_test tet_api)
# The installed C++ package (issue 11, part 2): cmake --install into a temporary prefix,
# then tests/consumer/ configured, built and run against it (its main() checks a pixel
# against the closed form). A sanitizer build's libtetrender.so needs the sanitizer
# runtimes linked into the program too.
set(_consumer_flags "")
if(TET_SANITIZE)
  set(_consumer_flags "-fsanitize=address,undefined")
endif()
add_test(NAME consumer_package
  COMMAND "${CMAKE_COMMAND}" "-DBUILD_DIR=${CMAKE_BINARY_DIR}"
    "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer" "-DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer"
    "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}" "-DEXTRA_FLAGS=${_consumer_flags}"
    "-DIMAGE_PLUGIN=$<IF:$<BOOL:${TET_SANITIZE}>,,lib/tetrender/image_oiio.so>"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake")
set_tests_properties(consumer_package PROPERTIES TIMEOUT 300 LABELS slow COST 13)

# The Python module (issue 11, part 3): pytest over tests/python with the interpreter the
# module was built for, importing it from the build tree. The CLI cross-checks run the
# tetrender binary (TET_BINARY). A sanitizer build's module needs the ASan runtime loaded
# first into a Python that is not instrumented: the compiler's shared runtime (clang's
# libclang_rt.asan-x86_64.so, which has UBSan's handlers too, or GCC's libasan.so)
# preloaded, with leak checks off (the interpreter keeps memory until exit by design).
if(TET_BUILD_PYTHON)
  set(_python_env
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
    "TET_BINARY=$<TARGET_FILE:tetrender>"
    "TET_MESHES_DIR=${PROJECT_SOURCE_DIR}/meshes"
    "TET_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "TET_BUILD_DIR=${PROJECT_BINARY_DIR}"
    "TET_CMAKE=${CMAKE_COMMAND}"
    "MPLBACKEND=Agg")
  if(TET_SANITIZE)
    # libstdc++ is preloaded too: Python does not link it, so without it ASan's __cxa_throw
    # interceptor finds no real function and the first C++ exception aborts.
    set(_asan_runtime libasan.so)
    if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
      set(_asan_runtime libclang_rt.asan-x86_64.so)
    endif()
    execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=${_asan_runtime}
      OUTPUT_VARIABLE _asan OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT IS_ABSOLUTE "${_asan}" OR NOT EXISTS "${_asan}")
      message(FATAL_ERROR "${CMAKE_CXX_COMPILER} does not know its ASan runtime "
        "${_asan_runtime} (clang-14: package libclang-rt-14-dev)")
    endif()
    execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libstdc++.so
      OUTPUT_VARIABLE _stdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND _python_env "LD_PRELOAD=${_asan}:${_stdcxx}"
      "ASAN_OPTIONS=detect_leaks=0:halt_on_error=1")
  endif()
  add_test(NAME python_module
    COMMAND "${Python_EXECUTABLE}" -m pytest "${CMAKE_CURRENT_SOURCE_DIR}/python" -q
      -p no:cacheprovider -rs
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  set_tests_properties(python_module PROPERTIES ENVIRONMENT "${_python_env}" TIMEOUT 600
    LABELS slow COST 80)
  add_dependencies(tetrender_python tetrender)
endif()

# The Gmsh/Medit reader, cross-checked against Gmsh's own library (libgmsh-dev: no CMake
# config, only gmsh.h and libgmsh.so), the gmsh program and meshio. One ctest entry for the
# whole binary: its fixture writes the files once (about 20 gmsh and meshio runs), which
# gtest_discover_tests would repeat for every test case.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_executable(gmsh_files_test gmsh_files_test.cpp)
target_link_libraries(gmsh_files_test PRIVATE tet_io ${GMSH_LIBRARY} GTest::gtest_main)
target_include_directories(gmsh_files_test PRIVATE ${GMSH_INCLUDE_DIR})
tet_test_paths(gmsh_files_test)
add_dependencies(gmsh_files_test tetrender)
add_test(NAME gmsh_files_test COMMAND gmsh_files_test)
set_tests_properties(gmsh_files_test PROPERTIES TIMEOUT 300 LABELS slow COST 9)

# The viewer in a real browser (issue 12): tests/browser/viewer_test.mjs drives Debian's
# Chromium (headless) with playwright-core against `tetrender view` on a free port.
# scripts/install-deps.sh installs Chromium and Node.js and runs `npm ci` in tests/browser/
# (node_modules, git-ignored). The test fails, saying so, when any of them is missing.
find_program(TET_NODE NAMES node nodejs)
if(NOT TET_NODE)
  set(TET_NODE node)
endif()
add_test(NAME viewer_browser
  COMMAND "${TET_NODE}" "${PROJECT_SOURCE_DIR}/tests/browser/viewer_test.mjs"
    --tetrender "$<TARGET_FILE:tetrender>" --out "${CMAKE_CURRENT_BINARY_DIR}/browser"
    --size 256x256 --frames 5)
set_tests_properties(viewer_browser PROPERTIES TIMEOUT 600 LABELS "browser;slow" COST 45)
# The viewer under load (issue 20): the real `tetrender view` on 127.0.0.1 with many clients,
# silent and byte-at-a-time connections, and a frame refused (503) under an address-space
# limit; one ctest entry for both (each starts its own viewer), label "viewer".
# The server's RSS must stay under its start + 4 large frames + a slack: 64 MB, or in a
# sanitizer build 256 MB with ASan's quarantine of freed blocks cut from 256 MB to 16 MB (its
# other options those of the sanitize test preset), since ASan's allocator also keeps
# redzones and per-thread caches.
add_executable(viewer_load_test viewer_load_test.cpp)
target_link_libraries(viewer_load_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_features(viewer_load_test PRIVATE cxx_std_20)
set(_viewer_rss_slack 64)
set(_viewer_env "")
if(TET_SANITIZE)
  set(_viewer_rss_slack 256)
  set(_viewer_env "ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:strict_init_order=1:quarantine_size_mb=16")
endif()
tet_test_paths(viewer_load_test)
target_compile_definitions(viewer_load_test PRIVATE TET_VIEWER_RSS_SLACK_MB=${_viewer_rss_slack})
add_dependencies(viewer_load_test tetrender)
add_test(NAME viewer_load COMMAND viewer_load_test)
set_tests_properties(viewer_load PROPERTIES TIMEOUT 180 LABELS "viewer;slow" COST 12
  ENVIRONMENT "${_viewer_env}")
tet_test(web_assets_test tet_app)
# tetrender-mpi under Open MPI (issue 13): registered only when MPI was found. The
# environment lets mpirun run as root in the test and keeps every byte on this machine
# (shared memory and the loopback interface); TIMEOUT turns a hang into a failure.
if(TARGET tetrender-mpi)
  tet_test(mpi_render_test tet_io nlohmann_json::nlohmann_json)
  add_dependencies(mpi_render_test tetrender tetrender-mpi)
  tet_test_paths(mpi_render_test MPI)
  target_compile_definitions(mpi_render_test PRIVATE TET_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  # In the sanitizer build, leak checking is off for these tests (ASan's other checks stay
  # on): Open MPI's plugins are dlopen()ed and unloaded at MPI_Finalize, so what they keep
  # allocated shows up with "<unknown module>" frames that no suppression can match.
  set(_mpi_asan "")
  if(TET_SANITIZE)
    set(_mpi_asan ";ASAN_OPTIONS=detect_leaks=0:halt_on_error=1:abort_on_error=1")
  endif()
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
    "${CMAKE_CURRENT_BINARY_DIR}/mpi_render_test_env.cmake")
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/mpi_render_test_env.cmake"
    "foreach(t IN LISTS mpi_render_test_TESTS)\n"
    "  set_tests_properties(\${t} PROPERTIES TIMEOUT 300 LABELS \"mpi;slow\" COST 20 ENVIRONMENT \"OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_btl_tcp_if_include=lo;OMPI_MCA_oob_tcp_if_include=lo;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/mpi_lsan.supp${_mpi_asan}\")\n"
    "endforeach()\n")
endif()

# ExactIntegrator against mpmath at 50 digits (issue 18): tests/exact_mpmath_cases prints
# the integrator's results on a case grid, tests/exact_against_mpmath.py recomputes them.
add_executable(exact_mpmath_cases exact_mpmath_cases.cpp)
target_link_libraries(exact_mpmath_cases PRIVATE tet_render)
add_test(NAME exact_against_mpmath
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/exact_against_mpmath.py"
    "$<TARGET_FILE:exact_mpmath_cases>")
set_tests_properties(exact_against_mpmath PROPERTIES TIMEOUT 600)
# Animations: --orbit N, movies through ffmpeg, .pvd time series (issue 22 part 4).
tet_test(animation_test tet_app nlohmann_json::nlohmann_json)
add_dependencies(animation_test tetrender)
