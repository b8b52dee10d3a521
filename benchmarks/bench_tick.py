"""One control tick of a bundled controller compiled to a CNN-UM program and run on the
machine, against the ideal controller's fused tick in the same process.

    python benchmarks/bench_tick.py [--chip castle12|ace16k|ace16k@3|...]

Per chip: the program brain's ``tick`` (sensors in, NIN/NRUN/NOUT/OUT through the chip's
converters and memories; as a tick plan where the chip offers one, and through the
general dispatch loop) on fixed sensor values; the reference is the ideal controller's
tick (``DirectBrain``: one compiled call). Best of 5 timings of 3,000 ticks each.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cnnum import backends, data  # noqa: E402
from cnnum.compile.brain import ProgramBrain, ProgramController  # noqa: E402
from cnnum.compile.compiler import CompileWarning, compile_controller  # noqa: E402
from cnnum.compile.harness import from_controller_file  # noqa: E402
from cnnum.compile.walk import BUNDLED  # noqa: E402
from cnnum.robot import load_controller_file  # noqa: E402
from cnnum.robot.episode import DirectBrain  # noqa: E402


def per_call(fn, n=3000) -> float:
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--chip", action="append", default=None)
    args = ap.parse_args(argv)
    sensors = np.linspace(-0.5, 0.5, 6)
    ideal = load_controller_file(data.path("sim", f"{BUNDLED['ideal']}.yaml"))
    direct = DirectBrain(ideal.controller, ideal.simulation.control_hz, 0)
    for chip in args.chip or ["castle12", "ace16k", "ace16k@3"]:
        cf = load_controller_file(data.path("sim", f"{BUNDLED[chip.split('@')[0]]}.yaml"))
        be = backends.get(chip, seed=0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", CompileWarning)
            c = compile_controller(cf, be, boundary="zero-flux" if be.kind == "analog" else None)
        pc = ProgramController(c.program, from_controller_file(cf), chip, 0)
        brain = pc.make_brain(cf.simulation.control_hz, 0)
        general = ProgramBrain(pc, 0, plan=False)     # every instruction dispatched
        for _ in range(50):
            brain.tick(sensors)
            general.tick(sensors)
        prog, ref = per_call(lambda b=brain: b.tick(sensors)), per_call(
            lambda: direct.tick(sensors))
        loop = per_call(lambda b=general: b.tick(sensors))
        # the network's advance alone, by the program's NRUN, as in a tick
        m = brain.machine
        s_index, tau = next(args for fn, args in m._ops if fn.__name__ == "op_nrun")
        kernel = per_call(lambda slot=m.slots[s_index], tau=tau: slot.advance(tau, None))
        planned = "tick plan" if m._plan is not None else "no plan"
        print(f"{chip:>10}: program tick {prog * 1e6:7.1f} us ({planned}; the general "
              f"loop {loop * 1e6:.1f} us), of which the network's advance "
              f"{kernel * 1e6:5.1f} us (the other instructions the rest); ideal fused tick "
              f"{ref * 1e6:5.1f} us ({prog / ref:.1f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
