"""Single-layer kernels for large arrays: the hot path of the ideal backend.

The state update of one layer,  dx/dt = -x + A (*) y + g,  with g = B (*) u + z
computed once per run (u does not change during a transient). ``(*)`` is correlation:
A[0, 1] weights the north neighbour. One forward-Euler step is

    x <- x + dt * d,    d = g - x + A (*) y,    y = clip(x, -1, 1)

and the FSR model clips the new state too. The drive d is computed in full before it is
scaled by dt, so cells at an exact equilibrium (d == 0 with dyadic coefficients) never
move. All arithmetic is in the array's dtype; products are accumulated with fused
multiply-adds (``fma``: one correctly rounded operation each, not a fastmath licence, so
results do not depend on compiler choices).

Why it is fast:
- Temporal blocking (overlapped tiling), by the one driver of the picture kernels,
  :mod:`cnnum.kernels.banding` (shared with the chip kernels): bands of rows with halos
  of k*r rows advanced k steps per parallel launch in each thread's private buffers,
  which stay in the core's cache; small arrays run as one band on one thread with no halo
  at all. This module gives the driver its arithmetic (the row loading, the step, the
  write-back, the r = 0 schedule; ``banding.driver``) and its tuning (see :func:`_plan`).
- Long vectorised loops: the band buffers are padded rows used as one flat array,
  interior rows aligned to 32 bytes; the 3x3 case is fully unrolled (9 fmas per cell) and
  steps the band's rows as two halves side by side, each one flat run, so that one loop
  carries two independent fma chains (a cell's chain of 10 dependent fmas is long:
  measured 1.2-1.3x faster than one run on one thread); the 5x5 case runs three passes
  over blocks of cells (rows 0-1, rows 2-3, row 4 and the step: 10 coefficients live at
  a time; 1.8x faster than one pass).
  Each cell's fmas stay one chain in the same order (partial sums stored in the array's
  dtype), so the results are those of the plain loops bit for bit (``euler_run(...,
  fast=False)``, tests). Clipping is min/max, and the FSR/CY and with/without-max-change
  choices are made outside the loop.
- The max |dx/dt| reduction is computed only where it is needed: every step when a stop
  tolerance is given, otherwise only on the run's last step (for the report); a 3x3
  row's changes are stored and reduced after the row's loop, in the same order (a float
  max inside the loop kept it from vectorising: measured 2-3x slower with a tolerance).
- A template whose A is zero off the centre (EDGE, THRESHOLD, ...) couples no cells: each
  row is advanced through all its steps while it sits in L1. A 5x5 A whose outer ring is
  zero runs as 3x3.
The stop rule is exact (the driver re-runs a launch that went past the stop). Results do
not depend on the banding or the thread count (halo rows repeat exactly the same
arithmetic), so the plan may change from call to call: when other processes keep the
cores busy the run uses fewer threads (see config.free_threads), because a parallel launch
waits for its slowest, descheduled thread.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import prange
from numba.core import types
from numba.extending import intrinsic

from . import banding
from .config import free_threads, jit, pjit, twin
from .padding import fill_frame, fill_row_ends, set_interior

# fill_frame and set_interior are padding's, offered here too (the ideal backend's callers
# pad and run through this module).
__all__ = ["correlate_into", "correlate_into_serial", "euler_run", "fill_frame", "set_interior"]

# Tiling (see _plan; the plan's other constants are the driver's): at most KMAX steps per
# parallel launch, this kernel's own tuning (the chip kernels take 32).
KMAX = 8
# Whether the 3x3 step without a change measure runs its rows as two halves side by side
# (_two3); IDEAL_ONE_RUN, the copy with SPLIT = False, is the one-run step the tests
# compare it with (euler_run's ``fast``).
SPLIT = True
# Whether _row3 reduces a row's changes after its loop (IDEAL_ONE_RUN's copy: inside it).
APART = True
# Cells per block of the 5x5 step's passes (the partial sums stay in L1).
FIVE_BLOCK = 1024


@intrinsic
def fma(typingctx, a, b, c):
    """a * b + c rounded once (LLVM's llvm.fma), in the operands' float type."""
    if not (isinstance(a, types.Float) and a == b and b == c):
        return None

    def codegen(context, builder, signature, args):
        ty = context.get_value_type(signature.return_type)
        fn = builder.module.declare_intrinsic("llvm.fma", [ty], ir.FunctionType(ty, [ty] * 3))
        return builder.call(fn, args)

    return a(a, b, c), codegen


def _correlate_into(out, pad, K, r, add):
    """out (+)= K (*) interior of pad: the input term B (*) u, computed once per run."""
    h, w = out.shape
    k = 2 * r + 1
    for i in prange(h):
        if not add:
            for j in range(w):
                out[i, j] = 0.0
        for di in range(k):
            for dj in range(k):
                c = K[di, dj]
                if c != 0.0:
                    row = pad[i + di]
                    for j in range(w):
                        out[i, j] += c * row[j + dj]


correlate_into = pjit()(_correlate_into)
correlate_into_serial = jit()(twin(_correlate_into, "serial"))


# ---------------------------------------------------------------------------------------
# One row of one step. xr: the row's state (updated in place), gr: dt*g for the row,
# y0..y2 / ypad rows: the padded outputs around it, yn: the padded row of new outputs
# (interior at offset r). Returns max |x_new - x_old| over the row when ``rec``, else 0.


@jit()
def _row3(xr, gr, y0, y1, y2, yn, A, dt, lo, hi, fsr, rec, acc):
    """3x3 template, fully unrolled: 9 fmas for the drive, one for the step. With ``rec``
    (and APART) the changes go into the scratch ``acc`` and are reduced after the loop:
    a float max inside the loop keeps it from vectorising (no fastmath)."""
    a00, a01, a02 = A[0, 0], A[0, 1], A[0, 2]
    a10, a11, a12 = A[1, 0], A[1, 1], A[1, 2]
    a20, a21, a22 = A[2, 0], A[2, 1], A[2, 2]
    m = lo - lo
    w = xr.shape[0]
    if fsr and rec:
        for j in range(w):
            xo = xr[j]
            t = gr[j] - xo
            t = fma(a00, y0[j], t)
            t = fma(a01, y0[j + 1], t)
            t = fma(a02, y0[j + 2], t)
            t = fma(a10, y1[j], t)
            t = fma(a11, y1[j + 1], t)
            t = fma(a12, y1[j + 2], t)
            t = fma(a20, y2[j], t)
            t = fma(a21, y2[j + 1], t)
            t = fma(a22, y2[j + 2], t)
            v = min(max(fma(dt, t, xo), lo), hi)
            xr[j] = v
            yn[j + 1] = v
            if APART:
                acc[j] = abs(v - xo)
            else:
                m = max(m, abs(v - xo))
    elif fsr:
        for j in range(w):
            xo = xr[j]
            t = gr[j] - xo
            t = fma(a00, y0[j], t)
            t = fma(a01, y0[j + 1], t)
            t = fma(a02, y0[j + 2], t)
            t = fma(a10, y1[j], t)
            t = fma(a11, y1[j + 1], t)
            t = fma(a12, y1[j + 2], t)
            t = fma(a20, y2[j], t)
            t = fma(a21, y2[j + 1], t)
            t = fma(a22, y2[j + 2], t)
            v = min(max(fma(dt, t, xo), lo), hi)
            xr[j] = v
            yn[j + 1] = v
    elif rec:
        for j in range(w):
            xo = xr[j]
            t = gr[j] - xo
            t = fma(a00, y0[j], t)
            t = fma(a01, y0[j + 1], t)
            t = fma(a02, y0[j + 2], t)
            t = fma(a10, y1[j], t)
            t = fma(a11, y1[j + 1], t)
            t = fma(a12, y1[j + 2], t)
            t = fma(a20, y2[j], t)
            t = fma(a21, y2[j + 1], t)
            t = fma(a22, y2[j + 2], t)
            v = fma(dt, t, xo)
            xr[j] = v
            yn[j + 1] = min(max(v, lo), hi)
            if APART:
                acc[j] = abs(v - xo)
            else:
                m = max(m, abs(v - xo))
    else:
        for j in range(w):
            xo = xr[j]
            t = gr[j] - xo
            t = fma(a00, y0[j], t)
            t = fma(a01, y0[j + 1], t)
            t = fma(a02, y0[j + 2], t)
            t = fma(a10, y1[j], t)
            t = fma(a11, y1[j + 1], t)
            t = fma(a12, y1[j + 2], t)
            t = fma(a20, y2[j], t)
            t = fma(a21, y2[j + 1], t)
            t = fma(a22, y2[j + 2], t)
            v = fma(dt, t, xo)
            xr[j] = v
            yn[j + 1] = min(max(v, lo), hi)
    if rec and APART:
        for j in range(w):      # the same maxima in the same order
            m = max(m, acc[j])
    return m


@jit(inline="always")
def _taps3x2(t, u, a, y0, y1, y2, z0, z1, z2, j):
    """The 9 taps of a 3x3 template (a: its coefficients row by row) at cell j of two
    runs, t on rows y, u on rows z, each in _row3's order (inlined: the loops vectorise)."""
    t, u = fma(a[0], y0[j], t), fma(a[0], z0[j], u)
    t, u = fma(a[1], y0[j + 1], t), fma(a[1], z0[j + 1], u)
    t, u = fma(a[2], y0[j + 2], t), fma(a[2], z0[j + 2], u)
    t, u = fma(a[3], y1[j], t), fma(a[3], z1[j], u)
    t, u = fma(a[4], y1[j + 1], t), fma(a[4], z1[j + 1], u)
    t, u = fma(a[5], y1[j + 2], t), fma(a[5], z1[j + 2], u)
    t, u = fma(a[6], y2[j], t), fma(a[6], z2[j], u)
    t, u = fma(a[7], y2[j + 1], t), fma(a[7], z2[j + 1], u)
    return fma(a[8], y2[j + 2], t), fma(a[8], z2[j + 2], u)


@jit()
def _two3(x0, x1, g0, g1, y0, y1, y2, z0, z1, z2, n0, n1, A, dt, lo, hi, fsr):
    """Two runs of cells in one loop, 3x3: the first as _row3(x0, g0, y0, y1, y2, n0),
    the second as _row3(x1, g1, z0, z1, z2, n1), same length, no change measured. Each
    cell's fmas are in _row3's order; the two independent chains in one loop keep the FMA
    units busier than one long chain does (measured 1.2x on one thread)."""
    a = (A[0, 0], A[0, 1], A[0, 2], A[1, 0], A[1, 1], A[1, 2], A[2, 0], A[2, 1], A[2, 2])
    w = x0.shape[0]
    if fsr:
        for j in range(w):
            xo, xq = x0[j], x1[j]
            t, u = _taps3x2(g0[j] - xo, g1[j] - xq, a, y0, y1, y2, z0, z1, z2, j)
            v, vq = min(max(fma(dt, t, xo), lo), hi), min(max(fma(dt, u, xq), lo), hi)
            x0[j], x1[j] = v, vq
            n0[j + 1], n1[j + 1] = v, vq
    else:
        for j in range(w):
            xo, xq = x0[j], x1[j]
            t, u = _taps3x2(g0[j] - xo, g1[j] - xq, a, y0, y1, y2, z0, z1, z2, j)
            v, vq = fma(dt, t, xo), fma(dt, u, xq)
            x0[j], x1[j] = v, vq
            n0[j + 1], n1[j + 1] = min(max(v, lo), hi), min(max(vq, lo), hi)


@jit()
def _row_any(xr, gr, ys, base, wp, yn, Ad, r, dt, lo, hi, fsr, rec, acc):
    """Any radius: one pass per nonzero coefficient (acc: scratch). ``ys`` is a flat padded
    output buffer of row stride ``wp`` whose cell 0 of this run is ys[base]; ``yn`` the
    flat new outputs from that same cell on. Same fma order as _row3."""
    w = xr.shape[0]
    k = 2 * r + 1
    for j in range(w):
        acc[j] = gr[j] - xr[j]
    for di in range(k):
        row = ys[base + (di - r) * wp - r:]
        for dj in range(k):
            c = Ad[di, dj]
            if c != 0.0:
                src = row[dj:]
                for j in range(w):
                    acc[j] = fma(c, src[j], acc[j])
    m = lo - lo
    if rec:
        for j in range(w):
            t = fma(dt, acc[j], xr[j])
            v = min(max(t, lo), hi)
            m = max(m, abs((v if fsr else t) - xr[j]))
    if fsr:
        for j in range(w):
            v = min(max(fma(dt, acc[j], xr[j]), lo), hi)
            xr[j] = v
            yn[j] = v
    else:
        for j in range(w):
            t = fma(dt, acc[j], xr[j])
            xr[j] = t
            yn[j] = min(max(t, lo), hi)
    return m


@jit(inline="always")
def _taps5x2(t, ya, yb, c, j):
    """t + the 10 taps of two template rows (coefficients c) at cell j."""
    t = fma(c[0], ya[j], t)
    t = fma(c[1], ya[j + 1], t)
    t = fma(c[2], ya[j + 2], t)
    t = fma(c[3], ya[j + 3], t)
    t = fma(c[4], ya[j + 4], t)
    t = fma(c[5], yb[j], t)
    t = fma(c[6], yb[j + 1], t)
    t = fma(c[7], yb[j + 2], t)
    t = fma(c[8], yb[j + 3], t)
    return fma(c[9], yb[j + 4], t)


@jit(inline="always")
def _last5(t, c, y4, j):
    """t + the 5 taps of template row 4 (coefficients c) at cell j."""
    t = fma(c[0], y4[j], t)
    t = fma(c[1], y4[j + 1], t)
    t = fma(c[2], y4[j + 2], t)
    t = fma(c[3], y4[j + 3], t)
    return fma(c[4], y4[j + 4], t)


@jit()
def _row5(xr, gr, ys, base, wp, yn, Ad, r, dt, lo, hi, fsr, rec, acc):
    """5x5 template, fully unrolled (the signature of :func:`_row_any`, which it replaces
    for r = 2 in its own driver copy, IDEAL5), in three passes over blocks of up to
    FIVE_BLOCK cells: the taps of template rows 0-1 into acc, rows 2-3 added, row 4 and
    the step (one loop per (fsr, rec) as _row3: a branch inside the loop keeps it from
    vectorising). Each pass keeps its 10 coefficients in registers: one pass with all 25
    left too few vector registers (measured 1.8x slower). The partial sums
    are stored in the run's dtype, so each cell's fmas are one chain in _row_any's order
    (a zero coefficient adds an exact zero: the sums equal _row_any's, which skips it,
    but for the sign of a zero)."""
    y0, y1, y2 = ys[base - 2 * wp - 2:], ys[base - wp - 2:], ys[base - 2:]
    y3, y4 = ys[base + wp - 2:], ys[base + 2 * wp - 2:]
    a = (Ad[0, 0], Ad[0, 1], Ad[0, 2], Ad[0, 3], Ad[0, 4],
         Ad[1, 0], Ad[1, 1], Ad[1, 2], Ad[1, 3], Ad[1, 4],
         Ad[2, 0], Ad[2, 1], Ad[2, 2], Ad[2, 3], Ad[2, 4],
         Ad[3, 0], Ad[3, 1], Ad[3, 2], Ad[3, 3], Ad[3, 4],
         Ad[4, 0], Ad[4, 1], Ad[4, 2], Ad[4, 3], Ad[4, 4])
    m = lo - lo
    w = xr.shape[0]
    block = min(FIVE_BLOCK, acc.shape[0])
    t = acc[:block]
    c01, c23, c4 = a[0:10], a[10:20], a[20:25]
    for j0 in range(0, w, block):
        n = min(block, w - j0)
        xb, gb, nb = xr[j0:j0 + n], gr[j0:], yn[j0:]
        u0, u1, u2, u3, u4 = y0[j0:], y1[j0:], y2[j0:], y3[j0:], y4[j0:]
        for j in range(n):
            t[j] = _taps5x2(gb[j] - xb[j], u0, u1, c01, j)
        for j in range(n):
            t[j] = _taps5x2(t[j], u2, u3, c23, j)
        if fsr and rec:
            for j in range(n):
                xo = xb[j]
                v = min(max(fma(dt, _last5(t[j], c4, u4, j), xo), lo), hi)
                xb[j] = v
                nb[j] = v
                m = max(m, abs(v - xo))
        elif fsr:
            for j in range(n):
                v = min(max(fma(dt, _last5(t[j], c4, u4, j), xb[j]), lo), hi)
                xb[j] = v
                nb[j] = v
        elif rec:
            for j in range(n):
                xo = xb[j]
                v = fma(dt, _last5(t[j], c4, u4, j), xo)
                xb[j] = v
                nb[j] = min(max(v, lo), hi)
                m = max(m, abs(v - xo))
        else:
            for j in range(n):
                v = fma(dt, _last5(t[j], c4, u4, j), xb[j])
                xb[j] = v
                nb[j] = min(max(v, lo), hi)
    return m


@jit()
def _row_local(xr, gr, a, dt, lo, hi, fsr, k, rec_from, mx):
    """A centre-only template: advance one row through k steps while it is in L1;
    the max change of steps s >= rec_from goes into mx[s]."""
    w = xr.shape[0]
    for s in range(k):
        m = lo - lo
        rec = s >= rec_from
        if fsr and rec:
            for j in range(w):
                xo = xr[j]
                v = min(max(fma(dt, fma(a, min(max(xo, lo), hi), gr[j] - xo), xo), lo), hi)
                xr[j] = v
                m = max(m, abs(v - xo))
        elif fsr:
            for j in range(w):
                xo = xr[j]
                xr[j] = min(max(fma(dt, fma(a, min(max(xo, lo), hi), gr[j] - xo), xo), lo), hi)
        elif rec:
            for j in range(w):
                xo = xr[j]
                v = fma(dt, fma(a, min(max(xo, lo), hi), gr[j] - xo), xo)
                xr[j] = v
                m = max(m, abs(v - xo))
        else:
            for j in range(w):
                xo = xr[j]
                xr[j] = fma(dt, fma(a, min(max(xo, lo), hi), gr[j] - xo), xo)
        if rec and m > mx[s]:
            mx[s] = m


# ---------------------------------------------------------------------------------------
# What the temporal-blocking driver (banding.py) runs for this kernel. A band's buffers
# are padded and also used flat: cell (row p, column j) of X, Ya, Yb sits at flat index
# p*wp + c0 + j, with the interior offset c0 >= r and the row stride wp >= c0 + w + r
# chosen so that interior rows start on 32-byte boundaries (aligned vector stores). One
# step over a run of rows is one long vectorised loop; the cells between rows get
# throw-away values, and the r frame cells next to the interior are then overwritten by
# the boundary rule (the driver does that). Gp is g laid out the same way, with `hh`
# extra rows above and below (wrapped when periodic) for the halos.
# params = (Gp, hh, c0, Ad, dt, lo, hi, fsr).


@jit()
def _step_rows(X, Ya, Yb, p0, p1, shift, h, w, r, own0, own1, rec, step, params, acc):
    """One step of padded rows p0..p1-1 (X, Ya -> X, Yb), buffer row p standing for array
    row p + shift (Gp has the halo rows). With ``rec``, rows in [own0, own1) report their
    max change; returns (0, the max as float64)."""
    Gp, hh, c0, Ad, dt, lo, hi, fsr = params
    wp = X.shape[1]
    goff = (shift + hh) * wp
    xs = X.reshape(-1)
    ys = Ya.reshape(-1)
    yn = Yb.reshape(-1)
    gs = Gp.reshape(-1)
    m = lo - lo
    if not rec:
        a, b = p0 * wp + c0, (p1 - 1) * wp + c0 + w
        if r == 1 and SPLIT and p1 - p0 >= 2:
            # The rows in two halves, each one flat run, stepped side by side (_two3); an
            # odd last row on its own.
            nh = (p1 - p0) // 2
            m = (nh - 1) * wp + w
            b = a + nh * wp
            _two3(xs[a:a + m], xs[b:b + m], gs[a + goff:], gs[b + goff:], ys[a - wp - 1:],
                  ys[a - 1:], ys[a + wp - 1:], ys[b - wp - 1:], ys[b - 1:], ys[b + wp - 1:],
                  yn[a - 1:], yn[b - 1:], Ad, dt, lo, hi, fsr)
            if (p1 - p0) % 2:
                a = (p1 - 1) * wp + c0
                _row3(xs[a:a + w], gs[a + goff:a + goff + w], ys[a - wp - 1:], ys[a - 1:],
                      ys[a + wp - 1:], yn[a - 1:], Ad, dt, lo, hi, fsr, rec, acc)
        elif r == 1:
            _row3(xs[a:b], gs[a + goff:b + goff], ys[a - wp - 1:], ys[a - 1:],
                  ys[a + wp - 1:], yn[a - 1:], Ad, dt, lo, hi, fsr, rec, acc)
        else:
            _row_any(xs[a:b], gs[a + goff:b + goff], ys, a, wp, yn[a:], Ad, r, dt, lo, hi,
                     fsr, rec, acc)
        return 0, np.float64(m)
    for p in range(p0, p1):
        a = p * wp + c0
        # A run-time value, not a literal: a literal argument compiles the row kernel again.
        own = own0 <= p < own1
        if r == 1:
            d = _row3(xs[a:a + w], gs[a + goff:a + goff + w], ys[a - wp - 1:], ys[a - 1:],
                      ys[a + wp - 1:], yn[a - 1:], Ad, dt, lo, hi, fsr, own, acc)
        else:
            d = _row_any(xs[a:a + w], gs[a + goff:a + goff + w], ys, a, wp, yn[a:], Ad, r,
                         dt, lo, hi, fsr, own, acc)
        m = max(m, d)
    return 0, np.float64(m)


@jit()
def _load_row(src, X, Ya, p, c0, r, kind, value, params):
    """A row of the state into the band buffers: x, y = clip(x) and y's frame cells; zeros
    in the cells outside those (the flat steps keep them finite throw-aways, and a reset
    each launch keeps them from decaying into subnormal numbers, which are slow)."""
    lo, hi = params[5], params[6]
    xl, yl = X[p], Ya[p]
    w = src.shape[0]
    zero = lo - lo
    for c in range(c0):
        xl[c] = zero
    for c in range(c0 + w, xl.shape[0]):
        xl[c] = zero
    for c in range(c0 - r):
        yl[c] = zero
    for c in range(c0 + w + r, yl.shape[0]):
        yl[c] = zero
    # Offset views, so every index below is a plain loop index: an index such as j + c0
    # with c0 a run-time value may be negative as far as the compiler knows, and the
    # negative-index wrap-around then turns the loop into gathers and scatters.
    xi = xl[c0:c0 + w]
    yi = yl[c0:c0 + w]
    for j in range(w):
        v = src[j]
        xi[j] = v
        yi[j] = min(max(v, lo), hi)
    fill_row_ends(yl[c0 - r:c0 + w + r], r, w, kind, value)


@jit(inline="always")
def _store_row(X, Ya, p, c0, dst):
    xi = X[p, c0:c0 + dst.shape[0]]
    for j in range(dst.shape[0]):
        dst[j] = xi[j]


@jit(inline="always")    # as if written in the launch: a unit of its own costs more
def _local_rows(xa, xb, a, b, k, rec_from, params, mx):
    """A centre-only template (r = 0): each row through all k steps while it is in L1."""
    Gp, hh, c0, Ad, dt, lo, hi, fsr = params
    c = Ad[0, 0]
    for i in range(a, b):
        xr = xb[i]
        src = xa[i]
        for j in range(xr.shape[0]):
            xr[j] = src[j]
        _row_local(xr, Gp[i, c0:c0 + xr.shape[0]], c, dt, lo, hi, fsr, k, rec_from, mx)
    return 0   # nothing counted


# The driver's copy for this kernel (its launchers kept under these names: tests check
# their builds).
IDEAL = banding.driver("ideal", _load_row, _step_rows, _store_row, _local_rows)
# r = 2 in a driver copy of its own, whose step calls the unrolled _row5 where IDEAL's
# calls _row_any: the 25-tap row kernel compiles only where a 5x5 template runs, so a
# first run of 3x3 templates never pays for it (issue 12).
_step_rows5 = jit()(twin(_step_rows.py_func, "r5", _row_any=_row5))
IDEAL5 = banding.driver("ideal_r5", _load_row, _step_rows5, _store_row, _local_rows)
# The plain loops (euler_run's ``fast=False``; tests, compiled only where used): the 3x3
# step as one flat run (SPLIT = False) and its change reduced inside the row's loop
# (APART = False), r = 2 by _row_any.
_row3_in_loop = jit()(twin(_row3.py_func, "in_loop", APART=False))
_step_rows_one_run = jit()(twin(_step_rows.py_func, "one_run", SPLIT=False,
                                _row3=_row3_in_loop))
IDEAL_ONE_RUN = banding.driver("ideal_one_run", _load_row, _step_rows_one_run, _store_row,
                               _local_rows)
_launch, _launch_serial = IDEAL.launch, IDEAL.launch_serial

_free_threads = free_threads  # the benchmark's --no-guard replaces this


def _plan(h, w, r, itemsize, nsteps, tol, threads):
    """(bands: row boundaries, steps per launch, whether one band is the whole array,
    workers: how many threads share the bands): the driver's plan with this kernel's
    tuning (at most KMAX steps a launch; bands sized so that one with its halo, X, Ya, Yb
    and a g row, fits the cache)."""
    return banding.plan(h, w, r, nsteps, tol > 0.0, threads, kmax=KMAX, rows_per_thread=4,
                        row_bytes=4 * (w + 2 * r) * itemsize, local=True, free=_free_threads)


def _layout(w, r, itemsize):
    """(interior offset c0, row stride wp) of the padded buffers: c0 >= r, wp >= c0 + w + r,
    both multiples of 32 bytes, so that interior rows start aligned."""
    if r == 0:
        return 0, w
    vl = max(1, 32 // itemsize)
    c0 = -(-r // vl) * vl
    return c0, -(-(c0 + w + r) // vl) * vl


def euler_run(x, g, A, dt, nsteps, fsr, kind, value, tol=0.0, plan=None, fast=True):
    """Run up to ``nsteps`` forward-Euler steps in place on the state ``x`` (H, W).

    ``g`` = B (*) u + z (constant during the run), ``A`` the (2r+1)^2 feedback template,
    all of x's dtype; ``kind``/``value`` the boundary (config codes). FSR (``fsr``) clips
    the state after every step. When ``tol > 0`` the run stops after the first step whose
    max |dx/dt| (measured as |x_new - x| / dt, so cells pinned by the FSR clip count as
    settled) falls below ``tol``. Returns (steps done, max |dx/dt| of the last step).

    ``plan``: (bands, steps per launch, whole, workers) instead of the automatic tiling
    plan (see :func:`_plan`; tests use it to reach every tiling). ``bands`` are row
    boundaries from 0 to H; ``whole`` (one band covering the array, no halo) needs
    ``bands == [0, H]``. The result does not depend on the plan.

    ``fast=False``: the plain loops that the fast ones must equal bit for bit (tests): a 3x3
    template's steps as one flat run of rows, not two halves side by side, its changes
    reduced inside the row's loop; a 5x5 one coefficient at a time (:func:`_row_any`, not
    :func:`_row5`).
    """
    if x.ndim != 2 or not x.flags.c_contiguous or x.dtype not in (np.float32, np.float64):
        raise ValueError("euler_run: x must be a C-contiguous 2-D float32 or float64 array")
    ft = x.dtype.type
    dt = ft(dt)
    h, w = x.shape
    if nsteps <= 0:
        return 0, np.inf
    r, Ad = banding.effective(np.asarray(A, dtype=ft))
    if plan is None:
        plan = _plan(h, w, r, x.itemsize, nsteps, float(tol), banding.threads())
    else:
        bands, kmax, whole, nw = plan
        plan = np.asarray(bands, np.int64), int(kmax), bool(whole), int(nw)
    hh = 0 if plan[2] else plan[1] * r
    c0, wp = _layout(w, r, x.itemsize)
    Gp = banding.laid_out(np.asarray(g), hh, kind, c0, wp, ft)
    scratch = banding.buffers(h, w, r, plan, ft, wp=wp, state=True, flat_acc=True, local=True)
    params = (Gp, hh, c0, Ad, dt, ft(-1), ft(1), bool(fsr))
    user = (IDEAL5 if r == 2 else IDEAL) if fast else IDEAL_ONE_RUN
    done, _, last = banding.banded_run(user, x, params, r, int(kind), ft(value), plan,
                                       int(nsteps), float(tol), scratch, unit=float(dt),
                                       report=True, c0=c0)
    return int(done), float(last)
