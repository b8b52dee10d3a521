"""Slow, obviously correct twins of the multi-layer model, for the tests.

Plain numpy: np.pad for the boundary, explicit loops over the kernel for correlation.
"""

from __future__ import annotations

import numpy as np

PAD_MODE = {"fixed": "constant", "zero-flux": "edge", "periodic": "wrap"}


def correlate(a, K, boundary):
    """sum_kl K[k, l] * a[i + k - r, j + l - r] with the boundary's virtual cells."""
    r = K.shape[0] // 2
    kw = {"constant_values": boundary.value} if boundary.kind == "fixed" else {}
    p = np.pad(a, r, mode=PAD_MODE[boundary.kind], **kw)
    h, w = a.shape
    out = np.zeros_like(a, dtype=float)
    for k in range(K.shape[0]):
        for l in range(K.shape[1]):
            out += K[k, l] * p[k:k + h, l:l + w]
    return out


def network_derivative(layers, x, u):
    """dx/dt of every layer; ``layers`` is a list of (template, input_index or None),
    ``x`` and ``u`` lists of arrays (u[q] ignored for layers fed by another layer)."""
    y = [np.clip(xq, -1, 1) for xq in x]
    out = []
    for q, (t, src) in enumerate(layers):
        d = -x[q] + correlate(y[q], t.A, t.boundary) + t.z
        d = d + correlate(u[q] if src is None else y[src], t.B, t.boundary)
        out.append(d)
    return out
