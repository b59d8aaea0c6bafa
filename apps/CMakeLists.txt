# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_app: the subcommands (argument parsing and printing over tet_api), as a library so
# tests can drive them; tetrender: main().
add_library(tet_app STATIC
  cli.cpp
  scene.cpp
  progress.cpp
  render_cmd.cpp
  animation_cmd.cpp
  compare_cmd.cpp
  check_cmd.cpp
  mesh_cmd.cpp
  bench_cmd.cpp
  svg_plot.cpp
  view/server.cpp
  view/requests.cpp
  view/assets.cpp
  view/http_server.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  partition_cmd.cpp
  info_cmd.cpp
)
target_link_libraries(tet_app PUBLIC tet_api TBB::tbb)

# The viewer (apps/view/): its page (apps/view/web/), compiled into the binary so that it
# runs from anywhere, offline; and its HTTP server, cpp-httplib (Debian's build: a shared
# library, found by pkg-config), used by view/http_server.cpp only.
set(TET_WEB_FILES index.html viewer.js viewer.css presets.json)
list(TRANSFORM TET_WEB_FILES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/view/web/" OUTPUT_VARIABLE _web_paths)
list(JOIN TET_WEB_FILES "|" _web_names)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
    -DBASE=${CMAKE_CURRENT_SOURCE_DIR}/view/web "-DFILES=${_web_names}"
    -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${_web_paths} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the viewer's page (apps/view/web/)" VERBATIM)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib>=0.11)
target_link_libraries(tet_app PRIVATE PkgConfig::HTTPLIB)

add_executable(tetrender main.cpp)
target_link_libraries(tetrender PRIVATE tet_app)
install(TARGETS tetrender RUNTIME DESTINATION bin)

# The MPI renderer, a separate executable so that tetrender itself never links MPI.
if(TARGET tet_parallel)
  add_executable(tetrender-mpi mpi_main.cpp)
  target_link_libraries(tetrender-mpi PRIVATE tet_app tet_parallel)
  install(TARGETS tetrender-mpi RUNTIME DESTINATION bin)
endif()
