"""Core benchmark: single-layer ideal Euler kernel vs a plain scipy.ndimage reference.

    python benchmarks/bench_core.py            # full table (about a minute)
    python benchmarks/bench_core.py --quick    # 256x256 only, fewer repetitions
    python benchmarks/bench_core.py --json out.json

Reports G cell-steps/s (cells x Euler steps per second) of ``cnnum.kernels.planar.euler_run``
and of the reference  x += dt*(-x + ndimage.correlate(clip(x), A, mode) + g)  measured in
the same run, on the same data, in the same dtype, and their ratio. The two are timed
alternately, many short timings each; the main figures are the best timing (the machine
may be shared: the load average is printed, and the medians are shown too). Also
times a second ``cnnum.apply`` in a fresh process (compiled kernels cached) and checks that
``import cnnum`` and the apply path load no heavy modules.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import platform
import statistics
import subprocess
import sys
import time

import numba
import numpy as np
from scipy import ndimage

from cnnum.kernels import planar
from cnnum.kernels.config import FIXED, PERIODIC, ZERO_FLUX

TEMPLATES = {
    # A dense 3x3 feedback template (no zero entries); small enough to be Euler-stable.
    "dense": np.array([[0.15, -0.2, 0.1], [0.25, 1.2, -0.1], [0.05, 0.3, -0.15]]),
    "HOLE": np.array([[0, 1, 0], [1, 2, 1], [0, 1, 0]], dtype=float),
    "EDGE": np.array([[0, 0, 0], [0, 2, 0], [0, 0, 0]], dtype=float),   # centre-only A
}
BOUNDARIES = {"zero-flux": (ZERO_FLUX, "nearest"), "fixed": (FIXED, "constant"),
              "periodic": (PERIODIC, "wrap")}
DT = 0.1
# Modules the apply path must not load. (Plain "scipy" is absent on purpose: numba itself
# imports the scipy package, about 10 ms, but none of its submodules.)
HEAVY = ("scipy.ndimage", "scipy.signal", "scipy.integrate", "scipy.linalg", "scipy.sparse",
         "scipy.optimize", "scipy.stats", "matplotlib", "PIL", "pybullet", "dask",
         "distributed", "cma", "tqdm")


def _case(n, dtype, seed=0):
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(-1, 1, (n, n)).astype(dtype)
    g = rng.uniform(-0.5, 0.5, (n, n)).astype(dtype)
    return x0, g


def _calibrate(fn, target):
    """How many calls of fn() make one timing of about ``target`` seconds."""
    fn()
    t = time.perf_counter()
    fn()
    return max(1, int(target / max(time.perf_counter() - t, 1e-9)))


def _time_pair(fa, fb, reps, target):
    """Per-call seconds of fa and fb, timed alternately (so both see the same machine
    load): (best a, median a, best b, median b, best a and best b in process CPU seconds) over
    ``reps`` timings of ~target s each."""
    na, nb = _calibrate(fa, target), _calibrate(fb, target)
    ta, tb, ca, cb = [], [], [], []
    for _ in range(reps):
        for fn, n, out, cpu in ((fa, na, ta, ca), (fb, nb, tb, cb)):
            c = time.process_time()
            t = time.perf_counter()
            for _ in range(n):
                fn()
            out.append((time.perf_counter() - t) / n)
            cpu.append((time.process_time() - c) / n)
    return (min(ta), statistics.median(ta), min(tb), statistics.median(tb), min(ca),
            min(cb))


def reference_run(x, g, A, dt, nsteps, mode, value):
    """The plain scipy.ndimage version of the same Euler steps (CY model), in x's dtype."""
    ft = x.dtype.type
    dt = ft(dt)
    y = np.empty_like(x)
    c = np.empty_like(x)
    for _ in range(nsteps):
        np.clip(x, -1, 1, out=y)
        ndimage.correlate(y, A, output=c, mode=mode, cval=value)
        c -= x
        c += g
        c *= dt
        x += c
    return x


