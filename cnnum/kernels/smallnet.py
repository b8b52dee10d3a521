"""Small networks (a few cells per layer, the hexapod's controllers), one call per run.

Three kernel families over the same flat tables (:class:`cnnum.network.FlatNetwork`),
one per chip arithmetic:
- uniform float coefficients (the ideal model, :class:`cnnum.tinynet.TinySimulator`):
  Euler or RK4 steps of every layer, and a whole control tick (sensors in, outputs
  gathered) in one call (``tick``);
- per-cell float coefficients, FSR, counter-based noise (the analog chip,
  ``small_fsr_run``);
- integers (the fixed-point chip, ``fixed_advance``: the contract is written in
  :mod:`cnnum.backends.fixed_network`; ``fixed_tick``: a controller's whole control
  tick on the chip's state grid, memories and converters included).

The hexapod's controllers are two or three layers of six cells. At that size a general
kernel's cost is all per call, so each kernel takes a whole network run at once.
Within a run, a cell's derivative is a short chain of dependent adds, so the float
kernels lay the cells out flat and step LANES of them side by side, each cell's sum in
its one stated order (tests compare plain loops bit for bit: recorded walks depend on
every last bit). The analog family's tables:

- ``tables[q]`` (cells, taps): the flat neighbour index of each tap of layer q's boundary,
  -1 for a virtual cell of a fixed boundary (value ``fills[q]``), as
  :func:`cnnum.kernels.padding.neighbour_table` builds it;
- ``A[q]``, ``B[q]`` (taps, cells): per-cell coefficients (an analog chip instance's
  mismatched ones), ``z[q]`` (cells) bias with offsets, ``inv_tau[q]`` (cells);
- ``src[q]``: the layer whose output layer q's B term reads (-1: its external input,
  folded into ``g0[q]`` by the caller).

Per step every layer reads the previous step's states of all layers (Jacobi order, as
:class:`cnnum.network.NetworkSimulator`), the state is clipped to [-1, 1] (FSR), and
noise ``amp[q]`` times a unit-variance Irwin-Hall variate of (key, step, layer, cell) is
added: counter-based, so a run's noise depends only on its key, never on how it is split.
The slow twin is ``tests/naive.py::small_fsr_run``.
"""

from __future__ import annotations

import numpy as np

from .analog import IRWIN_HALL_MEAN, IRWIN_HALL_SD, fields16, splitmix64
from .config import jit, twin
from .fixed_grid import state_codes, state_grid
from .padding import copy2d

__all__ = ["euler_advance", "fixed_advance", "fixed_input_term", "fixed_tick", "fold_input",
           "gather", "rk4_advance", "small_fsr_run", "tick"]


@jit()
def unit_noise(key, step, cell):
    """A unit-variance, zero-mean Irwin-Hall(4) variate of (key, step, cell)."""
    z = splitmix64(key ^ splitmix64(np.uint64(step) * np.uint64(0x100000001B3)
                                    + np.uint64(cell)))
    return (float(fields16(z)) - IRWIN_HALL_MEAN) / IRWIN_HALL_SD


# Cells stepped side by side, four independent chains of adds (the loops write out four
# lanes): against the one-cell-at-a-time kernels of e93f9ab run from a copy in the same
# minutes, benchmarks/bench_tick.py on the bundled controllers (call overheads included)
# read the ideal fused tick 1.45x faster, ace16k's network advance 1.18x.
LANES = 4


@jit(inline="always")
def _lane_sums(f0, f1, f2, f3, w, i, values):
    """Four sums side by side: lane l adds w[m, l] * values[i[m, l]] for each slot m in
    order, a zero weight skipped (a select, not a branch; skipping keeps a -0.0 sum's
    sign). Inlined, so the four chains stay in registers."""
    for m in range(w.shape[0]):
        f0 = f0 + w[m, 0] * values[i[m, 0]] if w[m, 0] != 0.0 else f0
        f1 = f1 + w[m, 1] * values[i[m, 1]] if w[m, 1] != 0.0 else f1
        f2 = f2 + w[m, 2] * values[i[m, 2]] if w[m, 2] != 0.0 else f2
        f3 = f3 + w[m, 3] * values[i[m, 3]] if w[m, 3] != 0.0 else f3
    return f0, f1, f2, f3


