"""Temporal blocking, the one driver of the picture kernels: k steps per launch, bands in cache.

Its users bring only their arithmetic: the ideal float kernel (planar.py) and the chip
kernels (fixed.py: castle12 fixed point; analog.py). Everything else is here, once: the
band plan (:func:`plan`), the scratch buffers (:func:`buffers`), the halo arithmetic and
the boundary refills at the true array edges (``_band``), the launches and the stop rule
(:func:`banded_run`).

The rows are cut into bands, one group of bands per worker thread. A band is copied with
a halo of k*r rows into the worker's private padded buffers and advanced k steps there
(the valid part shrinks by r rows per step on each side that is not a true array edge; at
a true edge the frame rows are refilled by the boundary rule each step; periodic halos
wrap row indices), then its own rows are written back. One parallel launch covers k
steps, so the launch overhead (and, on a shared machine, the wait for a descheduled
thread at the barrier) is paid once per k steps, and the buffers stay in the core's
cache. Halo rows are recomputed redundantly with exactly the same arithmetic, so results
do not depend on the banding. Small arrays run as one band (no halo) without a parallel
region.

With a stop tolerance a launch of k steps records every step's largest change; when it
went past the stop it is re-run from its (untouched) start for exactly the steps needed,
so the stop rule is exact and the step count, the counters and the analog noise (which
depends on the step number) are those of a step-by-step run. A whole-array band stops by
itself.

Buffers. Rows p of a band's buffers stand for array rows ``wrap(top + p - r, h)``,
interior columns at offset c0 >= r with r frame cells on each side. ``Ya`` holds the
outputs a step reads (its frame is the boundary's), ``Yb`` receives the new ones, and the
two swap every step; ``X`` is the state where it differs from the output (the ideal CY
model, y = clip(x)), a dummy for the chip kernels, whose state is their output.

A user gets its own compiled copy of the driver, :func:`driver` (``load``, ``step``,
``store`` and optionally ``local``, its jitted row loading, step, write-back and r = 0
schedule; the ideal kernel's state and output are two arrays), or for a chip kernel,
:func:`chip_driver` with one row kernel
``rows(L, Ln, p0, p1, shift, h, own0, own1, step, params, acc) -> count``: one step of
the local padded rows p0..p1-1 (array row ``wrap(p + shift, h)``) from L into Ln,
interior only, returning its count (saturations) over the rows p in [own0, own1). (One
call per step, not per row: views and reference counts per call cost too much next to a
320-cell row. A kernel with nothing to count may step the rows as one flat run, the
frame cells between rows getting throw-away values: the driver refills every stepped
row's frame cells afterwards.) ``step`` is the global step number (the analog noise
depends on it). A chip kernel may also bring an r = 0 schedule (``local``, the fixed
kernel's centre-only templates). A run compiles only the copies of its user.

Caching: numba keys the on-disk cache of the driver's copies on this file's time stamp,
and the compiled code contains its users' arithmetic, so the copies' cache files are also
named after a hash of the user's source file (:func:`driver`): editing planar.py,
fixed.py or analog.py compiles new copies (the old files stay in ``__pycache__``, unused).
Edits to the modules those call (padding.py, ...) are not seen, as everywhere in numba.
"""

from __future__ import annotations

import hashlib
import math
from typing import NamedTuple

import numba
import numpy as np
from numba import prange

from ..remembered import Remembered
from .config import PARALLEL, PERIODIC, free_threads, jit, pjit, twin
from .padding import copy2d, fill_bottom, fill_row_ends, fill_top

__all__: list[str] = []  # the picture kernels' machinery: nothing public

# Plan defaults (the chip kernels'; the ideal kernel passes its own, see planar.py): most
# steps per parallel launch (a launch costs microseconds on an idle machine but
# milliseconds when the cores are shared, so launches are made rare at the price of halos
# of up to a quarter band); most steps per launch of a whole-array band (no parallel
# region: the limit only bounds the per-step records); arrays with fewer cells run as one
# band; a band with its halo should fit in CACHE_BYTES when the user says what a row costs.
KMAX = 32
KMAX_WHOLE = 256
MIN_PARALLEL_CELLS = 8192
CACHE_BYTES = 3 << 19


