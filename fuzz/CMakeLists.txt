# SPDX-License-Identifier: AGPL-3.0-or-later
# libFuzzer targets, one per reader or parser: every fuzz/*_fuzzer.cpp becomes an
# executable of the same name, linked with tet_io (NAME_libs below names other libraries).
# They are built in the sanitizer tree (the "sanitize" preset: clang++-14, TET_SANITIZE and
# TET_BUILD_FUZZERS on), beside every test, so ASan and UBSan come from tet_flags.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT TET_SANITIZE)
  message(FATAL_ERROR "TET_BUILD_FUZZERS needs clang and TET_SANITIZE=ON "
    "(cmake --preset sanitize)")
endif()

# The command-line parser lives in the app library.
set(cli_fuzzer_libs tet_app)

# Coverage feedback (-fsanitize=fuzzer-no-link) only in the code the fuzzers reach: the
# libraries of readers and parsers, and the transfer function's checks in tet_render. The
# rest of tet_render (the per-ray loop) and the tests stay uninstrumented, so the tests in
# this tree run at ASan speed; the instrumented libraries linked into a program without
# libFuzzer call the sanitizer runtime's empty coverage hooks.
foreach(library tet_mesh tet_io tet_api tet_app)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()
set_property(SOURCE "${PROJECT_SOURCE_DIR}/render/transfer_function.cpp"
  TARGET_DIRECTORY tet_render APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)

file(GLOB fuzzer_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_fuzzer.cpp")
foreach(source IN LISTS fuzzer_sources)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} ${source})
  if(DEFINED ${name}_libs)
    target_link_libraries(${name} PRIVATE ${${name}_libs})
  else()
    target_link_libraries(${name} PRIVATE tet_io)
  endif()
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
