"""Speed of one 20 s hexapod evaluation at 240 Hz physics, and the controller's share.

    .venv/bin/python benchmarks/bench_robot.py [--repeat 5] [--controller FILE] [--chip C]

Measures in the same process, interleaved: (1) bare physics, a fresh world, settling and
the same number of physics steps with fixed motor targets (the motors' own loop
included: v2 motors run their servo loop every physics step); (2) the recorded targets
of the walk on ``--chip`` replayed (the same physics, no sensors, no controller); (3) a full
evaluation with the controller in the loop on ``--chip`` (default: the chip the
controller was evolved for): sensors, the network (ideal: the RK4 fast path; other
chips: the compiled CNN-UM program on the machine), 12 motor commands per tick.
Targets: (3) <= 0.6 s on ideal, <= 1.0 s on ace16k, on one core; the controller's share
under 15 %: (3)/(1) - 1 as the issue measures it, and (3)/(2) - 1, the stricter measure
(standing still costs the engine more contacts than walking: (1) > (2) for a walk). Also times
the tiny-network fast path against cnnum.network.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cnnum import data  # noqa: E402
from cnnum.robot import Simulation, load_controller_file, run_episode  # noqa: E402
from cnnum.robot.episode import DirectBrain as Brain  # noqa: E402
from cnnum.robot.episode import Trace
from cnnum.robot.world import Motors, build  # noqa: E402


def bare(sim: Simulation) -> float:
    t0 = time.perf_counter()
    robot = build(sim)
    motors = Motors(robot, sim)
    motors.command(motors.to_angles(np.zeros(12)))
    motors.step(int(round(sim.settle_s * sim.physics_hz)))
    motors.record = True
    motors.step(int(round(sim.seconds * sim.control_hz)) * sim.control_every)
    return time.perf_counter() - t0


def replay(sim: Simulation, targets) -> float:
    """The controller's walk again, its recorded joint targets replayed open-loop: the
    same physics (bit-identical trajectory) and motor commands, no sensors and no CNN."""
    t0 = time.perf_counter()
    robot = build(sim)
    motors = Motors(robot, sim)
    motors.command(motors.to_angles(np.zeros(12)))
    motors.step(int(round(sim.settle_s * sim.physics_hz)))
    motors.record = True
    for angles in targets:
        motors.command(angles)
        motors.step(sim.control_every)
    return time.perf_counter() - t0


def full(path, chip, seed, trace=None) -> tuple[float, float]:
    from cnnum.compile.walk import walk_controller_file

    t0 = time.perf_counter()
    r = walk_controller_file(path, chip=chip, episode_seed=seed, trace=trace)
    return time.perf_counter() - t0, r["fitness"]


def tick_cost(ctrl, sim, n=2000) -> tuple[float, float]:
    from cnnum.network import Network  # noqa: F401

    brain = Brain(ctrl, sim.control_hz, 0)
    sensors = np.zeros(6)
    t0 = time.perf_counter()
    for _ in range(n):
        brain.tick(sensors)
    fast = (time.perf_counter() - t0) / n
    net_sim = ctrl.network.simulator(ctrl.arrangement.shape)
    net_sim._checked_dt[(brain.dt, brain.method)] = True  # the controller is defined at its dt
    u = np.zeros(ctrl.arrangement.shape)
    t0 = time.perf_counter()
    for k in range(n + 1):
        if k == 1:                                          # k = 0 warms up (compilation)
            t0 = time.perf_counter()
        if ctrl.sensor_layer:
            net_sim.set_input(ctrl.sensor_layer, u)
        net_sim.advance(steps=brain.steps, dt=brain.dt, method=brain.method)
        net_sim.output(ctrl.drive["internal"][0])
        net_sim.output(ctrl.drive["external"][0])
    return fast, (time.perf_counter() - t0) / n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    default = data.path("sim", "evolved_ideal_v2.yaml")
    if not default.is_file():
        default = data.path("sim", "cpg_v2.yaml")
    ap.add_argument("--controller", default=str(default))
    ap.add_argument("--chip", default=None, help="chip to walk on (default: the one the "
                    "controller was evolved for, else ideal)")
    args = ap.parse_args(argv)
    f = load_controller_file(args.controller)
    chip = args.chip or (f.chip or {}).get("name") or "ideal"
    sim = f.simulation
    ref = run_episode(f.controller, sim, f.seed)                 # warm-up
    trace = Trace([], [], [], [])
    full(args.controller, chip, f.seed, trace)     # warm-up on the chip, and its targets
    bares, replays, fulls = [], [], []
    for _ in range(args.repeat):
        bares.append(bare(sim))
        replays.append(replay(sim, trace.targets))
        w, fit = full(args.controller, chip, f.seed)
        fulls.append(w)
    if chip == "ideal":
        assert fit == ref["fitness"]
    b, rp, fl = min(bares), min(replays), min(fulls)
    ticks = tick_cost(f.controller, sim) if f.controller.kind != "openloop" else None
    target = {"ideal": 0.6, "ace16k": 1.0}.get(chip.split("@")[0])
    print(f"controller {args.controller} ({f.controller.kind}, {f.controller.time} time) on "
          f"chip {chip}, {sim.seconds:g} s at {sim.physics_hz:g} Hz physics, "
          f"{sim.control_hz:g} Hz control, motors {sim.motors}; fitness {fit:.4f}")
    print(f"bare physics : min {b:.3f} s  median {statistics.median(bares):.3f} s")
    print(f"evaluation   : min {fl:.3f} s  median {statistics.median(fulls):.3f} s"
          + (f" (target <= {target:.3f})" if target else ""))
    print(f"replayed targets (same physics, same motor commands, no sensors/CNN): min "
          f"{rp:.3f} s  median {statistics.median(replays):.3f} s")
    med = statistics.median
    # Standing still costs the engine more contacts than walking, so bare physics is the
    # lenient reference (the issue's); the same walk replayed is the strict one.
    print(f"evaluation over bare physics (the issue's measure): {100 * (fl / b - 1):.1f} % "
          f"(min/min), {100 * (med(fulls) / med(bares) - 1):.1f} % (median/median); "
          f"target < 15 %")
    print(f"controller's share (sensors + network + chip) over the replay of the same walk "
          f"(strict): {100 * (fl / rp - 1):.1f} % (min/min), "
          f"{100 * (med(fulls) / med(replays) - 1):.1f} % (median/median); target < 15 %")
    if ticks:
        print(f"control tick : fast path {ticks[0] * 1e6:.1f} us, cnnum.network "
              f"{ticks[1] * 1e6:.1f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