@jit()
def wrap(i, n):
    return i % n if (i < 0 or i >= n) else i


@jit()
def max_change(a, b, r, w):
    m = 0.0
    for j in range(r, r + w):
        d = abs(np.float64(a[j]) - np.float64(b[j]))
        if d > m:
            m = d
    return m


# The chip kernels' change measure, row loading and write-back. Inlined into the driver's
# copies, as are the small functions the users give: a compiled unit each costs first-run
# compile time (tenths of a second) and buys nothing.
@jit(inline="always")
def _own_change(L, Ln, own0, own1, r, w):
    """The chip kernels' largest state change over the band's own rows (never NaN:
    max_change skips NaN)."""
    m = 0.0
    for p in range(own0, own1):
        m = max(m, max_change(L[p], Ln[p], r, w))
    return m


@jit(inline="always")
def _copy_in(src, X, Ya, p, c0, r, kind, value, params):
    """The chip kernels' row loading: the state is the output."""
    w = src.shape[0]
    dst = Ya[p, c0 - r:c0 + w + r]
    di = dst[r:r + w]     # an offset view keeps the loop's indices plain
    for j in range(w):
        di[j] = src[j]
    fill_row_ends(dst, r, w, kind, value)


@jit(inline="always")
def _copy_out(X, Ya, p, c0, dst):
    src = Ya[p, c0:c0 + dst.shape[0]]
    for j in range(dst.shape[0]):
        dst[j] = src[j]


# A user's arithmetic. The driver's functions below call these names; :func:`driver`
# compiles a copy of them per user with the names bound to the user's jitted functions
# (config.twin), so each user's copy calls its arithmetic directly and has cache files of
# its own. (Bound globals, not closures: a closure over a jitted function is recompiled in
# every process, numba cannot cache it.)

def load_row(src, X, Ya, p, c0, r, kind, value, params):
    """Array row ``src`` into buffer row p: X (the state) and Ya (the outputs, row ends
    filled by the boundary rule)."""
    raise NotImplementedError("bound per user by banding.driver")


def step_rows(X, Ya, Yb, p0, p1, shift, h, w, r, own0, own1, rec, step, params, acc):
    """One step of buffer rows p0..p1-1 (array row ``wrap(p + shift, h)``): X, Ya -> X, Yb,
    interior only. Returns (count over the own rows [own0, own1), their largest change
    as a float64 when ``rec``, else anything)."""
    raise NotImplementedError("bound per user by banding.driver")


def store_row(X, Ya, p, c0, dst):
    """The state of buffer row p into the array row ``dst``."""
    raise NotImplementedError("bound per user by banding.driver")


def local_rows(xa, xb, a, b, k, rec_from, params, mx):
    """Rows [a, b) of xa through k steps into xb, for r = 0 (no buffers, no halo); the
    largest change of step s >= rec_from into mx[s] (kept if larger). Returns the rows'
    count (every row is the band's own). Used when LOCAL."""
    raise NotImplementedError("bound per user by banding.driver")


LOCAL = False   # bound per user: whether it steps r = 0 rows with local_rows
rows = None     # bound per chip kernel: its row kernel (see the module doc)


def _chip_step(X, Ya, Yb, p0, p1, shift, h, w, r, own0, own1, rec, step, params, acc):
    """A chip kernel's step: its row kernel ``rows``, and the change measured here."""
    count = rows(Ya, Yb, p0, p1, shift, h, own0, own1, step, params, acc)
    m = 0.0
    if rec:
        m = _own_change(Ya, Yb, own0, own1, r, w)
    return count, m


@jit()
def _no_local(xa, xb, a, b, k, rec_from, params, mx):
    return 0


