"""Issue 14's kernel targets, as ratios measured in one run on this machine.

    python benchmarks/bench_targets.py [--quick] [--json out.json]

Rows (G = giga cell-steps per second, best of alternating timings, load printed):
- ideal float32 3x3 dense at 256x256 through ``cnnum.apply``'s kernel with the default
  settings a user gets, against (a) the plain parallel numba Euler kernel a competent user
  writes in an afternoon (``plain_euler`` below: two ``prange`` loops, clip into a padded
  buffer, 3x3 correlation, no fastmath), target 3x; (b) the scipy.ndimage Euler loop,
  target 40x; and (c) the measured float32 FMA peak of this machine (``fma_peak``: many
  independent fused multiply-adds per thread on every thread), as the fraction of the peak
  a 3x3 cell-step (9 multiply-adds) could reach;
- ideal float64, same, target 30x the scipy loop;
- analog with per-step noise (ace16k@3, its mismatch) at 128x128, target 2 G, with the
  profiles' splitmix64 noise and with ``analog.noise_generator=hash32`` (and, for what
  the noise costs, without noise: no target);
- castle12 at 240x320, 3x3 dense and centre-only EDGE, target 2x the 2.0 G of 2026-12-14
  (4 G);
- a radius-2 (5x5) dense template against the 3x3 one on the ideal kernel, per tap: a
  kernel that unrolls r = 2 like r = 1 costs about 25/9 of the 3x3 step.
Each target row says met or not met; nothing here is a constant but the targets.

Each row also gets its kernel's ceiling on this machine, measured in the same run: the
kernel stepping one thread's share of the picture (its top rows / threads) as one band
on one thread (no halo rows recomputed, no parallel launches, no per-run set-up) times
the threads, i.e. what a perfect split over the threads would reach with this arithmetic
(``ceiling_G``; that the cores run such steps side by side at the speed of one is
measured too: one process alone, then one per thread at once). A target above it is out
of reach of any driver: only other arithmetic could meet it (for the float kernels the
fma order is fixed by the recorded answers; the analog noise generator by the
profiles).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_backends import bench_case  # noqa: E402
from bench_core import TEMPLATES, _case, _time_pair, reference_run  # noqa: E402
from bench_scaling import best_of  # noqa: E402

import cnnum  # noqa: E402
from cnnum import backends  # noqa: E402
from cnnum.kernels import planar  # noqa: E402
from cnnum.kernels.config import ZERO_FLUX  # noqa: E402

DT = 0.1


@njit(parallel=True, cache=True)
def plain_euler(x, g, A, dt, nsteps, pad):
    """The reference of issue 14: zero-flux Euler steps of the CY model, ~20 lines."""
    h, w = x.shape
    for _ in range(nsteps):
        for i in prange(h + 2):
            si = min(max(i - 1, 0), h - 1)
            for j in range(w + 2):
                sj = min(max(j - 1, 0), w - 1)
                v = x[si, sj]
                pad[i, j] = 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)
        for i in prange(h):
            for j in range(w):
                s = g[i, j]
                for di in range(3):
                    for dj in range(3):
                        s += A[di, dj] * pad[i + di, j + dj]
                x[i, j] += dt * (s - x[i, j])
    return x


@njit(parallel=True, fastmath=True, cache=True)
def _fma_loop(out, n):
    """Per thread 64 independent float32 accumulators, n multiply-adds each."""
    threads = out.shape[0]
    for t in prange(threads):
        acc = np.empty(64, np.float32)
        for k in range(64):
            acc[k] = np.float32(k) * np.float32(1e-3)
        a, b = np.float32(0.999999), np.float32(1e-7)
        for _ in range(n):
            for k in range(64):
                acc[k] = acc[k] * a + b
        s = np.float32(0.0)
        for k in range(64):
            s += acc[k]
        out[t] = s


def fma_peak(reps=5) -> tuple[float, dict]:
    """Measured float32 multiply-adds per second on every thread, best of ``reps``: the
    larger of numpy's sgemm (its BLAS, on its threads: n^3 multiply-adds for n x n) and
    the numba loop above. A lower bound of the hardware's peak, measured under the same
    load as the kernels."""

    threads = numba.get_num_threads()
    out = np.zeros(threads * 8, np.float32)       # several chunks per thread
    n = 200_000
    _fma_loop(out, 10)
    a = np.random.default_rng(0).random((1024, 1024), dtype=np.float32)
    a @ a
    best_loop = best_gemm = float("inf")
    for _ in range(reps):
        t = time.perf_counter()
        _fma_loop(out, n)
        best_loop = min(best_loop, time.perf_counter() - t)
        t = time.perf_counter()
        a @ a
        best_gemm = min(best_gemm, time.perf_counter() - t)
    rates = {"numba_loop": out.size * 64 * n / best_loop, "sgemm_1024": 1024**3 / best_gemm}
    return max(rates.values()), rates


def ideal_rows(reps, target):
    return [ideal_row(np.float32, 40.0, reps, target), ideal_row(np.float64, 30.0, reps, target)]


def ideal_row(dtype, scipy_target, reps, target):
    n = 256
    A = TEMPLATES["dense"].astype(dtype)
    x0, g = _case(n, dtype)
    cells = n * n
    nk = 2400
    x, xp, xr = x0.copy(), x0.copy(), x0.copy()
    pad = np.empty((n + 2, n + 2), dtype)

    def ours():
        x[:] = x0
        planar.euler_run(x, g, A, DT, nk, False, ZERO_FLUX, 0.0, 0.0)

    def plain():
        xp[:] = x0
        plain_euler(xp, g, A, dtype(DT), nk, pad)

    def scipy_loop():
        xr[:] = x0
        reference_run(xr, g, A, DT, 6, "nearest", 0.0)

    a, b = x0.copy(), x0.copy()                  # the same answer (a sanity check)
    planar.euler_run(a, g, A, DT, 20, False, ZERO_FLUX, 0.0, 0.0)
    plain_euler(b, g, A, dtype(DT), 20, np.empty_like(pad))
    assert np.max(np.abs(a.astype(float) - b)) < (1e-4 if dtype == np.float32 else 1e-10)
    best_o, _, best_p, _, _, _ = _time_pair(ours, plain, reps, target)
    best_o2, _, best_s, _, _, _ = _time_pair(ours, scipy_loop, reps, target)
    go = cells * nk / min(best_o, best_o2) / 1e9
    gp, gs = cells * nk / best_p / 1e9, cells * 6 / best_s / 1e9
    return {"row": f"ideal {np.dtype(dtype).name} 3x3 dense 256x256", "G": go,
            "plain_numba_G": gp, "x_plain": go / gp, "scipy_G": gs, "x_scipy": go / gs,
            "targets": ({"x_plain": 3.0} if dtype == np.float32 else {})
            | {"x_scipy": scipy_target}}


def ideal_ceiling(dtype, reps) -> float:
    """G cell-steps/s of the ideal kernel on one thread's share of the 256x256 picture
    (its top 256 / threads rows) as one band (no halo, no launches), times the threads."""
    n, nk, threads = 256, 600, numba.get_num_threads()
    h = n // threads
    A = TEMPLATES["dense"].astype(dtype)
    x0, g = _case(n, dtype)
    x0, g = np.ascontiguousarray(x0[:h]), np.ascontiguousarray(g[:h])
    x = x0.copy()

    def one_band():
        x[:] = x0
        planar.euler_run(x, g, A, DT, nk, False, ZERO_FLUX, 0.0, 0.0,
                         plan=(np.array([0, h]), 256, True, 1))

    return h * n * nk / best_of(one_band, reps) / 1e9 * threads


_ONE_BAND = """
import sys, time, numpy as np
sys.path.insert(0, {bench!r})
from bench_core import TEMPLATES, _case
from cnnum.kernels import planar
from cnnum.kernels.config import ZERO_FLUX
x0, g = _case(256, np.float32)
x0, g = np.ascontiguousarray(x0[:128]), np.ascontiguousarray(g[:128])
A, x, best = TEMPLATES["dense"].astype(np.float32), x0.copy(), float("inf")
for _ in range({reps}):
    x[:] = x0
    t = time.perf_counter()
    planar.euler_run(x, g, A, 0.1, 600, False, ZERO_FLUX, 0.0, 0.0,
                     plan=(np.array([0, 128]), 256, True, 1))
    best = min(best, time.perf_counter() - t)
