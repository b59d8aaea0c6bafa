# SPDX-License-Identifier: AGPL-3.0-or-later
"""Transfer functions from a ParaView preset file, a preset dict, and arrays."""

import json

import numpy as np
import pytest

from conftest import cli_error, grid_mesh

PRESET = {
    "Name": "two knots of opacity",
    "RGBPoints": [0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 1.0, 0.0, 1.5, 0.0, 0.0, 1.0],
    "Points": [0.0, 0.0, 0.5, 0.0, 1.5, 0.8, 0.5, 0.0],
}
COLORS = [[0.0, 1.0, 0.0, 0.0], [0.5, 0.0, 1.0, 0.0], [1.5, 0.0, 0.0, 1.0]]
OPACITIES = [[0.0, 0.0], [1.5, 0.8]]


def test_preset_file_gives_its_knots(tetrender, tmp_path):
    path = tmp_path / "tf.json"
    path.write_text(json.dumps([PRESET]))
    tf = tetrender.TransferFunction.from_file(str(path))
    np.testing.assert_array_equal(tf.colors, COLORS)
    np.testing.assert_array_equal(tf.opacities, OPACITIES)
    # Piecewise linear between knots, clamped outside (conventions §4).
    assert tf.color(0.25) == pytest.approx((0.5, 0.5, 0.0))
    assert tf.opacity(0.75) == pytest.approx(0.4)
    assert tf.opacity(9.0) == pytest.approx(0.8)
    assert tf.color(-1.0) == (1.0, 0.0, 0.0)


def test_file_dict_and_arrays_render_the_same(tetrender, tmp_path):
    path = tmp_path / "tf.json"
    path.write_text(json.dumps(PRESET))
    mesh = tetrender.Mesh(*grid_mesh(5))
    from_file = tetrender.render(mesh, size=(32, 32), tf=path)
    from_str = tetrender.render(mesh, size=(32, 32), tf=str(path))
    from_dict = tetrender.render(mesh, size=(32, 32), tf=PRESET)
    from_arrays = tetrender.render(
        mesh, size=(32, 32), tf=tetrender.TransferFunction(np.array(COLORS), OPACITIES)
    )
    assert from_file[..., 3].max() > 0.05
    for other in (from_str, from_dict, from_arrays):
        np.testing.assert_array_equal(from_file, other)
    # And a different TF gives a different image (the option is not ignored).
    ramp = tetrender.render(mesh, size=(32, 32), tf=tetrender.TransferFunction.ramp(0, 1.5))
    assert np.abs(ramp - from_file).max() > 0.01


@pytest.mark.parametrize(
    "preset",
    [
        {"RGBPoints": [0, 1, 0, 0, 1, 0, 0, 1], "Points": [0, 0, 0.3, 0, 1, 1, 0.5, 0]},
        {"RGBPoints": [0, 1, 0, 0, 1, 0, 0]},
        {"Points": [0, 0, 0.5, 0]},
        {"RGBPoints": [1, 1, 0, 0, 0, 0, 0, 1]},
    ],
)
def test_bad_presets_raise_the_cli_message(tetrender, tmp_path, preset):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(preset))
    mesh_path = tmp_path / "m.vtu"
    import meshio

    points, tets, scalars = grid_mesh(2)
    meshio.write(str(mesh_path), meshio.Mesh(points, [("tetra", tets)], point_data={"f": scalars}))
    expected = cli_error("render", mesh_path, "--tf", path, "--out", tmp_path / "x.png")
    with pytest.raises((ValueError, RuntimeError)) as e:
        tetrender.TransferFunction.from_file(str(path))
    assert str(e.value) == expected
    with pytest.raises((ValueError, RuntimeError)) as e:
        tetrender.render(tetrender.Mesh(points, tets, scalars), tf=path)
    assert str(e.value) == expected


@pytest.mark.parametrize(
    "colors, opacities, message",
    [
        ([], [[0, 1]], "colors: shape (0,), expected (N, 4)"),
        ([[0, 1, 0]], [[0, 1]], "colors: shape (1, 3), expected (N, 4)"),
        ([[0, 1, 0, 0]], [[0, 1, 2]], "opacities: shape (1, 3), expected (N, 2)"),
    ],
)
def test_bad_arrays_raise(tetrender, colors, opacities, message):
    with pytest.raises(ValueError) as e:
        tetrender.TransferFunction(colors, opacities)
    assert str(e.value) == message


def test_knot_errors_are_the_library_messages(tetrender):
    with pytest.raises(ValueError) as e:
        tetrender.TransferFunction([[1, 0, 0, 0], [0, 1, 1, 1]], [[0, 1]])
    assert "knot" in str(e.value) and "\n" not in str(e.value)
