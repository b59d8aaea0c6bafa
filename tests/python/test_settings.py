# SPDX-License-Identifier: AGPL-3.0-or-later
"""The settings table walked from Python: every keyword the module takes refuses the values
the command line refuses, for the same reason, naming the keyword and the value given
(ValueError), and a value of the wrong type raises TypeError naming the keyword."""

import math

import pytest

from conftest import cli_error, kuhn_cube, python_message


def _bad_values(s):
    """Values of the right type that setting `s` refuses, as (Python value, CLI text)."""
    kind, lo, hi = s["kind"], s["lo"], s["hi"]
    if kind == "number":
        below = lo if s["lo_open"] else lo - 1.0
        out = [(below, repr(below))]
        if math.isfinite(hi):
            above = hi if s["hi_open"] else hi + 1.0
            out.append((above, repr(above)))
        return out
    if kind == "integer":
        return [(int(lo) - 1, str(int(lo) - 1)), (int(hi) + 1, str(int(hi) + 1))]
    if kind == "size":
        return [((0, 10), "0x10"), ((10, 65537), "10x65537")]
    if kind == "dims":
        return [((0, 2, 2), "0x2x2")]
    if kind == "choice":
        return [("nonsense", "nonsense")]
    return []


def _settings(tetrender):
    return tetrender._core.settings_table()


def test_the_table_reaches_python(tetrender):
    keys = {s["key"] for s in _settings(tetrender)}
    for key in ["eye", "size", "samples", "unit_distance", "backend", "dims", "cull", "tf"]:
        assert key in keys


def test_every_keyword_refuses_what_the_cli_refuses_for_the_same_reason(tetrender, tmp_path):
    mesh = tetrender.Mesh(*kuhn_cube())
    checked = 0
    for s in _settings(tetrender):
        for value, text in _bad_values(s):
            options = {s["key"]: value}
            cli = cli_error("render", "--" + s["flag"], text, "--out", tmp_path / "x.png")
            with pytest.raises(ValueError) as e:
                if s["reader"]:
                    tetrender.read(tmp_path / "never-read.vtu", **options)
                else:
                    tetrender.render(mesh, **options)
            assert str(e.value) == python_message(cli, options), s["key"]
            checked += 1
    assert checked >= 20
    assert not (tmp_path / "x.png").exists()


def test_a_value_of_the_wrong_type_is_a_type_error_naming_the_keyword(tetrender, tmp_path):
    mesh = tetrender.Mesh(*kuhn_cube())
    for s in _settings(tetrender):
        if s["kind"] in ("text", "path", "choice"):
            continue
        options = {s["key"]: object() if s["kind"] == "switch" else "abc"}
        with pytest.raises(TypeError) as e:
            if s["reader"]:
                tetrender.read(tmp_path / "never-read.vtu", **options)
            else:
                tetrender.render(mesh, **options)
        assert str(e.value).startswith(f"{s['key']}="), str(e.value)
