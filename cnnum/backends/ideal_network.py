"""The ideal chip's network slot for controller-sized networks: the robot's own fast path.

A compiled controller on the ideal chip must walk the distance its controller walks when
run directly, and PyBullet's contacts amplify a last-bit difference in a joint
target into centimetres within seconds. So for the networks the direct path can run, the
machine uses the very same kernel: :class:`cnnum.tinynet.TinySimulator` (float64,
at most ``TinySimulator.MAX_CELLS`` cells; like :mod:`cnnum.network` it reads a coupled
layer through the reading layer's boundary). The ideal chip keeps its stability check of
dt for its integrator.
For anything else :func:`ideal_network_simulator` returns None and the machine uses its
general slot (:mod:`cnnum.machine.networks`).
"""

from __future__ import annotations

import numpy as np

from ..stability import check_dt


def check_dt_for(net, dt: float, method: str = "euler") -> None:
    """The stability check of every layer's own feedback template at step ``dt``."""
    for d, s, k in net.dynamic:
        if d == s:
            check_dt(k, dt, method, f"layer {net.names[d]!r}")


class TinySlot:
    """The machine's slot interface (layer indices) over a TinySimulator."""

    def __init__(self, net, shape, method: str = "euler"):
        from ..tinynet import TinySimulator

        self.sim = TinySimulator(net, shape)
        self.shape = tuple(shape)
        self.method = method

    def set_input(self, index, values):
        a = np.asarray(values, float)
        if a.shape != self.shape:
            a = np.broadcast_to(a, self.shape)
        self.sim.set_input_index(index, a.ravel())

    def set_state(self, index, values):
        self.sim.set_state(self.sim.net.names[index], values)

    def output(self, index):
        # clip(x, -1, 1) as two ufuncs (np.clip's Python wrapper costs more on 6 cells)
        return np.minimum(np.maximum(self.sim.x[index], -1.0), 1.0).reshape(self.shape)

    def advance(self, steps, dt):
        self.sim.advance(steps, dt, self.method)


def eligible(backend, net, shape) -> bool:
    from ..tinynet import TinySimulator

    return (np.dtype(backend.dtype) == np.float64
            and shape[0] * shape[1] <= TinySimulator.MAX_CELLS)


def ideal_network_simulator(backend, net, shape, dt):
    """A TinySlot where the direct path applies (module doc), else None."""
    if not eligible(backend, net, shape):
        return None
    check_dt_for(net, dt, backend.network_method)
    return TinySlot(net, shape, backend.network_method)
