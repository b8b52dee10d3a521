"""Test vectors from the compiled program on the fixed-point chip: sensor codes in, actuator
codes out.

:class:`CodeBrain` is the brain ``cnnum walk PROG.cnnasm --chip C`` drives
(:class:`cnnum.compile.brain.ProgramBrain`: the compiled image on the CNN-UM machine, one
run to YIELD per tick), read as codes: the sensors as the machine's IN puts them on the
chip's grid (``io_in``), and after each tick the states of the layers that drive the joints
at the legs' cells, what the RTL's ``act_int``/``act_ext`` hold. :func:`record_walk` walks
the hexapod with it (the one physics loop, :func:`cnnum.robot.episode.walk`), so the
recorded walk is the program's walk.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ... import fixedpoint as fx
from .program import read_controller


class CodeBrain:
    """A compiled controller ``program`` (with its ``harness``) on a fixed-point
    ``backend``; ``seed``: of the initial states (default: the harness's)."""

    def __init__(self, program, harness, backend, seed: int | None = None):
        from ...compile.brain import ProgramBrain, ProgramController

        class OnBackend(ProgramController):
            def backend(self):
                return backend

        self.layout = read_controller(program)
        seed = harness.seed if seed is None else int(seed)
        self.brain = ProgramBrain(OnBackend(program, harness, backend.name), seed)
        self.backend = backend
        self.fmt = backend.format
        self.cells = harness.index
        self.needs_sensors = self.brain.needs_sensors
        (_, gi), (_, ge) = self.layout.drive
        self.gains = np.array([gi] * 6 + [ge] * 6, float)

    def codes(self, values) -> np.ndarray:
        return fx.to_fixed(np.asarray(values, float), self.fmt.Fs)

    def tick(self, sensors) -> np.ndarray:
        """One tick of the program: its joint targets, as ``cnnum walk`` gets them."""
        return self.brain.tick(sensors)

    def state_codes(self) -> np.ndarray:
        """The drive layers' states at the legs' cells (internal then external)."""
        slot = self.brain.machine.slots[self.layout.slot]
        out = [np.ravel(slot.output(layer))[self.cells] for layer, _ in self.layout.drive]
        return self.codes(np.concatenate(out))

    def tick_codes(self, sensor_codes) -> np.ndarray:
        """One control tick from sensor codes (LEGS order): the 12 actuator codes."""
        self.tick(fx.from_state(np.asarray(sensor_codes), self.fmt))
        return self.state_codes()

    def sensor_codes(self, sensors) -> np.ndarray:
        """Normalised joint angles on the chip's grid (``io_in``), as codes."""
        return self.codes(self.backend.io_in(np.asarray(sensors, float)))


@dataclass
class Vectors:
    sensors: list = field(default_factory=list)     # per tick: 6 codes
    actuators: list = field(default_factory=list)   # per tick: 12 codes
    distance: float | None = None
    reason: str = ""


def record_random(brain: CodeBrain, ticks: int, seed: int = 0,
                  full_range: bool = False) -> Vectors:
    """Random sensor codes through the program: the grid's [-1, 1] (its ends included), or
    with ``full_range`` every SB-bit code (beyond +-1 the chip's input clamps)."""
    rng = np.random.default_rng(seed)
    one = brain.fmt.one
    lo, hi = fx.signed_limits(brain.fmt.state_bits) if full_range else (-one, one)
    vec = Vectors()
    for _ in range(ticks):
        s = rng.integers(lo, hi + 1, 6)
        vec.sensors.append([int(v) for v in s])
        vec.actuators.append([int(v) for v in brain.tick_codes(s)])
    return vec


def record_walk(make_brain, sim, seed: int = 0, seconds: float | None = None) -> Vectors:
    """A closed-loop walk with the brain ``make_brain()`` builds (a :class:`CodeBrain`),
    every tick's codes recorded; the targets are the program's own."""
    from ...robot.episode import walk

    vec = Vectors()

    class Recording:
        def __init__(self, brain):
            self.brain = brain
            self.needs_sensors = brain.needs_sensors

        def tick(self, sensors):
            b = self.brain
            s = b.sensor_codes(np.zeros(6) if sensors is None else sensors)
            targets = b.tick(sensors)
            vec.sensors.append([int(v) for v in s])
            vec.actuators.append([int(v) for v in b.state_codes()])
            return targets

    r = walk(lambda robot: Recording(make_brain()), sim, seed, seconds=seconds)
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
