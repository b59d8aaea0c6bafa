# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_io: files in and out. Depends on tet_mesh (and tet_render's plain value types:
# transfer functions and images).
add_library(tet_io
  raw_volume.cpp
  transfer_function_json.cpp
  image_io.cpp
  mesh_reader.cpp
  mesh_writer.cpp
  atomic_file.cpp
  point_fields.cpp
  huge_pages.cpp
  text_reader.cpp
  tetgen_files.cpp
  gmsh_files.cpp
  surface_files.cpp
  surface_mesh.cpp
  vtk_dataset.cpp
  vtk_legacy.cpp
  vtk_xml.cpp
  pvtu.cpp
)
target_link_libraries(tet_io PUBLIC tet_mesh tet_render PRIVATE nlohmann_json::nlohmann_json
  OpenImageIO::OpenImageIO pugixml::pugixml ZLIB::ZLIB TBB::tbb)
