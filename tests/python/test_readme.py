# SPDX-License-Identifier: AGPL-3.0-or-later
"""The README's Python example runs as written (matplotlib with the Agg backend)."""

import os
import re
import runpy
from pathlib import Path

import pytest

ROOT = Path(os.environ.get("TET_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def test_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    text = (ROOT / "README.md").read_text()
    section = text[text.index("\n## Python\n") :]
    section = section[: section.index("\n## ", 1)]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert blocks, "no python block in the README's Python section"
    script = tmp_path / "example.py"
    script.write_text(blocks[0])
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    monkeypatch.chdir(ROOT)  # the example's paths are relative to the repository
    shown = []
    monkeypatch.setattr(plt, "show", lambda *a, **k: shown.append(plt.gcf()))
    runpy.run_path(str(script), run_name="__main__")
    assert len(shown) == 1
    images = [ax.get_images()[0].get_array() for ax in shown[0].axes]
    assert [im.shape for im in images] == [(256, 256, 3), (300, 400, 3)]
    for im in images:
        assert im.std() > 0.01  # not a blank picture
    assert "(300, 400, 4) float32" in capsys.readouterr().out
