# SPDX-License-Identifier: AGPL-3.0-or-later
"""Mesh.check(): the report of `tetrender check`, as a dict."""

import json

import meshio
import numpy as np
import pytest

from conftest import kuhn_cube, python_message, run_cli


def without_time(report):
    return {k: v for k, v in report.items() if k != "seconds"}


def defective_cube():
    """The Kuhn cube with an unused vertex (8) and a duplicate of tet 0: known defects."""
    points, tets, scalars = kuhn_cube()
    points = np.vstack([points, [[2.0, 2.0, 2.0]]])
    scalars = np.append(scalars, 0.0)
    tets = np.vstack([tets, tets[:1]])
    return points, tets, scalars


def test_check_equals_the_cli_report(tetrender, tmp_path):
    points, tets, scalars = defective_cube()
    path = tmp_path / "cube.vtu"
    meshio.write(str(path), meshio.Mesh(points, [("tetra", tets)], point_data={"f": scalars}))
    proc = run_cli("check", path, "--json", "-", check=False)
    assert proc.returncode == 1, proc.stderr  # read, and invalid
    cli = json.loads(proc.stdout)
    report = tetrender.read(path).check()
    assert without_time(report) == without_time(cli)
    # From arrays: the same report but for the label.
    from_arrays = tetrender.Mesh(points, tets, scalars).check()
    assert from_arrays["mesh"] == "arrays"
    assert {**without_time(from_arrays), "mesh": str(path)} == without_time(cli)


def test_check_counts_what_is_there(tetrender):
    points, tets, scalars = defective_cube()
    p = points[tets]
    det = np.linalg.det(np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]], 1))
    report = tetrender.Mesh(points, tets, scalars).check(examples=3)
    assert report["vertices"] == 9 and report["tets"] == 7
    assert not report["valid"]
    assert report["orientation"]["inverted"]["count"] == int((det < 0).sum())
    assert report["orientation"]["positive"] == int((det > 0).sum())
    assert report["topology"]["unused_vertices"] == {"count": 1, "examples": [8]}
    assert report["topology"]["duplicate_tets"] == {"count": 1, "examples": [6]}
    assert report["quality"]["total_volume"] == pytest.approx(7.0 / 6.0)  # the copy counts
    # The Kuhn cube as given has three inverted tets (check reports tets as read); the mesh's
    # own reoriented tets make a valid mesh.
    points, tets, scalars = kuhn_cube()
    assert tetrender.Mesh(points, tets, scalars).check()["defects"] == 3
    good = tetrender.Mesh(points, tetrender.Mesh(points, tets, scalars).tets, scalars).check()
    assert good["valid"] and good["defects"] == 0
    # 6 tets × 4 faces = 12 boundary faces (2 per cube side) + 2 × 6 interior.
    assert good["topology"]["boundary_faces"] == 12
    assert good["topology"]["interior_faces"] == 6


def test_check_options_are_refused_as_the_cli_refuses_them(tetrender, tmp_path):
    mesh = tetrender.Mesh(*kuhn_cube())
    path = tmp_path / "cube.vtu"
    points, tets, scalars = kuhn_cube()
    meshio.write(str(path), meshio.Mesh(points, [("tetra", tets)], point_data={"f": scalars}))
    for option, flags in [(dict(tolerance=-1.0), ["--tolerance", "-1"]),
                          (dict(examples=-2), ["--examples", "-2"])]:
        proc = run_cli("check", path, *flags, check=False)
        expected = proc.stderr.strip().removeprefix("tetrender: ")
        with pytest.raises(ValueError) as e:
            mesh.check(**option)
        assert str(e.value) == python_message(expected, option)
