"""Slow, obviously correct numpy twins of the numba kernels (one function per kernel).

They follow the model's definitions literally, with np.pad doing the boundary rule, and
are only ever used by the tests.
"""

from __future__ import annotations

import numpy as np

# Boundary kinds, as in cnnum.kernels.config.
_PAD_MODES = {0: "constant", 1: "edge", 2: "wrap"}


def pad_like_boundary(a, r, boundary_kind, value):
    """``a`` with an r-wide frame of virtual cells: fixed value, zero-flux or periodic."""
    mode = _PAD_MODES[boundary_kind]
    if mode == "constant":
        return np.pad(a, r, mode="constant", constant_values=value)
    return np.pad(a, r, mode=mode)


def correlate_naive(a, K, boundary_kind, value):
    """K (*) a (correlation: K[0, 1] weights the north neighbour) under the boundary."""
    k = K.shape[0]
    r = k // 2
    p = pad_like_boundary(a, r, boundary_kind, value)
    h, w = a.shape
    out = np.zeros_like(a)
    for di in range(k):
        for dj in range(k):
            out += K[di, dj] * p[di:di + h, dj:dj + w]
    return out


def euler_naive(x0, g, A, dt, nsteps, boundary_kind, value, fsr):
    """``nsteps`` forward-Euler steps of dx/dt = -x + A (*) y + g, y = clip(x, -1, 1).

    FSR clips the state itself after each step. Arithmetic in x0's dtype.
    Returns (x, max |dx/dt| of every step) as (array, list).
    """
    x = np.array(x0, copy=True)
    ft = x.dtype.type
    A = np.asarray(A, dtype=ft)
    g = np.asarray(g, dtype=ft)
    dt = ft(dt)
    value = ft(value)
    rates = []
    for _ in range(nsteps):
        y = np.clip(x, ft(-1), ft(1))
        dx = -x + correlate_naive(y, A, boundary_kind, value) + g
        new = x + dt * dx
        if fsr:
            new = np.clip(new, ft(-1), ft(1))
        rates.append(float(np.max(np.abs(new - x))) / float(dt))
        x = new
    return x, rates


# --- fixed-point chip (issue 3): the bit-exact contract, one Python integer at a time ---

def _q_naive(v, Fs):
    """q(v) = clamp(rint(v * 2^Fs), -2^Fs, 2^Fs); Python's round() is half-to-even."""
    one = 2 ** Fs
    return max(-one, min(one, round(float(v) * one)))


def _clamp_naive(v, bits):
    lo, hi = -(2 ** (bits - 1)), 2 ** (bits - 1) - 1
    return max(lo, min(hi, v)), v < lo or v > hi


def _virtual_naive(a, i, j, kind, fixed_value):
    """a[i][j] with the boundary rule for indices outside the array."""
    h, w = len(a), len(a[0])
    if 0 <= i < h and 0 <= j < w:
        return a[i][j]
    if kind == "fixed":
        return fixed_value
    if kind == "zero-flux":
        return a[min(max(i, 0), h - 1)][min(max(j, 0), w - 1)]
    return a[i % h][j % w]


def fixed_run_naive(A, B, z, u, x0, *, steps, h=0.125, state_bits=12, template_bits=12,
                    template_frac=9, acc_bits=32, rounding="nearest", boundary="fixed",
                    boundary_value=0.0):
    """The issue-3 fixed-point contract, literally. Returns (xq as int lists of lists,
    accumulator saturations, coefficient saturations)."""
    Fs, Ft = state_bits - 2, template_frac
    one = 2 ** Fs
    A, B = np.asarray(A, float), np.asarray(B, float)
    r = A.shape[0] // 2
    coef_sat = 0
    Aq, Bq = [], []
    for K, out, centre_term in ((A, Aq, True), (B, Bq, False)):
        for di in range(2 * r + 1):
            row = []
            for dj in range(2 * r + 1):
                v = h * K[di, dj] + ((1 - h) if centre_term and di == dj == r else 0.0)
                c, hit = _clamp_naive(round(v * 2 ** Ft), template_bits)
                coef_sat += hit
                row.append(c)
            out.append(row)
    H, W = np.shape(x0)
    zmap = np.broadcast_to(np.asarray(z, float), (H, W))
    uq = [[_q_naive(u[i][j], Fs) for j in range(W)] for i in range(H)]
    xq = [[_q_naive(x0[i][j], Fs) for j in range(W)] for i in range(H)]
    bq = _q_naive(boundary_value, Fs)
    g = [[round(h * zmap[i, j] * 2 ** (Fs + Ft))
          + sum(Bq[di][dj] * _virtual_naive(uq, i + di - r, j + dj - r, boundary, bq)
                for di in range(2 * r + 1) for dj in range(2 * r + 1))
          for j in range(W)] for i in range(H)]
    acc_sat = 0
    for _ in range(steps):
        new = []
        for i in range(H):
            row = []
            for j in range(W):
                acc = g[i][j] + sum(Aq[di][dj] * _virtual_naive(xq, i + di - r, j + dj - r,
                                                                boundary, bq)
                                    for di in range(2 * r + 1) for dj in range(2 * r + 1))
                acc, hit = _clamp_naive(acc, acc_bits)
                acc_sat += hit
                v = (acc + 2 ** (Ft - 1)) // 2 ** Ft if rounding == "nearest" else acc // 2 ** Ft
                row.append(max(-one, min(one, v)))
            new.append(row)
        xq = new
    return xq, acc_sat, coef_sat


