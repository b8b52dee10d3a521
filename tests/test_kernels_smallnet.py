"""The small-network kernels (cnnum.kernels.smallnet) against their numpy twins.

Every network case has layers with different boundaries (periodic, zero-flux, fixed with a
value) and terms between them, so the boundary rule is checked: every term of layer q
reads its signal through layer q's boundary, i.e. through ``tables[q]``/``fills[q]``.
Float kernels agree to rounding, the integer ones exactly.
"""

from __future__ import annotations

import naive
import numpy as np
import pytest

from cnnum.kernels import smallnet
from cnnum.kernels.config import FIXED, PERIODIC, ZERO_FLUX
from cnnum.kernels.padding import neighbour_table

BOUNDARIES = [(PERIODIC, 0.0), (ZERO_FLUX, 0.0), (FIXED, -0.4)]
SHAPES = [(2, 3), (1, 6), (4, 3)]


def _flat(shape, r, boundaries):
    tables = np.stack([neighbour_table(shape, r, kind) for kind, _ in boundaries])
    fills = np.array([value for _, value in boundaries], float)
    return tables, fills


def _taps(rng, n, r):
    """``n`` rows of (2r+1)^2 uniform tap weights, about a third of them zero."""
    K = rng.uniform(-0.5, 0.5, (n, (2 * r + 1) ** 2))
    K[rng.random(K.shape) < 0.3] = 0.0
    return K


@pytest.mark.parametrize("boundary", BOUNDARIES + [(FIXED, 0.7)])
@pytest.mark.parametrize("r", [1, 2])
def test_gather_matches_twin(boundary, r):
    rng = np.random.default_rng([boundary[0], r])
    for shape in SHAPES:
        values = rng.uniform(-1, 1, shape[0] * shape[1])
        kernel = _taps(rng, 1, r)[0]
        table = neighbour_table(shape, r, boundary[0])
        out = np.empty(values.size)
        smallnet.gather(values, table, boundary[1], kernel, out)
        np.testing.assert_allclose(out, naive.gather(values, shape, boundary, kernel),
                                   rtol=0, atol=1e-12)


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_fold_input_matches_twin(boundary):
    rng = np.random.default_rng(boundary[0] + 10)
    for shape in SHAPES:
        cells = shape[0] * shape[1]
        u, z = rng.uniform(-1, 1, cells), rng.uniform(-0.3, 0.3, cells)
        B = rng.uniform(-1, 1, (9, cells))     # per-cell coefficients
        B[rng.random(9) < 0.3] = 0.0
        out = np.empty(cells)
        smallnet.fold_input(u, B, z, neighbour_table(shape, 1, boundary[0]), boundary[1], out)
        np.testing.assert_allclose(out, naive.fold_input(u, B, z, shape, boundary),
                                   rtol=0, atol=1e-12)


def _network(rng, shape, r):
    """Three layers with the three boundaries: own feedback, and terms 0 -> 1, 1 -> 0,
    0 -> 2 between layers of different boundaries."""
    cells = shape[0] * shape[1]
    dst = np.array([0, 1, 2, 1, 0, 2], np.int64)
    src = np.array([0, 1, 2, 0, 1, 0], np.int64)
    return dict(x=rng.uniform(-1.5, 1.5, (3, cells)), g=rng.uniform(-0.5, 0.5, (3, cells)),
                K=_taps(rng, len(dst), r), dst=dst, src=src,
                fsr=np.array([True, False, True]))


@pytest.mark.parametrize("kernel, twin", [(smallnet.euler_advance, naive.euler_advance),
                                          (smallnet.rk4_advance, naive.rk4_advance)],
                         ids=["euler", "rk4"])
@pytest.mark.parametrize("r", [1, 2])
def test_advance_matches_twin(kernel, twin, r):
    rng = np.random.default_rng([r, kernel is smallnet.rk4_advance])
    for shape in SHAPES:
        n = _network(rng, shape, r)
        tables, fills = _flat(shape, r, BOUNDARIES)
        x = n["x"].copy()
        kernel(x, n["g"], n["K"], n["dst"], n["src"], tables, fills, n["fsr"], 0.1, 7)
        want = twin(n["x"], n["g"], n["K"], n["dst"], n["src"], shape, BOUNDARIES, n["fsr"],
                    0.1, 7)
        np.testing.assert_allclose(x, want, rtol=0, atol=1e-12)


def _derivative_in_order(x, g, K, dst, src, tables, fills):
    """dx/dt as plain Python loops, each cell's terms added in the kernels' stated order:
    g - x, then the terms of its layer in order, each term's non-zero taps in order."""
    y = np.clip(x, -1.0, 1.0)
    k = np.empty_like(x)
    for q in range(x.shape[0]):
        for c in range(x.shape[1]):
            f = g[q, c] - x[q, c]
            for t in range(len(dst)):
                if dst[t] == q:
                    for n in range(K.shape[1]):
                        if K[t, n] != 0.0:
                            i = tables[q][c, n]
                            f += K[t, n] * (fills[q] if i < 0 else y[src[t], i])
            k[q, c] = f
    return k


