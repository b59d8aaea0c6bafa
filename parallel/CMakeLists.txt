# SPDX-License-Identifier: AGPL-3.0-or-later
# tet_parallel: sort-last rendering's communication over MPI (Open MPI from Debian). The only
# library that includes <mpi.h>; built only when CMake finds MPI.
add_library(tet_parallel mpi_comm.cpp)
target_link_libraries(tet_parallel PUBLIC tet_render PRIVATE MPI::MPI_CXX)
