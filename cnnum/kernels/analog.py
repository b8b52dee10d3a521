"""Kernel of the analog-VLSI chip: FSR Euler-Maruyama sub-steps with per-cell coefficients.

Each sub-step, for every cell (i, j) (rows stepped by :mod:`cnnum.kernels.banding`):
    f = -x + sum_t A_t[i, j] * x[i + di_t, j + dj_t] + g[i, j]       (per-cell mismatched A)
    x <- clip(x + dt * inv_tau[i, j] * f + noise_amp * n(key, step, i, j), -1, 1)
computed either folded, as clip(sum_t C_t x_t + G + noise) with dt/tau and the leak folded
into C and G once per run (profile versions 1-2), or unfolded, as written above
(``folded=False``): in float32 the folded products round, so a cell whose derivative is
exactly 0 (a zero-margin cell) drifts and can start a wave, an error of the model's own
arithmetic, not the chip's; unfolded, an exact 0 stays exact.
``g`` holds the per-cell B (*) u + z + offset, computed once per run. Only the taps whose
nominal coefficient is non-zero are listed (``taps``), so sparse templates stay cheap.

Why it is fast: a dense 3x3 template with the FSR clip, on pictures of FLAT_CELLS cells
and more, steps each band in one fused flat pass (:func:`_analog_flat`: products in
registers, noise, clip), the padded rows and the per-cell arrays (laid out the same way
once per run) used as one array; per-row loops of 128 cells spent half their time
entering and leaving the loop. Other templates (and tiny arrays) step row by row, one pass
per live tap (:func:`_analog_row`). Both give the same states.

The noise ``n`` is counter-based: a hash of (run key, step, cell) gives random bits whose
four fields, summed and centred (Irwin-Hall, n = 4), have unit variance after NOISE_SD and
near-Gaussian shape (kurtosis 2.7, tails cut at 3.5 sigma). Two generators (the
profile's ``analog.noise_generator``): splitmix64 (every profile) reads four 16-bit
fields of a 64-bit hash; hash32 four 8-bit fields of a 32-bit one (mix32 of the cell's
mixed number xor the step's key), whose cost per cell-step is about a quarter of
splitmix64's (3.9-4.1x less in two runs on 2026-12-22: ``benchmarks/bench_targets.py``
prints it from its ace16k rows with each generator and without noise) because AVX2 multiplies
32-bit lanes natively and 64-bit ones not at all. Counter-based noise is deterministic for
a key whatever the thread schedule or banding, and vectorises. The slow twin is
``tests/naive.py::analog_run``.
"""

from __future__ import annotations

import numpy as np

from .banding import banded_run, buffers, chip_driver, given, laid_out, plan, wrap
from .config import jit

__all__ = ["add_input_term", "analog_run", "realise_taps"]

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_MASK16 = np.uint64(0xFFFF)
_S16 = np.uint64(16)
_S30, _S27, _S31 = np.uint64(30), np.uint64(27), np.uint64(31)
_S32, _S48 = np.uint64(32), np.uint64(48)
IRWIN_HALL_MEAN = 4 * 65535 / 2
IRWIN_HALL_SD = float(np.sqrt(4 * (65536.0**2 - 1) / 12))
_IH_MEAN32 = np.float32(IRWIN_HALL_MEAN)
# hash32: four 8-bit fields of a 32-bit hash
_U32 = np.uint32
_K1, _K2 = _U32(0x7FEB352D), _U32(0x846CA68B)
_V8, _V15, _V16, _V24 = _U32(8), _U32(15), _U32(16), _U32(24)
_MASK8, _LOW32 = _U32(0xFF), np.uint64(0xFFFFFFFF)
_IH8_MEAN32 = np.float32(4 * 255 / 2)
# The standard deviation of each generator's centred sum (divide the noise amplitude by it).
NOISE_SD = {"splitmix64": IRWIN_HALL_SD, "hash32": float(np.sqrt(4 * (256.0**2 - 1) / 12))}


