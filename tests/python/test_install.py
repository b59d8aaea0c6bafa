# SPDX-License-Identifier: AGPL-3.0-or-later
"""The module installed by cmake --install imports and renders from the prefix alone."""

import os
import subprocess
import sys

import pytest


def test_import_from_an_install_prefix(tmp_path):
    build = os.environ.get("TET_BUILD_DIR")
    if not build:
        pytest.fail("TET_BUILD_DIR is not set (run these tests through ctest)")
    prefix = tmp_path / "prefix"
    subprocess.run([os.environ.get("TET_CMAKE", "cmake"), "--install", build, "--prefix", str(prefix)], check=True,
                   capture_output=True)
    site = prefix / "lib" / "python3" / "dist-packages"
    assert (site / "tetrender" / "__init__.py").is_file()
    code = (
        "import numpy as np, tetrender\n"
        "m = tetrender.Mesh([[0,0,0],[1,0,0],[0,1,0],[0,0,1]], [[0,1,2,3]], [0,1,2,3])\n"
        "print(tetrender.__file__)\n"
        "print(tetrender.render(m, size=(8, 6)).shape)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    where, shape = out.stdout.splitlines()
    assert where.startswith(str(site)), where
    assert shape == "(6, 8, 4)"