print(128 * 256 * 600 / best / 1e9)
"""


def side_by_side(reps) -> tuple[float, list[float]]:
    """What the ceiling assumes: the ideal float32 one-band step (half the 256^2 picture,
    one thread) in one process alone, then in one process per thread at once (G each)."""
    import subprocess

    code = _ONE_BAND.format(bench=str(Path(__file__).resolve().parent), reps=reps)
    env = dict(os.environ, NUMBA_NUM_THREADS="1")

    def start():
        return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                                text=True, env=env)

    alone = float(start().communicate()[0])
    procs = [start() for _ in range(numba.get_num_threads())]
    return alone, [float(p.communicate()[0]) for p in procs]


def chip_ceiling(chip, overrides, shape, name, reps) -> tuple[float, float]:
    """The same for a chip backend's picture kernel: its arguments taken from one
    backend.run, then the kernel alone on one band and one thread, times the threads;
    and the kernel alone on the whole picture as a run plans it (no per-run set-up)."""
    from cnnum.backends import analog as ba
    from cnnum.backends import fixed as bf

    backend = backends.get(chip, seed=0, overrides=overrides)
    module, attr = (bf, "fixed_run") if backend.kind == "fixed" else (ba, "analog_run")
    kernel, seen = getattr(module, attr), {}

    def recording(*args, **kwargs):
        seen["call"] = (args, kwargs)
        return kernel(*args, **kwargs)

    rng = np.random.default_rng(0)
    template = cnnum.Template(A=TEMPLATES[name], B=0.5, z=0.1, boundary="zero-flux",
                              model="fsr", name=name)
    setattr(module, attr, recording)
    try:
        backend.run(template, rng.uniform(-1, 1, shape), rng.uniform(-1, 1, shape),
                    t_end=300 * backend.default_dt)
    finally:
        setattr(module, attr, kernel)
    threads = numba.get_num_threads()
    h = shape[0] // threads

    def share(a):      # one thread's top rows of each per-cell array
        if isinstance(a, np.ndarray) and a.shape[-2:] == tuple(shape):
            return np.ascontiguousarray(a[..., :h, :])
        return a

    args, kwargs = seen["call"]
    whole_x0 = args[0].copy()

    def planned():
        args[0][:] = whole_x0
        kernel(*args, **kwargs)

    kernel_g = shape[0] * shape[1] * args[11] / best_of(planned, reps) / 1e9
    args = [share(a) for a in args]
    kwargs = {k: share(v) for k, v in kwargs.items()} | {
        "layout": (np.array([0, h]), 256, True)}
    x0, nsteps = args[0].copy(), args[11]

    def one_band():
        args[0][:] = x0
        kernel(*args, **kwargs)

    return h * shape[1] * nsteps / best_of(one_band, reps) / 1e9 * threads, kernel_g


def ceiling_verdicts(row) -> list[str]:
    """Which of a row's targets need more than its kernel's ceiling."""
    if "ceiling_G" not in row:
        return []
    need = {"x_plain": row.get("plain_numba_G"), "x_scipy": row.get("scipy_G"), "G": 1.0}
    out = []
    for key, want in row["targets"].items():
        if key in need and need[key]:
            g = want * need[key]
            out.append(f"{key} needs {g:.2f} G, the ceiling is {row['ceiling_G']:.2f} G: "
                       + ("within it" if g <= row["ceiling_G"] else "ABOVE it"))
    return out


def radius_row(reps, target):
    n = 256
    rng = np.random.default_rng(1)
    A5 = (rng.uniform(-0.08, 0.08, (5, 5))).astype(np.float32)
    A5[2, 2] = 1.1
    A3 = TEMPLATES["dense"].astype(np.float32)
    x0, g = _case(n, np.float32)
    x = x0.copy()
    nk = 1200

    def r1():
        x[:] = x0
        planar.euler_run(x, g, A3, DT, nk, False, ZERO_FLUX, 0.0, 0.0)

    def r2():
        x[:] = x0
        planar.euler_run(x, g, A5, DT, nk, False, ZERO_FLUX, 0.0, 0.0)

    b1, _, b2, _, _, _ = _time_pair(r1, r2, reps, target)
    return {"row": "ideal float32 5x5 vs 3x3 dense 256x256", "G": n * n * nk / b2 / 1e9,
            "G_3x3": n * n * nk / b1 / 1e9, "cost_ratio": b2 / b1,
            "per_tap_ratio": (b2 / 25) / (b1 / 9), "targets": {"per_tap_ratio_max": 1.0}}


HASH32 = {"analog.noise_generator": "hash32"}
QUIET = {"analog.noise": 0.0}


def chip_rows(reps, seconds):
    rows = []
    for chip, overrides, shape, name, target in (
            ("ace16k@3", None, (128, 128), "dense", 2.0),
            ("ace16k@3", HASH32, (128, 128), "dense", 2.0),
            ("ace16k@3", QUIET, (128, 128), "dense", None),     # what the noise costs
            ("castle12@1", None, (240, 320), "dense", 4.0),
            ("castle12@1", None, (240, 320), "EDGE", 4.0)):
        r = bench_case(chip, overrides, shape, name, target, reps, seconds)
        ceiling, kernel = chip_ceiling(chip, overrides, shape, name, reps)
        rows.append({"row": f"{r['chip']} {name} {shape[0]}x{shape[1]}", "G": r["chip_Gcs"],
                     "targets": {} if target is None else {"G": target},
                     "ceiling_G": ceiling, "kernel_G": kernel})
    return rows


def noise_costs(rows) -> dict:
    """What each generator's noise adds to a cell-step, from the three ace16k rows."""
    g = {("hash32" if "hash32" in r["row"] else "quiet" if "noise=0" in r["row"]
          else "splitmix64"): r["G"] for r in rows if r["row"].startswith("ace16k")}
    cost = {k: 1.0 / g[k] - 1.0 / g["quiet"] for k in ("splitmix64", "hash32")}
    return {"splitmix64_ns": cost["splitmix64"], "hash32_ns": cost["hash32"],
            "ratio": cost["splitmix64"] / cost["hash32"] if cost["hash32"] > 0 else float("nan")}