# --- analog chip (issue 3): FSR Euler-Maruyama with per-cell coefficients, in numpy ----

_U64 = np.uint64


def splitmix64_naive(z):
    """splitmix64 on a uint64 array (numpy's uint64 arithmetic wraps like the kernel's)."""
    with np.errstate(over="ignore"):
        z = z + _U64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> _U64(30))) * _U64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> _U64(27))) * _U64(0x94D049BB133111EB)
    return z ^ (z >> _U64(31))


def unit_noise_naive(key, step, shape):
    """The kernel's noise for one step: four 16-bit fields of splitmix64(cell counter),
    summed, centred and scaled to unit variance (Irwin-Hall n = 4)."""
    with np.errstate(over="ignore"):
        k = splitmix64_naive(_U64(key) ^ splitmix64_naive(np.array(step, dtype=_U64)))
        z = splitmix64_naive(k + np.arange(shape[0] * shape[1], dtype=_U64).reshape(shape))
    m = _U64(0xFFFF)
    s = (z & m) + ((z >> _U64(16)) & m) + ((z >> _U64(32)) & m) + (z >> _U64(48))
    return (s.astype(float) - 4 * 65535 / 2) / np.sqrt(4 * (65536.0**2 - 1) / 12)


def analog_run_naive(x0, g, coef, inv_tau, dt, steps, boundary_kind, value, noise, key):
    """x <- clip(x + dt*inv_tau*(-x + sum_t coef[t] * shifted x + g) + noise*sqrt(dt)*n).
    ``coef`` is ((2r+1)^2, H, W) in row-major tap order."""
    k = int(round(np.sqrt(coef.shape[0])))
    r = k // 2
    x = np.array(x0, dtype=float)
    h, w = x.shape
    for step in range(steps):
        p = pad_like_boundary(x, r, boundary_kind, value)
        f = g - x
        for t in range(coef.shape[0]):
            di, dj = divmod(t, k)
            f = f + coef[t] * p[di:di + h, dj:dj + w]
        x = x + dt * inv_tau * f
        if noise:
            x = x + noise * np.sqrt(dt) * unit_noise_naive(key, step, (h, w))
        x = np.clip(x, -1.0, 1.0)
    return x


def small_noise_naive(key, step, n):
    """The small-network kernel's noise: splitmix64(key ^ splitmix64(step * P + cell))."""
    with np.errstate(over="ignore"):
        c = _U64(step) * _U64(0x100000001B3) + np.arange(n, dtype=_U64)
        z = splitmix64_naive(_U64(key) ^ splitmix64_naive(c))
    m = _U64(0xFFFF)
    s = (z & m) + ((z >> _U64(16)) & m) + ((z >> _U64(32)) & m) + (z >> _U64(48))
    return (s.astype(float) - 4 * 65535 / 2) / np.sqrt(4 * (65536.0**2 - 1) / 12)


def small_fsr_run(x, u, A, B, z, inv_tau, shape, boundaries, src, noise, dt, steps, key):
    """Layers (q, H*W) of FSR cells, every layer reading the previous step of all layers:
    x_q <- clip(x_q + dt*inv_tau_q*(-x_q + A_q (*) x_q + B_q (*) v_q + z_q) + noise_q
    sqrt(dt) n), v_q = the external input u_q or the output of layer src[q]. Per-cell
    coefficients A, B (q, taps, H*W) in row-major tap order; boundaries (kind, value)."""
    h, w = shape
    k = int(round(np.sqrt(A.shape[1])))
    r = k // 2
    x = np.array(x, float)
    n_layers = x.shape[0]
    for step in range(steps):
        old = x.copy()
        for q in range(n_layers):
            kind, value = boundaries[q]

            def corr(coef, v, kind=kind, value=value):
                p = pad_like_boundary(v.reshape(h, w), r, kind, value)
                out = np.zeros((h, w))
                for t in range(k * k):
                    di, dj = divmod(t, k)
                    out += coef[t].reshape(h, w) * p[di:di + h, dj:dj + w]
                return out.ravel()

            v = u[q] if src[q] < 0 else old[src[q]]
            f = -old[q] + corr(A[q], old[q]) + corr(B[q], v) + z[q]
            new = old[q] + dt * inv_tau[q] * f
            if noise[q]:
                new = new + noise[q] * np.sqrt(dt) * small_noise_naive(key, step, x.size)[
                    q * h * w:(q + 1) * h * w]
            x[q] = np.clip(new, -1.0, 1.0)
    return x
