"""The contention guard in a loop of runs, as a user's script makes them: the default guard
(other processes' runnable tasks only), no guard (CNNUM_LOAD_CHECK=0), and the guard
before 2026-12-18 (which counted our own spinning OpenMP workers as other processes).

    python benchmarks/bench_guard.py [--rounds 3]

Ideal chip, float32, dense 3x3, 256x256, eight runs of 1,000 steps per timing; the three
configurations alternate in each round, so they see the same load. G cell-steps/s.
Then what one look at the machine costs (config.LoadGuard with its verdicts never kept,
so each call reads /proc) against a kept verdict, best of repeated loops of calls.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import cnnum  # noqa: E402
from cnnum import backends  # noqa: E402
from cnnum.kernels import config, planar  # noqa: E402

DENSE = [[0.15, -0.2, 0.1], [0.25, 1.2, -0.1], [0.05, 0.3, -0.15]]


def old_guard(threads: int) -> int:
    return config.threads_to_use(threads, len(os.sched_getaffinity(0)),
                                 config.running_tasks() - 1)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    t = cnnum.Template(A=DENSE, B=0.5, z=0.1, boundary="zero-flux", model="fsr")
    rng = np.random.default_rng(0)
    u, x0 = rng.uniform(-1, 1, (256, 256)), rng.uniform(-1, 1, (256, 256))
    be = backends.get("ideal", overrides={"ideal.dtype": "float32"})
    be.run(t, u, x0, t_end=1.0, dt=0.1)                       # compile

    def loop(n=8):
        t0 = time.perf_counter()
        for _ in range(n):
            be.run(t, u, x0, t_end=100.0, dt=0.1)
        return 256 * 256 * 1000 * n / (time.perf_counter() - t0) / 1e9

    guard, res = planar._free_threads, {}
    for _ in range(args.rounds):
        for mode in ("default", "no guard", "old guard"):
            os.environ.pop("CNNUM_LOAD_CHECK", None)
            planar._free_threads = guard
            if mode == "no guard":
                os.environ["CNNUM_LOAD_CHECK"] = "0"
            if mode == "old guard":
                planar._free_threads = old_guard
            res.setdefault(mode, []).append(loop())
    os.environ.pop("CNNUM_LOAD_CHECK", None)
    planar._free_threads = guard
    print(f"load {os.getloadavg()[0]:.2f}")
    for mode, v in res.items():
        print(f"{mode:>10}: " + " ".join(f"{x:.2f}" for x in v) + " G cell-steps/s (best "
              f"{max(v):.2f}, {max(v) / max(res['no guard']):.2f} of no guard)")
    looking, kept = config.LoadGuard(seconds=0.0), config.LoadGuard()
    costs = {}
    for name, guard_fn in (("a look at /proc", looking), ("a kept verdict", kept)):
        best = float("inf")
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(200):
                guard_fn(2)
            best = min(best, (time.perf_counter() - t0) / 200)
        costs[name] = best
    print(f"one guard call: a look at /proc {costs['a look at /proc'] * 1e6:.0f} us "
          f"(its verdict {looking(2)} of 2 threads), a kept verdict "
          f"{costs['a kept verdict'] * 1e6:.2f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
