"""The analog chip's converters and memory writes (cnnum.kernels.analog_memory) and the
fixed-point state grid (cnnum.kernels.fixed_grid) against their numpy twins, bit for bit,
and the counter-based write error's statistics."""

from __future__ import annotations

import naive
import numpy as np
import pytest

from cnnum.kernels.analog_memory import controller_tick, quantise, recalled, written
from cnnum.kernels.fixed_grid import state_codes, state_grid
from cnnum.kernels.padding import neighbour_table


def _values(rng, n):
    """Random values, values beyond the rails, and exact half-level ties of 8 bits."""
    ties = (np.arange(-255, 256, 2) / 255.0)[:n]           # k/255, k odd: between levels
    return np.concatenate([rng.uniform(-1.5, 1.5, n), ties, [-1.0, 1.0, 0.0, -0.0]])


@pytest.mark.parametrize("bits", [0, 1, 7, 8, 12])
def test_quantise_matches_twin_bit_for_bit(bits):
    v = _values(np.random.default_rng(bits), 200)
    out = np.empty_like(v)
    quantise(v, bits, out)
    assert out.tobytes() == naive.quantise(v, bits).tobytes()


@pytest.mark.parametrize("sigma", [0.0, 0.005, 0.3])
def test_written_matches_twin_bit_for_bit(sigma):
    v = _values(np.random.default_rng(7), 100)
    out = np.empty_like(v)
    key = np.uint64(0x1234_5678_9ABC_DEF0)
    written(v, sigma, key, 41, out)
    assert out.tobytes() == naive.written(v, sigma, key, 41).tobytes()


def test_written_errors_are_fresh_per_write_and_have_the_asked_sigma():
    n, sigma, key = 4096, 0.01, np.uint64(99)
    v = np.zeros(n)
    errors = []
    for write in range(4):
        out = np.empty(n)
        written(v, sigma, key, write, out)
        errors.append(out)
    e = np.array(errors)
    assert abs(e.std() / sigma - 1) < 0.03 and abs(e.mean()) < 3 * sigma / np.sqrt(e.size)
    assert abs(np.corrcoef(e[0], e[1])[0, 1]) < 0.05        # another write, another error


@pytest.mark.parametrize("frac", [1, 4, 10, 14])
def test_state_grid_matches_twin_bit_for_bit(frac):
    rng = np.random.default_rng(frac)
    ties = (np.arange(-2 ** frac, 2 ** frac) + 0.5) / 2 ** frac        # exact half codes
    v = np.concatenate([rng.uniform(-1.5, 1.5, 300), ties, [-1.0, 1.0, 0.0, -0.0, 3e9]])
    codes = np.empty(v.size, np.int64)
    state_codes(v, frac, codes)
    assert np.array_equal(codes, naive.state_codes(v, frac))
    grid = np.empty(v.size)
    state_grid(v, frac, grid)
    assert grid.tobytes() == naive.state_grid(v, frac).tobytes()


@pytest.mark.parametrize("keep, to", [(1.0, 0.0), (0.97, 0.0), (0.5, -1.0), (0.999, 1.0)])
def test_recalled_matches_twin_bit_for_bit(keep, to):
    v = _values(np.random.default_rng(11), 100)
    out = np.empty_like(v)
    recalled(v, keep, to, out)
    assert out.tobytes() == naive.recalled(v, keep, to).tobytes()


@pytest.mark.parametrize("shape", [(2, 3), (3, 4)])
def test_controller_tick_matches_its_twin(shape):
    """The fused control tick against the composition of the twins: the network run to
    rounding (the twins sum in another order), and the write, read and conversion stages
    from its states bit for bit."""
    rng = np.random.default_rng(sum(shape))
    kinds = [(1, 0.0), (0, -0.5)]                  # zero-flux, fixed -0.5
    n, cells = 2, shape[0] * shape[1]
    A = rng.uniform(-1, 1, (n, 9, cells))
    B = rng.uniform(-1, 1, (n, 9, cells))
    z = rng.uniform(-0.3, 0.3, (n, cells))
    inv_tau = rng.uniform(0.8, 1.2, (n, cells))
    src = np.array([-1, 0])
    x0 = rng.uniform(-1, 1, (n, cells))
    g0 = rng.uniform(-1, 1, (n, cells))
    tables = np.stack([neighbour_table(shape, 1, k) for k, _ in kinds])
    fills = np.array([v for _, v in kinds])
    amp = np.array([0.05, 0.02]) * np.sqrt(0.01)
    values = _values(rng, cells)[:cells] * 1.2
    keeps = np.array([0.999, 0.98, 0.97])
    key, noise_key = np.uint64(0xABCDEF), np.uint64(77)
    out_layers = np.array([0, 1])
    x, g, lams = x0.copy(), g0.copy(), np.empty((3, *shape))
    outs, scratch = np.empty((2, cells)), np.empty((2, cells))
    nxt = controller_tick(values, 8, 7, 0.01, key, 5, keeps, -1.0, 0, x, g, A, B, z, inv_tau,
                          tables, fills, src, amp, 0.01, 30, noise_key, 11, out_layers,
                          lams, outs, scratch)
    lam_in, lam_outs = lams[0].ravel(), lams[1:].reshape(2, cells)
    want = naive.controller_tick(values, 8, 7, 0.01, key, 5, keeps, -1.0, 0, x0, g0, A, B, z,
                                 inv_tau, shape, kinds, src, amp, 0.01, 30, noise_key, 11,
                                 out_layers)
    assert nxt == want[5] == 41
    assert lam_in.tobytes() == want[2].tobytes()
    np.testing.assert_allclose(g, want[1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(x, want[0], rtol=0, atol=1e-12)
    for k, q in enumerate(out_layers):          # the stages after the run, from its states
        lam = naive.written(naive.quantise(x[q], 0), 0.01, key, 6 + k)
        assert lam_outs[k].tobytes() == lam.tobytes()
        assert outs[k].tobytes() == naive.quantise(naive.recalled(lam, keeps[1 + k], -1.0),
                                                   7).tobytes()
