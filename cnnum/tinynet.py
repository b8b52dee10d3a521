"""Tiny networks (the hexapod's 6-cell layers) on the fast path, same numbers as cnnum.network.

:class:`cnnum.network.NetworkSimulator` costs ~40 us per control tick on a 2x3 grid, mostly
Python overhead. Here a whole :class:`~cnnum.network.Network` on a small grid is compiled
once into flat tables (a 9-entry neighbour index per cell, one row of weights per coupling
term) and one numba call (:mod:`cnnum.kernels.smallnet`) integrates every layer for n
Euler or RK4 steps. Semantics are those of the network simulator: external-input terms are
folded into a constant g when the input is set, y = clip(x, -1, 1), FSR layers clip their
state after each step, and the terms are summed in the same order, so the results agree
to rounding (tests/test_robot_tinycnn.py).

No dt check here, on purpose: a v1 evolved controller is *defined* by its discrete
dynamics at the configured dt (random genomes would otherwise be refused by
cnnum.stability).
"""

from __future__ import annotations

import numpy as np

from .errors import InputError
from .kernels.config import FIXED
from .kernels.padding import neighbour_table
from .kernels.smallnet import euler_advance, gather, rk4_advance, tick
from .network import Network


class TinySimulator:
    """The state of a small network; ``advance`` is one compiled call (no Python loop).

    Mirrors the part of :class:`~cnnum.network.NetworkSimulator` a controller needs:
    ``set_input``, ``set_state``, ``advance(steps, dt)``, ``output``."""

    MAX_CELLS = 64

    def __init__(self, net: Network, shape):
        h, w = self.shape = tuple(int(s) for s in shape)
        if h * w > self.MAX_CELLS:
            raise InputError(f"the tiny-network fast path is for at most {self.MAX_CELLS} "
                             f"cells, got {shape}; use cnnum.network")
        self.net = net
        r = net.radius
        k2 = (2 * r + 1) ** 2
        n = len(net.layers)
        self.tables = np.stack([neighbour_table(self.shape, r, lay.template.boundary.code)
                                for lay in net.layers])
        self.fills = np.array([lay.template.boundary.value if lay.template.boundary.code
                               == FIXED else 0.0 for lay in net.layers])
        self.K = np.array([k.reshape(k2) for _, _, k in net.dynamic], float).reshape(-1, k2)
        self.dst = np.array([d for d, _, _ in net.dynamic], np.int64)
        self.src = np.array([s for _, s, _ in net.dynamic], np.int64)
        self.Kc = [(d, s, k.reshape(k2).astype(float)) for d, s, k in net.constant]
        self._Kc = np.array([k for _, _, k in self.Kc], float).reshape(-1, k2)
        self._cdst = np.array([d for d, _, _ in self.Kc], np.int64)
        self._csrc = np.array([s for _, s, _ in self.Kc], np.int64)
        self.fsr = np.array([lay.template.model == "fsr" for lay in net.layers])
        self.bias = np.array([np.broadcast_to(np.asarray(lay.template.z, float), self.shape)
                              .ravel() for lay in net.layers])
        self.x = np.zeros((n, h * w))
        self.u = np.zeros((n, h * w))
        self.g = self.bias.copy()
        self._tmp = np.empty(h * w)
        self._refresh_g()

    def _refresh_g(self):
        self.g[:] = self.bias
        for d, s, k in self.Kc:
            gather(self.u[s], self.tables[d], self.fills[d], k, self._tmp)
            self.g[d] += self._tmp

    def set_input(self, name, u) -> None:
        self.u[self.net.index[name]] = np.ravel(u)
        self._refresh_g()

    def set_input_index(self, q: int, u: np.ndarray) -> None:
        """``set_input`` by layer index, without name lookup (the control loop's call)."""
        self.u[q] = u
        self._refresh_g()

    def set_state(self, name, x) -> None:
        q = self.net.index[name]
        self.x[q] = np.ravel(np.broadcast_to(x, self.shape))
        if self.fsr[q]:
            np.clip(self.x[q], -1.0, 1.0, out=self.x[q])

    def set_states(self, x) -> None:
        """All layers' states at once, (layers, cells); FSR layers are clipped."""
        self.x[:] = x
        for q in np.flatnonzero(self.fsr):
            np.clip(self.x[q], -1.0, 1.0, out=self.x[q])

    def advance(self, steps: int, dt: float, method: str = "euler") -> None:
        step = rk4_advance if method == "rk4" else euler_advance
        step(self.x, self.g, self.K, self.dst, self.src, self.tables, self.fills,
             self.fsr, float(dt), int(steps))

    def tick(self, sensors, sensor_layer: int, cells, out_layers, gains, dt: float,
             steps: int, out: np.ndarray, method: str = "euler") -> np.ndarray:
        """``set_input`` (sensors scattered to ``cells``; ``sensor_layer`` -1 for none),
        ``advance`` (Euler or RK4) and the gathered outputs in one compiled call (the
        control loop's)."""
        tick(self.x, self.u, self.g, self.bias, self._Kc, self._cdst, self._csrc, self.K,
              self.dst, self.src, self.tables, self.fills, self.fsr, float(dt), int(steps),
              sensors, int(sensor_layer), cells, out_layers, gains, out, method == "rk4")
        return out

    def outputs(self) -> np.ndarray:
        """All layers' outputs, (layers, cells)."""
        return np.clip(self.x, -1.0, 1.0)

    def output(self, name) -> np.ndarray:
        return np.clip(self.x[self.net.index[name]], -1.0, 1.0).reshape(self.shape)

