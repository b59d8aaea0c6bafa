# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_api: what every front end needs (the command line, the Python module, the viewer, a
# user's own program): scenes and scene files, the default scene and camera, rendering a
# scene, comparing backends, and every report (tetrender/reports.h: the check, the comparison,
# pixel traces, run stats). No flag names and no printing to a terminal.
add_library(tet_api
  scene.cpp
  scene_file.cpp
  settings.cpp
  prepared_scene.cpp
  default_scene.cpp
  render.cpp
  animation.cpp
  legend.cpp
  compare.cpp
  reports.cpp
  run_stats.cpp
)
# The fuel volume of the default scene is compiled in (default_scene.cpp, .incbin).
set_source_files_properties(default_scene.cpp PROPERTIES OBJECT_DEPENDS
  "${PROJECT_SOURCE_DIR}/meshes/fuel_64x64x64_uint8.raw")
target_compile_definitions(tet_api PRIVATE TET_VERSION="${PROJECT_VERSION}"
  TET_FUEL_RAW="${PROJECT_SOURCE_DIR}/meshes/fuel_64x64x64_uint8.raw")
target_link_libraries(tet_api PUBLIC tet_render tet_io nlohmann_json::nlohmann_json
  PRIVATE TBB::tbb)
