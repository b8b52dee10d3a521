"""The closed loop: a fresh world, a brain, the physics loop, the distance along an axis.

One physics loop (:func:`walk`) serves every brain. A brain is anything with the
:class:`Brain` protocol (sensors in, motor targets out): the controller's network on the
float fast path (:class:`DirectBrain`), the open-loop anchor gait, a compiled CNN-UM
program on a chip (:mod:`cnnum.compile.brain`), a controller in a chip's network slot.

``evaluate(genome, settings, seed)`` is the pure, picklable function optimisers and
executors use: it depends only on its arguments (PyBullet in a fresh world is
bit-deterministic), builds its own DIRECT client in the worker process, and returns a
plain dict with the physics settings recorded. A flipped robot or a NaN gives
``valid: False`` and ``fitness = invalid_fitness``, never an exception.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..tinynet import TinySimulator
from .config import Simulation
from .controller import Controller, integration
from .files import controller_from_data
from .world import Motors, axis_distance, build, physics_record, pose


class Brain(Protocol):
    """What the physics loop needs of a controller, wherever it runs."""

    #: whether tick() reads the normalised internal-joint angles (else it gets None)
    needs_sensors: bool

    def tick(self, sensors: np.ndarray | None) -> np.ndarray:
        """One control tick: normalised internal angles (LEGS order) in, 12 normalised
        joint targets (internal then external, LEGS order) out."""


class DirectBrain:
    """A controller's network on the float64 fast path (no chip), wired to a robot.

    Discrete-time controllers step their defining Euler map; continuous-time ones are
    integrated at ``dt`` (default: the controller's dt_tau or IDEAL_DT), see
    :func:`cnnum.robot.controller.integration`."""

    chip_time = 0.0

    def __init__(self, ctrl: Controller, control_hz: float, seed: int,
                 dt: float | None = None):
        self.ctrl = ctrl
        self.sim = TinySimulator(ctrl.network, ctrl.arrangement.shape)
        self.sim.set_states(ctrl.x0(np.random.default_rng(seed)))
        self.cells = ctrl.arrangement.index          # leg -> flat cell
        self.dt, self.steps = integration(ctrl, control_hz, dt=dt)
        # The ideal model is the continuous-time reference: RK4, converged at its step.
        self.method = "euler" if ctrl.time == "discrete" else "rk4"
        idx = ctrl.network.index
        self.sensor = None if ctrl.sensor_layer is None else idx[ctrl.sensor_layer]
        self.needs_sensors = self.sensor is not None
        (li, gi), (le, ge) = ctrl.drive["internal"], ctrl.drive["external"]
        self.out_layers = np.array([idx[li], idx[le]], np.int64)
        self.gains = np.array([gi, ge], float)
        self._none = np.zeros(len(self.cells))
        self._out = np.zeros(2 * len(self.cells))

    def tick(self, sensors: np.ndarray | None) -> np.ndarray:
        s = self._none if sensors is None else np.asarray(sensors, float)
        return self.sim.tick(s, -1 if self.sensor is None else self.sensor, self.cells,
                             self.out_layers, self.gains, self.dt, self.steps,
                             self._out, self.method).copy()


class OpenLoopBrain:
    """The open-loop anchor gait behind the Brain protocol (no sensors, no network)."""

    needs_sensors = False
    chip_time = 0.0

    def __init__(self, gait, control_hz: float, internal_range, external_range):
        self.gait = gait
        self.period = 1.0 / control_hz
        self.k = 0
        lo = np.array([internal_range[0]] * 6 + [external_range[0]] * 6)
        hi = np.array([internal_range[1]] * 6 + [external_range[1]] * 6)
        self.lo, self.span = lo, hi - lo
        self.mid = 0.5 * (external_range[0] + external_range[1])

    def tick(self, sensors=None) -> np.ndarray:
        a = self.gait.angles(self.k * self.period, self.mid)
        self.k += 1
        return 2.0 * (a - self.lo) / self.span - 1.0


def make_brain(ctrl, control_hz: float, seed: int, robot, dt: float | None = None):
    # An object that builds its own brain (a compiled CNN-UM program,
    # cnnum.compile.brain.ProgramController) says so with make_brain.
    if hasattr(ctrl, "make_brain"):
        return ctrl.make_brain(control_hz, seed, robot)
    if getattr(ctrl, "kind", None) == "openloop":
        return OpenLoopBrain(ctrl, control_hz, robot.internal_range, robot.external_range)
    return DirectBrain(ctrl, control_hz, seed, dt)


@dataclass
class Trace:
    """Optional per-tick record of a walk (for plots and the compiler's golden vectors)."""

    t: list
    sensors: list
    targets: list
    position: list


def run_episode(ctrl, sim: Simulation, seed: int = 0, *, seconds=None, dt=None,
                frame_every: int = 0, camera=None, trace: Trace | None = None) -> dict:
    """Walk ``ctrl`` (a Controller, OpenLoop or ProgramController) for ``seconds``
    (default ``sim.seconds``) after settling; returns the result."""
    return walk(lambda robot: make_brain(ctrl, sim.control_hz, seed, robot, dt), sim,
                seed, seconds=seconds, frame_every=frame_every, camera=camera, trace=trace)


def walk(brain_for, sim: Simulation, seed: int = 0, *, seconds=None, frame_every: int = 0,
         camera=None, trace: Trace | None = None) -> dict:
    """The physics loop: a fresh world, the neutral pose held for ``settle_s``, then the
    brain made by ``brain_for(robot)`` in closed loop for ``seconds``."""
    t0 = time.perf_counter()
    seconds = sim.seconds if seconds is None else float(seconds)
    robot = build(sim)
    motors = Motors(robot, sim)
    motors.command(motors.to_angles(np.zeros(12)))
    motors.step(int(round(sim.settle_s * sim.physics_hz)))
    start, up = pose(robot)
    brain = brain_for(robot)
    motors.record = True                # joint speeds of the measured walk only
    ticks = int(round(seconds * sim.control_hz))
    reason = ""
    frames = []
    pos = start
    for k in range(ticks):
        sensors = motors.normalised_internal() if brain.needs_sensors else None
        angles = motors.angles_list(brain.tick(sensors))
        if trace is not None:
            trace.t.append(k / sim.control_hz)
            trace.sensors.append(None if sensors is None else sensors.tolist())
            trace.targets.append(list(angles))
            trace.position.append(list(pos))
        motors.command(angles)
        motors.step(sim.control_every)
        pos, up = pose(robot)
        if not all(math.isfinite(v) for v in pos) or not math.isfinite(up):
            reason = f"NaN in the simulation at t={(k + 1) / sim.control_hz:.3f} s"
            break
        if up < sim.flip_up_z:
            reason = f"flipped over at t={(k + 1) / sim.control_hz:.3f} s"
            break
        if frame_every and k % frame_every == 0 and camera is not None:
            frames.append(camera(robot))
    distance = axis_distance(start, pos, sim.fitness_axis) if not reason else float("nan")
    valid = not reason and math.isfinite(distance)
    result = {
        "fitness": float(distance) if valid else float(sim.invalid_fitness),
        "distance": float(distance) if valid else None,
        "valid": bool(valid),
        "reason": reason,
        "seconds": seconds,
        "start": [float(v) for v in start],
        "end": [float(v) for v in pos] if valid else None,
        "seed": int(seed),
        **motors.speed_report(),
        "chip_time_s": float(getattr(brain, "chip_time", 0.0)),
        "physics": physics_record(sim),
        "wall_s": time.perf_counter() - t0,
    }
    if getattr(brain, "dt", None) is not None:
        result["dt_tau"] = float(brain.dt)
    if frames:
        result["frames"] = frames
    return result


def evaluate(genome, settings: dict, seed: int) -> dict:
    """Fitness of ``genome`` under ``settings``: the pure function every executor maps.

    ``settings`` = {"simulation": Simulation fields, "controller": controller data (the
    base controller), "evolve": "cnn1" | "cnn2" | null}. With "evolve" set, the genome's
    19 genes replace that CNN of the base controller."""
    from .controller import with_genes

    sim = Simulation(**settings["simulation"])
    ctrl = controller_from_data(settings["controller"])
    if settings.get("evolve"):
        ctrl = with_genes(ctrl, settings["evolve"], np.asarray(genome, float))
    try:
        return run_episode(ctrl, sim, seed)
    except FloatingPointError as exc:  # numpy set to raise by a caller: still a result
        return {"fitness": float(sim.invalid_fitness), "distance": None, "valid": False,
                "reason": f"floating-point error: {exc}", "seed": int(seed),
                "physics": physics_record(sim)}
