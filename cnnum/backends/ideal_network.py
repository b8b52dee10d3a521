"""The ideal chip's network slots: its float arithmetic over the one network model.

A compiled controller on the ideal chip must walk the distance its controller walks when
run directly, and PyBullet's contacts amplify a last-bit difference in a joint target
into centimetres within seconds. So for small float64 networks the machine uses the very
same kernel as the robot's direct path, :class:`cnnum.tinynet.TinySimulator` (at most
``TinySimulator.MAX_CELLS`` cells); anything else (pictures, float32) runs on
:class:`cnnum.network.NetworkSimulator`. Both follow :mod:`cnnum.network`'s boundary rule
and integrate with the chip's ``network_method`` (Euler or RK4), after the stability
check of dt for that integrator.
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


class SimulatorSlot:
    """The machine's slot interface over a NetworkSimulator (any size, float32 too)."""

    def __init__(self, sim, net, method: str = "euler"):
        self.sim = sim
        self.names = net.names
        self.method = method

    def set_input(self, index, values):
        self.sim.set_input(self.names[index], values)

    def set_state(self, index, values):
        self.sim.set_state(self.names[index], values)

    def output(self, index):
        return self.sim.output(self.names[index])

    def advance(self, steps, dt):
        self.sim.advance(steps=steps, dt=dt, method=self.method)


def ideal_network_slot(backend, net, shape, dt):
    """The slot of ``net`` on the ideal ``backend`` (module doc)."""
    from ..tinynet import TinySimulator

    method = backend.network_method
    check_dt_for(net, dt, method)
    if np.dtype(backend.dtype) == np.float64 and shape[0] * shape[1] <= TinySimulator.MAX_CELLS:
        return TinySlot(net, shape, method)
    dtype = "float32" if np.dtype(backend.dtype) == np.float32 else "float64"
    return SimulatorSlot(net.simulator(shape, dtype), net, method)
