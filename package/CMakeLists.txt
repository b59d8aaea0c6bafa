# SPDX-License-Identifier: AGPL-3.0-or-later
# The installed C++ package: one shared library, tetrender::tetrender, made of the objects
# of the static libraries (mesh, render, io, and the front-end API tetrender/), with the
# headers their public declarations need. CGAL, Embree, TetGen, OpenImageIO, TBB and the
# parsers stay private to the .so: the public headers include nothing but the standard
# library, GLM and nlohmann-json (the reports of tetrender/check.h and compare.h).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(_tet_libraries tet_mesh tet_render tet_io tet_api)
add_library(tet_shared SHARED)
foreach(_lib IN LISTS _tet_libraries)
  target_sources(tet_shared PRIVATE $<TARGET_OBJECTS:${_lib}>)
endforeach()
# Linking the static libraries too brings their private dependencies (TBB, Embree, …);
# every object they hold is already in the .so, so nothing is taken from them twice.
target_link_libraries(tet_shared PRIVATE ${_tet_libraries})
set_target_properties(tet_shared PROPERTIES
  OUTPUT_NAME tetrender
  EXPORT_NAME tetrender
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
# What a consumer needs: C++20, GLM (the public headers use it) with the same
# configuration, and the two include roots: <tetrender/…> and the library folders
# (mesh/, render/, io/) that the public headers include as "mesh/tet_mesh.h".
target_compile_features(tet_shared INTERFACE cxx_std_20)
target_compile_definitions(tet_shared INTERFACE GLM_FORCE_CXX17)
target_link_libraries(tet_shared INTERFACE glm::glm nlohmann_json::nlohmann_json)
target_include_directories(tet_shared INTERFACE
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/tetrender/detail>")
add_library(tetrender::tetrender ALIAS tet_shared)

install(TARGETS tet_shared EXPORT tetrenderTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(_dir mesh render io)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/${_dir}/"
    DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/tetrender/detail/${_dir}"
    FILES_MATCHING PATTERN "*.h")
endforeach()
if(EXISTS "${PROJECT_SOURCE_DIR}/tetrender")
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/tetrender/"
    DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/tetrender" FILES_MATCHING PATTERN "*.h")
endif()

set(_config_dir "${CMAKE_INSTALL_LIBDIR}/cmake/tetrender")
install(EXPORT tetrenderTargets NAMESPACE tetrender:: DESTINATION "${_config_dir}")
configure_package_config_file(tetrenderConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/tetrenderConfig.cmake" INSTALL_DESTINATION "${_config_dir}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/tetrenderConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/tetrenderConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/tetrenderConfigVersion.cmake" DESTINATION "${_config_dir}")
