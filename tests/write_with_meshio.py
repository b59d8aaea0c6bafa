#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Writes one mixed-cell mesh with meshio (Debian's python3-meshio) in every format the
Gmsh/Medit reader takes, and as .vtu for the VTK reader to cross-check against.

The mesh: the unit cube as a 2x2x2 grid of cubes of side 0.5 (points on a 3x3x3 lattice,
then the centres of the pyramid cubes): the lower layer four hexahedra, the upper layer
two cubes as two prisms each, one cube as six pyramids around its centre, one hexahedron, every cell positively oriented
(Gmsh's node order);
plus one tetrahedron apart, (3,0,0) (4,0,0) (3,1,0) (3,0,1). Volume 1 + 1/6.
Point data: "temperature" = x + 2y + 3z, "velocity" = (x, y, z).

    write_with_meshio.py OUTDIR    writes OUTDIR/mixed{22,22b,41,41b}.msh, mixed.mesh, mixed.vtu
"""
import sys

import meshio
import numpy as np


def lattice(i, j, k):
    return i + 3 * j + 9 * k


def main(out):
    points = [(0.5 * i, 0.5 * j, 0.5 * k) for k in range(3) for j in range(3) for i in range(3)]
    hexes, prisms, pyramids = [], [], []

    def cube(i, j, k):  # VTK/Gmsh hexahedron order
        return [lattice(i, j, k), lattice(i + 1, j, k), lattice(i + 1, j + 1, k),
                lattice(i, j + 1, k), lattice(i, j, k + 1), lattice(i + 1, j, k + 1),
                lattice(i + 1, j + 1, k + 1), lattice(i, j + 1, k + 1)]

    for j in range(2):
        for i in range(2):
            hexes.append(cube(i, j, 0))
    for j in range(2):  # cubes (0, j, 1): two prisms each, cut along the xy diagonal
        c = cube(0, j, 1)
        prisms.append([c[0], c[1], c[2], c[4], c[5], c[6]])
        prisms.append([c[0], c[2], c[3], c[4], c[6], c[7]])
    c = cube(1, 0, 1)  # six pyramids around the centre
    points.append((0.75, 0.25, 0.75))
    centre = len(points) - 1
    # Each base seen from the centre runs counter-clockwise (its normal points to the apex).
    for face in ([0, 1, 2, 3], [4, 7, 6, 5], [0, 4, 5, 1], [1, 5, 6, 2], [2, 6, 7, 3],
                 [3, 7, 4, 0]):
        pyramids.append([c[f] for f in face] + [centre])
    hexes.append(cube(1, 1, 1))
    first = len(points)
    points += [(3, 0, 0), (4, 0, 0), (3, 1, 0), (3, 0, 1)]
    tets = [[first, first + 1, first + 2, first + 3]]

    points = np.array(points, dtype=float)
    cells = [("hexahedron", np.array(hexes)), ("wedge", np.array(prisms)),
             ("pyramid", np.array(pyramids)), ("tetra", np.array(tets))]
    point_data = {
        "temperature": points[:, 0] + 2 * points[:, 1] + 3 * points[:, 2],
        "velocity": points.copy(),
    }
    physical = [np.full(len(block), tag, dtype=int) for tag, (_, block) in
                zip((1, 2, 3, 4), cells)]
    gmsh_data = {"gmsh:physical": physical, "gmsh:geometrical": physical}
    # meshio's 4.1 writer needs every node's entity, and writes $Entities for those only:
    # each node goes to the volume of the last block that holds it, so all four appear.
    dim_tags = np.tile([3, 1], (len(points), 1))
    for tag, (_, block) in zip((1, 2, 3, 4), cells):
        dim_tags[np.unique(block), 1] = tag
    mesh = meshio.Mesh(points, cells, point_data={**point_data, "gmsh:dim_tags": dim_tags},
                       cell_data=gmsh_data)
    for name, fmt, binary in (("mixed22.msh", "gmsh22", False), ("mixed22b.msh", "gmsh22", True),
                              ("mixed41.msh", "gmsh", False), ("mixed41b.msh", "gmsh", True)):
        meshio.write(f"{out}/{name}", mesh, file_format=fmt, binary=binary)
    medit = meshio.Mesh(points, cells,
                        cell_data={"medit:ref": physical})
    meshio.write(f"{out}/mixed.mesh", medit, file_format="medit")
    meshio.write(f"{out}/mixed.vtu", meshio.Mesh(points, cells, point_data=point_data),
                 binary=False)


if __name__ == "__main__":
    main(sys.argv[1])