def bench_kernel(n, dtype, name, boundary, reps, target, guard):
    A = TEMPLATES[name].astype(dtype)
    kind, mode = BOUNDARIES[boundary]
    value = -1.0 if kind == FIXED else 0.0
    x0, g = _case(n, dtype)
    cells = n * n
    # Steps per call: about 40 ms of work, as in a real transient (HOLE on 256x256 runs
    # 8,000 steps), so the per-call set-up is amortised as it is in use.
    nk = max(64, int(1.6e8 // cells) // 8 * 8)
    nr = max(2, int(4e5 // cells))
    x = x0.copy()

    def run_cnnum():
        x[:] = x0
        planar.euler_run(x, g, A, DT, nk, False, kind, value, 0.0)

    xr = x0.copy()

    def run_ref():
        xr[:] = x0
        reference_run(xr, g, A, DT, nr, mode, value)

    free_before = guard(numba.get_num_threads())
    best_c, med_c, best_r, med_r, cpu_c, cpu_r = _time_pair(run_cnnum, run_ref, reps, target)
    free_after = guard(numba.get_num_threads())
    # Same steps, same answer (a sanity check, not the test suite).
    a = x0.copy()
    planar.euler_run(a, g, A, DT, 20, False, kind, value, 0.0)
    b = reference_run(x0.copy(), g, A, DT, 20, mode, value)
    err = float(np.max(np.abs(a.astype(float) - b)))
    # float32 sums in another order than scipy: a few ulps per step, far below 1e-4
    tol = 1e-4 if dtype == np.float32 else 1e-10
    assert err < tol, f"{n}x{n} {np.dtype(dtype).name} {name}: differs from scipy by {err:g}"
    work_c, work_r = cells * nk / 1e9, cells * nr / 1e9
    return {"size": f"{n}x{n}", "dtype": np.dtype(dtype).name, "template": name,
            "boundary": boundary, "cnnum_Gcs": work_c / best_c, "ref_Gcs": work_r / best_r,
            "ratio": (work_c / best_c) / (work_r / best_r),
            "cnnum_median_Gcs": work_c / med_c, "ref_median_Gcs": work_r / med_r,
            "ratio_median": (work_c / med_c) / (work_r / med_r),
            "cnnum_Gcs_per_cpu_s": work_c / cpu_c,
            # the same ratio per CPU second: cnnum uses every thread, scipy one
            "ratio_per_cpu_s": (work_c / cpu_c) / (work_r / cpu_r),
            "us_per_step": best_c / nk * 1e6, "steps_per_call": nk,
            "free_threads_before_after": [free_before, free_after],
            "max_abs_diff_20_steps": err}


APPLY_SNIPPET = """
import time, sys
t0 = time.perf_counter()
import numpy as np
import cnnum
t1 = time.perf_counter()
u = np.where(np.random.default_rng(0).random((256, 256)) < 0.3, 1.0, -1.0)
t = cnnum.Template(A=[[0, 1, 0], [1, 3, 1], [0, 1, 0]], B=4, z=-1, boundary='fixed -1')
y = cnnum.apply(t, u=u, x0=1, t_end=60)
t2 = time.perf_counter()
heavy = [m for m in {heavy!r} if m in sys.modules]
print(repr((t1 - t0, t2 - t1, heavy, float(y.mean()))))
"""


def bench_apply():
    """Wall time of two fresh processes running cnnum.apply on 256x256 (the second finds
    the compiled kernels cached), and which heavy modules the apply path imported."""
    code = APPLY_SNIPPET.format(heavy=HEAVY)
    runs = []
    for _ in range(2):
        t = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True)
        wall = time.perf_counter() - t
        imp, run, heavy, _mean = ast.literal_eval(out.stdout.strip().splitlines()[-1])
        runs.append({"wall_s": wall, "import_s": imp, "apply_s": run, "heavy": heavy})
    imp = subprocess.run([sys.executable, "-X", "importtime", "-c", "import cnnum"],
                         capture_output=True, text=True, check=True).stderr
    rows = []
    for line in imp.splitlines():
        if line.startswith("import time:") and "|" in line:
            parts = [p.strip() for p in line[len("import time:"):].split("|")]
            if parts[0].isdigit():
                rows.append((int(parts[1]), parts[2]))
    top = [f"{name.strip()} {us / 1e3:.0f} ms" for us, name in sorted(rows, reverse=True)[:8]]
    return {"first": runs[0], "second": runs[1], "import_top_cumulative": top}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="256x256 only, fewer repetitions")
    ap.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    ap.add_argument("--boundary", default="zero-flux", choices=sorted(BOUNDARIES))
    ap.add_argument("--no-apply", action="store_true", help="skip the cnnum.apply timing")
    ap.add_argument("--no-guard", action="store_true",
                    help="use every thread even when other processes keep the cores busy "
                         "(the kernel normally drops to fewer threads then)")
    args = ap.parse_args(argv)
    guard = planar._free_threads
    if args.no_guard:
        planar._free_threads = lambda threads: threads
    sizes = [256] if args.quick else [128, 256, 1024]
    reps, target = (15, 0.02) if args.quick else (25, 0.03)
    info = {"python": platform.python_version(), "numba": numba.__version__,
            "numpy": np.__version__, "threads": numba.get_num_threads(),
            "cpus": os.cpu_count(), "load_before": os.getloadavg()}
    rows = []
    print(f"numba {numba.__version__}, {numba.get_num_threads()} threads, "
          f"boundary {args.boundary}, dt {DT}, load {info['load_before'][0]:.2f}"
          f"{', no contention guard' if args.no_guard else ''}")
    print("G/s: best timing; free thr: threads the kernel's guard would use before/after the "
          "row (fewer when the cores are busy); G/cpu-s: cnnum cell-steps per CPU second of "
          "this process (all threads); ratio/cpu-s: the ratio per CPU second (scipy runs on "
          "one thread, cnnum on all: quote this one beside the wall-clock ratio)")
    head = (f"{'size':>9} {'dtype':>7} {'template':>8} {'cnnum G/s':>10} {'ref G/s':>8} "
            f"{'ratio':>6} {'us/step':>8}   {'(medians: cnnum':>15} {'ref':>6} {'ratio)':>6} "
            f"{'free thr':>8} {'G/cpu-s':>7} {'ratio/cpu-s':>11}")
    print(head)
    for n in sizes:
        for dtype in (np.float32, np.float64):
            for name in TEMPLATES:
                row = bench_kernel(n, dtype, name, args.boundary, reps, target, guard)
                rows.append(row)
                free = "%d/%d" % tuple(row["free_threads_before_after"])
                print(f"{row['size']:>9} {row['dtype']:>7} {name:>8} {row['cnnum_Gcs']:10.2f} "
                      f"{row['ref_Gcs']:8.3f} {row['ratio']:6.1f} {row['us_per_step']:8.1f}   "
                      f"{row['cnnum_median_Gcs']:15.2f} {row['ref_median_Gcs']:6.3f} "
                      f"{row['ratio_median']:6.1f} {free:>8} {row['cnnum_Gcs_per_cpu_s']:7.2f} "
                      f"{row['ratio_per_cpu_s']:11.1f}",
                      flush=True)
    info["load_after"] = os.getloadavg()
    info["threading_layer"] = numba.threading_layer()
    result = {"info": info, "kernel": rows}
    print(f"threading layer {info['threading_layer']}, load after {info['load_after'][0]:.2f}")
    if not args.no_apply:
        ap_res = bench_apply()
        result["apply"] = ap_res
        for which in ("first", "second"):
            r = ap_res[which]
            assert not r["heavy"], f"the apply path loaded heavy modules: {r['heavy']}"
            print(f"cnnum.apply 256x256, {which} process: {r['wall_s']:.2f} s wall "
                  f"(import {r['import_s']:.2f} s, apply {r['apply_s']:.2f} s); "
                  f"heavy modules loaded: {r['heavy'] or 'none'}")
        print("import cnnum, largest cumulative imports:",
              ", ".join(ap_res["import_top_cumulative"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)
    return result


if __name__ == "__main__":
    main()
