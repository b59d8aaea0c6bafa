# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_mesh: the mesh model. Knows nothing of files or pixels.
add_library(tet_mesh
  tet_mesh.cpp
  grid.cpp
  fresh_memory.cpp
  neighbours.cpp
  mesh_check.cpp
  # The two translation units of the project that include CGAL (compile cost: one each).
  cgal_checks.cpp
  exact_intersection.cpp
  cell_split.cpp
  kd_partition.cpp
)
target_link_libraries(tet_mesh PUBLIC tet_flags glm::glm PRIVATE TBB::tbb CGAL::CGAL)
# The surface model, and the TetGen front end: the only file that includes <tetgen.h>.
target_sources(tet_mesh PRIVATE surface.cpp fields.cpp tetgen_mesher.cpp)
target_link_libraries(tet_mesh PRIVATE TetGen::tetgen)
