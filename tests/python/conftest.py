# SPDX-License-Identifier: AGPL-3.0-or-later
"""Shared fixtures of the Python module's tests (run by ctest's python_module test, which
sets PYTHONPATH to the build tree's python/ folder, TET_BINARY and TET_MESHES_DIR)."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

BINARY = os.environ.get("TET_BINARY", "")
MESHES = Path(os.environ.get("TET_MESHES_DIR", Path(__file__).resolve().parents[2] / "meshes"))


def kuhn_cube(scalars=None):
    """The unit cube as six tets around its diagonal 0–7 (Kuhn), in mixed orientations;
    vertex i + 2j + 4k is at (i, j, k)."""
    points = np.array([[i, j, k] for k in (0, 1) for j in (0, 1) for i in (0, 1)], dtype=float)
    tets = np.array(
        [[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]]
    )
    if scalars is None:
        scalars = points @ np.array([1.0, 2.0, 3.0])
    return points, tets, np.asarray(scalars, dtype=float)


def grid_mesh(n=5):
    """A regular n³-point grid over [0, 1]³ split into Kuhn tets, with s = sin-ish field:
    enough tets that a render exercises the walk across many cells."""
    ax = np.linspace(0.0, 1.0, n)
    z, y, x = np.meshgrid(ax, ax, ax, indexing="ij")
    points = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    scalars = np.sin(3.0 * points[:, 0]) + points[:, 1] * points[:, 2]
    tets = []
    kuhn = [[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]]
    for k in range(n - 1):
        for j in range(n - 1):
            for i in range(n - 1):
                corner = [
                    (i + di) + n * ((j + dj) + n * (k + dk))
                    for dk in (0, 1)
                    for dj in (0, 1)
                    for di in (0, 1)
                ]
                tets.extend([[corner[v] for v in t] for t in kuhn])
    return points, np.array(tets, dtype=np.int64), scalars


def run_cli(*args, check=True):
    """Runs the tetrender binary; returns the CompletedProcess (text)."""
    if not BINARY:
        pytest.fail("TET_BINARY is not set (run these tests through ctest)")
    # Without the sanitizer build's LD_PRELOAD (ctest's, for this Python): clang links ASan's
    # runtime into the binary itself, and a second, preloaded copy makes it abort.
    env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
    proc = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True, env=env)
    if check and proc.returncode != 0:
        pytest.fail(f"tetrender {' '.join(map(str, args))}: exit {proc.returncode}: {proc.stderr}")
    return proc


def cli_error(*args):
    """The one-line message the CLI prints for a bad command, without "tetrender: "."""
    proc = run_cli(*args, check=False)
    assert proc.returncode != 0, f"tetrender {args} succeeded"
    line = proc.stderr.strip().splitlines()[-1]
    assert line.startswith("tetrender: "), proc.stderr
    return line[len("tetrender: ") :]


def python_message(cli_message, options):
    """What the module raises for a setting the CLI refuses with `cli_message`: the same
    reason, the setting named as its keyword with the value given ("--size: R" becomes
    "size=(0, 10): R"). A message that names no flag (a file's, the camera's) is the same."""
    if not cli_message.startswith("--"):
        return cli_message
    flag, reason = cli_message.split(": ", 1)
    key = flag[2:].replace("-", "_")
    key = "cull" if key == "no_cull" else key
    return f"{key}={options[key]!r}: {reason}" if key in options else f"{key}: {reason}"


@pytest.fixture
def tetrender():
    import tetrender as module

    return module
