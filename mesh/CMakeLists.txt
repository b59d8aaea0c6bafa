# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_mesh: the mesh model. Knows nothing of files or pixels.
add_library(tet_mesh
  tet_mesh.cpp
  grid.cpp
  cell_split.cpp
)
target_link_libraries(tet_mesh PUBLIC tet_flags glm::glm)
