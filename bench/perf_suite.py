#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""tetrender's performance suite: every backend on every mesh, and VTK's ray cast mapper
on the same mesh, view and transfer function, in the same run.

usage: perf_suite.py [--tetrender BIN] [--baseline BIN] [--work DIR] [--runs K] [--quick]
                     [--csv FILE] [--svg FILE] [--backends a,b,c] [--meshes a,b]
                     [--integrators exact,samples1] [--no-vtk] [--cold SECONDS]

A --backends entry is a backend (projection, bvh, walk) or walk:KERNEL, the walk with
--simd KERNEL (avx512, avx2, sse2: e.g. walk,walk:avx2,walk:sse2 to compare its kernels).

Meshes: the default scene (no MESH), Blunt Fin, the TetGen bunny and wave_16/32/64/128:
VTK's wavelet (vtkRTAnalyticSource, scalar RTData) on N^3 points spanning [-10, 10]^3,
tetrahedralized by vtkDataSetTriangleFilter (5 tets per voxel) and written as binary
legacy .vtk into DIR (cached there). Each setting runs K times, interleaved (one pass over
all settings, then the next), and the table gives medians. A backend that fails (e.g. not
in this build) is recorded as n/a. VTK renders offscreen under xvfb-run (Debian's xvfb).
--quick: wave_16 and wave_32 only, K = 1 (the ctest smoke test).
--baseline BIN: a second tetrender binary (e.g. the commit before a change) runs every
setting next to this one, interleaved in the same passes, so a speed change is measured
against its baseline under the same machine load; the two take turns at running first
(this one on even passes), and before a scene's timed runs its files are read once and it
is rendered once untimed, so that no timed run pays alone for what a large render before
it (VTK's of wave_128) left behind: its files out of the page cache, the memory it freed
(the first run after it loaded wave_128 in 1.0-1.2 s, the next in 0.4-0.5 s). Its rows
say "baseline" in the "binary" column and "new_over_baseline" gives the trace-time ratio
of this binary's row.
--cold SECONDS: sleep that long before every timed tetrender run (and skip the untimed
one), so that each run starts as a user's first run after a pause does: on a virtual machine
that hands freed memory back to its host (free page reporting, a few seconds after it is
freed), a process's fresh pages then cost a fault at the host too, and huge pages far more
than small ones; back to back, the runs reuse what the last one freed.
--integrators: exact (the default), samples1 (`samples --samples 1`), samplesN, preintegrated.
process_s: the wall time of the whole `tetrender render` command (start, load, prepare, trace
and the image file), the first frame as a user waits for it.
"""
import argparse
import csv
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BACKENDS = ["projection", "bvh", "walk"]
THREADS = 2
SIZE = 512
WAVE_VIEW = ["--eye", "39,30,35", "--target", "0,0,0", "--up", "0,0,1", "--fov", "30",
             "--unit-distance", "1"]
COLUMNS = ["mesh", "tets", "binary", "backend", "integrator", "load_s", "prepare_s", "trace_s", "segments_per_ray",
           "walk_steps_per_ray", "ns_per_step_per_core", "rays_per_s", "peak_rss_mb",
           "bytes_per_tet", "ns_per_segment_per_core", "walk_fallbacks", "walk_entries",
           "walk_abandoned", "vtk_first_s", "vtk_later_s", "vtk_later_over_trace",
           "process_s", "new_over_baseline"]

# The child that renders with VTK (run under xvfb-run): prints one JSON line.
VTK_RENDER = r'''
import json, sys, time
import vtk
mesh, tf_path, size, threads = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
eye, target, up = [list(map(float, a.split(","))) for a in sys.argv[5:8]]
fov, unit = float(sys.argv[8]), float(sys.argv[9])
t0 = time.perf_counter()
reader = vtk.vtkUnstructuredGridReader()
reader.SetFileName(mesh)
reader.Update()
load = time.perf_counter() - t0
tf = json.load(open(tf_path, encoding="utf-8"))
colour = vtk.vtkColorTransferFunction()
rgb = tf["RGBPoints"]
for i in range(0, len(rgb), 4):
    colour.AddRGBPoint(*rgb[i:i + 4])
opacity = vtk.vtkPiecewiseFunction()
pts = tf["Points"]
for i in range(0, len(pts), 4):
    opacity.AddPoint(pts[i], pts[i + 1])
prop = vtk.vtkVolumeProperty()
prop.SetColor(colour)
prop.SetScalarOpacity(opacity)
prop.SetScalarOpacityUnitDistance(unit)
prop.SetInterpolationTypeToLinear()
mapper = vtk.vtkUnstructuredGridVolumeRayCastMapper()
mapper.SetInputConnection(reader.GetOutputPort())
mapper.SetNumberOfThreads(threads)
mapper.SetRayIntegrator(vtk.vtkUnstructuredGridPartialPreIntegration())
volume = vtk.vtkVolume()
volume.SetMapper(mapper)
volume.SetProperty(prop)
renderer = vtk.vtkRenderer()
renderer.AddVolume(volume)
camera = renderer.GetActiveCamera()
camera.SetPosition(*eye)
camera.SetFocalPoint(*target)
camera.SetViewUp(*up)
camera.SetViewAngle(fov)
renderer.ResetCameraClippingRange()
window = vtk.vtkRenderWindow()
window.SetOffScreenRendering(1)
window.SetSize(size, size)
window.AddRenderer(renderer)
t0 = time.perf_counter()
window.Render()
first = time.perf_counter() - t0
t0 = time.perf_counter()
window.Render()
later = time.perf_counter() - t0
print(json.dumps({"load_s": load, "first_s": first, "later_s": later}))
'''


def wave_path(work, n):
    return os.path.join(work, "wave_%d.vtk" % n)


def wave_image(n):
    """VTK's wavelet on n^3 points spanning [-10, 10]^3, as a vtkImageData pipeline.

    vtkRTAnalyticSource evaluates its formula at (Center - index) / (extent width): with
    WholeExtent 0..n-1 and Center (n-1)/2 that is exactly -p/20 at the point
    p = -10 + index * 20/(n-1), the value the canonical -10..10 wavelet has at p.
    vtkImageChangeInformation then puts the points there."""
    import vtk
    source = vtk.vtkRTAnalyticSource()
    source.SetWholeExtent(0, n - 1, 0, n - 1, 0, n - 1)
    c = (n - 1) / 2.0
    source.SetCenter(c, c, c)
    place = vtk.vtkImageChangeInformation()
    place.SetInputConnection(source.GetOutputPort())
    place.SetOutputOrigin(-10.0, -10.0, -10.0)
    s = 20.0 / (n - 1)
    place.SetOutputSpacing(s, s, s)
    place.Update()
    return place


def check_wavelet():
    """On 21^3 points wave_image() is VTK's own default wavelet (extent -10..10, spacing
    1): the same points and bit for bit the same RTData."""
    import vtk
    ref = vtk.vtkRTAnalyticSource()
    ref.SetWholeExtent(-10, 10, -10, 10, -10, 10)
    ref.Update()
    image = wave_image(21)
    a, b = ref.GetOutput(), image.GetOutput()
    sa, sb = a.GetPointData().GetScalars(), b.GetPointData().GetScalars()
    if sb.GetName() != "RTData" or a.GetBounds() != b.GetBounds():
        sys.exit("wave_image(21) is not placed like VTK's wavelet")
    if any(sa.GetValue(i) != sb.GetValue(i) for i in range(sa.GetNumberOfTuples())):
        sys.exit("wave_image(21) differs from vtkRTAnalyticSource's own -10..10 wavelet")


def make_wave(work, n):
    """wave_N: wave_image(n) cut into 5 tets per voxel, binary legacy .vtk, cached."""
    path = wave_path(work, n)
    if os.path.exists(path):
        return path
    import vtk
    image = wave_image(n)  # kept: a connection does not keep its producer alive
    tets = vtk.vtkDataSetTriangleFilter()
    tets.SetInputConnection(image.GetOutputPort())
    tets.Update()
    grid = tets.GetOutput()
    expect_tets, expect_points = 5 * (n - 1) ** 3, n ** 3
    if grid.GetNumberOfCells() != expect_tets or grid.GetNumberOfPoints() != expect_points:
        sys.exit("wave_%d: %d tets and %d points, expected %d and %d" % (
            n, grid.GetNumberOfCells(), grid.GetNumberOfPoints(), expect_tets, expect_points))
    if grid.GetBounds() != (-10.0, 10.0, -10.0, 10.0, -10.0, 10.0):
        sys.exit("wave_%d: bounds %s, expected [-10, 10]^3" % (n, grid.GetBounds()))
    os.makedirs(work, exist_ok=True)
    writer = vtk.vtkUnstructuredGridWriter()
    writer.SetInputData(grid)
    writer.SetFileTypeToBinary()
    writer.SetFileName(path + ".tmp")
    writer.Write()
    os.replace(path + ".tmp", path)
    return path


def warm_files(scene_args):
    """Reads the scene's input files once, so that every timed run finds them in the page
    cache (a render of a large mesh by VTK just before can have pushed them out)."""
    for arg in scene_args:
        if os.path.isfile(arg):
            with open(arg, "rb") as f:
                while f.read(1 << 24):
                    pass


def scenes(args):
    """(name, tetrender arguments, the mesh for VTK or None, its transfer function)."""
    out = []
    if not args.quick:
        out.append(("default", [], None, None))
        out.append(("bluntfin", [os.path.join(ROOT, "meshes", "bluntfin.vts"), "--field",
                                 "Density", "--tf", os.path.join(ROOT, "docs",
                                                                 "bluntfin_density.json"),
                                 "--eye=-9,17,17", "--target", "3,3,1.5", "--up", "0,0,1",
                                 "--fov", "40", "--unit-distance", "0.12"], None, None))
        out.append(("bunny", [os.path.join(ROOT, "meshes", "stanfordbunny.smesh"), "--tf",
                              os.path.join(ROOT, "docs", "bunny_distance_tf.json"),
                              "--eye=1.0,4.6,1.75", "--target", "1,1,1", "--up", "0,0,1",
                              "--fov", "28", "--unit-distance", "0.025"], None, None))
    tf = os.path.join(HERE, "wave_tf.json")
    for n in (16, 32) if args.quick else (16, 32, 64, 128):
        path = make_wave(args.work, n)
        out.append(("wave_%d" % n, [path, "--tf", tf] + WAVE_VIEW, path, tf))
    return out


def integrator_args(name):
    """tetrender flags for an --integrators entry: exact, preintegrated, samplesN."""
    if name.startswith("samples"):
        return ["--integrator", "samples", "--samples", name[len("samples"):] or "8"]
    return ["--integrator", name]


def backend_args(name):
    """tetrender flags for a --backends entry: a backend, or walk:KERNEL (--simd KERNEL)."""
    backend, _, simd = name.partition(":")
    return ["--backend", backend] + (["--simd", simd] if simd else [])


def run_tetrender(binary, args, scene_args, backend, integrator, stats):
    cmd = [binary, "render"] + scene_args + backend_args(backend) + integrator_args(integrator) + [
        "--size", "%dx%d" % (SIZE, SIZE),
        "--threads", str(THREADS), "--stats", stats, "--quiet",
        "--out", os.path.join(args.work, "perf_suite.png")]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, encoding="utf-8")
    elapsed = time.perf_counter() - t0
    if done.returncode != 0:
        return None, done.stderr.strip().splitlines()[-1:] or ["exit %d" % done.returncode]
    with open(stats, encoding="utf-8") as f:
        result = json.load(f)
    # The whole command as a user waits for it: start, load, prepare, trace, the image file.
    result["process_s"] = elapsed
    return result, None


def run_vtk(args, mesh, tf):
    cmd = ["/usr/bin/python3", "-c", VTK_RENDER, mesh, tf, str(SIZE), str(THREADS),
           "39,30,35", "0,0,0", "0,0,1", "30", "1"]
    if shutil.which("xvfb-run"):
        cmd = ["xvfb-run", "-a", "-s", "-screen 0 1024x768x24"] + cmd
    done = subprocess.run(cmd, capture_output=True, text=True, encoding="utf-8")
    if done.returncode != 0:
        return None, (done.stderr.strip().splitlines() or ["exit %d" % done.returncode])[-1]
    return json.loads(done.stdout.strip().splitlines()[-1]), None


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def rows_from(results, args):
    rows = []
    for (name, binary, backend, integrator), runs in results.items():
        row = {"mesh": name, "binary": binary, "backend": backend, "integrator": integrator}
        if backend == "vtk":
            if not runs:
                row.update({"vtk_first_s": "n/a", "vtk_later_s": "n/a"})
            else:
                row["load_s"] = median([r["load_s"] for r in runs])
                row["vtk_first_s"] = median([r["first_s"] for r in runs])
                row["vtk_later_s"] = median([r["later_s"] for r in runs])
            rows.append(row)
            continue
        if not runs:
            row.update({c: "n/a" for c in COLUMNS[5:14]})
            rows.append(row)
            continue
        s = runs[0]
        row["tets"] = s["tets"]
        for key in ("load_s", "prepare_s", "trace_s", "peak_rss_mb"):
            row[key] = median([r[key] for r in runs])
        row["process_s"] = median([r.get("process_s") for r in runs])
        row["rays_per_s"] = median([r["rays_per_s"] for r in runs])
        row["segments_per_ray"] = s["segments"] / s["rays"] if s["rays"] else None
        if s["segments"]:
            row["ns_per_segment_per_core"] = row["trace_s"] * s["threads"] * 1e9 / s["segments"]
        for key in ("walk_fallbacks", "walk_entries", "walk_abandoned"):
            if key in s:
                row[key] = s[key]
        if "walk_steps" in s:
            steps = s["walk_steps"]
            row["walk_steps_per_ray"] = steps / s["rays"] if s["rays"] else None
            row["ns_per_step_per_core"] = (row["trace_s"] * s["threads"] * 1e9 / steps
                                           if steps else None)
        row["bytes_per_tet"] = row["peak_rss_mb"] * 1e6 / s["tets"] if s["tets"] else None
        rows.append(row)
    # VTK's numbers also go on each tetrender row of the same mesh, with the ratio.
    vtk_rows = {r["mesh"]: r for r in rows if r["backend"] == "vtk"}
    for r in rows:
        v = vtk_rows.get(r["mesh"])
        if r["backend"] == "vtk":
            r["tets"] = next((x["tets"] for x in rows if x["mesh"] == r["mesh"] and
                              isinstance(x.get("tets"), int)), "")
            continue
        if v and isinstance(v.get("vtk_later_s"), float):
            r["vtk_first_s"], r["vtk_later_s"] = v["vtk_first_s"], v["vtk_later_s"]
            if isinstance(r.get("trace_s"), float) and r["trace_s"] > 0:
                r["vtk_later_over_trace"] = v["vtk_later_s"] / r["trace_s"]
    # This binary against the baseline, setting by setting.
    base = {(r["mesh"], r["backend"], r["integrator"]): r for r in rows
            if r.get("binary") == "baseline"}
    for r in rows:
        b = base.get((r["mesh"], r["backend"], r["integrator"]))
        if r.get("binary") == "new" and b and isinstance(b.get("trace_s"), float) and \
                isinstance(r.get("trace_s"), float) and b["trace_s"] > 0:
            r["new_over_baseline"] = r["trace_s"] / b["trace_s"]
    return rows


def fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "%.4g" % v
    return str(v)


def write_svg(rows, path):
    """Trace time against tets, log-log, one polyline per backend plus VTK's later render."""
    series = {}
    for r in rows:
        if (r["mesh"].startswith("wave_") or r["backend"] == "vtk") and \
                r.get("binary") != "baseline":
            key = ("VTK later render" if r["backend"] == "vtk" else
                   r["backend"] + ("" if r["integrator"] == "exact" else " " + r["integrator"]))
            t = r.get("vtk_later_s") if r["backend"] == "vtk" else r.get("trace_s")
            if isinstance(t, float) and isinstance(r.get("tets"), int) and t > 0:
                series.setdefault(key, []).append((r["tets"], t, r["mesh"]))
    w, h, left, right, top, bottom = 640, 420, 70, 150, 20, 50
    pts = [p for s in series.values() for p in s]
    if not pts:
        return
    x0, x1 = (math.floor(math.log10(min(p[0] for p in pts))),
              math.ceil(math.log10(max(p[0] for p in pts))))
    y0, y1 = (math.floor(math.log10(min(p[1] for p in pts))),
              math.ceil(math.log10(max(p[1] for p in pts))))
    x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)

    def sx(v):
        return left + (math.log10(v) - x0) / (x1 - x0) * (w - left - right)

    def sy(v):
        return h - bottom - (math.log10(v) - y0) / (y1 - y0) * (h - top - bottom)

    colours = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" '
           'font-family="sans-serif" font-size="12">' % (w, h),
           '<rect width="100%" height="100%" fill="white"/>']
    for e in range(x0, x1 + 1):
        x = sx(10 ** e)
        out.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#ddd"/>' % (
            x, top, x, h - bottom))
        out.append('<text x="%.1f" y="%d" text-anchor="middle">1e%d</text>' % (
            x, h - bottom + 16, e))
    for e in range(y0, y1 + 1):
        y = sy(10 ** e)
        out.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#ddd"/>' % (
            left, y, w - right, y))
        out.append('<text x="%d" y="%.1f" text-anchor="end">%g s</text>' % (
            left - 6, y + 4, 10.0 ** e))
    out.append('<text x="%d" y="%d" text-anchor="middle">tets (wave_N)</text>' % (
        (left + w - right) // 2, h - 12))
    out.append('<text x="16" y="%d" transform="rotate(-90 16 %d)" text-anchor="middle">'
               'trace time (VTK: later render)</text>' % ((top + h - bottom) // 2,
                                                           (top + h - bottom) // 2))
    for i, (name, s) in enumerate(sorted(series.items())):
        c = colours[i % len(colours)]
        s.sort()
        out.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>' % (
            c, " ".join("%.1f,%.1f" % (sx(t), sy(y)) for t, y, _ in s)))
        for t, y, _ in s:
            out.append('<circle cx="%.1f" cy="%.1f" r="3" fill="%s"/>' % (sx(t), sy(y), c))
        ly = top + 16 + 18 * i
        out.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="%s" stroke-width="2"/>' % (
            w - right + 10, ly - 4, w - right + 30, ly - 4, c))
        out.append('<text x="%d" y="%d">%s</text>' % (w - right + 35, ly, name))
    out.append("</svg>")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")


