"""The single-layer Euler kernel (cnnum.kernels.planar) against its numpy twin.

Every case runs under several tiling plans (one band for the whole array; two bands with a
multi-step halo; many thin bands; one step per launch), so the temporal-blocking logic is
checked whatever the machine's thread count.
"""

from __future__ import annotations

import itertools

import naive
import numpy as np
import pytest

from cnnum.kernels import planar
from cnnum.kernels.config import FIXED, PERIODIC, ZERO_FLUX

KINDS = {"fixed": FIXED, "zero-flux": ZERO_FLUX, "periodic": PERIODIC}
TOL = {np.float64: dict(rtol=1e-12, atol=1e-12), np.float32: dict(rtol=1e-4, atol=2e-5)}


def _forced(nbands, kmax):
    """A tiling plan for ``euler_run(plan=...)`` as a function of (rows, steps):
    ``nbands`` equal bands shared by two workers (0: one band, the whole array), ``kmax``
    steps a launch."""
    def plan(h, nsteps):
        if nbands == 0:
            return np.array([0, h], dtype=np.int64), min(kmax, nsteps), True, 1
        nb = min(nbands, h)
        return np.linspace(0, h, nb + 1).astype(np.int64), min(kmax, nsteps), False, 2
    return plan


VARIANTS = [_forced(2, 8), _forced(5, 3), _forced(3, 1), _forced(4, 1024)]


@pytest.fixture(params=["default", "bands"])
def plan(request):
    """A plan chooser for :func:`_run`: 'default' gives None, the kernel's own plan (one
    whole-array band for these small arrays); 'bands' cycles through forced plans with
    2-5 bands, 1-8 steps a launch, one per run."""
    if request.param == "default":
        return lambda h, nsteps: None
    variants = itertools.cycle(VARIANTS)
    return lambda h, nsteps: next(variants)(h, nsteps)


def _case(rng, shape, r, dtype, kind, centre_only=False):
    k = 2 * r + 1
    A = rng.uniform(-0.3, 0.3, (k, k))
    if centre_only:
        A[:] = 0.0
        A[r, r] = rng.uniform(0.5, 2.0)
    x0 = rng.uniform(-1.5, 1.5, shape).astype(dtype)
    g = rng.uniform(-0.6, 0.6, shape).astype(dtype)
    value = float(rng.uniform(-1, 1)) if kind == "fixed" else 0.0
    return A.astype(dtype), x0, g, value


def _run(x0, g, A, dt, n, kind, value, fsr, tol=0.0, plan=None):
    """The kernel on a copy of x0; ``plan``: a plan chooser (the fixture) or None."""
    x = x0.copy()
    chosen = None if plan is None else plan(x0.shape[0], n)
    done, last = planar.euler_run(x, g, A, dt, n, fsr, KINDS[kind], value, tol, plan=chosen)
    return x, done, last


SHAPES = [(1, 9), (2, 3), (9, 1), (1, 1), (17, 12), (40, 23)]


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("r", [1, 2])
@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("fsr", [False, True], ids=["cy", "fsr"])
def test_euler_matches_twin(dtype, r, kind, fsr, plan):
    rng = np.random.default_rng([r, len(kind), fsr, dtype().itemsize])
    for shape, n in zip(SHAPES, [7, 1, 13, 5, 11, 25], strict=True):
        A, x0, g, value = _case(rng, shape, r, dtype, kind)
        want, rates = naive.euler_run(x0, g, A, 0.1, n, fsr, KINDS[kind], value)
        x, done, last = _run(x0, g, A, 0.1, n, kind, value, fsr, plan=plan)
        assert x.dtype == dtype and done == n, (shape, n)
        np.testing.assert_allclose(x, want, **TOL[dtype], err_msg=f"{shape} {n} steps")
        assert last == pytest.approx(rates[-1], rel=1e-3, abs=1e-4)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("fsr", [False, True], ids=["cy", "fsr"])
