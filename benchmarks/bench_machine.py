"""Machine benchmark: one yield-to-yield control tick of a program running two coupled
6-cell networks (2x3 torus) for 4 Euler steps, next to calling the models directly.

    .venv/bin/python benchmarks/bench_machine.py [--ticks 20000] [--repeat 7] [--json out.json]

Rows (median and best microseconds per tick over repetitions; the load average is printed, since
the machine may be shared):
  machine tick      bind the sensor vector, run to the next YIELD (IN, NIN, NRUN, NOUT,
                    OUT, YIELD, JMP), read the motor vector: the robot controller's path
  small-net kernel  the ideal chip's small-network slot (cnnum.backends.ideal_network) called
                    directly: the machine's own overhead is the difference
  network direct    the same work with cnnum.network's simulator (set_input, advance,
                    output), the way the controller runs without the machine
  backend.run x2    the two networks as two separate backend.run transients of 4 steps
                    (what a program of plain RUN instructions would cost)
Target (issue 4): machine tick <= 30 us on the ideal backend.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cnnum import backends  # noqa: E402
from cnnum.isa import assemble  # noqa: E402
from cnnum.machine import Machine  # noqa: E402
from cnnum.network import Layer, Network  # noqa: E402

PROGRAM = """
.array 2 3
.dt 0.1
.port sensors in vector
.port motors out vector
.template CNN1
  A: [0 0.3 0, -0.2 1.2 0.4, 0 0.1 0]
  B: [0.1 0.2 0, 0.2 1 0.2, 0 -0.3 0.1]
  z: 0.1
  boundary: periodic
.end
.template CNN2
  A: [0.1 0 -0.2, 0 0.9 0, 0.3 0 0]
  B: [0 0.4 0, 0.3 0.8 -0.1, 0 0.2 0]
  z: -0.2
  boundary: periodic
.end
.network ctl
  cnn1: CNN1
  cnn2: CNN2 <- cnn1
.end
    LOADN s0, ctl
tick:
    IN      lam0, sensors
    NIN     s0, cnn1, lam0
    NRUN    s0, 0.4
    NOUT    lam1, s0, cnn2
    OUT     motors, lam1
    YIELD
    JMP     tick
"""


def per_tick(fn, ticks: int, repeat: int) -> tuple[float, float]:
    """(median, best) microseconds per tick over ``repeat`` runs of ``ticks`` ticks."""
    fn(200)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(ticks)
        times.append((time.perf_counter() - t0) / ticks * 1e6)
    return statistics.median(times), min(times)


def machine_ticks(chip: str):
    m = Machine(assemble(PROGRAM), chip)
    sensors = np.linspace(-0.9, 0.9, 6)

    def ticks(n):
        for _ in range(n):
            m.bind("sensors", sensors)
            m.run()
            m.output("motors")
    return ticks


def network_ticks():
    program = assemble(PROGRAM)
    t1, t2 = program.templates
    sim = Network([Layer("cnn1", t1), Layer("cnn2", t2, input="cnn1")]).simulator((2, 3))
    sensors = np.linspace(-0.9, 0.9, 6).reshape(2, 3)

    def ticks(n):
        for _ in range(n):
            sim.set_input("cnn1", sensors)
            sim.advance(steps=4, dt=0.1)
            sim.output("cnn2")
    return ticks


def kernel_ticks():
    from cnnum.backends.ideal_network import TinySlot

    program = assemble(PROGRAM)
    t1, t2 = program.templates
    net = TinySlot(Network([Layer("cnn1", t1), Layer("cnn2", t2, input="cnn1")]), (2, 3))
    sensors = np.linspace(-0.9, 0.9, 6)

    def ticks(n):
        for _ in range(n):
            net.set_input(0, sensors.reshape(2, 3))
            net.advance(4, 0.1)
            net.output(1).ravel()
    return ticks


def backend_ticks():
    program = assemble(PROGRAM)
    t1, t2 = program.templates
    backend = backends.get("ideal")
    sensors = np.linspace(-0.9, 0.9, 6).reshape(2, 3)
    x1, x2 = np.zeros((2, 3)), np.zeros((2, 3))

    def ticks(n):
        nonlocal x1, x2
        for _ in range(n):
            r1 = backend.run(t1, sensors, x1, t_end=0.4, dt=0.1)
            r2 = backend.run(t2, r1.output, x2, t_end=0.4, dt=0.1)
            x1, x2 = r1.state, r2.state
    return ticks


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--ticks", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--json", default=None)
    args = parser.parse_args(argv)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    rows = {
        "machine tick (ideal)": per_tick(machine_ticks("ideal"), args.ticks, args.repeat),
        "small-net kernel direct": per_tick(kernel_ticks(), args.ticks, args.repeat),
        "network direct (ideal)": per_tick(network_ticks(), args.ticks, args.repeat),
        "backend.run x2 (ideal)": per_tick(backend_ticks(), max(args.ticks // 20, 100),
                                           args.repeat),
    }
    print(f"load average {load:.2f}; 2 networks x 6 cells x 4 Euler steps per tick")
    print(f"  {'':<26} {'median':>8} {'best':>8}  (us per tick)")
    for name, (median, best) in rows.items():
        print(f"  {name:<26} {median:8.2f} {best:8.2f}")
    target = rows["machine tick (ideal)"][0] <= 30.0
    print(f"target machine tick <= 30 us: {'met' if target else 'NOT met'}")
    if args.json:
        Path(args.json).write_text(json.dumps({"load": load, "us_per_tick": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
