# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_render: cameras, transfer functions, backends, integrators, compositing.
# Knows nothing of file formats.
add_library(tet_render
  camera.cpp
  transfer_function.cpp
  ray_tet.cpp
  footprint.cpp
  integrator.cpp
  special_functions.cpp
  exact_integrator.cpp
  preintegrated_integrator.cpp
  image.cpp
  image_metrics.cpp
  image_composite.cpp
  segment_source.cpp
  cull_mask.cpp
  view_cull.cpp
  walk_mesh.cpp
  walk_source.cpp
  projection_source.cpp
  bvh_source.cpp
  renderer.cpp
  segment_checks.cpp
)
target_link_libraries(tet_render PUBLIC tet_mesh TBB::tbb)
# ExactIntegrator's batch body once more for AVX2 and AVX-512, each unit compiled for its
# instruction set and called only where the CPU has it (__builtin_cpu_supports): the rest of
# the build stays baseline x86-64. Contraction stays off (tet_flags), so every kernel gives the
# scalar path's bits.
include(CheckCXXCompilerFlag)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  check_cxx_compiler_flag("-mavx2" TET_HAVE_MAVX2)
  check_cxx_compiler_flag("-mavx512f -mavx512dq -mavx512vl -mprefer-vector-width=512"
                          TET_HAVE_MAVX512)
  if(TET_HAVE_MAVX2)
    target_sources(tet_render PRIVATE exact_integrator_avx2.cpp walk_packet_avx2.cpp
                                      sampling_batch_avx2.cpp)
    set_source_files_properties(exact_integrator_avx2.cpp walk_packet_avx2.cpp
                                sampling_batch_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
    # TET_WALK_AVX2: the walk's packet kernel for AVX2 (render/walk_packet.h).
    target_compile_definitions(tet_render PRIVATE TET_EXACT_AVX2 TET_WALK_AVX2)
  endif()
  if(TET_HAVE_MAVX512)
    target_sources(tet_render PRIVATE exact_integrator_avx512.cpp)
    set_source_files_properties(exact_integrator_avx512.cpp PROPERTIES COMPILE_OPTIONS
      "-mavx512f;-mavx512dq;-mavx512vl;-mprefer-vector-width=512")
    target_compile_definitions(tet_render PRIVATE TET_EXACT_AVX512)
    # The walk's packet kernel (render/walk_packet.h), likewise.
    target_sources(tet_render PRIVATE walk_packet_avx512.cpp sampling_batch_avx512.cpp)
    set_source_files_properties(walk_packet_avx512.cpp sampling_batch_avx512.cpp PROPERTIES
      COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl")
    target_compile_definitions(tet_render PRIVATE TET_WALK_AVX512)
  endif()
endif()
# Embree stays behind bvh_source.cpp: linked privately, its headers nowhere else.
target_link_libraries(tet_render PRIVATE embree)
