#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Sort-last rendering over MPI, measured: wave_N (bench/perf_suite.py's wavelet, cut into
5 tets per voxel, cached in --work) rendered by one `tetrender render` process and by
`mpirun -n N tetrender-mpi` for N = 1 ... 4 from a .pvtu of 12 pieces (so every N reads an
equal share: 12 is divisible by 1, 2, 3 and 4). Prints, per N and rank, the read /
redistribute / render / composite seconds, the bytes each rank sent and its peak RSS, the
one-process peak to compare with, and the largest difference of each N's image from the
one-process image (premultiplied RGBA, exact integrator, no early termination: it must stay
under 1e-4).

Open MPI stays on this machine: shared memory and the loopback interface only
(OMPI_MCA_btl=self,vader, OMPI_MCA_btl_tcp_if_include=lo, OMPI_MCA_oob_tcp_if_include=lo)."""
import argparse
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import perf_suite  # noqa: E402  (make_wave, WAVE_VIEW)

LOCAL_ONLY = {
    "OMPI_MCA_btl": "self,vader",
    "OMPI_MCA_btl_tcp_if_include": "lo",
    "OMPI_MCA_oob_tcp_if_include": "lo",
}


def max_difference(a, b):
    """Largest per-channel difference of two images, from OpenImageIO's idiff
    (openimageio-tools, installed by scripts/install-deps.sh)."""
    out = subprocess.run(["idiff", "-v", "-a", a, b], capture_output=True, text=True).stdout
    for line in out.splitlines():
        if "Max error" in line:
            return float(line.split("=")[1].split()[0])
    return 0.0 if "PASS" in out else float("inf")  # identical images print no statistics


def run(cmd, env=None):
    result = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (result.returncode, " ".join(cmd), result.stderr))
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, default=128, help="wave_N grid points per axis")
    parser.add_argument("--size", default="256x256", help="image size")
    parser.add_argument("--ranks", default="1,2,3,4", help="process counts to run")
    parser.add_argument("--runs", type=int, default=1, help="runs per setting (median)")
    parser.add_argument("--methods", default="reduce,gather",
                        help="compositing methods to run for N > 1 (--composite)")
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--work", default=None, help="cache of meshes and images")
    parser.add_argument("--json", default=None, help="also write every number here")
    args = parser.parse_args()
    work = args.work or os.path.join(args.build, "perf_suite")
    tetrender = os.path.join(args.build, "apps", "tetrender")
    tetrender_mpi = os.path.join(args.build, "apps", "tetrender-mpi")
    os.makedirs(work, exist_ok=True)
    mesh = perf_suite.make_wave(work, args.n)
    pvtu = os.path.join(work, "wave_%d_mpi.pvtu" % args.n)
    if not os.path.exists(pvtu):
        run([tetrender, "partition", mesh, "--pieces", "12", "--out", pvtu, "--quiet"])
    view = ["--tf", os.path.join(HERE, "wave_tf.json")] + perf_suite.WAVE_VIEW + [
        "--size", args.size, "--integrator", "exact", "--termination", "0", "--alpha"]

    env = dict(os.environ, **LOCAL_ONLY)
    if os.geteuid() == 0:
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")

    results = {"one_process": [], "mpi": {}}
    one_image = os.path.join(work, "mpi_one.exr")
    for _ in range(args.runs):
        stats = os.path.join(work, "mpi_one.json")
        run([tetrender, "render", mesh, "--out", one_image, "--stats", stats, "--quiet"] + view)
        results["one_process"].append(json.load(open(stats)))
    one = results["one_process"]
    print("one process (tetrender render %s): load %.2f s, prepare %.2f s, trace %.2f s, "
          "peak RSS %.0f MB" % (os.path.basename(mesh),
                                statistics.median(r["load_s"] for r in one),
                                statistics.median(r["prepare_s"] for r in one),
                                statistics.median(r["trace_s"] for r in one),
                                statistics.median(r["peak_rss_mb"] for r in one)))
    print("%2s %4s %10s %7s %8s %7s %7s %9s %10s %10s %8s" % (
        "N", "rank", "tets", "read_s", "redist_s", "prep_s", "render_s", "compose_s",
        "sent_MB", "image_MB", "peak_MB"))
    for n in [int(x) for x in args.ranks.split(",")]:
        for method in args.methods.split(",") if n > 1 else ["reduce"]:
            image = os.path.join(work, "mpi_%d_%s.exr" % (n, method))
            runs = []
            for _ in range(args.runs):
                stats = os.path.join(work, "mpi_%d.json" % n)
                run(["mpirun", "-q", "--oversubscribe", "-n", str(n), tetrender_mpi, "render",
                     pvtu, "--out", image, "--stats", stats, "--quiet", "--composite", method]
                    + view, env=env)
                runs.append(json.load(open(stats)))
            results["mpi"]["%d_%s" % (n, method)] = runs
            for rank in range(n):
                rows = [r["per_rank"][rank] for r in runs]

                def med(key):
                    return statistics.median(row[key] for row in rows)
                print("%2d %4d %10d %7.2f %8.2f %7.2f %7.2f %9.3f %10.1f %10.2f %8.0f  %s" % (
                    n, rank, med("tets"), med("read_s"), med("redistribute_s"),
                    med("prepare_s"), med("render_s"), med("composite_s"),
                    med("bytes_sent_redistribute") / 1e6, med("bytes_sent_composite") / 1e6,
                    med("peak_rss_mb"), method))
            diff = max_difference(one_image, image)
            results["mpi"]["%d_%s_max_difference" % (n, method)] = diff
            print("   N = %d, %s: image differs from one process by at most %.2e" % (
                n, method, diff))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