def test_centre_only_template_matches_twin(dtype, kind, fsr, plan):
    rng = np.random.default_rng([len(kind), fsr, dtype().itemsize])
    for shape, n in [((3, 5), 9), ((33, 8), 17)]:
        A, x0, g, value = _case(rng, shape, 1, dtype, kind, centre_only=True)
        want, rates = naive.euler_run(x0, g, A, 0.05, n, fsr, KINDS[kind], value)
        x, done, last = _run(x0, g, A, 0.05, n, kind, value, fsr, plan=plan)
        np.testing.assert_allclose(x, want, **TOL[dtype])
        assert done == n and last == pytest.approx(rates[-1], rel=1e-3, abs=1e-4)


def test_zero_outer_ring_is_a_3x3_template():
    rng = np.random.default_rng(5)
    A3, x0, g, _ = _case(rng, (12, 10), 1, np.float64, "periodic")
    A5 = np.zeros((5, 5))
    A5[1:4, 1:4] = A3
    a, _, _ = _run(x0, g, A3, 0.1, 9, "periodic", 0.0, False)
    b, _, _ = _run(x0, g, A5, 0.1, 9, "periodic", 0.0, False)
    want, _ = naive.euler_run(x0, g, A5, 0.1, 9, False, PERIODIC, 0.0)
    assert np.array_equal(a, b)
    np.testing.assert_allclose(b, want, rtol=1e-12, atol=1e-12)


def _stop_points(rates, targets):
    """(s, tol) pairs: a tol whose first crossing by ``rates`` is unambiguously at step
    index s, for the first such s at or after each target."""
    out = []
    for target in targets:
        for s in range(target, len(rates)):
            above = min(rates[:s]) if s else np.inf
            if above > 1.02 * rates[s]:
                out.append((s, rates[s] * 1.01 if s == 0 else float(np.sqrt(above * rates[s]))))
                break
    return out


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("kind", ["fixed", "periodic"])
@pytest.mark.parametrize("fsr", [False, True], ids=["cy", "fsr"])
@pytest.mark.parametrize("centre_only", [False, True], ids=["dense", "centre"])
def test_stop_rule(dtype, kind, fsr, centre_only, plan):
    rng = np.random.default_rng([len(kind), fsr, centre_only, dtype().itemsize])
    A, x0, g, value = _case(rng, (21, 14), 1, dtype, kind, centre_only)
    A = A * 0.5      # a contracting network: max |dx/dt| decays step by step
    n = 40
    _, rates = naive.euler_run(x0, g, A, 0.1, n, fsr, KINDS[kind], value)
    points = _stop_points(rates, (0, 4, 11, 22))
    assert len(points) >= 2
    for s, tol in points:
        want, _ = naive.euler_run(x0, g, A, 0.1, s + 1, fsr, KINDS[kind], value)
        x, done, last = _run(x0, g, A, 0.1, n, kind, value, fsr, tol, plan=plan)
        assert done == s + 1
        assert last < tol and last == pytest.approx(rates[s], rel=1e-3)
        np.testing.assert_allclose(x, want, **TOL[dtype])
    # A tolerance never reached: the run goes to the end.
    x, done, last = _run(x0, g, A, 0.1, n, kind, value, fsr, min(rates) / 2, plan=plan)
    assert done == n and last == pytest.approx(rates[-1], rel=1e-3)


def test_no_steps_leaves_the_state_alone():
    x0 = np.linspace(-1, 1, 12).reshape(3, 4)
    x, done, _ = _run(x0, np.zeros_like(x0), np.ones((3, 3)), 0.1, 0, "zero-flux", 0.0, False)
    assert done == 0 and np.array_equal(x, x0)


def test_float32_arithmetic_stays_float32():
    """float32 runs give float32 answers, close to float64 but not identical to it."""
    rng = np.random.default_rng(9)
    A, x0, g, _ = _case(rng, (16, 16), 1, np.float64, "zero-flux")
    a, _, _ = _run(x0, g, A, 0.1, 20, "zero-flux", 0.0, False)
    b, _, _ = _run(x0.astype(np.float32), g.astype(np.float32), A.astype(np.float32), 0.1, 20,
                   "zero-flux", 0.0, False)
    twin32, _ = naive.euler_run(x0.astype(np.float32), g.astype(np.float32),
                                A.astype(np.float32), 0.1, 20, False, ZERO_FLUX, 0.0)
    assert b.dtype == np.float32
    assert np.abs(b - a).max() > 1e-9
    np.testing.assert_allclose(b, twin32, rtol=1e-5, atol=1e-5)


