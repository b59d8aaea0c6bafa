# SPDX-License-Identifier: AGPL-3.0-or-later
"""tetrender.render(): analytic pixels, the CLI's image, the CLI's errors, threads, GIL."""

import json
import math
import threading
import time

import meshio
import numpy as np
import pytest

from conftest import MESHES, cli_error, grid_mesh, kuhn_cube, python_message, run_cli

RGB = (0.2, 0.4, 0.8)


def constant_tf(tetrender, alpha):
    return tetrender.TransferFunction(
        [[0.0, *RGB], [1.0, *RGB]], [[0.0, alpha], [1.0, alpha]]
    )


def slab_view(**extra):
    """Orthographic, straight down −z onto the unit cube: every ray inside it crosses
    length 1. 16×16 pixels over a world height of 2."""
    return dict(eye=(0.5, 0.5, 5.0), target=(0.5, 0.5, 0.5), ortho_height=2.0, size=(16, 16),
                **extra)


@pytest.mark.parametrize("backend", ["walk", "projection", "bvh"])
@pytest.mark.parametrize("integrator", ["exact", "samples", "preintegrated"])
def test_constant_cube_pixel_is_one_minus_exp_sigma_l(tetrender, backend, integrator):
    # Constant opacity α and colour c over a crossing of length L = 1 with unit distance u:
    # A = 1 − exp(−αL/u), C = c·A, written RGB = C + (1 − A)·background (conventions §5).
    alpha, unit, background = 0.6, 0.5, (0.1, 0.2, 0.3)
    mesh = tetrender.Mesh(*kuhn_cube(np.full(8, 0.5)))
    image = tetrender.render(mesh, tf=constant_tf(tetrender, alpha), unit_distance=unit,
                             background=background, backend=backend, integrator=integrator,
                             **slab_view())
    assert image.shape == (16, 16, 4) and image.dtype == np.float32
    a = 1.0 - math.exp(-alpha / unit)
    # Pixel centres x, y = −0.5 + (i + 0.5)/8: pixels 4..11 see the cube; keep off the
    # planes x = y of the Kuhn split (x ≠ y, and x + y ≠ 15 for either row order).
    for x, y in [(6, 7), (4, 9), (10, 6), (11, 5)]:
        px = image[y, x]
        assert px[3] == pytest.approx(a, abs=2e-6), (x, y)
        for c in range(3):
            assert px[c] == pytest.approx(RGB[c] * a + (1 - a) * background[c], abs=2e-6)
    # Outside the cube: the background, A = 0.
    np.testing.assert_allclose(image[0, 0], [*background, 0.0], atol=1e-7)


def write_vtu(path, points, tets, scalars):
    meshio.write(str(path), meshio.Mesh(points, [("tetra", tets)], point_data={"f": scalars}))


PRESET = {
    "Name": "test preset",
    "ColorSpace": "RGB",
    "RGBPoints": [-0.5, 0.1, 0.2, 0.9, 0.6, 0.9, 0.9, 0.2, 1.8, 0.9, 0.1, 0.1],
    "Points": [-0.5, 0.0, 0.5, 0.0, 0.4, 0.8, 0.5, 0.0, 1.8, 0.2, 0.5, 0.0],
}


