# SPDX-License-Identifier: AGPL-3.0-or-later
# Debian's libtet1.5-dev ships neither a CMake config nor a .pc file: find it by hand.
find_path(TetGen_INCLUDE_DIR tetgen.h)
find_library(TetGen_LIBRARY NAMES tet)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(TetGen REQUIRED_VARS TetGen_LIBRARY TetGen_INCLUDE_DIR)
if(TetGen_FOUND AND NOT TARGET TetGen::tetgen)
  add_library(TetGen::tetgen UNKNOWN IMPORTED)
  set_target_properties(TetGen::tetgen PROPERTIES
    IMPORTED_LOCATION "${TetGen_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${TetGen_INCLUDE_DIR}"
    # libtet is built with TETLIBRARY; without it errors call exit() instead of throwing.
    INTERFACE_COMPILE_DEFINITIONS "TETLIBRARY")
endif()