def _band(xa, xb, params, r, c0, kind, value, a, b, k, step0, whole, rec_from, tol,
          unit, X, Ya, Yb, acc, mx):
    """Advance rows [a, b) of xa by k steps into xb (the worker's buffers X, Ya, Yb, acc).

    ``whole``: the band is the whole array, so every side is a true edge (periodic
    frames wrap within the band) and no halo is needed. The largest change of the band's
    rows at steps s >= rec_from goes into mx[s] (kept if larger); with ``whole`` and
    tol > 0 the band stops by itself after the first step whose change / unit < tol.
    Returns (steps done, summed counts of the own rows).
    """
    h, w = xa.shape
    if whole:
        top, bot = 0, h
    elif kind == PERIODIC:
        top, bot = a - k * r, b + k * r
    else:
        top, bot = max(a - k * r, 0), min(b + k * r, h)
    top_edge = whole or (kind != PERIODIC and top == 0)
    bot_edge = whole or (kind != PERIODIC and bot == h)
    n = bot - top
    for p in range(r, n + r):
        load_row(xa[wrap(top + p - r, h)], X, Ya, p, c0, r, kind, value, params)
    t0, t1 = r, n + r
    done = k
    count = 0
    for s in range(k):
        if top_edge:
            fill_top(Ya, r, n, kind, value)
        else:
            t0 += r
        if bot_edge:
            fill_bottom(Ya, r, n, kind, value)
        else:
            t1 -= r
        rec = s >= rec_from
        # Rows p of the buffers stand for array rows top + p - r; the band's own rows
        # (those written back) count.
        c, m = step_rows(X, Ya, Yb, t0, t1, top - r, h, w, r, a - top + r, b - top + r, rec,
                         step0 + s, params, acc)
        count += c
        for p in range(t0, t1):
            fill_row_ends(Yb[p, c0 - r:c0 + w + r], r, w, kind, value)
        Ya, Yb = Yb, Ya
        if rec:
            mx[s] = max(mx[s], m)
            if whole and tol > 0.0 and m / unit < tol:
                done = s + 1
                break
    for i in range(a, b):
        store_row(X, Ya, i - top + r, c0, xb[i])
    return done, count


def _launch_groups(xa, xb, params, r, c0, kind, value, bands, groups, k, step0, whole,
                   rec_from, tol, unit, X, Ya, Yb, acc, mx, counts, done):
    """One launch: every band advances k steps from xa into xb. Worker q takes bands
    groups[q] .. groups[q+1]-1 in turn, reusing its buffers X[q], Ya[q], Yb[q] (so they
    stay in its core's cache); mx[q, s] gets the largest change over its bands, counts[q]
    their counts, done[q] the steps done."""
    for q in prange(groups.shape[0] - 1):
        for s in range(k):
            mx[q, s] = 0.0
        done[q] = k
        counts[q] = 0
        for t in range(groups[q], groups[q + 1]):
            a, b = bands[t], bands[t + 1]
            if LOCAL and r == 0:
                counts[q] += local_rows(xa, xb, a, b, k, rec_from, params, mx[q])
            else:
                d, c = _band(xa, xb, params, r, c0, kind, value, a, b, k, step0, whole,
                             rec_from, tol, unit, X[q], Ya[q], Yb[q], acc[q], mx[q])
                done[q] = d
                counts[q] += c


def _launch(xa, xb, params, r, c0, kind, value, bands, groups, k, step0, whole, rec_from,
            tol, unit, X, Ya, Yb, acc, mx, counts, done):
    """One launch: bound per user to its parallel or serial launcher (see :func:`driver`)."""
    raise NotImplementedError("bound per user by banding.driver")


def _run(x, params, r, c0, kind, value, bands, groups, kmax, whole, nsteps, tol, unit,
         report, X, Ya, Yb, acc, mx, counts, done_t, x_tmp, level):
    # (x_tmp and level come from Python: numpy's allocators compile their own code.)
    xa, xb = x, x_tmp
    nw = groups.shape[0] - 1
    # Counters start as int64 values, not literals: a literal argument (0, True) makes
    # numba compile the callee once more for it.
    done = np.int64(0)
    total = np.int64(0)
    redo = np.int64(0)
    last = np.nan
    swaps = 0
    while done < nsteps:
        if redo:
            # The bands went past the stop: redo exactly the steps up to it from xa.
            # (One launch call in this loop: the serial launcher is inlined at each.)
            k, rec_from = redo, redo
        else:
            k = min(kmax, nsteps - done)
            # Changes: every step with a tolerance, else (``report``) only the run's last.
            rec_from = 0 if tol > 0.0 else (k - 1 if report and done + k == nsteps else k)
        _launch(xa, xb, params, r, c0, kind, value, bands, groups, k, done, whole,
                rec_from, tol, unit, X, Ya, Yb, acc, mx, counts, done_t)
        steps = done_t[0]
        if redo:
            redo = 0
        elif rec_from < k:
            # Plain loops, not numpy reductions: those compile their own implementations
            # (seconds on a first run) for a handful of workers.
            for s in range(k):
                level[s] = 0.0
                for q in range(nw):
                    level[s] = max(level[s], mx[q, s] / unit)
            last = level[steps - 1]
            if tol > 0.0:
                for s in range(steps):
                    if level[s] < tol:
                        last = level[s]
                        nsteps = done + s + 1
                        if s + 1 < steps:
                            redo = s + 1
                        break
                if redo:
                    continue
        for q in range(nw):
            total += counts[q]
        done += steps
        xa, xb = xb, xa
        swaps += 1
    if swaps % 2 == 1:
        # The result is in the scratch array: copy it home.
        copy2d(x, xa)
    return done, total, last


