"""Small networks (a few cells per layer) with per-cell coefficients, in one call per run.

The hexapod's controllers are two or three layers of six cells. At that size a general
kernel's cost is all per call, so this one takes a whole network run (``nsteps`` Euler(-
Maruyama) steps of every layer) at once, over flat tables:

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

from .analog import IRWIN_HALL_MEAN, IRWIN_HALL_SD, splitmix64
from .config import jit


@jit()
def unit_noise(key, step, cell):
    """A unit-variance, zero-mean Irwin-Hall(4) variate of (key, step, cell)."""
    z = splitmix64(key ^ splitmix64(np.uint64(step) * np.uint64(0x100000001B3)
                                    + np.uint64(cell)))
    s = (z & np.uint64(0xFFFF)) + ((z >> np.uint64(16)) & np.uint64(0xFFFF)) \
        + ((z >> np.uint64(32)) & np.uint64(0xFFFF)) + (z >> np.uint64(48))
    return (float(s) - IRWIN_HALL_MEAN) / IRWIN_HALL_SD


@jit()
def small_fsr_run(x, g0, A, B, z, inv_tau, tables, fills, src, amp, dt, nsteps, key,
                  step0):
    """Advance x (layers, cells) in place by ``nsteps`` FSR steps of ``dt``; steps are
    numbered from ``step0`` for the noise. Returns the next step number."""
    n_layers, n_cells = x.shape
    n_taps = A.shape[1]
    old = np.empty_like(x)
    for k in range(nsteps):
        step = step0 + k
        old[:, :] = x
        for q in range(n_layers):
            table = tables[q]
            s = src[q]
            for c in range(n_cells):
                f = -old[q, c]
                if s < 0:
                    f += g0[q, c]
                else:
                    f += z[q, c]
                    for t in range(n_taps):
                        w = B[q, t, c]
                        if w != 0.0:
                            i = table[c, t]
                            f += w * (fills[q] if i < 0 else old[s, i])
                for t in range(n_taps):
                    w = A[q, t, c]
                    if w != 0.0:
                        i = table[c, t]
                        f += w * (fills[q] if i < 0 else old[q, i])
                v = old[q, c] + dt * inv_tau[q, c] * f
                if amp[q] > 0.0:
                    v += amp[q] * unit_noise(key, step, q * n_cells + c)
                x[q, c] = -1.0 if v < -1.0 else (1.0 if v > 1.0 else v)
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


__all__ = ["fold_input", "small_fsr_run", "unit_noise"]
