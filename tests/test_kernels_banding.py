"""The temporal-blocking driver (cnnum.kernels.banding) with a stop tolerance, on the chip
kernels: a launch of k steps that goes past the stop is re-run from its start for exactly
the steps needed, so the steps done, the state, the saturation count and the analog noise
(which depends on the step number) are those of a step-by-step run, whatever the plan.
The fixed kernel's fast paths (the flat 3x3 step, the r = 0 local schedule of a
centre-only A) are checked against the integer twin under every plan too.
(The ideal kernel's stop rule under every plan: test_kernels_planar.py.)
"""

from __future__ import annotations

import naive
import numpy as np
import pytest

import cnnum
from cnnum.kernels.analog import IRWIN_HALL_SD, analog_run
from cnnum.kernels.fixed import fixed_run

SHAPE = (33, 17)
BANDS = np.array([0, 9, 20, 33])
LAYOUTS = [(np.array([0, 33]), 1, True),        # one step per launch: the reference
           (np.array([0, 33]), 64, True),       # one band that stops by itself
           (BANDS, 4, False), (BANDS, 7, False), (np.array([0, 16, 33]), 1, False)]


def _stop_points(rates, targets):
    """(s, tol): a tol whose first crossing by ``rates`` is unambiguously at step s, for
    the first such s at or after each target."""
    out = []
    for target in targets:
        for s in range(max(target, 1), len(rates)):
            above = min(rates[:s])
            if above > 1.05 * rates[s]:
                out.append((s, float(np.sqrt(above * rates[s])) if rates[s] else above / 2))
                break
    return out


@pytest.mark.parametrize("kind", ["fixed", "zero-flux", "periodic"])
@pytest.mark.parametrize("arithmetic", ["int", "float"])
def test_fixed_stop_rule_under_every_plan(kind, arithmetic):
    rng = np.random.default_rng([len(kind), len(arithmetic)])
    x0 = rng.integers(-1024, 1025, SHAPE)
    g = rng.integers(-2**18, 2**18, SHAPE)
    g[::5, ::3] = 2**21                    # cells that saturate the accumulator each step
    Aq = rng.integers(-60, 61, (3, 3))     # sum |Aq| < 2^9: a contraction, changes decay
    code = cnnum.Boundary(kind).code
    args = (1, 9, 256, 1024, -2**20, 2**20 - 1, code, -512)
    changes, x = [], x0
    for _ in range(20):                   # the changes step by step (no noise: exact)
        x, _, _, change = naive.fixed_run(x, g, Aq, *args, 1, 2.0**40, arithmetic)
        changes.append(change)
    points = _stop_points(changes, (1, 3, 6))
    assert len(points) >= 2, changes
    dtype = np.int64 if arithmetic == "int" else np.float64
    for s, stop in points:
        want, done, sat, last = naive.fixed_run(x0, g, Aq, *args, 40, stop, arithmetic)
        assert done == s + 1
        for layout in LAYOUTS:
            x = x0.astype(dtype)
            got = fixed_run(x, g, Aq, *args, 40, stop, arithmetic, layout)
            assert got == (done, sat, last), (layout[1:], s)
            assert np.array_equal(x, want), (layout[1:], s)


@pytest.mark.parametrize("kind", ["fixed", "zero-flux", "periodic"])
def test_analog_stop_rule_under_every_plan(kind):
    rng = np.random.default_rng(len(kind))
    x0 = rng.uniform(-1, 1, SHAPE)
    g = rng.uniform(-0.3, 0.3, SHAPE)
    coef = rng.uniform(-0.2, 0.2, (9, *SHAPE))
    inv_tau = rng.uniform(0.8, 1.2, SHAPE)
    taps = np.array([divmod(t, 3) for t in range(9)], dtype=np.int64)
    amp = 1e-3 * np.sqrt(0.05) / IRWIN_HALL_SD
    code = cnnum.Boundary(kind).code
    args = (taps, inv_tau, 0.05, amp, 99, 1, code, 0.3)
    rates = [naive.analog_run(x0, g, coef, *args, n, 1e-30)[2] for n in range(1, 31)]
    points = _stop_points(rates, (2, 8, 15))
    assert len(points) >= 2, rates
    for s, tol in points:
        want, done, _ = naive.analog_run(x0, g, coef, *args, 60, tol)
        assert done == s + 1
        results = []
        for layout in LAYOUTS:
            x = x0.copy()
            results.append((x, *analog_run(x, g, coef, *args, 60, tol, layout)))
        x, steps, last = results[0]
        assert steps == done and np.allclose(x, want, rtol=0, atol=1e-12)
        for other in results[1:]:
            assert np.array_equal(other[0], x) and other[1:] == (steps, last)