class Driver(NamedTuple):
    """One user's compiled copy of the driver (see :func:`driver`)."""
    name: str
    launch: object          # one parallel launch (a pjit dispatcher)
    launch_serial: object   # the same, serial (inlined into run_serial)
    run_serial: object      # the launch loop with the serial launcher (one worker)
    run_parallel: object    # the launch loop with the parallel launcher


def _source_salt(fns) -> str:
    """A short hash of the source files of ``fns`` (jitted functions)."""
    digest = hashlib.sha1()
    try:
        for path in sorted({f.py_func.__code__.co_filename for f in fns}):
            with open(path, "rb") as fh:
                digest.update(fh.read())
    except OSError:
        return "0"
    return digest.hexdigest()[:8]


def driver(name, load, step, store, local=None, sources=None) -> Driver:
    """The driver compiled for one user: its jitted ``load``, ``step``, ``store`` (and
    ``local``) take the arguments of :func:`load_row`, :func:`step_rows`,
    :func:`store_row` (:func:`local_rows`). ``name`` names the copies: one per user,
    unique. Their cache files are named after it and a hash of the user's source files
    (``sources``: the functions whose files count, default the four given), because
    numba checks only this file's time stamp: an edit of the user's arithmetic then
    compiles new copies instead of loading stale ones."""
    salt = _source_salt(sources or [f for f in (load, step, store, local) if f is not None])

    def compiled(fn, tag, decorator, **bind):
        copy = twin(fn, tag, **bind)
        copy.__qualname__ = f"{copy.__qualname__}_{salt}"   # names the cache files
        return decorator(copy)

    hooks = {"load_row": load, "step_rows": step, "store_row": store}
    band = compiled(_band, name, jit(), **hooks)
    bound = {"_band": band, "local_rows": local or _no_local, "LOCAL": local is not None}
    # The same launch compiled twice: a parallel one, and a serial one for a single worker
    # (no OpenMP team to wake, so nothing spins or waits at a barrier). The serial one is
    # inlined into its loop: compiled as a function of its own it costs a compile more,
    # and a call per launch buys nothing.
    launch = compiled(_launch_groups, name, pjit(), **bound)
    launch_serial = compiled(_launch_groups, f"serial_{name}", jit(inline="always"), **bound)
    # The loop twice, each with one launcher (chosen in Python by the number of workers),
    # so a run compiles only the launcher it uses (the parallel one costs most of the
    # compile).
    return Driver(name, launch, launch_serial,
                  compiled(_run, f"serial_{name}", jit(), _launch=launch_serial),
                  compiled(_run, f"parallel_{name}", jit(), _launch=launch))


def chip_driver(name, rows_kernel, local=None) -> Driver:
    """A chip kernel's driver: its row kernel (see the module doc) and optionally its r = 0
    schedule ``local`` (see :func:`local_rows`); rows are loaded and stored by copying, and
    the changes are measured (:func:`max_change`) here."""
    step = jit(inline="always")(twin(_chip_step, name, rows=rows_kernel))
    return driver(name, _copy_in, step, _copy_out, local,
                  sources=[rows_kernel] + ([local] if local is not None else []))


