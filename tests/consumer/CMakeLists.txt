# SPDX-License-Identifier: AGPL-3.0-or-later
# A program built against the installed package only: find_package(tetrender) and one
# target. tests/CMakeLists.txt installs the build into a temporary prefix, then configures,
# builds and runs this project with CMAKE_PREFIX_PATH set to that prefix.
cmake_minimum_required(VERSION 3.25)
project(tetrender_consumer LANGUAGES CXX)
find_package(tetrender 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tetrender::tetrender)
