# SPDX-License-Identifier: AGPL-3.0-or-later
# cmake -DBUILD_DIR=… -DWORK_DIR=… -DSOURCE_DIR=… [-DEXTRA_FLAGS=…] [-DIMAGE_PLUGIN=…] -P run.cmake
# Installs the build into WORK_DIR/prefix, then configures, builds and runs the consumer
# project (SOURCE_DIR) against that prefix alone. Fails on the first step that fails.
file(REMOVE_RECURSE "${WORK_DIR}")
function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer: step failed (${rc}): ${ARGN}")
  endif()
endfunction()
step("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
# IMAGE_PLUGIN: the image plugin's path in the prefix (empty in the sanitizer build, which
# links it into the library).
foreach(f include/tetrender/detail/render/renderer.h include/tetrender/detail/io/image_io.h
          ${IMAGE_PLUGIN} lib/cmake/tetrender/tetrenderConfig.cmake
          lib/cmake/tetrender/tetrenderConfigVersion.cmake)
  if(NOT EXISTS "${WORK_DIR}/prefix/${f}")
    message(FATAL_ERROR "consumer: ${f} is not installed")
  endif()
endforeach()
step("${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -G Ninja
  "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
  "-DCMAKE_EXE_LINKER_FLAGS=${EXTRA_FLAGS}" -DCMAKE_BUILD_TYPE=Release)
step("${CMAKE_COMMAND}" --build "${WORK_DIR}/build")
execute_process(COMMAND "${WORK_DIR}/build/consumer" WORKING_DIRECTORY "${WORK_DIR}"
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer: the consumer failed (${rc})")
endif()