@jit()
def _fsr_tables(x, g0, A, B, z, inv_tau, tables, fills, src, amp, dt, idx, wt, base, rate,
                noise, buf):
    """small_fsr_run's per-call tables. Unit u = q * cells + c is lane u % LANES of group
    u // LANES; per group and tap (B's taps, then A's): each lane's weight and the index
    of the value it multiplies in a state buffer of ``P`` units (P = groups * LANES,
    the padding lanes weigh nothing) plus one slot per layer holding its fill value.
    ``base``: a unit's drive before its taps (g0 for an external input, else z);
    ``rate``: dt * inv_tau, as the step's product (dt * inv_tau) * f groups it."""
    n_layers, n_cells = x.shape
    n_taps = A.shape[1]
    P = base.shape[0]
    for q in range(n_layers):
        s = src[q]
        buf[0, P + q] = fills[q]
        buf[1, P + q] = fills[q]
        for c in range(n_cells):
            u = q * n_cells + c
            grp, lane = u // LANES, u % LANES
            buf[0, u] = x[q, c]
            base[u] = g0[q, c] if s < 0 else z[q, c]
            rate[u] = dt * inv_tau[q, c]
            noise[u] = amp[q]
            for t in range(n_taps):
                i = tables[q][c, t]
                if s >= 0:
                    idx[grp, t, lane] = P + q if i < 0 else s * n_cells + i
                    wt[grp, t, lane] = B[q, t, c]
                idx[grp, n_taps + t, lane] = P + q if i < 0 else q * n_cells + i
                wt[grp, n_taps + t, lane] = A[q, t, c]


@jit()
def small_fsr_run(x, g0, A, B, z, inv_tau, tables, fills, src, amp, dt, nsteps, key,
                  step0):
    """Advance x (layers, cells) in place by ``nsteps`` FSR steps of ``dt``; steps are
    numbered from ``step0`` for the noise. Returns the next step number.

    Each cell's derivative is summed in one fixed order: -x, its drive (g0, or z then
    B's taps), A's taps, zero weights skipped (an ace16k walk is recorded to the last
    bit). A lone cell's sum is a chain of dependent adds, so LANES cells go side by side
    (``_fsr_tables``), each still in its own order."""
    n_layers, n_cells = x.shape
    n_taps = A.shape[1]
    groups = (n_layers * n_cells + LANES - 1) // LANES
    P = groups * LANES
    idx = np.zeros((groups, 2 * n_taps, LANES), np.int64)
    wt = np.zeros((groups, 2 * n_taps, LANES))
    base, rate, noise = np.zeros(P), np.zeros(P), np.zeros(P)
    buf = np.zeros((2, P + n_layers))       # this step's states, the next step's
    _fsr_tables(x, g0, A, B, z, inv_tau, tables, fills, src, amp, dt, idx, wt, base, rate,
                noise, buf)
    f = np.empty(LANES)
    for k in range(nsteps):
        step = step0 + k
        cur = buf[k & 1]
        nxt = buf[1 - (k & 1)]
        for grp in range(groups):
            u0 = grp * LANES
            f[0], f[1], f[2], f[3] = _lane_sums(
                -cur[u0] + base[u0], -cur[u0 + 1] + base[u0 + 1], -cur[u0 + 2] + base[u0 + 2],
                -cur[u0 + 3] + base[u0 + 3], wt[grp], idx[grp], cur)
            for lane in range(LANES):
                u = u0 + lane
                v = cur[u] + rate[u] * f[lane]
                if noise[u] > 0.0:
                    v += noise[u] * unit_noise(key, step, u)
                nxt[u] = -1.0 if v < -1.0 else (1.0 if v > 1.0 else v)
    last = buf[nsteps & 1]
    for q in range(n_layers):
        for c in range(n_cells):
            x[q, c] = last[q * n_cells + c]
    return step0 + nsteps


@jit()
def fold_input(u, B, z, table, fill, out):
    """out[c] = z[c] + sum_t B[t, c] * u[table[c, t]]: a layer's constant drive."""
    for c in range(out.size):
        acc = z[c]
        for t in range(B.shape[0]):
            w = B[t, c]
            if w != 0.0:
                i = table[c, t]
                acc += w * (fill if i < 0 else u[i])
        out[c] = acc