@pytest.mark.parametrize(
    "flags, options",
    [
        ([], {}),  # every default: fitted camera, ramp TF, unit distance, walk, exact
        (["--eye", "1.9,-1.2,2.5", "--up", "0,0,1", "--fov", "40", "--background", "0.2,0.1,0",
          "--backend", "projection", "--unit-distance", "0.3"],
         dict(eye=(1.9, -1.2, 2.5), up=(0, 0, 1), fov=40, background=(0.2, 0.1, 0),
              backend="projection", unit_distance=0.3)),
        (["--integrator", "samples", "--samples", "3", "--termination", "0", "--threads", "1"],
         dict(integrator="samples", samples=3, termination=0, threads=1)),
    ],
)
def test_render_of_a_numpy_mesh_equals_the_cli_image(tetrender, tmp_path, flags, options):
    # The same mesh reaches the CLI through a .vtu file meshio writes, and Python as
    # arrays; the CLI's float image (.exr) must equal the array bit for bit: RGB as
    # written, and, with --alpha, A (the RGB then being C, premultiplied).
    points, tets, scalars = grid_mesh(6)
    write_vtu(tmp_path / "grid.vtu", points, tets, scalars)
    (tmp_path / "tf.json").write_text(json.dumps([PRESET]))
    out, alpha = tmp_path / "cli.exr", tmp_path / "alpha.exr"
    common = ["--size", "40x32", "--tf", tmp_path / "tf.json", "--quiet", *flags]
    run_cli("render", tmp_path / "grid.vtu", "--out", out, *common)
    run_cli("render", tmp_path / "grid.vtu", "--out", alpha, "--alpha", *common)
    cli, cli_alpha = tetrender.read_image(out), tetrender.read_image(alpha)
    image = tetrender.render(tetrender.Mesh(points, tets, scalars), size=(40, 32),
                             tf=tmp_path / "tf.json", **options)
    assert cli.shape == (32, 40, 4)
    assert image[..., 3].max() > 0.1  # something is seen
    assert ((image[..., 3] > 0.01) & (image[..., 3] < 0.99)).any()  # ... some translucent
    np.testing.assert_array_equal(image[..., :3], cli[..., :3])
    np.testing.assert_array_equal(image[..., 3], cli_alpha[..., 3])


def test_render_of_a_file_equals_the_cli_image(tetrender, tmp_path):
    path = MESHES / "bluntfin.vts"
    out = tmp_path / "cli.exr"
    run_cli("render", path, "--field", "Density", "--size", "48x36", "--out", out, "--quiet")
    image = tetrender.render(tetrender.read(path, field="Density"), size=(48, 36))
    np.testing.assert_array_equal(image[..., :3], tetrender.read_image(out)[..., :3])
    # A path works as the mesh too, with field= choosing its array.
    np.testing.assert_array_equal(tetrender.render(str(path), field="Density", size=(48, 36)),
                                  image)


@pytest.mark.parametrize("file_format", ["gmsh22", "gmsh", "medit"])
def test_render_of_a_gmsh_or_medit_file_equals_the_cli_image(tetrender, tmp_path, file_format):
    # A .msh (2.2 and 4.1) or Medit .mesh written by meshio, read by tetrender's reader from
    # Python and from the command line: the same pixels; and the same as the numpy mesh.
    points, tets, scalars = grid_mesh(5)
    suffix = ".mesh" if file_format == "medit" else ".msh"
    path = tmp_path / ("grid" + suffix)
    data = {} if file_format == "medit" else {"f": scalars}
    meshio.write(str(path), meshio.Mesh(points, [("tetra", tets)], point_data=data),
                 file_format=file_format)
    out = tmp_path / "cli.exr"
    mesh = tetrender.read(path)
    assert mesh.tet_count == len(tets)
    assert mesh.total_volume == pytest.approx(1.0, rel=1e-12)
    if not data:
        # Medit files carry no point data: geometry only, the scalar 0 everywhere, which the
        # default transfer function would show as nothing; both refuse to render it blank.
        proc = run_cli("render", path, "--size", "40x30", "--out", out, "--quiet", check=False)
        assert proc.returncode != 0 and "geometry only" in proc.stderr, proc.stderr
        assert not out.exists()
        with pytest.raises(RuntimeError, match="geometry only"):
            tetrender.render(mesh, size=(40, 30), view="iso")
        return
    run_cli("render", path, "--size", "40x30", "--out", out, "--quiet", "--view", "iso")
    image = tetrender.render(mesh, size=(40, 30), view="iso")
    np.testing.assert_array_equal(image[..., :3], tetrender.read_image(out)[..., :3])
    assert image[..., 3].max() > 0.1  # the view shows the mesh
    from_arrays = tetrender.render(tetrender.Mesh(points, tets, scalars), size=(40, 30),
                                   view="iso")
    np.testing.assert_array_equal(from_arrays, image)


def test_alpha_is_one_minus_transmittance(tetrender):
    # Over two backgrounds the written RGB differ by T·(b1 − b0): A must equal 1 − T.
    mesh = tetrender.Mesh(*grid_mesh(5))
    black = tetrender.render(mesh, size=(24, 24), background=(0, 0, 0))
    white = tetrender.render(mesh, size=(24, 24), background=(1, 1, 1))
    np.testing.assert_array_equal(black[..., 3], white[..., 3])
    transmittance = white[..., :3] - black[..., :3]
    np.testing.assert_allclose(transmittance, (1.0 - black[..., 3])[..., None].repeat(3, 2),
                               atol=2e-7)


