# SPDX-License-Identifier: AGPL-3.0-or-later
"""tetrender.Mesh from numpy arrays and tetrender.read()."""

import os
import sys

import numpy as np
import pytest

from conftest import MESHES, cli_error, kuhn_cube, python_message


def test_module_comes_from_the_tree_under_test(tetrender):
    # PYTHONPATH points at <build>/python: the package and its extension are the built ones.
    root = os.path.abspath(os.environ.get("PYTHONPATH", "").split(os.pathsep)[0])
    assert os.path.abspath(tetrender.__file__).startswith(root), (tetrender.__file__, root)
    assert tetrender.__version__.count(".") == 2


def test_mesh_from_numpy_keeps_the_values(tetrender):
    points, tets, scalars = kuhn_cube()
    mesh = tetrender.Mesh(points, tets, scalars, "f")
    assert (mesh.vertex_count, mesh.tet_count, mesh.scalar_name) == (8, 6, "f")
    np.testing.assert_array_equal(mesh.points, points)
    np.testing.assert_array_equal(mesh.scalars, scalars)
    assert mesh.scalar_range == (0.0, 6.0)
    assert mesh.bounds == ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    # The six Kuhn tets fill the cube exactly.
    assert mesh.total_volume == pytest.approx(1.0, abs=1e-15)
    # Every tet is kept; those given with negative orientation have their last two
    # vertices swapped (the vertex sets are the same).
    assert [sorted(t) for t in mesh.tets.tolist()] == [sorted(t) for t in tets.tolist()]
    p = mesh.points[mesh.tets.astype(np.int64)]
    det = np.linalg.det(np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]], 1))
    assert (det > 0).all()


def test_mesh_arrays_are_views_of_the_mesh_not_copies(tetrender):
    # Documented rule: the input is copied once into the mesh (which validates it and
    # reorients tets in place, so it cannot alias the caller's arrays); what the mesh
    # hands out is its own memory, read-only, with no copy per access.
    points, tets, scalars = kuhn_cube()
    mesh = tetrender.Mesh(points, tets, scalars)
    for name in ("points", "tets", "scalars"):
        a, b = getattr(mesh, name), getattr(mesh, name)
        assert np.shares_memory(a, b), name
        assert not a.flags.writeable, name
        assert a.base is not None, name
    assert not np.shares_memory(mesh.points, points)  # the one copy in
    points[0, 0] = 42.0  # the caller's array stays the caller's
    assert mesh.points[0, 0] == 0.0
    with pytest.raises(ValueError):
        mesh.points[0, 0] = 1.0
    # A view keeps the mesh alive after the last reference to it is gone.
    view = tetrender.Mesh(points, tets, scalars).scalars
    del mesh
    np.testing.assert_array_equal(view, scalars)


def test_mesh_takes_other_dtypes_and_layouts(tetrender):
    points, tets, scalars = kuhn_cube()
    mesh = tetrender.Mesh(
        np.asfortranarray(points.astype(np.float32)), tets.astype(np.int32), list(scalars)
    )
    np.testing.assert_array_equal(mesh.points, points)
    assert mesh.tets.dtype == np.uint32


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda p, t, s: (p, np.array([[0, 1, 2, 8]]), s),
         "tet 0 refers to vertex 8, but the mesh has 8 vertices"),
        (lambda p, t, s: (p, np.array([[0, 1, 2, 3], [0, -1, 2, 3]]), s),
         "tet 1 refers to vertex -1, but the mesh has 8 vertices"),
        (lambda p, t, s: (p, t, s[:7]), "mesh has 8 vertices but 7 scalar values"),
        (lambda p, t, s: (p[:, :2], t, s), "points: shape (8, 2), expected (N, 3)"),
        (lambda p, t, s: (p, t[:, :3], s), "tets: shape (6, 3), expected (N, 4)"),
        (lambda p, t, s: (np.where(p == 1.0, np.nan, p), t, s),
         "vertex 1 has a non-finite coordinate (nan, 0, 0)"),
    ],
)
def test_bad_arrays_raise_one_line_naming_the_index(tetrender, change, message):
    with pytest.raises(ValueError) as e:
        tetrender.Mesh(*change(*kuhn_cube()))
    assert str(e.value) == message


def test_read_matches_the_file(tetrender):
    mesh = tetrender.read(MESHES / "bluntfin.vts", field="Density")
    assert mesh.scalar_name == "Density"
    assert mesh.vertex_count == 40960
    assert mesh.tet_count > 0


@pytest.mark.parametrize(
    "path, options, flags",
    [
        ("missing.vtu", {}, []),
        (str(MESHES / "bluntfin.vts"), {"field": "NoSuchField"}, ["--field", "NoSuchField"]),
        (str(MESHES / "bluntfin.vts"), {"split": "six"}, ["--split", "six"]),
        (str(MESHES / "fuel_64x64x64_uint8.raw"), {"type": "int7"}, ["--type", "int7"]),
    ],
)
def test_read_errors_give_the_cli_reason(tetrender, tmp_path, path, options, flags):
    expected = cli_error("render", path, *flags, "--out", tmp_path / "x.png")
    with pytest.raises(Exception) as e:
        tetrender.read(path, **options)
    assert str(e.value) == python_message(expected, options)