def banded_run(user, x, params, r, kind, value, layout, nsteps, tol, scratch, unit=1.0,
               report=False, c0=None):
    """Up to ``nsteps`` steps of ``user`` (its :class:`Driver`) in place on x (H, W), on
    the plan ``layout`` = (bands, steps per launch, whole, workers) (see :func:`plan`),
    with the scratch of :func:`buffers`. With ``tol`` > 0 it stops after the first step whose
    largest change / ``unit`` is below ``tol``; ``report``: without a tolerance, measure
    the last step's change all the same. ``c0``: the buffers' interior column offset
    (default r). Returns (steps done, summed counts, the last measured change / unit, or
    NaN if none was)."""
    bands, kmax, whole, workers = layout
    nb = bands.shape[0] - 1
    nw = max(1, min(workers, nb))
    groups = (np.array([0, nb], dtype=np.int64) if nw == 1
              else cuts(nb, nw))
    run = user.run_serial if nw == 1 else user.run_parallel
    X, Ya, Yb, acc, mx, counts, done_t = scratch
    return run(x, params, r, r if c0 is None else c0, kind, value, bands, groups, kmax,
               bool(whole), int(nsteps), float(tol), float(unit), bool(report), X, Ya, Yb,
               acc, mx, counts, done_t, np.empty_like(x), np.zeros(kmax, dtype=np.float64))


def oversubscribed() -> bool:
    """Under load a second thread would mostly wait at each launch's barrier (measured
    here: 3-5x slower than one thread); see :func:`config.free_threads`."""
    return PARALLEL and free_threads(numba.get_num_threads()) < 2


def threads() -> int:
    return numba.get_num_threads() if PARALLEL else 1


