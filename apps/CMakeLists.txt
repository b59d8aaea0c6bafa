# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_app: the subcommands, as a library so tests can drive them; tetrender: main().
add_library(tet_app STATIC
  cli.cpp
  scene.cpp
  default_scene.cpp
  progress.cpp
  run_stats.cpp
  render_cmd.cpp
  backend_compare.cpp
  compare_cmd.cpp
  check_cmd.cpp
  mesh_cmd.cpp
  bench_cmd.cpp
  svg_plot.cpp
  partition_cmd.cpp
)
set_source_files_properties(default_scene.cpp PROPERTIES OBJECT_DEPENDS
  "${PROJECT_SOURCE_DIR}/meshes/fuel_64x64x64_uint8.raw")
target_compile_definitions(tet_app PRIVATE
  TET_FUEL_RAW="${PROJECT_SOURCE_DIR}/meshes/fuel_64x64x64_uint8.raw")
target_link_libraries(tet_app PUBLIC tet_render tet_io nlohmann_json::nlohmann_json TBB::tbb)

add_executable(tetrender main.cpp)
target_link_libraries(tetrender PRIVATE tet_app)
install(TARGETS tetrender RUNTIME DESTINATION bin)

# The MPI renderer, a separate executable so that tetrender itself never links MPI.
if(TARGET tet_parallel)
  add_executable(tetrender-mpi mpi_main.cpp)
  target_link_libraries(tetrender-mpi PRIVATE tet_app tet_parallel)
  install(TARGETS tetrender-mpi RUNTIME DESTINATION bin)
endif()
