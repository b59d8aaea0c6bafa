# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_app: the subcommands (argument parsing and printing over tet_api), as a library so
# tests can drive them; tetrender: main().
add_library(tet_app STATIC
  cli.cpp
  scene.cpp
  progress.cpp
  render_cmd.cpp
  compare_cmd.cpp
  check_cmd.cpp
  mesh_cmd.cpp
  bench_cmd.cpp
  svg_plot.cpp
)
target_link_libraries(tet_app PUBLIC tet_api TBB::tbb)

add_executable(tetrender main.cpp)
target_link_libraries(tetrender PRIVATE tet_app)
install(TARGETS tetrender RUNTIME DESTINATION bin)
