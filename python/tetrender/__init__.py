# SPDX-License-Identifier: AGPL-3.0-or-later
"""tetrender: direct volume rendering of tetrahedral meshes, from Python.

    import numpy as np, tetrender
    mesh = tetrender.Mesh(points, tets, scalars)        # numpy arrays
    mesh = tetrender.read("bluntfin.vts", field="Density")
    image = tetrender.render(mesh, size=(256, 256), tf="preset.json")   # (h, w, 4) float32

Keyword settings are those of the settings table that `tetrender render`'s flags, scene
files and the viewer share (docs/conventions.md §8; `unit_distance` is `--unit-distance`),
checked by the same code: a value of the wrong type raises TypeError, one out of range
ValueError, each naming the keyword and the value ("size=(0, 10): ...").
"""

import json
import os

from . import _core
from ._core import Mesh, TransferFunction, __version__

__all__ = [
    "Mesh",
    "TransferFunction",
    "__version__",
    "as_mesh",
    "compare",
    "from_meshio",
    "from_pyvista",
    "read",
    "read_image",
    "render",
    "render_orbit",
]

# VTK's cell type number of the linear tetrahedron (pyvista.CellType.TETRA).
_VTK_TETRA = 10


_SETTINGS = frozenset(_core.setting_keys())
_READER_SETTINGS = frozenset(_core.reader_setting_keys())


def _json_value(key, value):
    """One keyword's value as JSON: numbers, text and booleans as they are, paths as text,
    sequences (tuples, numpy arrays) as lists."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if getattr(value, "ndim", None) == 0 and hasattr(value, "item"):  # a numpy scalar
        return value.item()
    try:
        items = list(value)
    except TypeError:
        raise TypeError(f"{key}={value!r}: not a number, text or sequence") from None
    return [_json_value(key, v) for v in items]


def _settings(function, options, known=_SETTINGS):
    """The keywords given (None leaves a setting at its default) as the settings' JSON text."""
    for key in options:
        if key not in known:
            raise TypeError(f"{function}() got an unexpected keyword argument '{key}'")
    return json.dumps({k: _json_value(k, v) for k, v in options.items() if v is not None})


def _native(call, options):
    """Calls into _core; a setting it refuses becomes the TypeError or ValueError naming the
    keyword as given."""
    try:
        return call()
    except _core.SettingError as e:
        key, message, wrong_kind = e.args
        where = f"{key}={options[key]!r}" if key in options else key
        raise (TypeError if wrong_kind else ValueError)(f"{where}: {message}") from None


def _transfer_function(tf, options):
    """The TransferFunction object for render's tf= (None: a preset file path, which goes
    into the settings as `tf`, or no tf at all)."""
    if tf is None:
        return None
    if isinstance(tf, TransferFunction):
        return tf
    if isinstance(tf, dict):
        return TransferFunction.from_json(json.dumps(tf), "tf")
    options["tf"] = tf
    return None


def read(path, field=None, **options):
    """Reads any mesh file the CLI reads (chosen by extension), like `tetrender render PATH
    --field FIELD`: a point or cell array, "point:NAME" / "cell:NAME", "NAME:x" (or :0, :y,
    :mag ...) a component or the magnitude. Further reader options as keywords:
    cell_to_point=True (a cell array converted as ParaView's Cell Data to Point Data does),
    dims=(nx, ny, nz) or "NXxNYxNZ", type=, split=, spacing=, origin= (for .raw volumes and
    structured grids)."""
    options = dict(field=field, **options)
    settings = _settings("read", options, _READER_SETTINGS)
    mesh = _native(lambda: _core.read(os.fspath(path), settings), options)
    mesh.label = os.fspath(path)
    return mesh


def _check(self, tolerance=None, examples=10):
    """The report of `tetrender check` on this mesh, as a dict: exactly what
    `tetrender check MESH --json -` prints (exact orientation, quality, topology, scalars;
    "valid" and "defects"), "mesh" being the path it was read from ("arrays" for a mesh
    made from arrays). tolerance: the near-duplicate distance (default 1e-9 × the bounding
    box diagonal); examples: indices kept per defect."""
    options = dict(tolerance=tolerance, examples=examples)
    text = _native(
        lambda: _core.check(self, getattr(self, "label", "arrays"), tolerance, examples), options
    )
    return json.loads(text)


Mesh.check = _check


def read_image(path):
    """An image file, such as `tetrender render --out x.exr` writes, as a float32 array of
    shape (h, w, 4): linear RGB and alpha (1 where the file has none). A float format
    (.exr) holds exactly the values render() returns."""
    return _core.read_image(os.fspath(path))


def from_meshio(mesh, field=None):
    """A Mesh from a meshio.Mesh: its points, every "tetra" cell block, and the point array
    `field` (default: the first). Cells of other types (a Gmsh file's boundary triangles,
    say) are left out."""
    import numpy as np

    blocks = [c.data for c in mesh.cells if c.type == "tetra"]
    if not blocks:
        types = sorted({c.type for c in mesh.cells})
        raise ValueError(f"meshio.Mesh: no tetra cells (cell types: {', '.join(types) or 'none'})")
    tets = np.concatenate(blocks) if len(blocks) > 1 else blocks[0]
    name, scalars = _point_array(mesh.point_data, field, "meshio.Mesh", len(mesh.points))
    return Mesh(mesh.points, tets, scalars, name)