def verdicts(row) -> list[str]:
    out = []
    for key, want in row["targets"].items():
        if key.endswith("_max"):
            got = row[key[:-4]]
            out.append(f"{key[:-4]} {got:.2f} <= {want:g}: {'met' if got <= want else 'NOT met'}")
        else:
            got = row[key]
            out.append(f"{key} {got:.2f} >= {want:g}: {'met' if got >= want else 'NOT met'}")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    ap.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    args = ap.parse_args(argv)
    reps, target = (7, 0.02) if args.quick else (15, 0.03)
    load = os.getloadavg()[0]
    peak, rates = fma_peak()
    print(f"numba {numba.__version__}, {numba.get_num_threads()} threads, load {load:.2f}; "
          f"measured float32 FMA rate {peak / 1e9:.1f} G/s (sgemm "
          f"{rates['sgemm_1024'] / 1e9:.1f}, numba loop {rates['numba_loop'] / 1e9:.1f}): a 3x3 "
          f"cell-step (9 multiply-adds) could reach {peak / 9e9:.1f} G cell-steps/s")
    rows = ideal_rows(reps, target) + [radius_row(reps, target)] + chip_rows(reps, target)
    for row in rows[:2]:
        row["ceiling_G"] = ideal_ceiling(np.float32 if "float32" in row["row"] else np.float64,
                                         reps)
    for row in rows:
        if row["row"].startswith("ideal float32 3x3"):
            row["peak_fraction"] = row["G"] / (peak / 9e9)
        extra = f", {row['peak_fraction']:.0%} of the FMA peak" if "peak_fraction" in row else ""
        if "kernel_G" in row:
            extra += f" (the kernel alone, as a run plans it: {row['kernel_G']:.2f} G)"
        print(f"{row['row']}: {row['G']:.2f} G{extra}; " + "; ".join(verdicts(row)))
        for line in ceiling_verdicts(row):
            print(f"    {line}")
    alone, together = side_by_side(reps)
    print(f"the ceiling's assumption: the ideal float32 one-band step alone {alone:.2f} G, "
          f"{len(together)} processes at once " + " / ".join(f"{g:.2f}" for g in together)
          + " G each")
    noise = noise_costs(rows)
    print(f"the noise's cost per cell-step of an ace16k@3 run (its time less the noiseless "
          f"run's): splitmix64 {noise['splitmix64_ns']:.2f} ns, hash32 "
          f"{noise['hash32_ns']:.2f} ns ({noise['ratio']:.1f}x less)")
    result = {"load_before": load, "load_after": os.getloadavg()[0], "fma_per_s": peak,
              "fma_rates": rates, "rows": rows, "noise": noise,
              "side_by_side": {"alone_G": alone, "together_G": together}}
    print(f"load after {result['load_after']:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
