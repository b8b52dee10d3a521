"""Plant one-line bugs, one at a time, and see whether the tests that should catch each do.

    .venv/bin/python benchmarks/mutations.py              # every mutant (minutes each)
    .venv/bin/python benchmarks/mutations.py --list
    .venv/bin/python benchmarks/mutations.py --only ga-parents,sensor-offset

Each mutant is applied to a fresh copy of the working tree (tracked and untracked files
that git does not ignore, modification times kept), always at the same path with one
numba cache shared by all mutants: numba stamps each source by its time and size, so the
mutated file recompiles and the others load from the cache, but for a mutant in a kernel
file: it changes the kernels' source stamp, so every kernel recompiles
(``cnnum.kernels.config.clear_stale_caches``; without it, a kernel that calls the mutated
one from another file would run its cached, unmutated code). The tests named for the
mutant run there (default suite selection: slow tests stay deselected, as in CI). A mutant the
tests fail on is killed; one they pass is a hole in the specification. Not run by CI;
add a mutant whenever a bug is fixed, so the bug cannot come back unnoticed.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    name: str
    file: str
    old: str          # must occur exactly once in the file
    new: str
    tests: tuple      # pytest arguments, relative to the repository root
    why: str


MUTANTS = [
    Mutant("state-rounding-half-up", "cnnum/fixedpoint.py",
           "return np.rint(np.asarray(v, dtype=np.float64) * float(1 << frac_bits))",
           "return np.floor(np.asarray(v, dtype=np.float64) * float(1 << frac_bits) + 0.5)",
           ("tests/test_backend_fixed.py",), "half-to-even state rounding replaced by half-up"),
    Mutant("accumulator-truncates", "cnnum/kernels/smallnet.py",
           "v = (acc + half) >> shift", "v = acc >> shift",
           ("tests/test_closedloop_fixed_network.py",),
           "the network slot's accumulator shift ignores the rounding setting"),
    Mutant("ga-parents", "cnnum/evolve/ga.py",
           "crossover(rng, elite[i], elite[j], cfg.crossover_points)",
           "crossover(rng, population[i], population[j], cfg.crossover_points)",
           ("tests/test_evolve_ga.py",), "children bred from the population, not the elite"),
    Mutant("sensor-offset", "cnnum/robot/world.py",
           "return np.array([2.0 * (s[0] - lo) / span - 1.0 for s in states[:6]])",
           "return np.array([2.0 * (s[0] - lo) / span - 0.98 for s in states[:6]])",
           ("tests/test_motors.py", "tests/test_robot_episode.py"),
           "a 2 % offset in the sensor normalisation"),
    Mutant("servo-limit", "cnnum/robot/world.py",
           "gain, vmax, low, forces = self.sim.servo_gain, self.vmax, -self.vmax, self.forces",
           "gain, vmax, low, forces = self.sim.servo_gain, 2 * self.vmax, -2 * self.vmax, "
           "self.forces",
           ("tests/test_motors.py",), "the v2 motors' hard speed limit doubled"),
    Mutant("error-rate-zero", "cnnum/sweep/workloads.py",
           "rows.append(dict(case=name, error_rate=float(np.mean(errors)),",
           "rows.append(dict(case=name, error_rate=0.0,",
           ("tests/test_sweep.py",), "the template sweep's error_rate forced to 0"),
    Mutant("boundary-rule", "cnnum/kernels/smallnet.py",
           "i = tables[q][c, n]", "i = tables[src[t]][c, n]",
           ("tests/test_robot_tinycnn.py", "tests/test_machine_network.py"),
           "the small-network kernel reads a coupled layer through the source's boundary"),
    Mutant("reframe-skipped", "cnnum/network.py",
           "if s == d or _same(frames[s], b):", "if True:",
           ("tests/test_kernels_layered.py",),
           "cnnum.network reads a coupled layer through the source's boundary"),
    Mutant("rk4-weights", "cnnum/kernels/smallnet.py",
           "(k1[u] + 2.0 * k2[u] + 2.0 * k3[u]", "(k1[u] + 1.0 * k2[u] + 3.0 * k3[u]",
           ("tests/test_robot_tinycnn.py", "tests/test_time_semantics.py"),
           "RK4's stage weights wrong (still consistent to first order)"),
    Mutant("noise-per-step", "cnnum/backends/analog_network.py",
           "self.noise * np.sqrt(h)))", "self.noise * h))",
           ("tests/test_time_semantics.py",),
           "analog network noise scaled per step instead of per sqrt(tau)"),
    Mutant("dac-levels", "cnnum/kernels/analog_memory.py",
           "n = float(2 ** bits - 1)", "n = float(2 ** bits)",
           ("tests/test_backend_analog.py",), "the analog I/O grid has one level too many"),
    # added 2026-12-18
    Mutant("grid-negative-zero", "cnnum/kernels/fixed_grid.py",
           "q = np.rint(v * scale) + 0.0", "q = np.rint(v * scale)",
           ("tests/test_kernels_analog_memory.py",),
           "the compiled state grid keeps -0.0 where numpy's integer codes give +0.0"),
    Mutant("binary-set-grows", "cnnum/sweep/workloads.py",
           "if library.get(n).binary and library.origin(n) == standard]",
           "if library.get(n).binary]",
           ("tests/test_sweep_workloads.py",),
           "a sweep's 'binary' set follows every loaded library (recorded sweeps change)"),
    Mutant("guard-counts-own-threads", "cnnum/kernels/config.py",
           "return threads_to_use(threads, cpus, running - own())",
           "return threads_to_use(threads, cpus, running - 1)",
           ("tests/test_kernels_threads.py",),
           "the contention guard counts our own OpenMP workers as other processes"),
    Mutant("guard-verdict-kept-forever", "cnnum/kernels/config.py",
           "if kept is not None and now < kept[0]:", "if kept is not None:",
           ("tests/test_kernels_threads.py",),
           "the contention guard never looks at the machine again"),
    Mutant("analog-parts-key-without-b", "cnnum/backends/analog.py",
           "key = (template.radius, template.A.tobytes(), template.B.tobytes(),",
           "key = (template.radius, template.A.tobytes(),",
           ("tests/test_backend_analog.py",),
           "a remembered template's coefficients serve a template with another B"),
    Mutant("fold-key-without-bias", "cnnum/backends/fixed.py",
           "key = (A.shape, A.tobytes(), B.shape, B.tobytes(), float(z), float(h))",
           "key = (A.shape, A.tobytes(), B.shape, B.tobytes(), float(h))",
           ("tests/test_backend_fixed.py",),
           "a remembered folding serves a template with another bias"),
    Mutant("effective-shares-read-only-block", "cnnum/kernels/banding.py",
           "return hit[0], hit[1].copy()", "return hit[0], hit[1]",
           ("tests/test_first_run.py",),
           "a remembered read-only template block reaches the kernels (compiled twice)"),
    Mutant("invalid-ranking", "cnnum/evolve/evaluation.py",
           "float(sim.invalid_fitness) - (len(bad) - 1)", "float(sim.invalid_fitness)",
           ("tests/test_evolve_evaluation.py",),
           "more invalid walks no longer rank a genome lower"),
    Mutant("initial-state-seed", "cnnum/robot/episode.py",
           "self.sim.set_states(ctrl.x0(np.random.default_rng(seed)))",
           "self.sim.set_states(ctrl.x0(np.random.default_rng(seed + 1)))",
           ("tests/test_motors.py", "tests/test_bundled_controllers.py"),
           "the controller's initial states drawn from another seed"),
    Mutant("stored-g-truncates", "cnnum/fixedpoint.py",
           "half = (1 << (shift - 1)) if self.rounding == \"nearest\" and shift > 0 else 0",
           "half = 0",
           ("tests/test_backend_fixed.py", "tests/test_export_verilog.py"),
           "castle12 v3's stored g word ignores the rounding setting"),
    Mutant("stored-g-every-step-skipped", "cnnum/kernels/smallnet.py",
           "                                           gshift, ghalf, glo, ghi)\n",
           "                                           0, 0, -(1 << 62), 1 << 62)\n",
           ("tests/test_kernels_smallnet.py", "tests/test_export_verilog.py"),
           "a layer reading a layer keeps its g whole on castle12 v3"),
    # added 2026-12-22
    Mutant("flat-halo-offset", "cnnum/kernels/analog.py",
           "q = a + (shift + hh) * wp", "q = a + shift * wp",
           ("tests/test_backend_analog.py",),
           "the analog flat pass reads the per-cell arrays without their halo rows"),
    Mutant("hash32-unmixed", "cnnum/kernels/analog.py",
           "z = mix32(_U32(base ^ cell))", "z = _U32(base ^ cell)",
           ("tests/test_backend_analog.py",),
           "hash32 noise drawn from the counter itself, not its hash"),
    # added 2026-12-22, evening
    Mutant("tick-input-g-whole", "cnnum/kernels/smallnet.py",
           "g[c], clamped = _stored(g[c], gshift, ghalf, glo, ghi)", "clamped = 0",
           ("tests/test_kernels_smallnet.py", "tests/test_machine_plan.py"),
           "castle12's fused control tick keeps the input's g whole, not as the stored word"),
    # added 2026-12-22, morning (second session)
    Mutant("lane-sums-reversed", "cnnum/kernels/smallnet.py",
           "    for m in range(w.shape[0]):\n", "    for m in range(w.shape[0] - 1, -1, -1):\n",
           ("tests/test_time_semantics.py", "tests/test_kernels_smallnet.py"),
           "the small networks add a cell's taps last to first (equal to rounding only)"),
]


def copy_tree(dst: Path) -> None:
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.splitlines()
    for rel in files:
        src = ROOT / rel
        if src.is_file():
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst / rel)


WORK = Path(tempfile.gettempdir()) / "cnnum-mutants"


def run_mutant(m: Mutant, timeout: float) -> tuple[str, float]:
    tmp = WORK / "tree"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    try:
        copy_tree(tmp)
        path = tmp / m.file
        text = path.read_text()
        if text.count(m.old) != 1:
            return f"not applied ({text.count(m.old)} matches: update the mutant)", 0.0
        path.write_text(text.replace(m.old, m.new))
        env = {**os.environ, "PYTHONPATH": str(tmp), "NUMBA_CACHE_DIR": str(WORK / "numba")}
        t0 = time.perf_counter()
        try:
            r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p",
                                "no:cacheprovider", *m.tests], cwd=tmp, env=env,
                               capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return "timed out", time.perf_counter() - t0
        wall = time.perf_counter() - t0
        if r.returncode == 0:
            return "SURVIVED", wall
        if r.returncode == 1:
            return "killed", wall
        return f"killed (pytest exit {r.returncode}: errors, not failures)", wall
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--only", help="comma-separated mutant names")
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds per mutant")
    args = ap.parse_args(argv)
    chosen = MUTANTS
    if args.only:
        names = args.only.split(",")
        unknown = set(names) - {m.name for m in MUTANTS}
        if unknown:
            print(f"unknown mutants: {', '.join(sorted(unknown))}", file=sys.stderr)
            return 2
        chosen = [m for m in MUTANTS if m.name in names]
    if args.list:
        for m in chosen:
            print(f"{m.name:24} {m.file}: {m.why}")
        return 0
    killed = 0
    for m in chosen:
        verdict, wall = run_mutant(m, args.timeout)
        killed += verdict.startswith("killed")
        print(f"{m.name:24} {verdict:12} {wall:6.0f} s  {m.why}", flush=True)
    print(f"kill rate: {killed}/{len(chosen)}")
    return 0 if killed == len(chosen) else 1


if __name__ == "__main__":
    sys.exit(main())
