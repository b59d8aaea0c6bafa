# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_io: files in and out. Depends on tet_mesh (and tet_render's plain value types:
# transfer functions and images).
add_library(tet_io
  raw_volume.cpp
  transfer_function_json.cpp
  image_io.cpp
  png_file.cpp
  mesh_reader.cpp
  mesh_writer.cpp
  atomic_file.cpp
  point_fields.cpp
  text_reader.cpp
  tetgen_files.cpp
  gmsh_files.cpp
  surface_files.cpp
  surface_mesh.cpp
  vtk_dataset.cpp
  vtk_legacy.cpp
  vtk_xml.cpp
  pvtu.cpp
  pvd.cpp
  frame_output.cpp
)
target_link_libraries(tet_io PUBLIC tet_mesh tet_render PRIVATE nlohmann_json::nlohmann_json
  pugixml::pugixml ZLIB::ZLIB TBB::tbb ${CMAKE_DL_LIBS})

# OpenImageIO and the ~250 shared libraries it needs cost every process ~0.3 s to start and
# ~100 MiB resident: image reading and writing is a plugin (io/image_plugin.h), opened on
# the first image, found beside the program or library, in the build tree, or installed in
# <libdir>/tetrender/.
#
# The sanitizer build links it in instead: there LeakSanitizer's tracer crashed (signal 11
# in StopTheWorld, seen with GCC 12's libasan) at the exit of a process that opened
# OpenImageIO's libraries with dlopen and stopped soon after, as every command that fails
# after its early image check does. The clang 14 sanitizer tree keeps it linked in; the
# plugin has not been tried under clang's runtime.
include(GNUInstallDirs)
if(TET_SANITIZE)
  target_sources(tet_io PRIVATE image_oiio.cpp)
  target_link_libraries(tet_io PRIVATE OpenImageIO::OpenImageIO)
  target_compile_definitions(tet_io PRIVATE TET_IMAGE_LINKED)
else()
  add_library(tet_image_oiio MODULE image_oiio.cpp)
  target_link_libraries(tet_image_oiio PRIVATE tet_flags OpenImageIO::OpenImageIO)
  target_include_directories(tet_image_oiio PRIVATE "${PROJECT_SOURCE_DIR}")
  set(_plugin_dir "${PROJECT_BINARY_DIR}/lib/tetrender")
  set_target_properties(tet_image_oiio PROPERTIES PREFIX "" OUTPUT_NAME image_oiio
    LIBRARY_OUTPUT_DIRECTORY "${_plugin_dir}")
  set(_plugin_name "image_oiio${CMAKE_SHARED_MODULE_SUFFIX}")
  target_compile_definitions(tet_io PRIVATE
    TET_IMAGE_PLUGIN_NAME="${_plugin_name}"
    TET_IMAGE_PLUGIN_BUILD_PATH="${_plugin_dir}/${_plugin_name}"
    TET_IMAGE_PLUGIN_INSTALL_PATH="${CMAKE_INSTALL_FULL_LIBDIR}/tetrender/${_plugin_name}")
  # Whatever links tet_io gets the plugin built with it.
  add_dependencies(tet_io tet_image_oiio)
  install(TARGETS tet_image_oiio LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}/tetrender")
endif()
