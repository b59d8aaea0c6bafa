# SPDX-License-Identifier: AGPL-3.0-or-later
"""tetrender.compare(): the report of `tetrender compare --json`, as a dict."""

import json

import pytest

from conftest import MESHES, cli_error, python_message, run_cli

# Times and thread counts differ from run to run; everything else must be equal.
_VOLATILE = {"load_s", "compare_s", "prepare_s", "build_s", "trace_s", "seconds", "threads"}


def stable(value):
    if isinstance(value, dict):
        return {k: stable(v) for k, v in value.items() if k not in _VOLATILE}
    if isinstance(value, list):
        return [stable(v) for v in value]
    return value


def test_compare_equals_the_cli_report(tetrender, tmp_path):
    mesh = MESHES / "bluntfin.vts"
    args = dict(field="Density", size=(40, 30), reference_stride=8)
    out = tmp_path / "cli.json"
    run_cli("compare", mesh, "--field", "Density", "--size", "40x30", "--reference-stride", "8",
            "--json", out, "--quiet")
    cli = json.loads(out.read_text())
    report = tetrender.compare(str(mesh), **args)
    assert stable(report) == stable(cli)
    # Real content, not two empty reports: every backend ran and they agree exactly.
    assert [b["backend"] for b in report["backends"]] == ["projection", "bvh", "walk"]
    assert report["segment_sets"]["common_segments"] > 1000
    assert report["agree"] is True
    assert report["exact_reference"]["exact_segments"] > 0
    # The keys that said "crossing" before, still written for one release: the same values.
    assert report["crossing_sets"] == report["segment_sets"]
    assert report["exact_reference"]["exact_crossings"] == report["exact_reference"]["exact_segments"]
    for b in report["backends"]:
        assert b["crossings_per_ray"] == b["segments_per_ray"] == pytest.approx(b["segments"] / b["rays"])


def test_compare_one_pixel_lists_the_exact_reference(tetrender):
    report = tetrender.compare(str(MESHES / "bluntfin.vts"), field="Density", size=(40, 30),
                               pixel=(20, 15))
    p = report["pixel"]
    assert (p["x"], p["y"]) == (20, 15)
    lengths = [b["length"] for b in p["backends"].values()]
    assert p["exact_segments"] > 0
    for length in lengths:  # total segment length = the exact chord, for every backend
        assert length == pytest.approx(p["exact_length"], rel=1e-9)


def test_compare_errors_give_the_cli_reason(tetrender):
    mesh = str(MESHES / "bluntfin.vts")
    with pytest.raises(ValueError) as e:
        tetrender.compare(mesh, size=(8, 8), pixel=(8, 0))
    cli = cli_error("compare", mesh, "--size", "8x8", "--pixel", "8,0")
    assert str(e.value) == python_message(cli, dict(size=(8, 8), pixel=(8, 0)))
    with pytest.raises(ValueError):
        tetrender.compare(mesh, backend="walk")
