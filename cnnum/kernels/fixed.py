"""Kernels of the CASTLE-style fixed-point chip (no fastmath anywhere).

One step of the folded FSR update of a cell:
    acc = clamp(Aq (*) xq + g, acc_lo, acc_hi);  v = floor((acc + half) / 2^Ft);
    x = clamp(v, -one, one)
with ``half`` = 2^(Ft-1) for rounding to nearest, 0 for truncation.

Two exact implementations of the same integer arithmetic:
- ``int``: int64 throughout, ``>>`` (an arithmetic shift, i.e. floor division);
- ``float``: the integers carried in float32 or float64 registers. The caller picks it
  only when the worst case |acc| + half is below 2^24 (float32) or 2^53 (float64), where
  every product, partial sum, the scaling by 2^-Ft and the floor are exact; it
  vectorises far better (AVX has no fast int64 multiply).
Steps are driven by :mod:`cnnum.kernels.banding`, the temporal-blocking driver shared
with the ideal kernel (k steps per parallel launch); this module gives it the row kernels
and, for a centre-only A, an r = 0 schedule. The float kernel runs the radius A actually
has (zero outer rings dropped: they multiply frame cells by zero) and reads g laid out
like the band buffers:
- 3x3, when the worst case proves the accumulator cannot saturate (nothing to count):
  the step's rows as one flat run of cells (the frame cells between rows get throw-away
  values, which the driver overwrites by the boundary rule), in two passes over blocks
  of cells with fused multiply-adds (exact: every value is an integer in range);
- 3x3 that may saturate: row by row, the saturations counted, nine products in registers;
- centre-only (EDGE, ...): no coupling, so each row goes through the launch's k steps
  while it is in L1 (the driver's local schedule), saturations counted where possible;
- other radii, and the int arithmetic: one coefficient at a time over contiguous columns,
  zero coefficients skipped.
Selects instead of branches throughout. The slow integer twin is
``tests/naive.py::fixed_run``.
"""

from __future__ import annotations

import numpy as np

from .banding import banded_run, buffers, chip_driver, effective, given, laid_out, plan, wrap
from .config import jit
from .planar import fma

__all__ = ["fixed_run"]

FLAT_BLOCK = 1024   # cells per block of the flat 3x3 step (measured: 1024 best, 320 4 % slower)
# Most steps per parallel launch (the driver's default is 32): a band's halo is k rows
# (r = 1) recomputed by its worker, and at 240x320 in two bands 16 steps a launch cost 5 %
# less than 30 (measured, 8 to 30 tried). A busy machine runs one whole band (no halo, up
# to the driver's 256 steps a launch) either way.
KMAX = 16

# The two row kernels are the same source but for the line that scales the accumulator
# back (kept as two plain functions: sharing a helper defeated vectorisation).


@jit()
def _int_rows(L, Ln, p0, p1, shift, h, own0, own1, step, params, acc):
    count = 0
    for p in range(p0, p1):
        n = _int_row(L, Ln, p, wrap(p + shift, h), params, acc)
        if own0 <= p < own1:
            count += n
    return count


@jit()
def _int_row(L, Ln, p, gi, params, acc):
    g, Aq, r, shift, half, one, acc_lo, acc_hi = params
    w = acc.shape[0]
    k = 2 * r + 1
    grow = g[gi]
    for j in range(w):
        acc[j] = grow[j]
    for di in range(k):
        for dj in range(k):
            c = Aq[di, dj]
            if c != 0:
                src = L[p - r + di, dj:dj + w]
                for j in range(w):
                    acc[j] += c * src[j]
    out = Ln[p, r:r + w]
    nsat = 0
    for j in range(w):
        a = acc[j]
        nsat += (a < acc_lo) | (a > acc_hi)
        a = acc_lo if a < acc_lo else a
        a = acc_hi if a > acc_hi else a
        v = (a + half) >> shift  # arithmetic shift: floor division by 2^Ft
        v = -one if v < -one else v
        out[j] = one if v > one else v
    return nsat


@jit()
def _float_row3(y0, y1, y2, out, grow, Aq, scale, half, one, acc_lo, acc_hi):
    """r = 1 with saturations counted, all nine products in registers (no accumulator
    row traffic; exact in any order, see the module doc). Cell j of ``out`` reads
    y0[j:j+3], y1[j:j+3], y2[j:j+3] (the rows above, at, below) and grow[j]."""
    w = grow.shape[0]
    a00, a01, a02 = Aq[0, 0], Aq[0, 1], Aq[0, 2]
    a10, a11, a12 = Aq[1, 0], Aq[1, 1], Aq[1, 2]
    a20, a21, a22 = Aq[2, 0], Aq[2, 1], Aq[2, 2]
    nsat = 0
    for j in range(w):
        a = (grow[j] + a00 * y0[j] + a01 * y0[j + 1] + a02 * y0[j + 2] + a10 * y1[j]
             + a11 * y1[j + 1] + a12 * y1[j + 2] + a20 * y2[j] + a21 * y2[j + 1]
             + a22 * y2[j + 2])
        nsat += (a < acc_lo) | (a > acc_hi)
        a = acc_lo if a < acc_lo else a
        a = acc_hi if a > acc_hi else a
        v = np.floor((a + half) * scale)
        v = -one if v < -one else v
        out[j] = one if v > one else v
    return nsat


