"""Test vectors from the Python fixed-point backend: sensor codes in, actuator codes out.

:class:`SlotBrain` runs a controller's network the way the CNN-UM machine runs a network
slot (:func:`cnnum.machine.networks.network_slot` on a :class:`~cnnum.machine.Machine` for
the chip: a fast ``network_simulator`` when the backend offers one, otherwise every layer
through ``backend.run`` one Euler step at a time), with the sensors put on the chip's grid
by the backend's ``io_in``. :func:`record_walk` drives it in closed loop on the hexapod
(the loop of :func:`cnnum.robot.episode.run_episode`) and records every tick's codes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ... import fixedpoint as fx
from ...isa.image import NetworkSpec, Program
from ...machine import Machine
from ...machine.networks import network_slot


class SlotBrain:
    """A controller's network in a fixed-point chip's network slot; codes in, codes out."""

    def __init__(self, ctrl, backend, control_hz: float, seed: int = 0):
        self.ctrl = ctrl
        net = ctrl.network
        self.fmt = backend.format
        self.dt = float(ctrl.dt(control_hz))
        self.steps = int(ctrl.euler_steps)
        spec = NetworkSpec("controller", tuple(
            (lay.name, q, None if lay.input is None else net.index[lay.input])
            for q, lay in enumerate(net.layers)))
        program = Program(templates=[lay.template for lay in net.layers], networks=[spec],
                          array=tuple(ctrl.arrangement.shape), dt=self.dt, target="any")
        self.machine = Machine(program, chip=backend)
        self.backend = self.machine.backend
        self.slot = network_slot(self.machine, spec)
        self.shape = tuple(ctrl.arrangement.shape)
        self.cells = ctrl.arrangement.index
        x0 = ctrl.x0(np.random.default_rng(seed))
        for q in range(len(net.layers)):
            self.slot.set_state(q, self.backend.io_in(x0[q]).reshape(self.shape))
        idx = net.index
        self.sensor = None if ctrl.sensor_layer is None else idx[ctrl.sensor_layer]
        (li, gi), (le, ge) = ctrl.drive["internal"], ctrl.drive["external"]
        self.out_layers = (idx[li], idx[le])
        self.gains = np.array([gi] * 6 + [ge] * 6, float)

    def codes(self, values) -> np.ndarray:
        return fx.to_fixed(np.asarray(values, float), self.fmt.Fs)

    def tick_codes(self, sensor_codes) -> np.ndarray:
        """One control tick from sensor codes (LEGS order): the 12 actuator codes (internal
        then external joints, LEGS order)."""
        if self.sensor is not None:
            u = np.zeros(self.shape[0] * self.shape[1])
            u[self.cells] = fx.from_state(sensor_codes, self.fmt)
            self.slot.set_input(self.sensor, u.reshape(self.shape))
        self.slot.advance(self.steps * self.dt)
        out = [np.ravel(self.slot.output(q))[self.cells] for q in self.out_layers]
        return self.codes(np.concatenate(out))

    def sensor_codes(self, sensors) -> np.ndarray:
        """Normalised joint angles on the chip's grid (``io_in``), as codes."""
        return self.codes(self.backend.io_in(np.asarray(sensors, float)))


@dataclass
class Vectors:
    sensors: list = field(default_factory=list)     # per tick: 6 codes
    actuators: list = field(default_factory=list)   # per tick: 12 codes
    distance: float | None = None
    reason: str = ""


def record_random(brain: SlotBrain, ticks: int, seed: int = 0) -> Vectors:
    """Random sensor codes (the whole grid, +-1 included) through the slot."""
    rng = np.random.default_rng(seed)
    one = brain.fmt.one
    vec = Vectors()
    for _ in range(ticks):
        s = rng.integers(-one, one + 1, 6)
        vec.sensors.append([int(v) for v in s])
        vec.actuators.append([int(v) for v in brain.tick_codes(s)])
    return vec


def record_walk(ctrl, sim, backend, seed: int = 0, seconds: float | None = None) -> Vectors:
    """A closed-loop walk with the fixed-point brain (the one physics loop,
    :func:`cnnum.robot.episode.walk`), every tick's codes recorded."""
    from ...robot.episode import walk

    vec = Vectors()

    class Recording:
        def __init__(self, brain):
            self.brain = brain
            self.needs_sensors = brain.sensor is not None

        def tick(self, sensors):
            b = self.brain
            s = b.sensor_codes(np.zeros(6) if sensors is None else sensors)
            a = b.tick_codes(s)
            vec.sensors.append([int(v) for v in s])
            vec.actuators.append([int(v) for v in a])
            return b.gains * fx.from_state(a, b.fmt)

    r = walk(lambda robot: Recording(SlotBrain(ctrl, backend, sim.control_hz, seed)), sim,
             seed, seconds=seconds)
    if r["valid"]:
        vec.distance = float(r["distance"])
    else:
        vec.reason = f"stopped: {r['reason']}"
    return vec


def memh_lines(rows, bits: int, order_low_first=True) -> str:
    """One hex word per row, rows[i][0] in the lowest ``bits`` bits."""
    width = (bits * len(rows[0]) + 3) // 4 if rows else 1
    out = []
    mask = (1 << bits) - 1
    for row in rows:
        word = 0
        for i, v in enumerate(row):
            word |= (int(v) & mask) << (i * bits)
        out.append(f"{word:0{width}x}")
    return "\n".join(out) + "\n"