def check_csv(path, meshes, with_vtk):
    """The rows --check insists on (exits with a message when one is missing)."""
    with open(path, encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    for name in meshes:
        mine = {r["backend"]: r for r in rows if r["mesh"] == name and
                r.get("binary") == "new" and r.get("integrator") == "exact"}
        proj = mine.get("projection")
        if not proj or not all(float(proj[c] or 0) > 0 for c in
                               ("tets", "load_s", "trace_s", "segments_per_ray", "rays_per_s",
                                "peak_rss_mb", "bytes_per_tet")):
            sys.exit("check: %s has no complete projection row in %s" % (name, path))
        if with_vtk and name.startswith("wave_"):
            if not all(float(proj[c] or 0) > 0 for c in ("vtk_first_s", "vtk_later_s",
                                                        "vtk_later_over_trace")):
                sys.exit("check: %s has no VTK render times in %s" % (name, path))
    print("check: %s has the rows of %s" % (path, ", ".join(meshes)), file=sys.stderr)


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--tetrender", default=os.path.join(ROOT, "build", "apps", "tetrender"))
    p.add_argument("--work", default=os.path.join(ROOT, "build", "perf_suite"),
                   help="generated meshes and scratch files (not in git)")
    p.add_argument("--runs", type=int, default=3, help="K: runs per setting, interleaved")
    p.add_argument("--quick", action="store_true", help="wave_16 and wave_32 only, K = 1")
    p.add_argument("--csv", default=os.path.join(ROOT, "docs", "perf_suite.csv"))
    p.add_argument("--svg", default=os.path.join(ROOT, "docs", "perf_suite.svg"))
    p.add_argument("--baseline", help="a second tetrender binary, run interleaved with this one")
    p.add_argument("--backends", default=",".join(BACKENDS),
                   help="backends, or walk:KERNEL for the walk with --simd KERNEL")
    p.add_argument("--meshes", help="only these scenes (default, bluntfin, bunny, wave_N)")
    p.add_argument("--integrators", default="exact",
                   help="exact, samples1 (samples --samples 1), samplesN, preintegrated")
    p.add_argument("--no-vtk", action="store_true", help="skip VTK's ray cast mapper")
    p.add_argument("--cold", type=float, default=0.0,
                   help="idle this many seconds before every timed tetrender run")
    p.add_argument("--check", action="store_true",
                   help="read the CSV back and fail unless every mesh has a projection row "
                        "with times and segments and (without --no-vtk) VTK's render times")
    args = p.parse_args()
    if args.quick:
        args.runs = 1
    os.makedirs(args.work, exist_ok=True)
    backends = [b for b in args.backends.split(",") if b]
    check_wavelet()
    plan = scenes(args)
    if args.meshes:
        wanted = args.meshes.split(",")
        plan = [p for p in plan if p[0] in wanted]
        if not plan:
            sys.exit("--meshes: none of %s is a scene of the suite" % args.meshes)
    integrators = [i for i in args.integrators.split(",") if i]
    binaries = [("new", args.tetrender)] + ([("baseline", args.baseline)] if args.baseline else [])
    results = {}
    failures = {}
    stats = os.path.join(args.work, "stats.json")
    for k in range(args.runs):
        for name, scene_args, vtk_mesh, tf in plan:
            warm_files(scene_args)
            if args.baseline and not args.cold:
                run_tetrender(args.tetrender, args, scene_args, backends[0], integrators[0], stats)
            for b in backends:
                for integ in integrators:
                    for label, binary in (binaries if k % 2 == 0 else binaries[::-1]):
                        key = (name, label, b, integ)
                        if k > 0 and not results.get(key):
                            continue  # failed on the first pass: n/a
                        if args.cold:
                            time.sleep(args.cold)
                        s, err = run_tetrender(binary, args, scene_args, b, integ, stats)
                        results.setdefault(key, [])
                        if s:
                            results[key].append(s)
                        else:
                            failures[key] = err
            if vtk_mesh and not args.no_vtk:
                key = (name, "vtk", "vtk", "")
                if k > 0 and not results.get(key):
                    continue
                v, err = run_vtk(args, vtk_mesh, tf)
                results.setdefault(key, [])
                if v:
                    results[key].append(v)
                else:
                    failures[key] = err
            print("pass %d/%d: %s done" % (k + 1, args.runs, name), file=sys.stderr)
    for (name, label, b, integ), err in sorted(failures.items()):
        print("n/a: %s %s %s on %s: %s" % (label, b, integ, name, err), file=sys.stderr)
    rows = rows_from(results, args)
    os.makedirs(os.path.dirname(os.path.abspath(args.csv)), exist_ok=True)
    with open(args.csv, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        for r in rows:
            writer.writerow({c: fmt(r.get(c)) for c in COLUMNS})
    write_svg(rows, args.svg)
    if args.check:
        check_csv(args.csv, [name for name, _, _, _ in plan], not args.no_vtk)
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for r in rows:
        print("| " + " | ".join(fmt(r.get(c)) for c in COLUMNS) + " |")
    print("medians of %d run(s), %d threads, %dx%d; wrote %s and %s" % (
        args.runs, THREADS, SIZE, SIZE, args.csv, args.svg), file=sys.stderr)


if __name__ == "__main__":
    main()