# The flat 3x3 step without saturation checks, in two passes over blocks of cells (the
# top and middle rows' six taps into t, then the bottom row's three and the scaling):
# one pass with all nine coefficients live left too few vector registers, and the
# broadcast coefficients were reloaded from the stack every vector (measured 1.3x
# slower). Products and sums are integers below 2^24 (2^53), exact in any order, so fused
# multiply-adds change nothing; nor does scaling (a + half) by 2^-Ft as one fma.
@jit(inline="always")
def _taps01(y0, y1, grow, t, a00, a01, a02, a10, a11, a12, n):
    for j in range(n):
        s = fma(a00, y0[j], grow[j])
        s = fma(a01, y0[j + 1], s)
        s = fma(a02, y0[j + 2], s)
        s = fma(a10, y1[j], s)
        s = fma(a11, y1[j + 1], s)
        t[j] = fma(a12, y1[j + 2], s)


@jit(inline="always")
def _taps2(y2, t, out, a20, a21, a22, scale, hs, one, n):
    for j in range(n):
        a = fma(a22, y2[j + 2], fma(a21, y2[j + 1], fma(a20, y2[j], t[j])))
        v = np.floor(fma(a, scale, hs))
        v = -one if v < -one else v
        out[j] = one if v > one else v


@jit()
def _float_flat3(y0, y1, y2, out, grow, Aq, scale, half, one, t):
    """r = 1, no saturation possible: cell j of ``out`` from y0[j:j+3], y1[j:j+3],
    y2[j:j+3] and grow[j], in blocks of up to FLAT_BLOCK cells (t: scratch)."""
    n = grow.shape[0]
    block = min(FLAT_BLOCK, t.shape[0])
    hs = half * scale
    for j0 in range(0, n, block):
        m = min(block, n - j0)
        _taps01(y0[j0:], y1[j0:], grow[j0:], t, Aq[0, 0], Aq[0, 1], Aq[0, 2], Aq[1, 0],
                Aq[1, 1], Aq[1, 2], m)
        _taps2(y2[j0:], t, out[j0:], Aq[2, 0], Aq[2, 1], Aq[2, 2], scale, hs, one, m)


@jit()
def _float_rows(L, Ln, p0, p1, shift, h, own0, own1, step, params, acc):
    """The float kernel's step. Gp is g in the buffers' layout (row stride wp = w + 2r,
    interior at column r, zero frame cells), with hh rows above and below (wrapped when
    periodic): buffer row p reads Gp row p + shift + hh."""
    Gp, hh, Aq, r, scale, half, one, acc_lo, acc_hi, check = params
    wp = L.shape[1]
    w = wp - 2 * r
    if r == 1 and not check:
        # Nothing to count: the rows p0..p1-1 as one flat run (one long loop instead of a
        # short one per row: measured 1.2x). The 2r frame cells between two rows get
        # throw-away values, which the driver then overwrites by the boundary rule.
        a, b = p0 * wp + 1, (p1 - 1) * wp + 1 + w
        goff = (shift + hh) * wp
        ys = L.reshape(-1)
        gs = Gp.reshape(-1)
        _float_flat3(ys[a - wp - 1:], ys[a - 1:], ys[a + wp - 1:], Ln.reshape(-1)[a:b],
                     gs[a + goff:b + goff], Aq, scale, half, one, acc)
        return 0
    count = 0
    for p in range(p0, p1):
        grow = Gp[p + shift + hh, r:r + w]
        if r == 1:
            n = _float_row3(L[p - 1], L[p], L[p + 1], Ln[p, 1:1 + w], grow, Aq, scale, half,
                            one, acc_lo, acc_hi)
        else:
            n = _float_row(L, Ln, p, grow, params, acc)
        if own0 <= p < own1:
            count += n
    return count


@jit()
def _float_row(L, Ln, p, grow, params, acc):
    Aq, r, scale, half, one, acc_lo, acc_hi = params[2:9]
    w = L.shape[1] - 2 * r
    k = 2 * r + 1
    for j in range(w):
        acc[j] = grow[j]
    for di in range(k):
        for dj in range(k):
            c = Aq[di, dj]
            if c != 0:
                src = L[p - r + di, dj:dj + w]
                for j in range(w):
                    acc[j] += c * src[j]
    out = Ln[p, r:r + w]
    nsat = 0
    for j in range(w):
        a = acc[j]
        nsat += (a < acc_lo) | (a > acc_hi)
        a = acc_lo if a < acc_lo else a
        a = acc_hi if a > acc_hi else a
        v = np.floor((a + half) * scale)  # scale = 2^-Ft: exact
        v = -one if v < -one else v
        out[j] = one if v > one else v
    return nsat