# --- uniform coefficients: the ideal model's small networks -------------------------

@jit()
def gather(values, table, fill, kernel, out):
    """out[c] = sum_n kernel[n] * values[table[c, n]] (fill for index -1), zeros skipped."""
    for c in range(table.shape[0]):
        s = 0.0
        for n in range(table.shape[1]):
            w = kernel[n]
            if w != 0.0:
                t = table[c, n]
                s += w * (fill if t < 0 else values[t])
        out[c] = s


@jit()
def _feedback(x, g, K, dst, src, tables, fills, fsr):
    """The advance kernels' flat form of a network (set up once per call): unit
    u = q * cells + c is lane u % LANES of group u // LANES (padding lanes weigh
    nothing). Per group and slot m, each lane's m-th non-zero feedback weight in its sum's
    order (the terms t with dst[t] == q in order, each term's taps in order) and the index
    of the output it multiplies in ``yb`` (the clipped states, then one slot per layer
    holding its fill value: every term reads through its destination's boundary,
    cnnum.network's rule). Returns (W, I, yb, x, g, fsr) with x, g and fsr per unit."""
    n_layers, n_cells = x.shape
    P = (n_layers * n_cells + LANES - 1) // LANES * LANES
    slots = np.zeros(n_layers, np.int64)
    for t in range(K.shape[0]):
        for n in range(K.shape[1]):
            if K[t, n] != 0.0:
                slots[dst[t]] += 1
    W = np.zeros((P // LANES, max(1, slots.max()), LANES))
    I = np.zeros((P // LANES, max(1, slots.max()), LANES), np.int64)
    yb = np.zeros(P + n_layers)
    xf, gf, ff = np.zeros(P), np.zeros(P), np.zeros(P, np.bool_)
    for q in range(n_layers):
        yb[P + q] = fills[q]
        for c in range(n_cells):
            u = q * n_cells + c
            xf[u], gf[u], ff[u] = x[q, c], g[q, c], fsr[q]
        m = 0
        for t in range(K.shape[0]):
            if dst[t] == q:
                for n in range(K.shape[1]):
                    w = K[t, n]
                    if w != 0.0:
                        for c in range(n_cells):
                            u = q * n_cells + c
                            i = tables[q][c, n]
                            W[u // LANES, m, u % LANES] = w
                            I[u // LANES, m, u % LANES] = (P + q if i < 0
                                                           else src[t] * n_cells + i)
                        m += 1
    return W, I, yb, xf, gf, ff


@jit(inline="always")
def _derivative(x, g, W, I, yb, k):
    """k = dx/dt = -x + g + the feedback terms on y = clip(x, -1, 1) (clipped once into
    ``yb``, not once per tap), flat units as :func:`_feedback` lays them out. Each unit's
    sum in the order (g - x), then its slots (:func:`_lane_sums`)."""
    for u in range(k.shape[0]):
        v = x[u]
        yb[u] = 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)
    for grp in range(W.shape[0]):
        u0 = grp * LANES
        k[u0], k[u0 + 1], k[u0 + 2], k[u0 + 3] = _lane_sums(
            g[u0] - x[u0], g[u0 + 1] - x[u0 + 1], g[u0 + 2] - x[u0 + 2], g[u0 + 3] - x[u0 + 3],
            W[grp], I[grp], yb)


@jit()
def _unflatten(xf, x):
    n_layers, n_cells = x.shape
    for q in range(n_layers):
        for c in range(n_cells):
            x[q, c] = xf[q * n_cells + c]


@jit()
def euler_advance(x, g, K, dst, src, tables, fills, fsr, dt, nsteps):
    """Advance states x (layers, cells) in place by ``nsteps`` Euler steps of ``dt``."""
    W, I, yb, xf, gf, ff = _feedback(x, g, K, dst, src, tables, fills, fsr)
    k1 = np.empty_like(xf)
    for _ in range(nsteps):
        _derivative(xf, gf, W, I, yb, k1)
        for u in range(xf.size):
            v = xf[u] + dt * k1[u]
            if ff[u]:
                v = 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)
            xf[u] = v
    _unflatten(xf, x)


@jit()
def rk4_advance(x, g, K, dst, src, tables, fills, fsr, dt, nsteps):
    """``nsteps`` classical RK4 steps of dt (FSR layers clipped after each whole step, as
    cnnum.network does): the ideal model's continuous-time integrator."""
    W, I, yb, xf, gf, ff = _feedback(x, g, K, dst, src, tables, fills, fsr)
    k1, k2, k3, k4 = (np.empty_like(xf), np.empty_like(xf), np.empty_like(xf),
                      np.empty_like(xf))
    xs = np.empty_like(xf)
    for _ in range(nsteps):
        _derivative(xf, gf, W, I, yb, k1)
        for u in range(xf.size):
            xs[u] = xf[u] + 0.5 * dt * k1[u]
        _derivative(xs, gf, W, I, yb, k2)
        for u in range(xf.size):
            xs[u] = xf[u] + 0.5 * dt * k2[u]
        _derivative(xs, gf, W, I, yb, k3)
        for u in range(xf.size):
            xs[u] = xf[u] + dt * k3[u]
        _derivative(xs, gf, W, I, yb, k4)
        for u in range(xf.size):
            v = xf[u] + dt / 6.0 * (k1[u] + 2.0 * k2[u] + 2.0 * k3[u] + k4[u])
            if ff[u]:
                v = 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)
            xf[u] = v
    _unflatten(xf, x)


def tick(x, u, g, bias, Kc, cdst, csrc, K, dst, src, tables, fills, fsr, dt, nsteps,
         sensors, sensor_layer, cells, out_layers, gains, out, rk4):
    """One control tick in one call: scatter the sensors into the sensor layer's input,
    fold the input terms into g, advance (RK4 if ``rk4``, else Euler), gather the driven
    layers' outputs (x gains). One compiled tick per method, picked here: a tick that
    named both would compile both."""
    run = _tick_rk4 if rk4 else _tick_euler
    run(x, u, g, bias, Kc, cdst, csrc, K, dst, src, tables, fills, fsr, dt, nsteps, sensors,
        sensor_layer, cells, out_layers, gains, out)


def _tick(x, u, g, bias, Kc, cdst, csrc, K, dst, src, tables, fills, fsr, dt, nsteps,
          sensors, sensor_layer, cells, out_layers, gains, out):
    n_layers, n_cells = x.shape
    if sensor_layer >= 0:
        for i in range(cells.size):
            u[sensor_layer, cells[i]] = sensors[i]
    for q in range(n_layers):
        for c in range(n_cells):
            g[q, c] = bias[q, c]
    for t in range(Kc.shape[0]):
        d = cdst[t]
        s = csrc[t]
        table = tables[d]
        for c in range(n_cells):
            acc = 0.0
            for n in range(Kc.shape[1]):
                w = Kc[t, n]
                if w != 0.0:
                    idx = table[c, n]
                    acc += w * (fills[d] if idx < 0 else u[s, idx])
            g[d, c] += acc
    _advance(x, g, K, dst, src, tables, fills, fsr, dt, nsteps)
    m = cells.size
    for k in range(out_layers.size):
        q = out_layers[k]
        for i in range(m):
            v = x[q, cells[i]]
            v = 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)
            out[k * m + i] = gains[k] * v


# _tick's integrator, bound per compiled twin (the name alone is for readers and linters).
_advance = None
_tick_rk4 = jit()(twin(_tick, "rk4", _advance=rk4_advance))
_tick_euler = jit()(twin(_tick, "euler", _advance=euler_advance))


# --- integers: the fixed-point chip's small networks --------------------------------

@jit()
def _int_gather(K, values, table, fill, c):
    s = np.int64(0)
    for n in range(K.shape[0]):
        w = K[n]
        if w != 0:
            t = table[c, n]
            s += w * (fill if t < 0 else values[t])
    return s


@jit()
def fixed_input_term(Bq, uq, table, fill, gz, out):
    for c in range(out.shape[0]):
        out[c] = gz[c] + _int_gather(Bq, uq, table, fill, c)


@jit(inline="always")
def _stored(g, gshift, ghalf, glo, ghi):
    """g as the chip stores a run's constant, and whether it was clamped:
    clamp((g + ghalf) >> gshift, glo, ghi) << gshift (``fx.store_constant``'s word)."""
    word = (g + ghalf) >> gshift
    if word < glo:
        return glo << gshift, 1
    if word > ghi:
        return ghi << gshift, 1
    return word << gshift, 0


@jit()
def fixed_advance(x, prev, gext, gz, Aq, Bq, src, tables, fills, shift, half, one, lo, hi,
                  gshift, ghalf, glo, ghi, nsteps):
    """``nsteps`` integer steps of every layer, the contract of
    :mod:`cnnum.backends.fixed_network`; a layer reading another layer stores its g each
    step: ``clamp((g + ghalf) >> gshift, glo, ghi) << gshift`` (gshift 0, ghalf 0 and the
    int64 range keep it whole). Returns (accumulator saturations, stored-g saturations)."""
    n_layers, n_cells = x.shape
    nsat = 0
    gsat = 0
    for _ in range(nsteps):
        copy2d(prev, x)
        for q in range(n_layers):
            s = src[q]
            table = tables[q]
            fill = fills[q]
            for c in range(n_cells):
                if s < 0:
                    acc = gext[q, c]
                else:
                    acc, clamped = _stored(gz[q, c] + _int_gather(Bq[q], prev[s], table,
                                                                 fill, c),
                                           gshift, ghalf, glo, ghi)
                    gsat += clamped
                acc += _int_gather(Aq[q], prev[q], table, fill, c)
                if acc < lo:
                    acc = lo
                    nsat += 1
                elif acc > hi:
                    acc = hi
                    nsat += 1
                v = (acc + half) >> shift
                x[q, c] = -one if v < -one else (one if v > one else v)
    return nsat, gsat


@jit()
def fixed_tick(values, frac_bits, layer, x, prev, gext, gz, Aq, Bq, src, tables, fills,
               shift, half, one, lo, hi, gword, nsteps, out_layers, y, work, lams, outs):
    """A controller program's control tick on the fixed-point chip's network slot in one
    call, the calls the machine's handlers make in their order, on the state grid: IN
    (``values`` through the converter, ``lams[0]``, a LAM write of it: each
    ``state_grid``), NIN (its codes, ``state_codes``, into layer ``layer``'s input term,
    ``fixed_input_term``, stored as a run's constant: ``gword`` = (shift, half, lo, hi)
    of :func:`fixed_advance`), NRUN (``fixed_advance``; ``y`` = x / one), then per driven
    layer k of ``out_layers`` NOUT (``lams[1 + k]`` = the grid of its outputs) and OUT
    (``outs[k]`` = the grid of that LAM). ``lams``: (1 + K, ...) of any cell shape,
    ``outs``: (K, cells); ``work``: (cells,) float scratch.
    Returns (stored-g saturations of the input, accumulator saturations, stored-g
    saturations of the run): counted, never errors (a strict chip runs the general
    path, whose error names the instruction)."""
    gshift, ghalf, glo, ghi = gword
    lams = lams.reshape(lams.shape[0], -1)
    state_grid(values, frac_bits, work)
    lam_in = lams[0]
    state_grid(work, frac_bits, lam_in)
    codes = np.empty(lam_in.size, np.int64)
    state_codes(lam_in, frac_bits, codes)
    g = gext[layer]
    fixed_input_term(Bq[layer], codes, tables[layer], fills[layer], gz[layer], g)
    nin = 0
    for c in range(g.size):
        g[c], clamped = _stored(g[c], gshift, ghalf, glo, ghi)
        nin += clamped
    nsat, gsat = fixed_advance(x, prev, gext, gz, Aq, Bq, src, tables, fills, shift, half,
                               one, lo, hi, gshift, ghalf, glo, ghi, nsteps)
    n_layers, n_cells = x.shape
    scale = float(one)
    for q in range(n_layers):
        for c in range(n_cells):
            y[q, c] = x[q, c] / scale
    for k in range(out_layers.size):
        state_grid(y[out_layers[k]], frac_bits, lams[1 + k])
        state_grid(lams[1 + k], frac_bits, outs[k])
    return nin, nsat, gsat