@jit(inline="always")
def _mix64(z):
    """splitmix64's output function (inlined, so the loops calling it vectorise)."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@jit(inline="always")
def fields16(z):
    """The sum of the four 16-bit fields of a 64-bit word (Irwin-Hall, n = 4)."""
    return (z & _MASK16) + ((z >> _S16) & _MASK16) + ((z >> _S32) & _MASK16) + (z >> _S48)


@jit()
def splitmix64(z):
    return _mix64(z + _GOLDEN)


@jit()
def step_key(key, step):
    return splitmix64(key ^ splitmix64(np.uint64(step)))


@jit()
def _analog_rows(L, Ln, p0, p1, shift, h, own0, own1, step, params, acc):
    if params[11]:    # flat
        _analog_flat(L, Ln, p0, p1, shift, step, params, acc)
    else:
        for p in range(p0, p1):
            _analog_row(L, Ln, p, wrap(p + shift, h), step, params, acc)
    return 0


# --- the unit noise: a cell's centred Irwin-Hall sum, from its counter --------------------
# Inlined, so that the loops calling them vectorise (a call would stop that).

@jit(inline="always")
def _noise64(base, cell):
    """splitmix64's mix of base + cell (base: the step's key + the golden ratio), its
    four 16-bit fields summed and centred."""
    return np.float32(np.int32(fields16(_mix64(base + np.uint64(cell))))) - _IH_MEAN32


@jit(inline="always")
def mix32(z):
    """A bijective 32-bit hash (xorshift-multiply, constants of C. Wellons' lowbias32);
    every step truncated to 32 bits (numba would widen it to 64)."""
    z = _U32(_U32(z ^ (z >> _V16)) * _K1)
    z = _U32(_U32(z ^ (z >> _V15)) * _K2)
    return _U32(z ^ (z >> _V16))


@jit(inline="always")
def _noise32(base, cell):
    """mix32 of base ^ the cell's mixed number, its four 8-bit fields summed and centred
    (eight lanes to a vector where the 64-bit hash has four, and 32-bit multiplies)."""
    z = mix32(_U32(base ^ cell))
    s = (_U32(z & _MASK8) + _U32((z >> _V8) & _MASK8) + _U32((z >> _V16) & _MASK8)
         + _U32(z >> _V24))
    return np.float32(np.int32(s)) - _IH8_MEAN32


@jit()
def _noise_into(nz, base, base32, cells, n, gen32):
    """The unit noise of the n cells numbered ``cells`` (mixed numbers for hash32). A
    function of its own, not inlined: the flat and the row steps share one compiled copy
    of each generator's loop (a second copy would cost a second of compile)."""
    if gen32:
        for j in range(n):
            nz[j] = _noise32(base32, cells[j])
    else:
        for j in range(n):
            nz[j] = _noise64(base, cells[j])


@jit(inline="always")
def _drive3(g, c, y0, y1, y2, j):
    """g + the nine taps of a dense 3x3 template at flat cell j, in _analog_row's order
    (c: the nine coefficient views)."""
    return (g[j] + c[0][j] * y0[j] + c[1][j] * y0[j + 1] + c[2][j] * y0[j + 2]
            + c[3][j] * y1[j] + c[4][j] * y1[j + 1] + c[5][j] * y1[j + 2]
            + c[6][j] * y2[j] + c[7][j] * y2[j + 1] + c[8][j] * y2[j + 2])


@jit(inline="always")
def _clip(v):
    v = -1.0 if v < -1.0 else v
    return 1.0 if v > 1.0 else v


@jit(inline="always")
def _dense_pass(out, g, c, y0, y1, y2, own, rf, nz, k, folded, amp):
    """k cells of a dense 3x3 step: the products in registers, noise, clip. Every array
    is a view starting at the first cell, so the loops index plainly. Without noise nz
    holds zeros (one loop per arithmetic, not two: each costs compile time; adding +0
    changes nothing but a -0 state into +0)."""
    # One loop per arithmetic: a branch inside the loop keeps it from vectorising.
    if folded:
        for j in range(k):
            out[j] = _clip(_drive3(g, c, y0, y1, y2, j) + amp * nz[j])
    else:
        for j in range(k):
            v = _drive3(g, c, y0, y1, y2, j)
            out[j] = _clip(own[j] + rf[j] * (v - own[j]) + amp * nz[j])


@jit()
def _analog_flat(L, Ln, p0, p1, shift, step, params, acc):
    """Rows p0..p1-1 of a dense 3x3 step as flat loops: the padded rows used as one
    array, so each loop runs over the whole band at once (per-row loops of 128 cells
    spent half their time getting in and out of the loop). The frame cells between rows
    get throw-away values, which the driver then overwrites by the boundary rule. The
    per-cell arrays come in the same padded layout with ``hh`` halo rows
    (:func:`analog_run`), the noise counters' cell numbers in ``cells``. The same
    arithmetic in the same order as :func:`_analog_row`: the same states (but for the
    sign of a zero, see :func:`_dense_pass`)."""
    (g, coef, taps, amp, key, r, folded, rate, sat, slope, shaped, flat, hh, cells,
     gen32) = params
    wp = L.shape[1]
    w = wp - 2
    a, b = p0 * wp + 1, (p1 - 1) * wp + 1 + w
    n = b - a
    q = a + (shift + hh) * wp           # the per-cell arrays' flat index of cell a
    m = coef.shape[1] * wp              # one coefficient plane
    Lf, cf = L.reshape(-1), coef.reshape(-1)
    gf, cid = g.reshape(-1)[q:], cells.reshape(-1)[q:]
    out, own = Ln.reshape(-1)[a:b], Lf[a:]
    rf = gf if folded else rate.reshape(-1)[q:]
    base = step_key(key, step) + _GOLDEN
    nz = acc[:n]                        # the noise of the range (zeros without)
    if amp > 0.0:
        _noise_into(nz, base, _U32(base & _LOW32), cid, n, gen32)
    else:
        for j in range(n):
            nz[j] = 0.0
    # Nine 1-D views: a 2-D slice has run-time strides and keeps the loop scalar.
    c = (cf[q:], cf[m + q:], cf[2 * m + q:], cf[3 * m + q:], cf[4 * m + q:],
         cf[5 * m + q:], cf[6 * m + q:], cf[7 * m + q:], cf[8 * m + q:])
    _dense_pass(out, gf, c, Lf[a - wp - 1:], Lf[a - 1:], Lf[a + wp - 1:], own, rf, nz, n,
                folded, amp)


@jit()
def _analog_row(L, Ln, p, gi, step, params, acc):
    """One sub-step of local padded row p (array row gi) on pictures too small for the
    flat loops; see :mod:`cnnum.kernels.banding`. ``coef`` and ``g`` come folded (see
    :func:`analog_run`); ``amp`` is noise * sqrt(dt) / the generator's IH_SD."""
    (g, coef, taps, amp, key, r, folded, rate, sat, slope, shaped, flat, hh, cells,
     gen32) = params
    w = acc.shape[0] // 2
    grow = g[gi]
    for j in range(w):
        acc[j] = grow[j]
    for t in range(taps.shape[0]):
        src = L[p - r + taps[t, 0], taps[t, 1]:taps[t, 1] + w]
        c = coef[t, gi]
        for j in range(w):
            acc[j] += c[j] * src[j]
    own = L[p, r:r + w]
    if not folded:
        rrow = rate[gi]
        for j in range(w):
            acc[j] = own[j] + rrow[j] * (acc[j] - own[j])
    if amp > 0.0:
        nz = acc[w:]
        numbers = np.empty(w, dtype=np.uint32)      # tiny pictures only: a heap row is cheap
        for j in range(w):
            numbers[j] = _U32(gi * w + j)
        if gen32:
            for j in range(w):
                numbers[j] = mix32(numbers[j])
        base = step_key(key, step) + _GOLDEN
        _noise_into(nz, base, _U32(base & _LOW32), numbers, w, gen32)
        for j in range(w):
            acc[j] += amp * nz[j]
    out = Ln[p, r:r + w]
    if shaped:
        for j in range(w):
            out[j] = rail(acc[j], own[j], sat[gi, j], slope)
    else:
        for j in range(w):
            out[j] = _clip(acc[j])


@jit()
def rail(v, x, level, slope):
    """The new state of a cell with saturation level ``level`` and soft slope ``slope``,
    from its unclipped update ``v`` and its old state ``x``: inside +-level, v; moving
    outwards beyond it, the move past max(level, x) scaled by ``slope`` (0: a clamp at
    level, the FSR clip when level = 1)."""
    if v > level:
        base = x if x > level else level
        return base + slope * (v - base) if v > base else v
    if v < -level:
        base = x if x < -level else -level
        return base + slope * (v - base) if v < base else v
    return v


ANALOG_ROWS = chip_driver("analog", _analog_rows)   # the driver's copy for these rows


# --- a run's per-cell coefficients, from the chip's fields --------------------------------
# The backend's effective_coefficients builds them with numpy, a pass per operation over
# every tap's plane; these build what a run needs in one pass per tap, with the same
# float64 operations in the same order (no fastmath, so no fused multiply-adds): equal bit
# for bit (tests/test_backend_analog.py).

@jit()
def realise_taps(out, values, gain, offset, live, with_offset):
    """out[k] = values[t] * gain[t] (+ offset[t]) for t = live[k], cell by cell in float64,
    stored in out's dtype: the per-cell A of the live taps."""
    for k in range(live.shape[0]):
        t = live[k]
        v, gt, ot, o = values[t], gain[t], offset[t], out[k]
        for i in range(o.shape[0]):
            if with_offset:
                for j in range(o.shape[1]):
                    o[i, j] = v * gt[i, j] + ot[i, j]
            else:
                for j in range(o.shape[1]):
                    o[i, j] = v * gt[i, j]


@jit()
def add_input_term(g, values, gain, offset, used, k, upad, with_offset):
    """g += (values[t] * gain[t] (+ offset[t])) * u shifted to tap t, for the taps ``used``
    in turn (tap t of a k x k template reads upad[i + t // k, j + t % k]): B (*) u."""
    h, w = g.shape
    for n in range(used.shape[0]):
        t = used[n]
        di, dj = t // k, t % k
        v, gt, ot = values[t], gain[t], offset[t]
        for i in range(h):
            ur = upad[i + di]
            if with_offset:
                for j in range(w):
                    g[i, j] += (v * gt[i, j] + ot[i, j]) * ur[j + dj]
            else:
                for j in range(w):
                    g[i, j] += (v * gt[i, j]) * ur[j + dj]


def analog_run(x, g, coef, taps, inv_tau, dt, noise_amp, key, r, kind, value, nsteps, tol,
               layout=None, folded=True, sat=None, slope=0.0, generator="splitmix64",
               flat=None):
    """Run up to ``nsteps`` sub-steps in place on the state ``x`` (H, W; float32 or
    float64, every other array in the same dtype). ``coef``: (taps, H, W) per-cell A of
    the listed ``taps`` ((di, dj) rows); ``noise_amp``: noise * sqrt(dt) /
    NOISE_SD[generator] (``generator``: 'splitmix64' or 'hash32', see the module doc).
    Stops after the first step whose max |dx/dt| is below ``tol`` (0: never, not
    tracked). ``layout``: (bands, kmax, whole) instead of the automatic plan (tests).
    ``folded``: the arithmetic of the module doc. ``sat`` (H, W): each cell's saturation
    level, with soft slope ``slope`` (:func:`rail`); None: the FSR clip at +-1. ``flat``:
    whether a dense 3x3 template with the FSR clip steps bands in flat loops
    (:func:`_analog_flat`; None: on pictures of at least FLAT_CELLS cells; the same
    states either way). Returns (steps done, max |dx/dt| of
    the last step or NaN)."""
    if generator not in NOISE_SD:
        raise ValueError(f"analog_run: unknown noise generator {generator!r}")
    h, w = x.shape
    ft = x.dtype.type
    rate = dt * inv_tau.astype(np.float64)
    if folded:
        # Fold dt/tau in once per run: x + dt/tau (-x + sum c x' + g) = sum C x' + G, with
        # the leak (1 - dt/tau) joining the centre tap.
        centre = [t for t in range(len(taps)) if taps[t, 0] == r and taps[t, 1] == r]
        if not centre:
            taps = np.vstack([taps, [[r, r]]]).astype(np.int64)
            coef = np.concatenate([coef, np.zeros((1, h, w), dtype=coef.dtype)])
            centre = [len(taps) - 1]
        C = coef.astype(np.float64) * rate
        C[centre[0]] += 1.0 - rate
        C = np.ascontiguousarray(C, dtype=ft)
        G = np.ascontiguousarray(rate * g, dtype=ft)
        R = np.zeros((1, 1), dtype=ft)
    else:
        C = np.ascontiguousarray(coef, dtype=ft)
        G = np.ascontiguousarray(g, dtype=ft)
        R = np.ascontiguousarray(rate, dtype=ft)
    layout = plan(h, w, r, nsteps, tol > 0) if layout is None else given(layout)
    X, Ya, Yb, acc, mx, counts, done_t = buffers(h, w, r, layout, x.dtype)
    taps = np.ascontiguousarray(taps, dtype=np.int64)
    # A dense 3x3 template with the FSR clip: flat fused passes (products in registers).
    dense = sat is None and r == 1 and taps.shape == (9, 2) and bool(np.all(taps == np.array(
        [divmod(t, 3) for t in range(9)])))
    S = (np.ones((1, 1), dtype=ft) if sat is None
         else np.ascontiguousarray(np.broadcast_to(sat, (h, w)), dtype=ft))
    gen32 = generator == "hash32"
    flat = dense and (h * w >= FLAT_CELLS if flat is None else bool(flat))
    hh = 0
    cells = np.zeros((1, 1), dtype=np.uint32)
    if flat:
        hh = 0 if layout[2] else layout[1] * r
        wp = w + 2 * r

        def lay(a):
            return laid_out(a, hh, kind, r, wp)

        if noise_amp > 0:
            numbers = np.arange(h * w, dtype=np.uint32).reshape(h, w)
            cells = lay(_mixed(numbers) if gen32 else numbers)
        G, C = lay(G), lay(C)
        R = R if folded else lay(R)
        acc = np.zeros((acc.shape[0], Ya.shape[1] * Ya.shape[2]), dtype=x.dtype)   # noise
    else:
        acc = np.zeros((acc.shape[0], 2 * w), dtype=x.dtype)    # the sums, the noise
    params = (G, C, taps, ft(noise_amp), np.uint64(key), r, bool(folded), R, S, ft(slope),
              sat is not None, flat, hh, cells, gen32)
    done, _, last = banded_run(ANALOG_ROWS, x, params, r, kind, ft(value), layout, nsteps,
                               float(tol) * float(dt), (X, Ya, Yb, acc, mx, counts, done_t))
    return int(done), float(last) / float(dt)


# Pictures from this many cells on step in flat loops (below it, as in the tiny networks
# of a stepped network slot, laying the per-cell arrays out again for each run of a step
# or two would cost more than the loops save).
FLAT_CELLS = 256


@jit()
def _mixed(numbers):
    """hash32's cell numbers: mix32 of each (compiled only where hash32 runs)."""
    out = np.empty_like(numbers)
    flat, res = numbers.reshape(-1), out.reshape(-1)
    for i in range(flat.size):
        res[i] = mix32(flat[i])
    return out