def from_pyvista(grid, field=None):
    """A Mesh from a pyvista.UnstructuredGrid: its points, its tetrahedra (VTK_TETRA cells;
    others are left out), and the point array `field` (default: the active scalars, or
    else the first)."""
    cells = grid.cells_dict.get(_VTK_TETRA)
    if cells is None or len(cells) == 0:
        raise ValueError("pyvista.UnstructuredGrid: no tetrahedra (VTK_TETRA cells)")
    if field is None and getattr(grid.point_data, "active_scalars_name", None):
        field = grid.point_data.active_scalars_name
    data = {key: grid.point_data[key] for key in grid.point_data.keys()}
    name, scalars = _point_array(data, field, "pyvista.UnstructuredGrid", grid.n_points)
    return Mesh(grid.points, cells, scalars, name)


def _point_array(data, field, what, count):
    import numpy as np

    if not data:
        raise ValueError(f"{what}: no point data array to use as the scalar")
    if field is None:
        field = next(iter(data))
    if field not in data:
        raise ValueError(f"{what}: no point data array '{field}' (arrays: {', '.join(data)})")
    values = np.asarray(data[field])
    if values.ndim == 2 and values.shape[1] == 1:
        values = values[:, 0]
    if values.ndim != 1 or len(values) != count:
        raise ValueError(
            f"{what}: point data array '{field}' has shape {values.shape}, expected ({count},)"
        )
    return field, values


def as_mesh(mesh, field=None):
    """A Mesh from a Mesh (itself), a meshio.Mesh, a pyvista.UnstructuredGrid, or a file
    path (read())."""
    if isinstance(mesh, Mesh):
        return mesh
    if isinstance(mesh, (str, os.PathLike)):
        return read(mesh, field=field)
    kind = type(mesh).__module__.split(".")[0]
    if kind == "meshio":
        return from_meshio(mesh, field)
    if kind == "pyvista":
        return from_pyvista(mesh, field)
    raise TypeError(f"cannot make a tetrender.Mesh from {type(mesh).__name__}")


def render(
    mesh,
    *,
    eye=None,
    target=None,
    up=None,
    fov=None,
    size=None,
    tf=None,
    backend=None,
    integrator=None,
    unit_distance=None,
    background=None,
    threads=None,
    **options,
):
    """Renders `mesh` (a Mesh, or anything as_mesh() takes) as `tetrender render` would and
    returns a float32 array of shape (h, w, 4): RGB = C + T·background exactly as the CLI
    writes it to a float image (.exr, .pfm), and A = 1 − T, linear values.

    eye, target, up: 3 numbers; fov: degrees; size: (w, h); tf: a ParaView preset file, a
    TransferFunction, or a preset dict; backend: "walk" | "projection" | "bvh";
    integrator: "exact" | "samples" | "preintegrated"; unit_distance; background: 3
    numbers; threads: worker threads (default all cores). Further keywords are the other
    render flags: samples=, table_size=, termination=, ortho_height=, cull=False, and
    field= (with a path or a converted mesh: the point array to use).
    The GIL is released while the image is traced."""
    mesh = as_mesh(mesh, options.pop("field", None))
    options = dict(
        eye=eye,
        target=target,
        up=up,
        fov=fov,
        size=size,
        backend=backend,
        integrator=integrator,
        unit_distance=unit_distance,
        background=background,
        threads=threads,
        **options,
    )
    tf_object = _transfer_function(tf, options)
    settings = _settings("render", options)
    return _native(lambda: _core.render(mesh, settings, tf_object), options)


def render_orbit(mesh, orbit, *, tf=None, **options):
    """The N = orbit frames of `tetrender render --orbit N` as a float32 array of shape
    (N, h, w, 4), each frame as render() returns one: frame k is the camera given (eye=,
    target=, up=, or the default view) with its eye turned by 360°·k/N about the axis
    through the target along up, right-handed; frame 0 is the camera given. The mesh's
    per-mesh and per-transfer-function parts are built once, only the per-view part per
    frame. The other keywords are render()'s. The GIL is released while the frames are
    traced."""
    mesh = as_mesh(mesh, options.pop("field", None))
    options = dict(orbit=orbit, **options)
    tf_object = _transfer_function(tf, options)
    settings = _settings("render_orbit", options)
    return _native(lambda: _core.render_orbit(mesh, settings, tf_object), options)


def compare(
    mesh,
    *,
    pixel=None,
    list=20,
    reference_stride=16,
    tf=None,
    **options,
):
    """Every backend on one view, as `tetrender compare` does, and its report as a dict:
    exactly what `tetrender compare --json` writes (segment sets settled by the exact
    intersection, image differences, times, the exhaustive exact reference on every
    reference_stride-th pixel). pixel=(x, y) compares that one pixel only. The other
    keywords are render()'s (eye=, target=, size=, unit_distance=, field=, ...); backend= is
    not one of them (every backend runs). The GIL is released while it runs."""
    if "backend" in options:
        raise ValueError("compare: runs every backend; backend= is not an option")
    field = options.pop("field", None)
    label = os.fspath(mesh) if isinstance(mesh, (str, os.PathLike)) else getattr(mesh, "label", "arrays")
    mesh = as_mesh(mesh, field)
    tf_object = _transfer_function(tf, options)
    settings = _settings("compare", options)
    if pixel is not None:
        pixel = (int(pixel[0]), int(pixel[1]))
    options.update(list=list, reference_stride=reference_stride, pixel=pixel)
    text = _native(
        lambda: _core.compare(
            mesh, settings, tf_object, pixel, int(list), int(reference_stride), label
        ),
        options,
    )
    return json.loads(text)
