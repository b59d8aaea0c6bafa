# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_mesh: the mesh model. Knows nothing of files or pixels.
add_library(tet_mesh
  tet_mesh.cpp
  grid.cpp
)
target_link_libraries(tet_mesh PUBLIC tet_flags glm::glm)
target_sources(tet_mesh PRIVATE neighbours.cpp mesh_check.cpp cgal_checks.cpp)
target_link_libraries(tet_mesh PRIVATE TBB::tbb CGAL::CGAL)