def _advance_in_order(rk4, x, g, K, dst, src, tables, fills, fsr, dt, nsteps):
    x = x.copy()
    for _ in range(nsteps):
        k1 = _derivative_in_order(x, g, K, dst, src, tables, fills)
        if rk4:
            k2 = _derivative_in_order(x + 0.5 * dt * k1, g, K, dst, src, tables, fills)
            k3 = _derivative_in_order(x + 0.5 * dt * k2, g, K, dst, src, tables, fills)
            k4 = _derivative_in_order(x + dt * k3, g, K, dst, src, tables, fills)
            new = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        else:
            new = x + dt * k1
        x = np.where(fsr[:, None], np.clip(new, -1.0, 1.0), new)
    return x


@pytest.mark.parametrize("rk4", [False, True], ids=["euler", "rk4"])
@pytest.mark.parametrize("case", range(6))
def test_advance_adds_each_cells_terms_in_its_stated_order(rk4, case):
    """Bit for bit (the recorded ideal walks depend on it, and the kernels step cells side
    by side): 1 to 18 cells a layer, so some groups of cells are partly padding, one to
    four terms, weights zero here and there, a network without any feedback."""
    rng = np.random.default_rng([11, case, rk4])
    shape = [(1, 1), (1, 6), (2, 3), (5, 1), (3, 6), (1, 2)][case]
    layers, terms = 1 + case % 3, 1 + case % 4
    kinds = [BOUNDARIES[k] for k in rng.integers(0, 3, layers)]
    tables, fills = _flat(shape, 1, kinds)
    K = _taps(rng, terms, 1) * (case != 5)
    dst, src = rng.integers(0, layers, (2, terms))
    x0 = rng.uniform(-1.5, 1.5, (layers, shape[0] * shape[1]))
    x0[rng.random(x0.shape) < 0.2] = 0.0
    g = rng.uniform(-0.5, 0.5, x0.shape)
    fsr = rng.random(layers) < 0.5
    x = x0.copy()
    (smallnet.rk4_advance if rk4 else smallnet.euler_advance)(x, g, K, dst, src, tables,
                                                               fills, fsr, 0.05, 9)
    want = _advance_in_order(rk4, x0, g, K, dst, src, tables, fills, fsr, 0.05, 9)
    assert x.tobytes() == want.tobytes()


@pytest.mark.parametrize("rk4", [False, True], ids=["euler", "rk4"])
@pytest.mark.parametrize("sensor_layer", [0, -1])
def test_tick_matches_twin(rk4, sensor_layer):
    rng = np.random.default_rng([rk4, sensor_layer + 1])
    for shape in SHAPES[:2]:
        cells = shape[0] * shape[1]
        n = _network(rng, shape, 1)
        tables, fills = _flat(shape, 1, BOUNDARIES)
        u = rng.uniform(-1, 1, (3, cells))
        bias = rng.uniform(-0.3, 0.3, (3, cells))
        # input terms: layer 0's own, layer 0's input read by layer 1, layer 2's own
        cdst, csrc = np.array([0, 1, 2], np.int64), np.array([0, 0, 2], np.int64)
        Kc = _taps(rng, 3, 1)
        sensors = rng.uniform(-1, 1, 4)
        where = rng.permutation(cells)[:4].astype(np.int64)
        out_layers = np.array([1, 2], np.int64)
        gains = rng.uniform(0.5, 2.0, 2)
        x, uk, g, out = n["x"].copy(), u.copy(), np.empty((3, cells)), np.empty(8)
        smallnet.tick(x, uk, g, bias, Kc, cdst, csrc, n["K"], n["dst"], n["src"], tables,
                      fills, n["fsr"], 0.1, 5, sensors, sensor_layer, where, out_layers, gains,
                      out, rk4)
        want = naive.tick(n["x"], u, bias, Kc, cdst, csrc, n["K"], n["dst"], n["src"], shape,
                          BOUNDARIES, n["fsr"], 0.1, 5, sensors, sensor_layer, where,
                          out_layers, gains, rk4)
        for got, expected in zip((x, uk, g, out), want, strict=True):
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


INT_BOUNDARIES = [(PERIODIC, 0), (ZERO_FLUX, 0), (FIXED, -100)]


@pytest.mark.parametrize("boundary", INT_BOUNDARIES + [(FIXED, 256)])
def test_fixed_input_term_matches_twin(boundary):
    rng = np.random.default_rng(boundary[0] + 20)
    for shape in SHAPES:
        cells = shape[0] * shape[1]
        Bq = rng.integers(-300, 300, 9)
        uq, gz = rng.integers(-256, 257, cells), rng.integers(-5000, 5000, cells)
        out = np.empty(cells, np.int64)
        smallnet.fixed_input_term(Bq, uq, neighbour_table(shape, 1, boundary[0]),
                                  boundary[1], gz, out)
        assert np.array_equal(out, naive.fixed_input_term(Bq, uq, shape, boundary, gz))


