# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_mesh: the mesh model. Knows nothing of files or pixels.
add_library(tet_mesh
  tet_mesh.cpp
  grid.cpp
)
target_link_libraries(tet_mesh PUBLIC tet_flags glm::glm)
# The surface model, and the TetGen front end: the only file that includes <tetgen.h>.
target_sources(tet_mesh PRIVATE surface.cpp fields.cpp tetgen_mesher.cpp)
target_link_libraries(tet_mesh PRIVATE TetGen::tetgen)
