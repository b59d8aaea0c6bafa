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
  embree_source.cpp
  renderer.cpp
)
target_link_libraries(tet_render PUBLIC tet_mesh TBB::tbb)
# Embree stays behind embree_source.cpp: linked privately, its headers nowhere else.
target_link_libraries(tet_render PRIVATE embree)
