"""What one template application costs besides its steps: the per-run fixed cost.

    python benchmarks/bench_run_cost.py [--quick] [--json out.json]

A CNN-UM program applies many templates for a few steps each, so the cost of a run that
is not its steps (checking and converting the pictures, folding the template, the chip's
per-cell coefficients, the input term, the band plan, buffers, the result) decides its
speed. For each backend and picture size this times ``backend.run`` of a dense 3x3
template for 1 and for 21 steps, alternately (best of repetitions; the load is printed),
and reports
- fixed: the 1-step run less one step (one step = (t21 - t1) / 20);
- share: fixed / t21, the part of a 21-step application that is not stepping;
- fixed / step: the fixed cost in steps of the same run (a ratio measured in one run,
  which the host's speed changes less than the times).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_core import TEMPLATES  # noqa: E402

import cnnum  # noqa: E402
from cnnum import backends  # noqa: E402

CHIPS = ("ideal", "castle12@1", "ace16k@3", "ace16k@4")
SIZES = (64, 128)


def measure(chip, n, reps):
    backend = backends.get(chip, seed=0)
    rng = np.random.default_rng(1)
    template = cnnum.Template(A=TEMPLATES["dense"], B=0.5, z=0.1, boundary="zero-flux",
                              model="fsr", name="dense")
    u, x0 = rng.uniform(-1, 1, (n, n)), rng.uniform(-1, 1, (n, n))
    dt = backend.default_dt
    for steps in (1, 21):
        backend.run(template, u, x0, t_end=steps * dt)        # compile / warm up
    best = {1: float("inf"), 21: float("inf")}
    for _ in range(reps):
        for steps in (1, 21):
            t = time.perf_counter()
            backend.run(template, u, x0, t_end=steps * dt)
            best[steps] = min(best[steps], time.perf_counter() - t)
    step = (best[21] - best[1]) / 20
    fixed = best[1] - step
    return {"chip": chip, "size": n, "t1_ms": best[1] * 1e3, "t21_ms": best[21] * 1e3,
            "step_ms": step * 1e3, "fixed_ms": fixed * 1e3, "share": fixed / best[21],
            "fixed_in_steps": fixed / step if step > 0 else float("nan")}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    ap.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    args = ap.parse_args(argv)
    reps = 15 if args.quick else 60
    load = os.getloadavg()[0]
    print(f"load {load:.2f}; best of {reps}; fixed = a 1-step run less one step")
    rows = [measure(chip, n, reps) for chip in CHIPS for n in SIZES]
    for r in rows:
        print(f"{r['chip']:11s} {r['size']:4d}^2: fixed {r['fixed_ms']:.3f} ms "
              f"({r['share']:.0%} of a 21-step run, {r['fixed_in_steps']:.1f} steps); "
              f"1 step {r['t1_ms']:.3f} ms, 21 steps {r['t21_ms']:.3f} ms")
    print(f"load after {os.getloadavg()[0]:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"load": load, "rows": rows}, indent=2))
    return rows


if __name__ == "__main__":
    main()
