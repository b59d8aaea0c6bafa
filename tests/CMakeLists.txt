# SPDX-License-Identifier: AGPL-3.0-or-later
# One *_test.cpp per unit; GoogleTest, discovered by CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

# tet_test(NAME LIBS...): builds NAME.cpp into a test executable linked with LIBS.
# Asset folders reach tests as compile definitions (STYLE.md).
function(tet_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    TET_MESHES_DIR="${PROJECT_SOURCE_DIR}/meshes"
    TET_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    TET_BINARY="$<TARGET_FILE:tetrender>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

tet_test(grid_test tet_mesh)
tet_test(cell_split_test tet_mesh)
tet_test(vtk_legacy_test tet_io)
tet_test(vtk_xml_test tet_io ZLIB::ZLIB)
