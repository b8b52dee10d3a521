"""The analog chip's converters and memory writes, cell by cell over an array of any shape.

A closed-loop controller moves six values through them several times per control tick, so
their cost is all per call: one compiled call instead of a chain of numpy calls (clip,
round, scale; a generator built per write). The arithmetic is the numpy formula's, in the
same order, so results are identical (the twins in ``tests/naive.py`` check it):

- ``quantise``: clip to [-1, 1], then round to 2^bits evenly spaced levels, half to even
  (``bits`` = 0: clip only);
- ``recalled``: a stored value read back, decayed by the factor ``keep`` towards ``to``
  (``to + (v - to) * keep``; ``to`` = 0: ``v * keep``);
- ``written``: the value written plus ``sigma`` times a unit-variance Irwin-Hall variate of
  (key, write number, cell) (:func:`cnnum.kernels.smallnet.unit_noise`, the noise of the
  analog network runs), clipped to [-1, 1]: counter-based, so a write's error depends only
  on the chip instance's key and the write's number.
"""

from __future__ import annotations

import numpy as np

from .config import jit
from .smallnet import fold_input, small_fsr_run, unit_noise

__all__ = ["controller_tick", "quantise", "recalled", "written"]


@jit()
def _clip(v):
    return 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)


@jit()
def quantise(values, bits, out):
    """``out`` (flat, float64) = ``values`` (flat) clipped and rounded to 2^bits levels."""
    n = float(2 ** bits - 1)
    for i in range(values.size):
        v = _clip(values[i])
        if bits:
            v = np.rint((v + 1.0) * n / 2.0) * 2.0 / n - 1.0
        out[i] = v


@jit()
def written(values, sigma, key, write, out):
    """``out`` (flat) = ``values`` (flat) plus the write error of write number ``write``,
    clipped to [-1, 1]."""
    for i in range(values.size):
        v = values[i]
        if sigma > 0.0:
            v = v + unit_noise(key, write, i) * sigma
        out[i] = _clip(v)


@jit()
def recalled(values, keep, to, out):
    """``out`` (flat) = ``values`` (flat) decayed by ``keep`` towards ``to``."""
    for i in range(values.size):
        out[i] = values[i] * keep if to == 0.0 else to + (values[i] - to) * keep


@jit()
def controller_tick(values, dac, adc, sigma, lam_key, write, keeps, to, fold_q, x, g0, A, B,
                    z, inv_tau, tables, fills, src, amp, dt, nsteps, key, step0, out_layers,
                    lams, outs, scratch):
    """A controller program's control tick on an analog chip (a continuous-time network
    slot, counter-based LAM writes) in one call, the calls the machine's handlers make in
    their order: IN (``values`` through the DAC, written to ``lam_in`` as write number
    ``write``), NIN (read back decayed by ``keeps[0]``, folded into layer ``fold_q``'s
    drive ``g0``), NRUN (``small_fsr_run``), then per driven layer k of ``out_layers``
    NOUT (its states clipped, written to ``lams[1 + k]`` as write ``write + 1 + k``) and
    OUT (read back decayed by ``keeps[1 + k]``, through the ADC into ``outs[k]``).
    ``lams``: (1 + K, ...) of any cell shape, IN's LAM first; ``outs``: (K, cells);
    ``scratch``: (2, cells). Returns the next noise step of the network."""
    lams = lams.reshape(lams.shape[0], -1)
    lam_in = lams[0]
    q = scratch[0]
    r = scratch[1]
    quantise(values, dac, q)
    written(q, sigma, lam_key, write, lam_in)
    recalled(lam_in, keeps[0], to, r)
    fold_input(r, B[fold_q], z[fold_q], tables[fold_q], fills[fold_q], g0[fold_q])
    step = small_fsr_run(x, g0, A, B, z, inv_tau, tables, fills, src, amp, dt, nsteps, key,
                         step0)
    for k in range(out_layers.size):
        quantise(x[out_layers[k]], 0, q)
        written(q, sigma, lam_key, write + 1 + k, lams[1 + k])
        recalled(lams[1 + k], keeps[1 + k], to, r)
        quantise(r, adc, outs[k])
    return step
