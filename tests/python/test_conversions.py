# SPDX-License-Identifier: AGPL-3.0-or-later
"""Meshes from meshio and pyvista objects."""

import meshio
import numpy as np
import pytest

from conftest import grid_mesh, kuhn_cube


def test_meshio_mesh_converts_with_its_tetra_and_point_data(tetrender, tmp_path):
    points, tets, scalars = grid_mesh(4)
    surface = np.array([[0, 1, 4]])  # a boundary triangle, as Gmsh files carry: left out
    m = meshio.Mesh(points, [("tetra", tets[:50]), ("triangle", surface), ("tetra", tets[50:])],
                    point_data={"other": -scalars, "f": scalars})
    mesh = tetrender.from_meshio(m, field="f")
    assert mesh.scalar_name == "f" and mesh.tet_count == len(tets)
    np.testing.assert_array_equal(mesh.points, points)
    np.testing.assert_array_equal(mesh.scalars, scalars)
    direct = tetrender.Mesh(points, tets, scalars)
    np.testing.assert_array_equal(mesh.tets, direct.tets)
    # Default field: the first point array; render() takes the meshio object as it is.
    assert tetrender.from_meshio(m).scalar_name == "other"
    np.testing.assert_array_equal(tetrender.render(tetrender.from_meshio(m, "f"), size=(20, 20)),
                                  tetrender.render(direct, size=(20, 20)))
    np.testing.assert_array_equal(tetrender.render(m, size=(20, 20)),
                                  tetrender.render(tetrender.from_meshio(m), size=(20, 20)))
    # A file meshio wrote and read back gives the same mesh.
    meshio.write(str(tmp_path / "g.vtu"), meshio.Mesh(points, [("tetra", tets)],
                                                       point_data={"f": scalars}))
    back = tetrender.from_meshio(meshio.read(str(tmp_path / "g.vtu")), field="f")
    np.testing.assert_array_equal(back.tets, direct.tets)


def test_meshio_errors_name_what_is_missing(tetrender):
    points, tets, scalars = kuhn_cube()
    with pytest.raises(ValueError, match=r"^meshio.Mesh: no tetra cells \(cell types: triangle\)$"):
        tetrender.from_meshio(meshio.Mesh(points, [("triangle", [[0, 1, 2]])],
                                          point_data={"f": scalars}))
    with pytest.raises(ValueError, match=r"^meshio.Mesh: no point data array 'g' \(arrays: f\)$"):
        tetrender.from_meshio(meshio.Mesh(points, [("tetra", tets)], point_data={"f": scalars}),
                              field="g")
    with pytest.raises(ValueError, match="no point data array to use"):
        tetrender.from_meshio(meshio.Mesh(points, [("tetra", tets)]))


def test_pyvista_unstructured_grid_converts(tetrender):
    pv = pytest.importorskip(
        "pyvista", reason="pyvista is not installed (it is not packaged in Debian)")
    points, tets, scalars = grid_mesh(4)
    cells = np.hstack([np.full((len(tets), 1), 4), tets]).ravel()
    grid = pv.UnstructuredGrid(cells, np.full(len(tets), pv.CellType.TETRA, np.uint8), points)
    grid.point_data["f"] = scalars
    mesh = tetrender.from_pyvista(grid)
    np.testing.assert_array_equal(mesh.tets, tetrender.Mesh(points, tets, scalars).tets)
    np.testing.assert_array_equal(mesh.scalars, scalars)
    np.testing.assert_array_equal(tetrender.render(grid, size=(20, 20)),
                                  tetrender.render(mesh, size=(20, 20)))
