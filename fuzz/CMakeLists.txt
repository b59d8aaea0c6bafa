# SPDX-License-Identifier: AGPL-3.0-or-later
# libFuzzer targets, one per reader or parser: every fuzz/*_fuzzer.cpp becomes an
# executable of the same name, linked with tet_io (NAME_libs below names other libraries). Needs clang (scripts/fuzz.sh configures build-fuzz with clang++-14).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TET_BUILD_FUZZERS needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
endif()
# Every library the fuzzers link is instrumented too; UB aborts instead of recovering.
target_compile_options(tet_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
  -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_link_options(tet_flags INTERFACE -fsanitize=address,undefined)

# The command-line parser lives in the app library.
set(cli_fuzzer_libs tet_app)

file(GLOB fuzzer_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_fuzzer.cpp")
foreach(source IN LISTS fuzzer_sources)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} ${source})
  if(DEFINED ${name}_libs)
    target_link_libraries(${name} PRIVATE ${${name}_libs})
  else()
    target_link_libraries(${name} PRIVATE tet_io)
  endif()
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
