# SPDX-License-Identifier: AGPL-3.0-or-later
"""Vector and cell arrays (issue 22): --field NAME, NAME:mag, NAME:0|1|2, NAME:x|y|z,
point:NAME and cell:NAME pick the same values numpy computes from the file's arrays, in
Python, in a scene file and on the command line; cell_to_point is read like the CLI."""

import json

import numpy as np
import pytest

from conftest import cli_error, grid_mesh, run_cli


def write_vector_file(path):
    """A legacy ASCII .vtk of conftest's grid mesh with a point vector "vel", a cell vector
    "cv" and a cell scalar "vel" (a name both kinds have); values printed exactly (%.17g).
    Returns the arrays as numpy has them."""
    points, tets, _ = grid_mesh(4)
    rng = np.random.default_rng(22)
    vel = rng.uniform(-2.0, 2.0, size=(len(points), 3))
    cv = rng.uniform(-1.0, 3.0, size=(len(tets), 3))
    cs = rng.uniform(0.0, 1.0, size=len(tets))
    g = lambda rows: "\n".join(" ".join("%.17g" % v for v in np.atleast_1d(r)) for r in rows)
    text = ["# vtk DataFile Version 3.0", "vectors", "ASCII", "DATASET UNSTRUCTURED_GRID",
            "POINTS %d double" % len(points), g(points),
            "CELLS %d %d" % (len(tets), 5 * len(tets)),
            "\n".join("4 " + " ".join(map(str, t)) for t in tets),
            "CELL_TYPES %d" % len(tets), "\n".join("10" for _ in tets),
            "POINT_DATA %d" % len(points), "VECTORS vel double", g(vel),
            "CELL_DATA %d" % len(tets), "VECTORS cv double", g(cv),
            "SCALARS vel double 1", "LOOKUP_TABLE default", g(cs), ""]
    path.write_text("\n".join(text))
    return points, vel, cv, cs


COMPONENTS = {"": None, ":mag": None, ":0": 0, ":x": 0, ":1": 1, ":y": 1, ":2": 2, ":z": 2}


def expected(values, suffix):
    k = COMPONENTS[suffix]
    return np.sqrt((values * values).sum(axis=1)) if k is None else values[:, k]


@pytest.mark.parametrize("suffix", list(COMPONENTS))
def test_point_vector_components_and_magnitude_match_numpy(tetrender, tmp_path, suffix):
    path = tmp_path / "v.vtk"
    _, vel, _, _ = write_vector_file(path)
    for request in ("vel" + suffix, "point:vel" + suffix):
        mesh = tetrender.read(path, field=request)
        assert not mesh.cell_data
        np.testing.assert_allclose(mesh.scalars, expected(vel, suffix), rtol=1e-15, atol=0)


@pytest.mark.parametrize("suffix", list(COMPONENTS))
def test_cell_vector_components_and_magnitude_match_numpy(tetrender, tmp_path, suffix):
    path = tmp_path / "v.vtk"
    _, _, cv, _ = write_vector_file(path)
    for request in ("cv" + suffix, "cell:cv" + suffix):
        mesh = tetrender.read(path, field=request)
        assert mesh.cell_data
        # Every cell a tetra: tet i is cell i.
        np.testing.assert_allclose(mesh.cell_scalars, expected(cv, suffix), rtol=1e-15, atol=0)


def test_a_name_both_kinds_have_is_the_point_array_unless_told(tetrender, tmp_path):
    path = tmp_path / "v.vtk"
    _, vel, _, cs = write_vector_file(path)
    assert not tetrender.read(path, field="vel").cell_data
    cell = tetrender.read(path, field="cell:vel")
    np.testing.assert_array_equal(cell.cell_scalars, cs)
    proc = run_cli("render", path, "--field", "vel", "--size", "8x8", "--out",
                   tmp_path / "x.png", "--quiet")
    assert "'vel' is both a point and a cell array; using the point array" in proc.stderr


def test_renders_of_a_component_equal_renders_of_the_numpy_field(tetrender, tmp_path):
    path = tmp_path / "v.vtk"
    points, vel, cv, _ = write_vector_file(path)
    size = (40, 30)
    read = tetrender.read(path, field="vel:y")
    ours = tetrender.Mesh(read.points, read.tets, vel[:, 1])
    np.testing.assert_array_equal(tetrender.render(read, size=size),
                                  tetrender.render(ours, size=size))
    read = tetrender.read(path, field="cv:z")
    ours = tetrender.Mesh(read.points, read.tets, cell_scalars=cv[:, 2])
    image = tetrender.render(ours, size=size)
    assert image[..., 3].max() > 0.1
    np.testing.assert_array_equal(tetrender.render(read, size=size), image)
    # The same names in a scene file, rendered by the command line.
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps({"mesh": str(path), "field": "cv:z", "size": "40x30"}))
    run_cli("render", "--scene", scene, "--out", tmp_path / "cli.exr", "--quiet")
    np.testing.assert_array_equal(tetrender.read_image(tmp_path / "cli.exr")[..., :3],
                                  image[..., :3])


def test_cell_to_point_is_the_mean_over_the_cells_of_each_point(tetrender, tmp_path):
    path = tmp_path / "v.vtk"
    points, _, cv, _ = write_vector_file(path)
    mesh = tetrender.read(path, field="cv:x", cell_to_point=True)
    assert not mesh.cell_data
    tets = grid_mesh(4)[1]
    total, count = np.zeros(len(points)), np.zeros(len(points))
    for t, cell in enumerate(tets):
        np.add.at(total, cell, cv[t, 0])
        np.add.at(count, cell, 1)
    np.testing.assert_allclose(mesh.scalars, total / count, rtol=1e-13, atol=1e-15)


def test_bad_names_say_what_there_is(tetrender, tmp_path):
    path = tmp_path / "v.vtk"
    write_vector_file(path)
    message = cli_error("render", path, "--field", "pressure", "--out", tmp_path / "x.png")
    assert "no array 'pressure'; point arrays: 'vel'; cell arrays: 'cv' 'vel'" in message
    message = cli_error("render", path, "--field", "vel:w", "--out", tmp_path / "x.png")
    assert "has 3 component(s)" in message
    with pytest.raises(RuntimeError, match="no array 'pressure'"):
        tetrender.read(path, field="pressure")