# A value the CLI refuses, the module refuses for the same reason (the settings table's),
# naming the keyword and the value given; ValueError for a value out of range, TypeError for
# one of the wrong type, whose reason is written for Python's syntax (reason given here).
@pytest.mark.parametrize(
    "options, flags, error, reason",
    [
        (dict(backend="octree"), ["--backend", "octree"], ValueError, None),
        (dict(integrator="riemann"), ["--integrator", "riemann"], ValueError, None),
        (dict(size=(0, 10)), ["--size", "0x10"], ValueError, None),
        (dict(size=(200000, 200000)), ["--size", "200000x200000"], ValueError, None),
        (dict(unit_distance=-1.0), ["--unit-distance", "-1.0"], ValueError, None),
        (dict(fov=200), ["--fov", "200"], ValueError, None),
        (dict(eye=(0.5, 0.5, 0.5), target=(0.5, 0.5, 0.5)), ["--eye", "0.5,0.5,0.5",
                                                            "--target", "0.5,0.5,0.5"],
         ValueError, None),
        (dict(termination=2), ["--termination", "2"], ValueError, None),
        (dict(threads=0), ["--threads", "0"], ValueError, None),
        (dict(samples=0, integrator="samples"), ["--samples", "0", "--integrator", "samples"],
         ValueError, None),
        (dict(tf="missing.json"), ["--tf", "missing.json"], RuntimeError, None),
        (dict(background=(1, 2)), ["--background", "1.0,2.0"], TypeError,
         "background=(1, 2): must be an array of three numbers"),
        (dict(fov="wide"), ["--fov", "wide"], TypeError, "fov='wide': must be a finite number"),
        (dict(samples=2.5), ["--samples", "2.5"], TypeError, "samples=2.5: must be an integer"),
        (dict(colour=1), ["--colour", "1"], TypeError,
         "render() got an unexpected keyword argument 'colour'"),
    ],
)
def test_bad_options_raise_for_the_cli_reason(tetrender, tmp_path, options, flags, error, reason):
    points, tets, scalars = kuhn_cube()
    write_vtu(tmp_path / "cube.vtu", points, tets, scalars)
    cli = cli_error("render", tmp_path / "cube.vtu", *flags, "--out", tmp_path / "x.png")
    with pytest.raises(error) as e:
        tetrender.render(tetrender.Mesh(points, tets, scalars), **options)
    assert type(e.value) is error
    assert str(e.value) == (reason or python_message(cli, options))
    assert "\n" not in str(e.value)
    assert not (tmp_path / "x.png").exists()


def test_threads_are_honoured(tetrender):
    # With threads=1 the render's CPU time (all threads of the process) cannot exceed its
    # wall time by more than the interpreter's own bits; unlimited, oneTBB would use every
    # core this machine has.
    mesh = tetrender.read(MESHES / "bluntfin.vts")
    tetrender.render(mesh, size=(16, 16), threads=1)  # warm up the arena
    wall, cpu = time.perf_counter(), time.process_time()
    tetrender.render(mesh, size=(160, 160), threads=1)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    assert cpu <= 1.15 * wall + 0.02, (cpu, wall)


def test_the_gil_is_released_while_rendering(tetrender):
    # A second Python thread keeps running while the render traces: it records its ticks,
    # the render thread records when the native call started and ended; ticks strictly
    # inside that window are only possible with the GIL released.
    mesh = tetrender.read(MESHES / "bluntfin.vts")
    window = {}

    def work():
        window["start"] = time.perf_counter()
        tetrender._core.render(mesh, json.dumps({"size": [384, 384], "threads": 1}), None)
        window["end"] = time.perf_counter()

    ticks = []
    worker = threading.Thread(target=work)
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    start, end = window["start"], window["end"]
    assert end - start > 0.1, "the render is too short to tell"
    inside = [t for t in ticks if start + 0.02 < t < end - 0.02]
    assert len(inside) >= 10, (len(inside), end - start)
