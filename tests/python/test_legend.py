# SPDX-License-Identifier: AGPL-3.0-or-later
"""tetrender.render(legend=True): the CLI's --legend image, and nothing but the legend's
rectangle at the right edge changed."""

import numpy as np

from conftest import MESHES, run_cli


def test_legend_keyword_draws_what_the_cli_draws_at_the_right_edge_only(tetrender, tmp_path):
    path = MESHES / "bluntfin.vts"
    out = tmp_path / "cli.exr"
    run_cli("render", path, "--field", "Density", "--size", "160x128", "--legend", "--out", out,
            "--quiet")
    mesh = tetrender.read(path, field="Density")
    with_legend = tetrender.render(mesh, size=(160, 128), legend=True)
    plain = tetrender.render(mesh, size=(160, 128), legend=False)
    np.testing.assert_array_equal(with_legend[..., :3], tetrender.read_image(out)[..., :3])
    changed = np.argwhere(np.any(with_legend != plain, axis=2))
    assert len(changed) > 500
    rows, cols = changed[:, 0], changed[:, 1]
    assert cols.min() > 160 // 2  # the right edge
    assert abs((rows.min() + rows.max()) / 2 - 64) < 8  # about vertically centred
    np.testing.assert_array_equal(plain, tetrender.render(mesh, size=(160, 128)))
