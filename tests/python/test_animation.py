# SPDX-License-Identifier: AGPL-3.0-or-later
"""tetrender.render_orbit(): the frames of `render --orbit N`, each the render of its camera
(computed here with numpy from the rotation rule), and the same as the CLI's frames."""

import math

import meshio
import numpy as np
import pytest

from conftest import grid_mesh, run_cli

VIEW = dict(eye=(0.4, 0.5, -3.0), target=(0.5, 0.5, 0.5), up=(0.2, 1.0, 0.1), size=(24, 20),
            termination=0.0)


def orbit_eye(k, n):
    """Frame k of n: the eye turned by 360°·k/n about the axis through the target along up
    (right-handed), by a rotation matrix built from the axis (not the module's formula)."""
    eye, target = np.array(VIEW["eye"]), np.array(VIEW["target"])
    u = np.array(VIEW["up"]) / np.linalg.norm(VIEW["up"])
    t = 2.0 * math.pi * k / n
    ux = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    rotation = math.cos(t) * np.eye(3) + math.sin(t) * ux + (1 - math.cos(t)) * np.outer(u, u)
    return tuple(target + rotation @ (eye - target))


def test_each_frame_is_the_render_of_its_camera(tetrender):
    mesh = tetrender.Mesh(*grid_mesh())
    frames = tetrender.render_orbit(mesh, 6, **VIEW)
    assert frames.shape == (6, 20, 24, 4) and frames.dtype == np.float32
    for k in range(6):
        alone = tetrender.render(mesh, **dict(VIEW, eye=orbit_eye(k, 6)))
        np.testing.assert_allclose(frames[k], alone, atol=1e-6, rtol=0, err_msg=f"frame {k}")
    assert np.abs(frames[0] - frames[3]).max() > 1e-3, "the frames differ"


def test_the_frames_are_the_command_lines(tetrender, tmp_path):
    points, tets, scalars = grid_mesh()
    meshio.write(str(tmp_path / "g.vtu"), meshio.Mesh(points, [("tetra", tets)],
                                                       point_data={"f": scalars}))
    frames = tetrender.render_orbit(tmp_path / "g.vtu", 3, **VIEW)
    run_cli("render", tmp_path / "g.vtu", "--orbit", 3, "--eye", "0.4,0.5,-3", "--target",
            "0.5,0.5,0.5", "--up", "0.2,1,0.1", "--size", "24x20", "--termination", 0,
            "--alpha", "--quiet", "--out", tmp_path / "f_%d.exr")
    for k in range(3):
        cli = tetrender.read_image(tmp_path / f"f_{k}.exr")
        np.testing.assert_allclose(frames[k], cli, atol=1e-6, rtol=0, err_msg=f"frame {k}")


def test_render_refuses_an_orbit(tetrender):
    mesh = tetrender.Mesh(*grid_mesh(3))
    with pytest.raises(ValueError, match="render_orbit"):
        tetrender.render(mesh, orbit=4)
    with pytest.raises(ValueError, match=r"orbit=0: 0 is outside \[1, 100000\]"):
        tetrender.render_orbit(mesh, 0)
