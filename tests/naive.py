"""Slow, obviously correct numpy twins of the numba kernels, only ever used by the tests.

The rule (enforced by tests/test_kernels_twins.py): every public kernel ``X`` of a module
of :mod:`cnnum.kernels` (a name in that module's ``__all__``) has a twin ``naive.X`` here,
and some test compares the two. A twin follows the model's definition literally: np.pad
does the boundary rule, correlation is an explicit loop over the template, one step is
one line of the formula. It never calls a kernel.

Conventions:
- A twin takes the kernel's arguments in the kernel's order, with the same meaning,
  except where said otherwise in its docstring.
- A twin never writes into its arguments: where the kernel updates arrays in place, the
  twin returns the new arrays (its docstring says what it returns). Arguments that the
  kernel uses only as scratch or output are not taken.
- A boundary is a kind code (cnnum.kernels.config: 0 fixed, 1 zero-flux, 2 periodic) and
  a value (used by the fixed kind only). Twins of the small-network kernels take the grid
  ``shape`` and the layers' ``boundaries`` (a (kind, value) pair per layer) in place of
  the kernel's flat neighbour ``tables`` and ``fills``, so that a comparison checks the
  tables too.

The other functions here (``pad``, ``correlate``, ``network_derivative``,
``periodic_network_outputs``, ``fixed_contract``, the noise helpers) are twins of the
models the kernels serve, used by the backend and network tests.
"""

from __future__ import annotations

import numpy as np

FIXED, ZERO_FLUX, PERIODIC = 0, 1, 2
_PAD_MODES = {FIXED: "constant", ZERO_FLUX: "edge", PERIODIC: "wrap"}


# --- boundaries and correlation ----------------------------------------------------------

def pad(a, r, kind, value=0.0):
    """``a`` with an r-wide frame of virtual cells: fixed value, zero-flux or periodic."""
    if kind == FIXED:
        return np.pad(a, r, mode="constant", constant_values=value)
    return np.pad(a, r, mode=_PAD_MODES[kind])


def windows(p, k, h, w):
    """The k*k shifted (h, w) views of a padded array, in correlation order."""
    return [p[di:di + h, dj:dj + w] for di in range(k) for dj in range(k)]


