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
from .kernels.smallnet import euler_advance, gather, rk4_advance, tick
from .network import Network


class TinySimulator:
    """The state of a small network; ``advance`` is one compiled call (no Python loop).

    Mirrors the part of :class:`~cnnum.network.NetworkSimulator` a controller needs:
    ``set_input``, ``set_state``, ``advance(steps, dt)``, ``output``."""

    MAX_CELLS = 1024

    def __init__(self, net: Network, shape):
        h, w = self.shape = tuple(int(s) for s in shape)
        if h * w > self.MAX_CELLS:
            raise InputError(f"the small-network fast path is for at most {self.MAX_CELLS} "
                             f"cells, got {shape}; use cnnum.network")
        self.net = net
        f = self.flat = net.flat(self.shape)
        self.tables, self.fills, self.fsr, self.bias = f.tables, f.fills, f.fsr, f.bias
        self.K, self.dst, self.src = f.K, f.dst, f.src
        n = len(net.layers)
        self.x = np.zeros((n, h * w))
        self.u = np.zeros((n, h * w))
        self.g = self.bias.copy()
        self._tmp = np.empty(h * w)
        self._refresh_g()

    def _refresh_g(self):
        f = self.flat
        self.g[:] = self.bias
        for d, s, k in zip(f.cdst, f.csrc, f.Kc, strict=True):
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
        f = self.flat
        tick(self.x, self.u, self.g, self.bias, f.Kc, f.cdst, f.csrc, self.K,
              self.dst, self.src, self.tables, self.fills, self.fsr, float(dt), int(steps),
              sensors, int(sensor_layer), cells, out_layers, gains, out, method == "rk4")
        return out

    def outputs(self) -> np.ndarray:
        """All layers' outputs, (layers, cells)."""
        return np.clip(self.x, -1.0, 1.0)

    def output(self, name) -> np.ndarray:
        return np.clip(self.x[self.net.index[name]], -1.0, 1.0).reshape(self.shape)