@jit()   # a unit of its own: inlined, it cost the parallel launcher's compile more
def _local_rows(xa, xb, a, b, k, rec_from, params, mx):
    """The driver's r = 0 schedule for a centre-only A: each row of [a, b) from xa through
    k steps into xb while it is in L1; the largest change of step s >= rec_from into
    mx[s] (kept if larger). Returns the saturations."""
    Gp, hh, Aq, r, scale, half, one, acc_lo, acc_hi, check = params
    c = Aq[0, 0]
    nsat = 0
    for i in range(a, b):
        xr = xb[i]
        src = xa[i]
        grow = Gp[i]
        w = xr.shape[0]
        for j in range(w):
            xr[j] = src[j]
        for s in range(k):
            m = 0.0
            rec = s >= rec_from
            if check:
                for j in range(w):
                    xo = xr[j]
                    acc = grow[j] + c * xo
                    nsat += (acc < acc_lo) | (acc > acc_hi)
                    acc = acc_lo if acc < acc_lo else acc
                    acc = acc_hi if acc > acc_hi else acc
                    v = np.floor((acc + half) * scale)
                    v = -one if v < -one else v
                    v = one if v > one else v
                    xr[j] = v
                    m = max(m, abs(v - xo))   # exact: integers below 2^24
            elif rec:
                for j in range(w):
                    xo = xr[j]
                    v = np.floor((grow[j] + c * xo + half) * scale)
                    v = -one if v < -one else v
                    v = one if v > one else v
                    xr[j] = v
                    m = max(m, abs(v - xo))
            else:
                for j in range(w):
                    v = np.floor((grow[j] + c * xr[j] + half) * scale)
                    v = -one if v < -one else v
                    xr[j] = one if v > one else v
            if rec and m > mx[s]:
                mx[s] = m
    return nsat


# The driver's copies for the two row kernels (see banding.chip_driver); the float one
# also steps centre-only templates (r = 0) with the local schedule.
INT_ROWS = chip_driver("fixed_int", _int_rows)
FLOAT_ROWS = chip_driver("fixed_float", _float_rows, _local_rows)


def fixed_run(x, g, Aq, r, Ft, half, one, acc_lo, acc_hi, kind, bvalue, nsteps, stop_below,
              arithmetic, layout=None):
    """Run up to ``nsteps`` steps in place on the state ``x`` (H, W): int64, or float32 /
    float64 holding integers when ``arithmetic`` is 'float' (see the module doc).
    Stops after the first step whose largest state change (in LSBs) is below
    ``stop_below`` (0: run every step, changes not tracked). Returns (steps done,
    accumulator saturations, largest change of the last step in LSBs or NaN).
    ``layout``: (bands, kmax, whole) instead of the automatic plan (tests)."""
    h, w = x.shape
    if arithmetic != "int":
        # The float kernel runs the radius A actually has: centre-only (EDGE) cells step
        # independently (r = 0, the local schedule), a 5x5 with a zero ring runs as 3x3.
        r, Aq = effective(np.asarray(Aq))
    local = r == 0 and arithmetic != "int"   # (the int kernel has no local schedule)
    layout = (plan(h, w, r, nsteps, stop_below > 0, kmax=KMAX, local=local) if layout is None
              else given(layout))
    # (the float kernel's accumulator scratch: blocks of the flat step, FLAT_BLOCK cells)
    scratch = buffers(h, w, r, layout, x.dtype, flat_acc=arithmetic != "int", local=local)
    if arithmetic == "int":
        # (a copy: a backend's folded templates are shared and read-only, and a read-only
        # array would compile the kernel a second time)
        params = (g, np.array(Aq, dtype=np.int64), r, Ft, half, one, acc_lo, acc_hi)
        user = INT_ROWS
        value = np.int64(bvalue)
    else:
        ft = x.dtype.type
        # Can the accumulator reach its limits at all? (x is the state, |x| <= one.)
        worst = float(np.abs(Aq).sum()) * one + max(float(g.max()), -float(g.min()))
        check = not (worst <= acc_hi and -worst >= acc_lo)
        hh = 0 if layout[2] or local else layout[1] * r
        params = (laid_out(g, hh, kind, r, w + 2 * r, x.dtype), hh, Aq.astype(x.dtype), r,
                  ft(2.0 ** -Ft), ft(half), ft(one), ft(acc_lo), ft(acc_hi), check)
        user = FLOAT_ROWS
        value = ft(bvalue)
    done, saturations, last = banded_run(user, x, params, r, kind, value, layout, nsteps,
                                         float(stop_below), scratch)
    return int(done), int(saturations), float(last)