FAST_SHAPE = (29, 40)     # a whole band's flat run (29 * 42 cells) spans two blocks
FAST_LAYOUTS = [(np.array([0, 29]), 1, True), (np.array([0, 29]), 64, True),
                (np.array([0, 8, 19, 29]), 4, False), (np.array([0, 8, 19, 29]), 7, False),
                (np.array([0, 15, 29]), 1, False)]


def _fast_case(rng, case):
    """(Aq as the caller gives it, r, g) of the float kernel's fast paths: 'dense' (the
    flat 3x3 step: nothing can saturate), 'centre' (a centre-only A: r = 0, the local
    schedule), 'centre-sat' (the same with saturating cells, counted), 'ring' (a 5x5
    with a zero outer ring: runs as 3x3)."""
    g = rng.integers(-2**18, 2**18, FAST_SHAPE)
    if case == "dense":
        return rng.integers(-60, 61, (3, 3)), 1, g
    if case == "ring":
        Aq = np.zeros((5, 5), dtype=np.int64)
        Aq[1:4, 1:4] = rng.integers(-60, 61, (3, 3))
        return Aq, 2, g
    Aq = np.zeros((3, 3), dtype=np.int64)
    Aq[1, 1] = rng.integers(200, 480)       # a contraction: changes decay
    if case == "centre-sat":
        g[::4, ::3] = 2**21
    return Aq, 1, g


@pytest.mark.parametrize("kind", ["fixed", "zero-flux", "periodic"])
@pytest.mark.parametrize("case", ["dense", "centre", "centre-sat", "ring"])
def test_fixed_fast_paths_equal_the_integer_twin_under_every_plan(kind, case):
    rng = np.random.default_rng([len(kind), len(case)])
    x0 = rng.integers(-1024, 1025, FAST_SHAPE)
    Aq, r, g = _fast_case(rng, case)
    code = cnnum.Boundary(kind).code
    args = (r, 9, 256, 1024, -2**20, 2**20 - 1, code, -512)
    changes, x = [], x0
    for _ in range(12):
        x, _, _, change = naive.fixed_run(x, g, Aq, *args, 1, 2.0**40, "float")
        changes.append(change)
    stops = [0.0] + [stop for _, stop in _stop_points(changes, (1, 4))]
    assert len(stops) >= 2, changes
    for stop in stops:
        want, done, sat, last = naive.fixed_run(x0, g, Aq, *args, 12, stop, "float")
        assert (sat > 0) == (case == "centre-sat")
        for dtype in (np.float32, np.float64):
            for layout in FAST_LAYOUTS + [None]:
                x = x0.astype(dtype)
                got = fixed_run(x, g, Aq, *args, 12, stop, "float", layout)
                assert got[:2] == (done, sat), (dtype, layout, stop)
                assert got[2] == last or np.isnan(got[2]) and np.isnan(last)
                assert np.array_equal(x, want), (dtype, layout, stop)


def test_band_cuts_are_numpys_linspace_truncated():
    """The plan's row cuts (banding.cuts) are the numbers np.linspace gave before, on
    every picture height and band count a plan can make."""
    from cnnum.kernels.banding import cuts

    for n in range(0, 2100, 7):
        for parts in (1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 31, 32, 64):
            want = np.linspace(0, n, parts + 1).astype(np.int64)
            got = cuts(n, parts)
            assert got.dtype == want.dtype and np.array_equal(got, want), (n, parts)