def correlate(a, K, kind, value=0.0):
    """K (*) a (correlation: K[0, 1] weights the north neighbour) under the boundary, in
    the common dtype of ``a`` and ``K``."""
    a = np.asarray(a)
    K = np.asarray(K)
    k = K.shape[0]
    h, w = a.shape
    out = np.zeros((h, w), dtype=np.result_type(a, K))
    for c, win in zip(K.ravel(), windows(pad(a, k // 2, kind, value), k, h, w)):
        out += c * win
    return out


def correlate_boundary(a, K, boundary):
    """:func:`correlate` under a :class:`cnnum.Boundary`."""
    return correlate(a, K, boundary.code, boundary.value)


def network_derivative(layers, x, u):
    """dx/dt of every layer; ``layers`` is a list of (template, input_index or None),
    ``x`` and ``u`` lists of arrays (u[q] ignored for layers fed by another layer)."""
    y = [np.clip(xq, -1, 1) for xq in x]
    out = []
    for q, (t, src) in enumerate(layers):
        d = -x[q] + correlate_boundary(y[q], t.A, t.boundary) + t.z
        d = d + correlate_boundary(u[q] if src is None else y[src], t.B, t.boundary)
        out.append(d)
    return out


# --- cnnum.kernels.padding ---------------------------------------------------------------

def fill_frame(p, r, kind, value):
    """Returns ``p`` with its r-wide frame refilled from its interior by the boundary."""
    p = np.asarray(p)
    if r == 0:
        return p.copy()
    return pad(p[r:-r, r:-r], r, kind, value).astype(p.dtype)


def set_interior(p, values, r, saturate):
    """Returns ``p`` with its interior replaced by ``values`` (clipped to [-1, 1] if
    ``saturate``); the frame is left as it was."""
    out = np.array(p, copy=True)
    h, w = np.shape(values)
    v = np.clip(values, -1.0, 1.0) if saturate else values
    out[r:r + h, r:r + w] = v
    return out


def neighbour_table(shape, radius, kind):
    """(cells, k*k) flat index of each tap's cell, -1 for a virtual cell of a fixed
    boundary: the row-major cell numbers, padded by the boundary, read through the taps."""
    h, w = shape
    k = 2 * radius + 1
    index = pad(np.arange(h * w).reshape(h, w), radius, kind, -1)
    return np.stack([win.ravel() for win in windows(index, k, h, w)], axis=1).astype(np.int64)


# --- cnnum.kernels.planar ----------------------------------------------------------------

def correlate_into(out, pad, K, r, add):
    """Returns ``out + K (*) pad`` if ``add``, else ``K (*) pad``, where the correlation
    reads the padded array ``pad`` (H + 2r, W + 2r) as it is (frame included)."""
    h, w = np.shape(out)
    k = 2 * r + 1
    acc = np.array(out, copy=True) if add else np.zeros_like(out)
    for c, win in zip(np.asarray(K).ravel(), windows(pad, k, h, w)):
        acc += c * win
    return acc


correlate_into_serial = correlate_into  # the same correlation, compiled without threads


def euler_run(x, g, A, dt, nsteps, fsr, kind, value, tol=0.0):
    """Up to ``nsteps`` forward-Euler steps of dx/dt = -x + A (*) y + g, y = clip(x, -1, 1),
    in x's dtype; FSR clips the state itself after each step. With ``tol > 0`` it stops
    after the first step whose max |x_new - x| / dt is below ``tol``.
    Returns (x, max |dx/dt| of every step done) as (array, list)."""
    x = np.array(x, copy=True)
    ft = x.dtype.type
    A = np.asarray(A, dtype=ft)
    g = np.asarray(g, dtype=ft)
    dt = ft(dt)
    value = ft(value)
    rates = []
    for _ in range(nsteps):
        y = np.clip(x, ft(-1), ft(1))
        dx = -x + correlate(y, A, kind, value) + g
        new = x + dt * dx
        if fsr:
            new = np.clip(new, ft(-1), ft(1))
        rates.append(float(np.max(np.abs(new - x))) / float(dt))
        x = new
        if tol > 0.0 and rates[-1] < tol:
            break
    return x, rates


# --- cnnum.kernels.layered ---------------------------------------------------------------

def _planes(x, r, kinds, values, copy_of):
    """Every padded plane the layered kernel reads: layer p's outputs for p < layers, then
    the copy of layer copy_of[e]'s outputs, each framed by its own boundary."""
    n = x.shape[0]
    layer = list(range(n)) + [int(c) for c in copy_of]
    return np.stack([pad(np.clip(x[q], -1.0, 1.0), r, kinds[p], values[p])
                     for p, q in enumerate(layer)])


def refresh_outputs(x, ypad, r, fsr, kinds, values, copy_of):
    """Returns (x with its FSR layers clipped to [-1, 1], the planes of y = clip(x)):
    plane p < layers is layer p's, plane layers + e a copy of layer copy_of[e]'s, each
    framed by boundary (kinds[p], values[p]). ``ypad`` is only a shape: not read."""
    x = np.array(x, copy=True)
    for q in range(x.shape[0]):
        if fsr[q]:
            x[q] = np.clip(x[q], -1.0, 1.0)
    return x, _planes(x, r, kinds, values, copy_of).astype(np.asarray(ypad).dtype)


def run(x, ypad, g, K, dst, src, r, fsr, kinds, values, copy_of, dt, nsteps, method, tol,
        parallel):
    """Up to ``nsteps`` steps (``method`` 0: Euler, 1: classical RK4) of
    dx_q/dt = -x_q + g_q + sum over terms t with dst[t] == q of K[t] (*) plane src[t]
    (the planes of :func:`refresh_outputs`). FSR layers are clipped after each step and
    at each RK4 stage, as the kernel's stage refresh does. With ``tol > 0`` it stops after
    the first step whose max |x_new - x| / dt is below ``tol``. Returns (x, planes, steps
    done, max |dx/dt| of the last step; inf when no step is done).

    ``ypad`` is not read: the twin starts from ``refresh_outputs(x)``, which the kernel
    requires its caller to have done. ``parallel`` changes nothing here."""
    x, planes = refresh_outputs(x, ypad, r, fsr, kinds, values, copy_of)
    n, h, w = x.shape
    k = 2 * r + 1

    def f(s):
        P = _planes(s, r, kinds, values, copy_of)
        d = np.array(g, copy=True) - s
        for t in range(len(dst)):
            for c, win in zip(K[t].ravel(), windows(P[src[t]], k, h, w)):
                d[dst[t]] += c * win
        return d

    def clip_fsr(s):
        return refresh_outputs(s, ypad, r, fsr, kinds, values, copy_of)[0]

    last, done = np.inf, 0
    for _ in range(nsteps):
        old = x
        k1 = f(x)
        if method == 0:
            x = x + dt * k1
        else:
            k2 = f(clip_fsr(x + dt / 2 * k1))
            k3 = f(clip_fsr(x + dt / 2 * k2))
            k4 = f(clip_fsr(x + dt * k3))
            x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        x = clip_fsr(x)
        done += 1
        last = float(np.max(np.abs(x - old))) / dt
        if tol > 0.0 and last < tol:
            break
    return x, _planes(x, r, kinds, values, copy_of), done, last


# --- cnnum.kernels.fixed: the fixed-point chip -------------------------------------------

def fixed_run(x, g, Aq, r, Ft, half, one, acc_lo, acc_hi, kind, bvalue, nsteps, stop_below,
              arithmetic):
    """Up to ``nsteps`` integer steps, in Python integers:
    acc = clamp(Aq (*) x + g, acc_lo, acc_hi) (counted), x = clamp((acc + half) // 2^Ft,
    -one, one), the state's virtual cells by the boundary (fixed: ``bvalue``). With
    ``stop_below > 0`` it stops after the first step whose largest change is below it.
    ``arithmetic`` ('int' or 'float') changes nothing: both must be exact.
    Returns (x as int64, steps done, saturations, largest change of the last step or NaN)."""
    xq = np.array(x).astype(np.int64).astype(object)
    g = np.asarray(g).astype(np.int64).astype(object)
    k = 2 * r + 1
    h, w = xq.shape
    Aq = np.asarray(Aq).astype(np.int64)
    done, sat, last = 0, 0, float("nan")
    for _ in range(nsteps):
        p = pad(xq, r, kind, int(bvalue))
        new = np.empty_like(xq)
        for i in range(h):
            for j in range(w):
                acc = g[i, j] + sum(int(Aq[di, dj]) * p[i + di, j + dj]
                                    for di in range(k) for dj in range(k))
                if acc < acc_lo or acc > acc_hi:
                    sat += 1
                acc = min(max(acc, acc_lo), acc_hi)
                new[i, j] = min(max((acc + half) // 2 ** Ft, -one), one)
        change = max(abs(a - b) for a, b in zip(new.ravel(), xq.ravel()))
        xq = new
        done += 1
        if stop_below > 0:
            last = float(change)
            if change < stop_below:
                break
    return xq.astype(np.int64), done, sat, last


def _q(v, Fs):
    """q(v) = clamp(rint(v * 2^Fs), -2^Fs, 2^Fs); Python's round() is half-to-even."""
    one = 2 ** Fs
    return max(-one, min(one, round(float(v) * one)))


def _clamp(v, bits):
    lo, hi = -(2 ** (bits - 1)), 2 ** (bits - 1) - 1
    return max(lo, min(hi, v)), v < lo or v > hi


def _virtual(a, i, j, kind, fixed_value):
    """a[i][j] with the boundary rule for indices outside the array."""
    h, w = len(a), len(a[0])
    if 0 <= i < h and 0 <= j < w:
        return a[i][j]
    if kind == "fixed":
        return fixed_value
    if kind == "zero-flux":
        return a[min(max(i, 0), h - 1)][min(max(j, 0), w - 1)]
    return a[i % h][j % w]


def fixed_contract(A, B, z, u, x0, *, steps, h=0.125, state_bits=12, template_bits=12,
                   template_frac=9, acc_bits=32, rounding="nearest", boundary="fixed",
                   boundary_value=0.0, g_int_bits=5, g_frac=None):
    """The fixed-point chip's contract (folding, quantising and stepping a template run),
    literally (defaults: castle12's newest profile). With ``g_int_bits`` g is stored as a
    word of a sign, g_int_bits integer and ``g_frac`` (default: the state's) fraction bits,
    rounded as the accumulator is. Returns (xq as int lists of lists, accumulator
    saturations, coefficient saturations, stored-g saturations)."""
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
                c, hit = _clamp(round(v * 2 ** Ft), template_bits)
                coef_sat += hit
                row.append(c)
            out.append(row)
    H, W = np.shape(x0)
    zmap = np.broadcast_to(np.asarray(z, float), (H, W))
    uq = [[_q(u[i][j], Fs) for j in range(W)] for i in range(H)]
    xq = [[_q(x0[i][j], Fs) for j in range(W)] for i in range(H)]
    bq = _q(boundary_value, Fs)
    g = [[round(h * zmap[i, j] * 2 ** (Fs + Ft))
          + sum(Bq[di][dj] * _virtual(uq, i + di - r, j + dj - r, boundary, bq)
                for di in range(2 * r + 1) for dj in range(2 * r + 1))
          for j in range(W)] for i in range(H)]
    g_sat = 0
    if g_int_bits is not None:
        Fg = Fs if g_frac is None else g_frac
        drop, g_bits = Fs + Ft - Fg, 1 + g_int_bits + Fg
        for row in g:
            for j, v in enumerate(row):
                word = (v + 2 ** (drop - 1)) // 2 ** drop if rounding == "nearest" and drop \
                    else v // 2 ** drop
                word, hit = _clamp(word, g_bits)
                g_sat += hit
                row[j] = word * 2 ** drop
    acc_sat = 0
    for _ in range(steps):
        new = []
        for i in range(H):
            row = []
            for j in range(W):
                acc = g[i][j] + sum(Aq[di][dj] * _virtual(xq, i + di - r, j + dj - r,
                                                          boundary, bq)
                                    for di in range(2 * r + 1) for dj in range(2 * r + 1))
                acc, hit = _clamp(acc, acc_bits)
                acc_sat += hit
                v = (acc + 2 ** (Ft - 1)) // 2 ** Ft if rounding == "nearest" else acc // 2 ** Ft
                row.append(max(-one, min(one, v)))
            new.append(row)
        xq = new
    return xq, acc_sat, coef_sat, g_sat


# --- cnnum.kernels.analog: the analog chip -----------------------------------------------

_U64 = np.uint64
_IH_MEAN = 4 * 65535 / 2                          # Irwin-Hall(4) of 16-bit uniforms
_IH_SD = np.sqrt(4 * (65536.0**2 - 1) / 12)


def splitmix64(z):
    """splitmix64 on a uint64 array (numpy's uint64 arithmetic wraps like the kernel's)."""
    with np.errstate(over="ignore"):
        z = z + _U64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> _U64(30))) * _U64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> _U64(27))) * _U64(0x94D049BB133111EB)
    return z ^ (z >> _U64(31))


def _field_sum(z):
    """The sum of the four 16-bit fields of each 64-bit word."""
    m = _U64(0xFFFF)
    return ((z & m) + ((z >> _U64(16)) & m) + ((z >> _U64(32)) & m) + (z >> _U64(48)))


def mix32(z):
    """lowbias32 (C. Wellons) on a uint32 array: xorshift-multiply, wrapping mod 2^32."""
    z = np.asarray(z, dtype=np.uint32)
    z = (z ^ (z >> np.uint32(16))) * np.uint32(0x7FEB352D)
    z = (z ^ (z >> np.uint32(15))) * np.uint32(0x846CA68B)
    return z ^ (z >> np.uint32(16))


def analog_noise(key, step, shape, generator="splitmix64"):
    """The analog kernel's noise for one step before scaling, centred (unit variance
    after / NOISE_SD[generator]). splitmix64: the four 16-bit fields of
    splitmix64(k + cell), k = splitmix64(key ^ splitmix64(step)); hash32: the four 8-bit
    fields of mix32(mix32(cell) ^ the low 32 bits of k + golden ratio)."""
    cells = np.arange(shape[0] * shape[1]).reshape(shape)
    with np.errstate(over="ignore"):
        k = splitmix64(_U64(key) ^ splitmix64(np.array(step, dtype=_U64)))
        if generator == "hash32":
            low = np.uint32((int(k) + 0x9E3779B97F4A7C15) % 2**64 % 2**32)
            z = mix32(mix32(cells.astype(np.uint32)) ^ low).astype(np.int64)
            s = (z & 255) + ((z >> 8) & 255) + ((z >> 16) & 255) + (z >> 24)
            return s.astype(float) - 4 * 255 / 2
        z = splitmix64(k + cells.astype(_U64))
    return _field_sum(z).astype(float) - _IH_MEAN


def rail(v, x, level, slope):
    """A cell's new state from its unclipped update v and old state x, with saturation
    level ``level`` and soft slope ``slope``: inside [-level, level] v itself; past it,
    the outward move beyond the farther of level and x shrunk by ``slope``."""
    hi = np.maximum(x, level)
    lo = np.minimum(x, -level)
    up = np.where(v > hi, hi + slope * (v - hi), v)
    down = np.where(v < lo, lo + slope * (v - lo), v)
    return np.where(v > level, up, np.where(v < -level, down, v))


def analog_run(x, g, coef, taps, inv_tau, dt, noise_amp, key, r, kind, value, nsteps,
               tol=0.0, sat=None, slope=0.0, generator="splitmix64"):
    """Up to ``nsteps`` FSR Euler-Maruyama sub-steps
    x <- clip(x + dt*inv_tau*(-x + sum_t coef[t] * x at offset taps[t] + g)
              + noise_amp * (centred noise), -1, 1)
    (``taps[t]`` = (di, dj) in the padded window, ``noise_amp`` as the kernel's:
    noise * sqrt(dt) / NOISE_SD[generator], the noise :func:`analog_noise`'s). With
    ``tol > 0`` it stops after the first step whose max |x_new - x| / dt is below ``tol``.
    Returns (x, steps done, max |dx/dt| of the last step or NaN when not tracked).
    ``sat``: per-cell saturation levels with soft ``slope`` (:func:`rail`) in place of
    the clip at +-1."""
    x = np.array(x, dtype=float)
    h, w = x.shape
    done, last = 0, float("nan")
    for step in range(nsteps):
        p = pad(x, r, kind, value)
        f = g - x
        for t, (di, dj) in enumerate(taps):
            f = f + coef[t] * p[di:di + h, dj:dj + w]
        new = x + dt * inv_tau * f
        if noise_amp:
            new = new + noise_amp * analog_noise(key, step, (h, w), generator)
        new = np.clip(new, -1.0, 1.0) if sat is None else rail(new, x, sat, slope)
        done += 1
        rate = float(np.max(np.abs(new - x))) / dt
        x = new
        if tol > 0.0:
            last = rate
            if rate < tol:
                break
    return x, done, last


# --- cnnum.kernels.smallnet: small networks ----------------------------------------------

def small_noise(key, step, n):
    """The small-network kernel's unit noise of cells 0..n-1 (every layer's cells in a
    row): splitmix64(key ^ splitmix64(step * P + cell)), Irwin-Hall(4), unit variance."""
    with np.errstate(over="ignore"):
        c = _U64(step) * _U64(0x100000001B3) + np.arange(n, dtype=_U64)
        z = splitmix64(_U64(key) ^ splitmix64(c))
    return (_field_sum(z).astype(float) - _IH_MEAN) / _IH_SD


# --- cnnum.kernels.fixed_grid: the fixed-point state grid -------------------------------

def state_codes(values, frac_bits):
    """rint(values * 2^frac_bits) as int64, clamped to +-2^frac_bits."""
    one = 1 << frac_bits
    return np.clip(np.rint(np.asarray(values, float) * float(one)).astype(np.int64), -one, one)


def state_grid(values, frac_bits):
    """The state codes as values: codes / 2^frac_bits."""
    return state_codes(values, frac_bits).astype(np.float64) / float(1 << frac_bits)


# --- cnnum.kernels.analog_memory: the analog chip's converters and memory writes ---------

def quantise(values, bits):
    """``values`` clipped to [-1, 1] and rounded to 2^bits evenly spaced levels (numpy's
    round: half to even); bits = 0: clipped only. Returns the new array."""
    v = np.clip(np.asarray(values, dtype=float), -1.0, 1.0)
    if not bits:
        return v
    n = 2 ** bits - 1
    return np.round((v + 1.0) * n / 2.0) * 2.0 / n - 1.0


def recalled(values, keep, to):
    """A stored value read back: decayed by the factor keep towards to."""
    v = np.asarray(values, dtype=float)
    return v * keep if to == 0 else to + (v - to) * keep


def written(values, sigma, key, write):
    """A memory write: values + sigma * the unit noise of (key, write, cell), clipped to
    [-1, 1] (the noise as ``small_noise`` defines it, cells numbered in a row)."""
    v = np.asarray(values, dtype=float)
    if sigma > 0:
        v = v + small_noise(key, write, v.size) * sigma
    return np.clip(v, -1.0, 1.0)


def _per_cell_correlate(coef, v, shape, boundary):
    """sum_t coef[t] * (v at tap t), per-cell coefficients coef (taps, cells), v (cells)."""
    h, w = shape
    k = int(round(np.sqrt(coef.shape[0])))
    wins = windows(pad(np.reshape(v, shape), k // 2, *boundary), k, h, w)
    out = np.zeros(h * w, dtype=np.result_type(coef, v))
    for t, win in enumerate(wins):
        out += coef[t] * win.ravel()
    return out


def fold_input(u, B, z, shape, boundary):
    """Returns out (cells) = z + sum_t B[t] * (u at tap t), per-cell coefficients B (taps,
    cells), u read through ``boundary``."""
    return z + _per_cell_correlate(B, u, shape, boundary)


def gather(values, shape, boundary, kernel):
    """Returns out (cells) = kernel (*) values on the grid ``shape`` through ``boundary``
    (``kernel``: the (2r+1)^2 taps, row-major)."""
    k = int(round(np.sqrt(len(kernel))))
    return correlate(np.reshape(values, shape), np.reshape(kernel, (k, k)), *boundary).ravel()


def small_fsr_run(x, g0, A, B, z, inv_tau, shape, boundaries, src, amp, dt, nsteps, key,
                  step0):
    """Layers (q, cells) of FSR cells, every layer reading the previous step of all
    layers: x_q <- clip(x_q + dt*inv_tau_q*(-x_q + A_q (*) x_q + g_q) + amp_q n), with
    g_q = g0_q for an external input (src[q] < 0), else B_q (*) x_src + z_q, every term
    read through layer q's boundary; per-cell coefficients A, B (q, taps, cells); n the
    unit noise of (key, step, cell), steps numbered from ``step0``. Returns x."""
    x = np.array(x, float)
    n_layers, cells = x.shape
    for step in range(step0, step0 + nsteps):
        old = x.copy()
        noise = small_noise(key, step, n_layers * cells).reshape(n_layers, cells)
        for q in range(n_layers):
            b = boundaries[q]
            drive = (g0[q] if src[q] < 0
                     else z[q] + _per_cell_correlate(B[q], old[src[q]], shape, b))
            f = -old[q] + _per_cell_correlate(A[q], old[q], shape, b) + drive
            new = old[q] + dt * inv_tau[q] * f
            if amp[q] > 0.0:
                new = new + amp[q] * noise[q]
            x[q] = np.clip(new, -1.0, 1.0)
    return x


def _small_derivative(x, g, K, dst, src, shape, boundaries):
    """-x + g + sum over terms t of K[t] (*) clip(x[src[t]]), through layer dst[t]'s
    boundary (cnnum.network's boundary rule)."""
    y = np.clip(x, -1.0, 1.0)
    d = g - x
    for t in range(len(dst)):
        d[dst[t]] += gather(y[src[t]], shape, boundaries[dst[t]], K[t])
    return d


def _clip_fsr(x, fsr):
    return np.where(np.asarray(fsr)[:, None], np.clip(x, -1.0, 1.0), x)


def euler_advance(x, g, K, dst, src, shape, boundaries, fsr, dt, nsteps):
    """Returns x after ``nsteps`` Euler steps of dx/dt = -x + g + sum_t K[t] (*) y[src[t]]
    (the terms of layer dst[t], read through its boundary), FSR layers clipped after each
    step."""
    x = np.array(x, float)
    for _ in range(nsteps):
        x = _clip_fsr(x + dt * _small_derivative(x, g, K, dst, src, shape, boundaries), fsr)
    return x


def rk4_advance(x, g, K, dst, src, shape, boundaries, fsr, dt, nsteps):
    """As :func:`euler_advance` with classical RK4 steps (stages unclipped, FSR layers
    clipped after each whole step)."""
    x = np.array(x, float)

    def f(s):
        return _small_derivative(s, g, K, dst, src, shape, boundaries)

    for _ in range(nsteps):
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = _clip_fsr(x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), fsr)
    return x


def tick(x, u, bias, Kc, cdst, csrc, K, dst, src, shape, boundaries, fsr, dt, nsteps,
         sensors, sensor_layer, cells, out_layers, gains, rk4):
    """One control tick: the sensors into u[sensor_layer] at ``cells`` (none if
    sensor_layer < 0), g = bias + the input terms Kc[t] (*) u[csrc[t]] of layer cdst[t]
    (through its boundary), ``nsteps`` Euler or RK4 steps, then out[k*m + i] =
    gains[k] * clip(x[out_layers[k], cells[i]]). The kernel's scratch/output ``g`` and
    ``out`` are not taken. Returns (x, u, g, out)."""
    u = np.array(u, float)
    if sensor_layer >= 0:
        u[sensor_layer, cells] = sensors
    g = np.array(bias, float)
    for t in range(len(cdst)):
        g[cdst[t]] += gather(u[csrc[t]], shape, boundaries[cdst[t]], Kc[t])
    advance = rk4_advance if rk4 else euler_advance
    x = advance(x, g, K, dst, src, shape, boundaries, fsr, dt, nsteps)
    out = np.concatenate([gains[k] * np.clip(x[q, cells], -1.0, 1.0)
                          for k, q in enumerate(out_layers)])
    return x, u, g, out


def _int_correlate(taps, v, shape, boundary):
    """sum_n taps[n] * (v at tap n) in Python integers (cells,)."""
    h, w = shape
    k = int(round(np.sqrt(len(taps))))
    p = pad(np.reshape(np.asarray(v, np.int64), shape).astype(object), k // 2,
            boundary[0], int(boundary[1]))
    out = np.zeros(h * w, dtype=object)
    for c, win in zip(taps, windows(p, k, h, w)):
        out = out + int(c) * win.ravel()
    return out


def fixed_input_term(Bq, uq, shape, boundary, gz):
    """Returns out (cells, int64) = gz + Bq (*) uq through ``boundary`` (integers)."""
    return (np.asarray(gz).astype(object)
            + _int_correlate(Bq, uq, shape, boundary)).astype(np.int64)


def fixed_advance(x, gext, gz, Aq, Bq, src, shape, boundaries, shift, half, one, lo, hi,
                  nsteps, g_word=None):
    """``nsteps`` integer steps of every layer reading the previous step of all layers:
    g = gext[q] (external input) or gz[q] + Bq[q] (*) x[src[q]]; acc = clamp(Aq[q] (*)
    x[q] + g, lo, hi) (counted); x[q] = clamp((acc + half) // 2^shift, -one, one); every
    term through layer q's boundary. ``g_word`` = (gshift, ghalf, glo, ghi): a layer that
    reads a layer stores its g as clamp((g + ghalf) // 2^gshift, glo, ghi) * 2^gshift
    (counted). The kernel's scratch ``prev`` is not taken.
    Returns (x as int64, accumulator saturations, stored-g saturations)."""
    x = np.array(x).astype(np.int64).astype(object)
    nsat = gsat = 0
    for _ in range(nsteps):
        prev = x.copy()
        for q in range(x.shape[0]):
            b = boundaries[q]
            if src[q] < 0:
                g = np.asarray(gext[q]).astype(object)
            else:
                g = np.asarray(gz[q]).astype(object) + _int_correlate(Bq[q], prev[src[q]],
                                                                      shape, b)
                if g_word is not None:
                    gshift, ghalf, glo, ghi = g_word
                    words = [(v + ghalf) // 2 ** gshift for v in g]
                    gsat += sum(1 for w in words if w < glo or w > ghi)
                    g = np.array([min(max(w, glo), ghi) * 2 ** gshift for w in words],
                                 dtype=object)
            acc = _int_correlate(Aq[q], prev[q], shape, b) + g
            nsat += sum(1 for a in acc if a < lo or a > hi)
            acc = np.array([min(max(a, lo), hi) for a in acc], dtype=object)
            x[q] = np.array([min(max((a + half) // 2 ** shift, -one), one) for a in acc],
                            dtype=object)
    return x.astype(np.int64), nsat, gsat


def fixed_tick(values, frac_bits, layer, x, gext, gz, Aq, Bq, src, shape, boundaries, shift,
               half, one, lo, hi, g_word, nsteps, out_layers):
    """A controller's tick on the fixed-point chip, as the machine's handlers make it: IN
    and the LAM write (the state grid, twice), NIN (layer ``layer``'s input term of the
    LAM's codes, stored as clamp((g + ghalf) // 2^gshift, glo, ghi) * 2^gshift, counted),
    NRUN (``fixed_advance``), then per driven layer its outputs x / one on the grid (NOUT)
    and that again (OUT). Returns (x, gext, lam_in, lam_outs, outs, (input, accumulator,
    stored-g saturations))."""
    lam_in = state_grid(state_grid(values, frac_bits), frac_bits)
    gext = np.array(gext, dtype=np.int64)
    g = fixed_input_term(Bq[layer], state_codes(lam_in, frac_bits), shape, boundaries[layer],
                         gz[layer])
    gshift, ghalf, glo, ghi = g_word
    words = [(int(v) + ghalf) // 2 ** gshift for v in g]
    nin = sum(1 for w in words if w < glo or w > ghi)
    gext[layer] = [min(max(w, glo), ghi) * 2 ** gshift for w in words]
    x, nsat, gsat = fixed_advance(x, gext, gz, Aq, Bq, src, shape, boundaries, shift, half,
                                  one, lo, hi, nsteps, g_word)
    lam_outs = [state_grid(x[q] / float(one), frac_bits) for q in out_layers]
    outs = [state_grid(v, frac_bits) for v in lam_outs]
    return x, gext, lam_in, np.array(lam_outs), np.array(outs), (nin, nsat, gsat)


# --- a whole network (the robot's tiny networks) -----------------------------------------

def correlate_periodic(y, k):
    """sum_{di,dj} k[di,dj] * y[i+di-1, j+dj-1] with wrap-around (A[0][1] = north)."""
    out = np.zeros_like(y)
    for di in range(3):
        for dj in range(3):
            out += k[di, dj] * np.roll(np.roll(y, 1 - di, axis=0), 1 - dj, axis=1)
    return out


def periodic_network_outputs(net, shape, x0, inputs, steps, dt):
    """A multi-layer network on a periodic grid, Euler: the outputs after ``steps`` steps
    after each input (layers, cells); ``net`` is a cnnum.network.Network."""
    names = net.names
    x = {n: np.array(x0[i], float).reshape(shape) for i, n in enumerate(names)}
    fsr = {lay.name: lay.template.model == "fsr" for lay in net.layers}
    for n in names:
        if fsr[n]:
            x[n] = np.clip(x[n], -1, 1)
    u = {n: np.zeros(shape) for n in names}
    out = []
    for inp in inputs:
        for lay in net.layers:
            if lay.input is None and inp is not None and np.any(lay.template.B != 0):
                u[lay.name] = np.asarray(inp, float).reshape(shape)
        for _ in range(steps):
            y = {n: np.clip(x[n], -1, 1) for n in names}
            dx = {}
            for lay in net.layers:
                t = lay.template
                d = -x[lay.name] + t.z + correlate_periodic(y[lay.name], t.A)
                src = u[lay.name] if lay.input is None else y[lay.input]
                d = d + correlate_periodic(src, t.B)
                dx[lay.name] = d
            for c in net.couplings:
                k = np.zeros((3, 3))
                kk = np.asarray(c.kernel, float)
                if kk.ndim == 0:
                    k[1, 1] = kk
                else:
                    k = kk
                dx[c.dst] = dx[c.dst] + correlate_periodic(y[c.src], k)
            for n in names:
                x[n] = x[n] + dt * dx[n]
                if fsr[n]:
                    x[n] = np.clip(x[n], -1, 1)
        out.append(np.stack([np.clip(x[n], -1, 1).ravel() for n in names]))
    return np.array(out)


def controller_tick(values, dac, adc, sigma, key, write, keeps, to, fold_q, x, g0, A, B, z,
                    inv_tau, shape, boundaries, src, amp, dt, nsteps, noise_key, step0,
                    out_layers):
    """A controller's tick on an analog chip: IN (DAC, LAM write ``write``), NIN (read
    back decayed by keeps[0], folded into layer fold_q's g0), the network run, and per
    driven layer k NOUT (clipped states, LAM write ``write + 1 + k``) and OUT (read back
    decayed by keeps[1 + k], ADC). Returns (x, g0, lam_in, lam_outs, outs, next step)."""
    lam_in = written(quantise(values, dac), sigma, key, write)
    g0 = np.array(g0, float)
    g0[fold_q] = fold_input(recalled(lam_in, keeps[0], to), B[fold_q], z[fold_q], shape,
                            boundaries[fold_q])
    x = small_fsr_run(x, g0, A, B, z, inv_tau, shape, boundaries, src, amp, dt, nsteps,
                      noise_key, step0)
    lam_outs, outs = [], []
    for k, q in enumerate(out_layers):
        lam = written(quantise(x[q], 0), sigma, key, write + 1 + k)
        lam_outs.append(lam)
        outs.append(quantise(recalled(lam, keeps[1 + k], to), adc))
    return x, g0, lam_in, np.array(lam_outs), np.array(outs), step0 + nsteps


def realise_taps(values, gain, offset, live, with_offset, dtype):
    """kernels.analog.realise_taps as numpy: the live taps' per-cell A, an operation at a
    time in float64, then stored in ``dtype``."""
    live = np.asarray(live, dtype=np.int64)
    out = np.asarray(values, np.float64)[live][:, None, None] * np.asarray(gain)[live]
    if with_offset:
        out = out + np.asarray(offset)[live]
    return out.astype(dtype)


def add_input_term(g, values, gain, offset, used, k, upad, with_offset):
    """kernels.analog.add_input_term as numpy: g plus each used tap's realised B times the
    input shifted to that tap, one tap after the other."""
    g = np.array(g, dtype=np.float64)
    h, w = g.shape
    for t in used:
        di, dj = divmod(int(t), k)
        b = values[t] * gain[t]
        if with_offset:
            b = b + offset[t]
        g = g + b * upad[di:di + h, dj:dj + w]
    return g