@pytest.mark.parametrize("half", [32, 0], ids=["nearest", "truncate"])
@pytest.mark.parametrize("stored", [False, True], ids=["g-whole", "g-stored"])
def test_fixed_advance_matches_twin(half, stored):
    rng = np.random.default_rng(half + stored)
    one, shift, lo, hi = 256, 6, -2**16, 2**16 - 1        # narrow enough to saturate
    # a stored g: 4 low bits dropped, a 10-bit word (narrow enough to saturate too)
    g_word = (4, half // 4, -512, 511) if stored else None
    kernel_word = g_word or (0, 0, np.iinfo(np.int64).min, np.iinfo(np.int64).max)
    saturations = g_saturations = 0
    for shape in SHAPES:
        cells = shape[0] * shape[1]
        x0 = rng.integers(-one, one + 1, (3, cells))
        gext, gz = rng.integers(-8000, 8000, (2, 3, cells))
        Aq, Bq = rng.integers(-120, 120, (2, 3, 9))
        src = np.array([-1, 0, 1], np.int64)
        tables, _ = _flat(shape, 1, INT_BOUNDARIES)
        fills = np.array([value for _, value in INT_BOUNDARIES], np.int64)
        x = x0.copy()
        nsat, gsat = smallnet.fixed_advance(x, np.empty_like(x), gext, gz, Aq, Bq, src,
                                            tables, fills, shift, half, one, lo, hi,
                                            *kernel_word, 6)
        want, want_sat, want_gsat = naive.fixed_advance(x0, gext, gz, Aq, Bq, src, shape,
                                                        INT_BOUNDARIES, shift, half, one, lo,
                                                        hi, 6, g_word)
        assert np.array_equal(x, want) and nsat == want_sat and gsat == want_gsat
        saturations += nsat
        g_saturations += gsat
    assert saturations > 0
    assert (g_saturations > 0) == stored


@pytest.mark.parametrize("stored", [False, True], ids=["g-whole", "g-stored"])
def test_fixed_tick_matches_twin(stored):
    """The fused fixed-point control tick against the composition of its twins, bit for
    bit: LAMs, outputs, states, stored input terms and every saturation count; narrow
    words, so the input's stored g, the accumulator and a layer's stored g all saturate."""
    rng = np.random.default_rng([stored, 3])
    frac, one, shift, lo, hi = 8, 256, 6, -2**15, 2**15 - 1
    g_word = (4, 2, -2000, 1999) if stored else (0, 0, np.iinfo(np.int64).min,
                                                 np.iinfo(np.int64).max)
    fills = np.array([value for _, value in INT_BOUNDARIES], np.int64)
    counts = np.zeros(3, np.int64)
    for case in range(12):
        shape = SHAPES[case % len(SHAPES)]
        cells = shape[0] * shape[1]
        tables, _ = _flat(shape, 1, INT_BOUNDARIES)
        x0 = rng.integers(-one, one + 1, (3, cells))
        gext, gz = rng.integers(-8000, 8000, (2, 3, cells))
        Aq, Bq = rng.integers(-120, 120, (2, 3, 9))
        src = np.array([-1, 0, 1], np.int64)
        layer, out_layers = case % 2, np.array([[1, 2], [2]][case % 2], np.int64)
        # in and out of range, or small enough that the input's g fits its word
        values = rng.uniform(-1.3, 1.3, cells) * (1.0 if case % 3 == 0 else 0.02)
        values[rng.random(cells) < 0.2] = 0.5 / one          # a tie of the grid's rounding
        x, g = x0.copy(), gext.copy()
        y, work = np.empty((3, cells)), np.empty(cells)
        k = out_layers.size
        lams, outs = np.full((1 + k, *shape), np.nan), np.full((k, cells), np.nan)
        got = smallnet.fixed_tick(values, frac, layer, x, np.empty_like(x), g, gz, Aq, Bq,
                                  src, tables, fills, shift, 32, one, lo, hi, g_word, 5,
                                  out_layers, y, work, lams, outs)
        want = naive.fixed_tick(values, frac, layer, x0, gext, gz, Aq, Bq, src, shape,
                                INT_BOUNDARIES, shift, 32, one, lo, hi, g_word, 5, out_layers)
        assert got == want[5]
        assert np.array_equal(x, want[0]) and np.array_equal(g, want[1])
        assert lams[0].tobytes() == want[2].tobytes()
        assert lams[1:].tobytes() == want[3].tobytes()
        assert outs.tobytes() == want[4].tobytes()
        assert np.array_equal(y, x / float(one))
        counts += got
    assert counts[1] > 0
    assert (counts[0] > 0) == (counts[2] > 0) == stored
