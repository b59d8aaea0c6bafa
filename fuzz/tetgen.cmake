# SPDX-License-Identifier: AGPL-3.0-or-later
# libFuzzer targets for the TetGen-file and surface readers (included from
# fuzz/CMakeLists.txt). The parsers are compiled again here, instrumented, so that
# libFuzzer sees their coverage; no TetGen, no OpenImageIO needed.
set(_tet_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -g -O1)
set(_tet_parser_sources
  ${PROJECT_SOURCE_DIR}/io/text_reader.cpp
  ${PROJECT_SOURCE_DIR}/io/tetgen_files.cpp
  ${PROJECT_SOURCE_DIR}/io/point_fields.cpp
  ${PROJECT_SOURCE_DIR}/io/surface_files.cpp
  ${PROJECT_SOURCE_DIR}/mesh/surface.cpp
  ${PROJECT_SOURCE_DIR}/mesh/tet_mesh.cpp
)
foreach(_fuzzer tetgen_files_fuzzer surface_files_fuzzer)
  add_executable(${_fuzzer} ${CMAKE_CURRENT_LIST_DIR}/${_fuzzer}.cpp ${_tet_parser_sources})
  target_link_libraries(${_fuzzer} PRIVATE tet_flags glm::glm)
  target_compile_options(${_fuzzer} PRIVATE ${_tet_fuzz_flags})
  target_link_options(${_fuzzer} PRIVATE ${_tet_fuzz_flags})
endforeach()
