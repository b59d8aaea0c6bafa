# SPDX-License-Identifier: AGPL-3.0-or-later
# The Python module `tetrender`: the native extension tetrender._core (pybind11) and the
# pure-Python package around it (python/tetrender/). Both are laid out in
# <build>/python/tetrender/, so that PYTHONPATH=<build>/python imports it from the build
# tree, and installed into <prefix>/lib/python3/dist-packages/tetrender (Debian's layout).
#
# Debian's /usr/bin/python3 is the interpreter (numpy, meshio and pytest are its
# packages); a python3 earlier on PATH (pyenv, a venv) would be found first otherwise.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python of the tetrender module")
endif()
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

set(TET_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
  "Where cmake --install puts the Python package tetrender, relative to the prefix")

pybind11_add_module(tetrender_core MODULE tetrender_module.cpp)
target_link_libraries(tetrender_core PRIVATE tet_api tet_render tet_io TBB::tbb)
set(_package_dir "${CMAKE_CURRENT_BINARY_DIR}/tetrender")
set_target_properties(tetrender_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY "${_package_dir}")

# The pure-Python files are copied next to the extension at build time.
set(_python_sources tetrender/__init__.py)
set(_copied "")
foreach(_file IN LISTS _python_sources)
  add_custom_command(OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/${_file}"
    COMMAND "${CMAKE_COMMAND}" -E copy "${CMAKE_CURRENT_SOURCE_DIR}/${_file}"
      "${CMAKE_CURRENT_BINARY_DIR}/${_file}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${_file}")
  list(APPEND _copied "${CMAKE_CURRENT_BINARY_DIR}/${_file}")
endforeach()
add_custom_target(tetrender_python ALL DEPENDS ${_copied} tetrender_core)

install(TARGETS tetrender_core LIBRARY DESTINATION "${TET_PYTHON_INSTALL_DIR}/tetrender")
install(FILES ${_python_sources} DESTINATION "${TET_PYTHON_INSTALL_DIR}/tetrender")
target_compile_definitions(tetrender_core PRIVATE TET_VERSION="${PROJECT_VERSION}")
