"""A compiled program as the hexapod's brain: one machine run to YIELD per control tick.

:class:`ProgramController` stands where a :class:`~cnnum.robot.controller.Controller`
goes in :func:`cnnum.robot.episode.run_episode` (the episode asks it for its brain). Each
brain is a fresh :class:`~cnnum.machine.Machine` on a fresh chip instance (``chip``,
``chip_seed``, ``overrides``), so two walks with the same arguments are the same walk.
Per tick the host scatters the six normalised internal-joint angles into the array's
cells (the harness's leg -> cell map), binds them to the ``sensors`` port and runs the
program to its YIELD; the machine's IN passes them through the chip's input quantisation
(``io_in``), its OUT the targets through the output quantisation (``io_out``); the host
gathers the ``internal`` and ``external`` ports back into LEGS order. From the second
tick on, the machine runs the loop as a tick plan where the chip offers one
(:mod:`cnnum.machine.plan`: the same results, bit for bit).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import backends
from ..errors import MachineError
from ..machine import Machine
from .harness import Harness


@dataclass
class ProgramController:
    program: object                   # an assembled Program
    harness: Harness
    chip: object = "ideal"            # a chip name, profile path or Profile (not a Backend)
    chip_seed: int = 0
    overrides: dict | list | None = None
    kind: str = "program"
    brains: list = field(default_factory=list, repr=False)  # the latest brain

    def backend(self):
        return backends.get(self.chip, seed=self.chip_seed, overrides=self.overrides or None)

    def make_brain(self, control_hz: float, seed: int, robot=None) -> ProgramBrain:
        want = self.harness.sim().control_hz
        if abs(control_hz - want) > 1e-9 * want:
            raise MachineError(f"the program was compiled for {want:g} Hz control, the walk "
                               f"runs at {control_hz:g} Hz: recompile it")
        brain = ProgramBrain(self, seed)
        self.brains[:] = [brain]
        return brain


class ProgramBrain:
    def __init__(self, pc: ProgramController, seed: int, plan: bool = True):
        h = pc.harness
        self.plan = plan        # False: every tick through the general dispatch loop
        self.machine = m = Machine(pc.program, pc.backend())
        self.cells = h.index
        n = h.shape[0] * h.shape[1]
        x0 = h.x0(np.random.default_rng(seed))
        for q, name in enumerate(h.layers):
            m.bind(f"x0_{name}", x0[q])
        self.sensor = h.sensor_layer
        self.needs_sensors = self.sensor is not None
        self.dt = pc.program.dt
        self._vec = np.zeros(n)
        self._out = np.zeros(2 * len(self.cells))
        self.ticks = 0

    def tick(self, sensors) -> np.ndarray:
        m = self.machine
        if self.sensor is not None:
            self._vec[self.cells] = sensors
            m.bind("sensors", self._vec)
        if m.run() != "yield":
            raise MachineError("the program halted instead of yielding a control tick")
        k = len(self.cells)
        self._out[:k] = m.outputs["internal"][self.cells]
        self._out[k:] = m.outputs["external"][self.cells]
        self.ticks += 1
        if self.ticks == 1:
            self.after_first_tick = m.chip_time   # start-up (LOADN, initial states) + 1 tick
            if self.plan:
                m.plan_ticks()      # the loop as one call per tick, where the chip can
        return self._out.copy()

    @property
    def chip_time(self) -> float:
        """Chip seconds used so far (the machine's timing model)."""
        return self.machine.chip_time

    @property
    def chip_time_per_tick(self) -> float:
        """Chip seconds of one steady-state tick (timing model), after the start-up."""
        if self.ticks < 2:
            return float("nan")
        return (self.machine.chip_time - self.after_first_tick) / (self.ticks - 1)


def load_program(path, chip="ideal", harness=None, *, chip_seed: int = 0,
                 overrides=None) -> ProgramController:
    """A ProgramController for a ``.cnnasm`` (assembled for ``chip``) or ``.cnnb`` file;
    ``harness``: a Harness or a path (default: the ``.cnnasm`` file's own header)."""
    from pathlib import Path

    from ..isa import assemble
    from ..machine.core import load_program as read
    from . import harness as hmod

    path = Path(path)
    backend = backends.get(chip, seed=chip_seed, overrides=overrides or None)
    if path.suffix == ".cnnasm":
        text = path.read_text()
        program = assemble(text, file=str(path), chip=backend)
    else:
        program = read(path)
        if harness is None:
            raise MachineError(f"{path}: a program image keeps no comments, so no hexapod "
                               "harness: pass --harness PROG.cnnasm (or the controller YAML)")
    if harness is None:
        harness = hmod.parse(text, str(path))
    elif not isinstance(harness, Harness):
        harness = hmod.load(harness)
    return ProgramController(program, harness, chip, chip_seed, overrides)