def plan(h, w, r, nsteps, track, workers=None, *, kmax=KMAX, rows_per_thread=16,
         row_bytes=0, local=False, free=free_threads):
    """(bands: row boundaries, steps per launch, whether one band is the whole array,
    workers: how many threads share the bands). The banding never changes the result,
    only the speed.

    One band per thread on large arrays, else (small arrays, fewer than
    ``rows_per_thread`` rows a thread, one thread, or a machine whose cores are busy, see
    ``free``) one band for the whole array, run without a parallel region. ``row_bytes``
    (what a buffer row costs, 0: never mind the cache): more bands than workers, each
    worker taking several in turn, so that a band with its halo fits CACHE_BYTES.
    ``local``: the user steps r = 0 templates row by row (one band per worker, no halo)."""
    workers = threads() if workers is None else workers
    if workers > 1 and h * w >= MIN_PARALLEL_CELLS:
        workers = free(workers)
    if r == 0 and local:
        nb = max(1, min(workers, h))
        k = KMAX if track else KMAX_WHOLE     # KMAX: a stop is found within a few steps
        return cuts(h, nb), min(k, nsteps), False, nb
    if h * w < MIN_PARALLEL_CELLS or h < rows_per_thread * workers:
        workers = 1
    rows_fit = max(8, CACHE_BYTES // row_bytes) if row_bytes else 1 << 62
    if workers == 1 and (h <= 2 * rows_fit or h < 32):
        return np.array([0, h], dtype=np.int64), min(KMAX_WHOLE, nsteps), True, 1
    nb = workers
    while (h + nb - 1) // nb + 2 * kmax * r > rows_fit and (h + 2 * nb - 1) // (2 * nb) >= 8:
        nb *= 2
    band = (h + nb - 1) // nb
    k = max(1, min(kmax, band // (4 * r), nsteps))
    return cuts(h, nb), k, False, workers


def cuts(n, parts):
    """``np.linspace(0, n, parts + 1).astype(np.int64)``, the same numbers (numpy's
    i * (n / parts), truncated, and n last) in plain Python, which costs less than
    linspace's general machinery for a handful of bands (every run plans)."""
    step = n / parts
    return np.array([int(i * step) for i in range(parts)] + [n], dtype=np.int64)


def given(layout):
    """A chip kernel's forced ``layout`` (bands, kmax, whole) of the tests as a plan: one
    worker per band."""
    bands, kmax, whole = layout
    bands = np.asarray(bands, dtype=np.int64)
    return bands, int(kmax), bool(whole), bands.shape[0] - 1


def aligned_zeros(shape, dtype, align=64):
    n = math.prod(shape)      # not np.prod: a ufunc reduction costs microseconds a call
    itemsize = np.dtype(dtype).itemsize
    buf = np.zeros(n + align // itemsize, dtype=dtype)
    off = (-buf.ctypes.data % align) // itemsize
    return buf[off:off + n].reshape(shape)


_EFFECTIVE = Remembered(entries=64)   # (dtype, shape, bytes) -> (reach, block): effective


def effective(A):
    """(the radius a (2R+1)^2 template actually reaches, its matching centre block): zero
    outer rings multiply frame cells by zero, so dropping them changes no result, and a
    centre-only template (radius 0) couples no cells. Remembered for the last templates
    (every run asks; the answer takes several small numpy calls); each call gets a copy of
    the block of its own (writable: a read-only array would compile the kernels it is
    passed to a second time), never a view of the caller's array."""
    key = (A.dtype.str, A.shape, A.tobytes())
    hit = _EFFECTIVE.get(key)
    if hit is None:
        r = A.shape[0] // 2
        nz = np.argwhere(A != 0)
        reach = int(np.max(np.abs(nz - r))) if nz.size else 0
        block = np.array(A[r - reach:r + reach + 1, r - reach:r + reach + 1], order="C")
        block.setflags(write=False)
        hit = _EFFECTIVE.put(key, (reach, block))
    return hit[0], hit[1].copy()


def laid_out(a, hh, kind, c0, wp, dtype=None):
    """A per-cell array (..., H, W) in the band buffers' flat layout, for a user whose
    step reads it at the buffers' flat indices: rows of stride ``wp`` (64-byte aligned),
    the interior at column ``c0``, zeros in the other cells, with ``hh`` rows above and
    below for the halos (wrapped when periodic, else copies of the edge rows: a band never
    computes rows outside the array there). ``dtype``: the copy's (default a's)."""
    h, w = a.shape[-2:]
    out = aligned_zeros(a.shape[:-2] + (h + 2 * hh, wp), dtype or a.dtype)
    out[..., hh:hh + h, c0:c0 + w] = a       # (cast in place: no temporary of the picture)
    if hh:
        above, below = np.arange(-hh, 0), np.arange(h, h + hh)
        if kind == PERIODIC:
            above, below = above % h, below % h
        else:
            above, below = np.zeros(hh, np.int64), np.full(hh, h - 1)
        out[..., :hh, c0:c0 + w] = a[..., above, :]
        out[..., hh + h:, c0:c0 + w] = a[..., below, :]
    return out


def buffers(h, w, r, layout, dtype, wp=None, state=False, flat_acc=False, local=False):
    """Per-worker scratch for :func:`banded_run`: X (the state: only with ``state``), Ya, Yb
    (padded rows of stride ``wp``, default w + 2r, 64-byte aligned), an accumulator row of
    w cells (``flat_acc``: as many as a whole buffer), the steps' largest changes, counts,
    steps done. ``local``: r = 0 rows stepped by the user's local schedule, no buffers."""
    bands, kmax, whole, workers = layout
    nw = max(1, min(workers, bands.shape[0] - 1))
    if local and r == 0:
        X = Ya = Yb = np.empty((nw, 1, 1), dtype=dtype)
        acc = np.empty((nw, 1), dtype=dtype)
    else:
        wp = w + 2 * r if wp is None else wp
        n = (h if whole else int(np.max(np.diff(bands))) + 2 * kmax * r) + 2 * r
        Ya = aligned_zeros((nw, n, wp), dtype)
        Yb = aligned_zeros((nw, n, wp), dtype)
        X = aligned_zeros((nw, n, wp), dtype) if state else np.zeros((nw, 1, 1), dtype)
        # (written before it is read: the flat one, larger, is not cleared)
        acc = np.empty((nw, n * wp), dtype) if flat_acc else np.zeros((nw, w), dtype)
    mx = np.zeros((nw, kmax), dtype=np.float64)
    counts = np.zeros(nw, dtype=np.int64)
    done = np.zeros(nw, dtype=np.int64)
    return X, Ya, Yb, acc, mx, counts, done