@pytest.mark.slow
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("kind", sorted(KINDS))
def test_large_arrays_match_twin(dtype, kind):
    """Sizes where the default plan uses many bands and multi-step launches."""
    rng = np.random.default_rng(len(kind))
    for shape in [(256, 256), (300, 1030)]:
        A, x0, g, value = _case(rng, shape, 1, dtype, kind)
        want, rates = naive.euler_run(x0, g, A, 0.1, 19, False, KINDS[kind], value)
        x, done, last = _run(x0, g, A, 0.1, 19, kind, value, False)
        np.testing.assert_allclose(x, want, **TOL[dtype])


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_results_do_not_depend_on_the_plan(kind):
    """Halo rows repeat exactly the same arithmetic: any banding gives the same bits."""
    rng = np.random.default_rng(len(kind) + 7)
    for r, dtype in [(1, np.float64), (2, np.float32)]:
        A, x0, g, value = _case(rng, (37, 19), r, dtype, kind)
        results = []
        for variant in [_forced(0, 1024)] + VARIANTS:
            results.append(_run(x0, g, A, 0.1, 17, kind, value, False, plan=variant))
        for x, done, last in results[1:]:
            assert np.array_equal(x, results[0][0]) and done == 17 and last == results[0][2]


@pytest.mark.parametrize("kernel, twin", [
    (planar.correlate_into, naive.correlate_into),
    (planar.correlate_into_serial, naive.correlate_into_serial)], ids=["parallel", "serial"])
@pytest.mark.parametrize("add", [False, True])
def test_correlate_into_matches_twin(kernel, twin, add):
    """The input term B (*) u: the padded array read as it is, frame included."""
    rng = np.random.default_rng([add, kernel is planar.correlate_into])
    for (h, w), r, dtype in [((1, 1), 1, np.float64), ((6, 9), 1, np.float64),
                             ((5, 4), 2, np.float32), ((8, 3), 0, np.float64)]:
        k = 2 * r + 1
        K = rng.uniform(-1, 1, (k, k)).astype(dtype)
        K[rng.random((k, k)) < 0.3] = 0.0           # zero taps are skipped
        pad = rng.uniform(-1, 1, (h + 2 * r, w + 2 * r)).astype(dtype)
        out = rng.uniform(-1, 1, (h, w)).astype(dtype)
        want = twin(out, pad, K, r, add)
        kernel(out, pad, K, r, add)
        np.testing.assert_allclose(out, want, **TOL[dtype])


@pytest.mark.parametrize("r", [1, 2])
def test_fast_steps_equal_the_plain_loops(r):
    """The fast steps (3x3: the rows as two halves side by side, planar._two3, a row's
    changes reduced after its loop; 5x5: three passes over blocks, planar._row5) give the
    same bits as the plain loops (``fast=False``: one flat run of rows, the changes reduced
    in the loop; one coefficient at a time), on random cases with
    odd and even row counts, bands and halos, both models, both dtypes, every boundary,
    with and without a stop rule."""
    rng = np.random.default_rng([2026, r])
    heights = [2, 3, 4, 5, 7, 8, 16, 17, 33]
    for case in range(60 if r == 1 else 30):
        dtype = (np.float32, np.float64)[case % 2]
        fsr = bool(case // 2 % 2)
        kind = sorted(KINDS)[case % 3]
        h, w = heights[case % len(heights)], int(rng.integers(1, 30 if r == 1 else 1100))
        A, x0, g, value = _case(rng, (h, w), r, dtype, kind)
        A[r, r] = dtype(rng.uniform(1.0, 2.5))       # settles: the stop rule has a stop
        n = int(rng.integers(1, 40))
        nb = int(rng.integers(0, min(h, 6) + 1))
        plan = None if case % 7 == 0 else _forced(nb, int(rng.integers(1, 9)))(h, n)
        tol = 0.0 if case % 4 else float(rng.uniform(0.01, 0.3))
        runs = []
        for fast in (True, False):
            x = x0.copy()
            runs.append((x, *planar.euler_run(x, g, A, 0.1, n, fsr, KINDS[kind], value, tol,
                                              plan=plan, fast=fast)))
        (a, *got), (b, *want) = runs
        assert np.array_equal(a, b), (case, h, w, plan)
        assert got == want, case
