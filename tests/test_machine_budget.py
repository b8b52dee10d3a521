"""A chip-time budget stops a running transient on every chip (the ideal one has a
nominal timing model for that), and changes nothing of a run that stays within it."""

import time

import numpy as np
import pytest

from cnnum import backends
from cnnum.errors import BudgetError, MachineError
from cnnum.isa import assemble
from cnnum.machine import Machine

CHIPS = ["ideal", "castle12", "ace16k"]
RNG = np.random.default_rng(3)
PICTURE = np.where(RNG.random((16, 16)) > 0.5, 1.0, -1.0)

# A transient of 5e9 steps on the ideal chip (1e6 tau at dt 2e-4): it must not run to
# its end under a budget.
ENDLESS = """.array 16 16
.dt {dt}
.import EDGE
.port cam in picture
    IN    lam0, cam
    LOADT s0, EDGE
    RUN   s0, lam0, 0, lam1, 1000000
    HALT
"""
# chip seconds of about 4000 steps of the 16x16 array on each chip
BUDGET = {"ideal": 1e-3, "castle12": 1e-3, "ace16k": 4e-6}


def budgeted(chip, budget, src):
    m = Machine(assemble(src, "t.cnnasm"), chip, max_chip_time=budget)
    m.bind("cam", PICTURE)
    return m


@pytest.mark.parametrize("chip", CHIPS)
def test_a_budget_stops_a_running_transient(chip):
    m = budgeted(chip, BUDGET[chip], ENDLESS.format(dt="0.0002"))
    start = time.perf_counter()
    with pytest.raises(BudgetError) as info:
        m.run()
    assert time.perf_counter() - start < 20
    message = str(info.value)
    assert message.startswith("at 2 (RUN s0, lam0, 0.0, lam1, 1000000.0): chip-time budget")
    planned = m.backend.plan_steps(1e6, 2e-4)[0]
    assert planned >= 2 * 10 ** 7                    # 5e9 at dt 2e-4; ace16k: its sub-step
    assert "during the transient (stopped after" in message
    assert f"of {planned} steps)" in message
    assert m.chip_time <= BUDGET[chip] * (1 + 1e-9)


def test_the_ideal_chip_charges_its_integration_work():
    m = Machine(assemble(".array 4 5\n.import EDGE\nLOADT s0, EDGE\n"
                         "RUN s0, 0, 0, lam0, 1\nHALT\n"), "ideal")
    m.run()
    timing = backends.get("ideal").timing
    assert m.chip_time == timing.iterations(10, 20) > 0      # 10 Euler steps of 20 cells


# A settling transient whose time limit is far longer than its settling: its planned
# steps exceed the budget, the steps it runs do not.
SETTLING = """.array 16 16
.import EDGE
.port cam in picture
.port out out picture
    IN    lam0, cam
    LOADT s0, EDGE
    RUNS  s0, lam0, 0, lam1, 1000
    OUT   out, lam1
    NRUN_HERE
    HALT
"""
NETWORK = """.template L
 A: [0 0.5 0, 0.5 1.5 0.5, 0 0.5 0]
 B: 1
 boundary: zero-flux
.end
.network net
 a: L
.end
"""


def run_to_halt(chip, budget, src):
    m = Machine(assemble(src, "t.cnnasm"), chip, max_chip_time=budget)
    m.bind("cam", PICTURE)
    m.run()
    return m


@pytest.mark.parametrize("chip", CHIPS)
def test_a_run_within_its_budget_is_bit_for_bit_the_unbudgeted_run(chip):
    src = SETTLING.replace("NRUN_HERE", "").replace(".import EDGE", ".import EDGE\n" + NETWORK)
    src = src.replace("    HALT", "    LOADN s1, net\n    NIN s1, a, lam1\n    NRUN s1, 2\n"
                      "    NOUT lam2, s1, a\n    HALT")
    free = run_to_halt(chip, None, src)
    assert free.flag                                   # RUNS settled
    spent = free.chip_time
    for budget in (spent * (1 + 1e-9), spent * 2, 1.0):
        m = run_to_halt(chip, budget, src)
        assert m.chip_time == spent
        for lam in (1, 2):
            assert np.array_equal(m.lam(lam), free.lam(lam)), (chip, budget, lam)
        assert np.array_equal(m.output("out"), free.output("out"))


@pytest.mark.parametrize("chip", CHIPS)
def test_a_budget_stops_a_long_network_run(chip):
    src = (".array 2 3\n.dt 0.0001\n" + NETWORK + "    LOADN s0, net\n    NIN s0, a, 0.5\n"
           "    NRUN s0, 1000000\n    HALT\n")
    m = Machine(assemble(src), chip, max_chip_time=1e-4)
    with pytest.raises(BudgetError, match=r"at 2 \(NRUN s0, 1000000.0\): chip-time budget.*"
                                          r"during the network run"):
        m.run()


def test_a_budget_on_a_chip_that_prices_no_transient_is_refused():
    with pytest.raises(MachineError, match="ideal@2 charges no chip time for transients"):
        Machine(assemble(".array 1 1\nHALT\n"), "ideal@2", max_chip_time=1.0)
