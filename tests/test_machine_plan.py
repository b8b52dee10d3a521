"""The tick plan (cnnum.machine.plan) gives the general dispatch loop's results bit for bit.

Two brains of the same compiled controller on the same chip instance, one ticking through
the plan and one through the general loop (the reference), fed the same sensors (in and
out of range, so the converters clip): every tick's targets, and after the run every LAM
(values and write time), the chip time, the instruction count, the counters of the chip's
noise streams and the network slot's whole state are equal (``np.array_equal``, ``==``).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from cnnum import backends, data
from cnnum.compile.brain import ProgramBrain, ProgramController
from cnnum.compile.compiler import CompileWarning, compile_controller
from cnnum.compile.harness import from_controller_file
from cnnum.errors import MachineError
from cnnum.robot import load_controller_file

# (chip, controller evolved for it or another, whether the chip offers a chain)
CASES = [("castle12", "castle12", True), ("castle12@2", "castle12", True),
         ("ace16k", "ace16k", True), ("ace4k", "ace16k", True), ("ace16k", "ideal", True),
         ("castle12", "ideal", True), ("ace16k@3", "ace16k", False),
         ("ideal", "ideal", False)]


def controller(chip, evolved_for, overrides=None, seed=0):
    cf = load_controller_file(data.path("sim", f"evolved_{evolved_for}_v2.yaml"))
    be = backends.get(chip, seed=seed, overrides=overrides)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CompileWarning)
        c = compile_controller(cf, be, boundary="zero-flux" if be.kind == "analog" else None)
    return ProgramController(c.program, from_controller_file(cf), chip, seed, overrides), cf


def slot_state(brain):
    inner = brain.machine.slots[0].inner
    return {k: v for k, v in vars(inner).items()
            if isinstance(v, (np.ndarray, int, float)) and not isinstance(v, bool)}


def lam_state(brain):
    out = []
    for lam in brain.machine.lams:
        if lam is None:
            out.append(None)
        elif isinstance(lam, np.ndarray):
            out.append((lam,))
        else:
            out.append((lam.values, lam.written_at))
    return out


def run_pair(pc, ticks, rng):
    planned, general = ProgramBrain(pc, 3), ProgramBrain(pc, 3, plan=False)
    for k in range(ticks):
        s = rng.uniform(-1.3, 1.3, 6)
        a, b = planned.tick(s), general.tick(s)
        assert np.array_equal(a, b), f"tick {k}: {a} != {b}"
    return planned, general


@pytest.mark.parametrize("chip,evolved_for,chained", CASES)
def test_the_plan_equals_the_general_loop(chip, evolved_for, chained):
    pc, _ = controller(chip, evolved_for)
    planned, general = run_pair(pc, 400, np.random.default_rng(len(chip)))
    m, r = planned.machine, general.machine
    assert (m._plan is not None) == chained
    assert m.chip_time == r.chip_time and m.executed == r.executed and m.pc == r.pc
    for x, y in zip(lam_state(planned), lam_state(general), strict=True):
        assert (x is None) == (y is None)
        if x is not None:
            assert all(np.array_equal(p, q) for p, q in zip(x, y, strict=True))
    assert vars(m.backend).get("writes") == vars(r.backend).get("writes")
    assert vars(m.backend).get("runs") == vars(r.backend).get("runs")
    ours, theirs = slot_state(planned), slot_state(general)
    assert ours.keys() == theirs.keys()
    for key in ours:
        assert np.array_equal(ours[key], theirs[key]), key
    assert m.outputs.keys() == r.outputs.keys()
    for port in m.outputs:
        assert np.array_equal(m.outputs[port], r.outputs[port]), port
    assert m.slots[0].last_steps == r.slots[0].last_steps


def test_other_chip_instances_and_formats():
    rng = np.random.default_rng(5)
    for chip, overrides, seed in (("ace16k", {"analog.weight_mismatch": 0.2}, 4),
                                  ("castle12", {"fixed.state_bits": 8}, 0),
                                  ("ace16k", {"analog.lam_decay_per_s": 1e4}, 2)):
        pc, _ = controller(chip, chip.split("@")[0], overrides, seed)
        planned, general = run_pair(pc, 150, rng)
        assert planned.machine._plan is not None
        assert planned.machine.chip_time == general.machine.chip_time


def test_saturations_counted_as_the_general_loop_counts_them_and_strict_has_no_plan():
    """A 14-bit accumulator saturates on most ticks: the plan counts what the general loop
    counts. In strict mode a saturation is an error that names its instruction, so a
    strict chip offers no chain and the general loop runs (and locates it)."""
    pc, _ = controller("castle12", "castle12", {"fixed.acc_bits": 14})
    planned, general = run_pair(pc, 100, np.random.default_rng(9))
    assert planned.machine._plan is not None
    ours, theirs = (b.machine.slots[0].inner.sat.counts for b in (planned, general))
    assert ours == theirs and ours["accumulator"] > 0
    slot = planned.machine.slots[0].inner
    strict_chip = backends.get("castle12", overrides={"fixed.strict": True})
    assert strict_chip.controller_chain(slot, slot.shape, 0, [1]) is None
    assert planned.machine.backend.controller_chain(slot, slot.shape, 0, [1]) is not None
    strict = ProgramController(pc.program, pc.harness, "castle12", 0,      # the compiler's
                               {"fixed.acc_bits": 14, "fixed.strict": True})  # check is strict
    brain = ProgramBrain(strict, 3)
    with pytest.raises(MachineError, match=r"at \d+ \(NRUN .*accumulator saturation"):
        for _ in range(3):
            brain.tick(np.zeros(6))
    assert brain.machine._plan is None


def test_without_a_plan_where_the_run_needs_the_general_loop():
    pc, _ = controller("ace16k", "ace16k")
    brain = ProgramBrain(pc, 0)
    brain.tick(np.zeros(6))
    m = brain.machine
    assert m._plan is not None and m._plan.usable()
    m.max_chip_time = 1.0                        # a budget: charged per instruction
    assert not m._plan.usable()
    m.max_chip_time = None
    m.bind("sensors", np.zeros(5))               # the wrong size: the general fault
    assert not m._plan.usable()
    with pytest.raises(MachineError, match="5 values for an array of 2x3 cells"):
        m.run()


def test_a_walk_on_the_plan_is_the_walk_on_the_general_loop(monkeypatch):
    from cnnum.compile import brain as brain_module
    from cnnum.compile.walk import walk_program

    pc, _ = controller("ace16k", "ace16k")
    planned = walk_program(pc, seconds=3.0)
    assert pc.brains[0].machine._plan is not None
    real = brain_module.ProgramBrain.__init__
    monkeypatch.setattr(brain_module.ProgramBrain, "__init__",
                        lambda self, pc, seed, plan=True: real(self, pc, seed, plan=False))
    reference = walk_program(pc, seconds=3.0)
    assert pc.brains[0].machine._plan is None
    assert planned["distance"] == reference["distance"]
    assert planned["chip_time_s"] == reference["chip_time_s"]
    assert planned["joint_speed_max"] == reference["joint_speed_max"]
