# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_mesh: the mesh model. Knows nothing of files or pixels.
add_library(tet_mesh
  tet_mesh.cpp
  grid.cpp
)
target_link_libraries(tet_mesh PUBLIC tet_flags glm::glm)
# The exact ray–tet intersection is the one translation unit of tet_mesh that includes CGAL.
target_sources(tet_mesh PRIVATE exact_intersection.cpp)
target_link_libraries(tet_mesh PRIVATE CGAL::CGAL)
