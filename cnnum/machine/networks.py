"""Multi-layer networks in template slots (LOADN/NIN/NSTATE/NRUN/NOUT).

A network slot keeps its layers' states between runs: a robot controller's CNNs run a
few Euler steps per control tick and carry on from there at the next tick.

Every backend supplies its arithmetic as a slot over the one network model
(:mod:`cnnum.network`): ``backend.network_simulator(network, shape, dt)``. A backend
without one (the base default returns None) gets :class:`SteppedSlot`: every layer
stepped through ``backend.run`` one step at a time, all layers reading the outputs of the
previous step. That composition of template runs is also the definition the chips' fast
slots are tested against.
"""

from __future__ import annotations

import numpy as np

from ..errors import MachineError
from ..network import Layer, Network


def build_network(program, spec) -> Network:
    names = [name for name, _, _ in spec.layers]
    return Network([Layer(name, program.templates[t], None if src is None else names[src])
                    for name, t, src in spec.layers])


def network_slot(machine, spec):
    shape = machine.need_shape()
    net = build_network(machine.program, spec)
    backend = machine.backend
    dt = machine.dt or backend.default_dt
    slot = make_slot(backend, net, shape, dt)
    slot.cells = shape[0] * shape[1] * len(net.layers)
    return slot


def make_slot(backend, net, shape, dt):
    """The network slot a backend gives ``net`` on an array of ``shape`` at step ``dt``:
    its own where it has one, else per-layer stepping."""
    inner = backend.network_simulator(net, shape, dt)
    if inner is None:
        inner = SteppedSlot(backend, net, shape, dt)
    return CheckedSlot(inner, net, dt)


class CheckedSlot:
    """Checks layer indices and counts steps, then delegates."""

    def __init__(self, inner, net: Network, dt: float):
        self.inner = inner
        self.n = len(net.layers)
        self.names = net.names
        self.dt = dt
        self.last_steps = 0
        self.cells = 0
        self.cut = None   # (steps done, steps asked) of an advance a step limit cut short
        self._steps = {}

    def layer(self, index: int) -> int:
        if index >= self.n:
            raise MachineError(f"layer {index}: the network has {self.n} layers "
                               f"({', '.join(self.names)})")
        return index

    def set_input(self, index, values):
        self.inner.set_input(self.layer(index), values)

    def set_state(self, index, values):
        self.inner.set_state(self.layer(index), values)

    def output(self, index):
        return self.inner.output(self.layer(index))

    def advance(self, time: float, max_steps: int | None = None) -> float:
        """Advance by ``time`` tau, or by its first ``max_steps`` steps (a budget: then
        ``cut`` says so); returns the time actually run."""
        steps = self._steps.get(time)
        if steps is None:
            steps = self._steps[time] = max(1, int(round(time / self.dt)))
        self.cut = None
        if max_steps is not None and max_steps < steps:
            self.cut = (max_steps, steps)
            steps = max_steps
        self.inner.advance(steps, self.dt)
        self.last_steps = steps
        return steps * self.dt


class SteppedSlot:
    """Any backend: one ``backend.run`` of one step per layer per step."""

    def __init__(self, backend, net: Network, shape, dt):
        self.backend = backend
        self.layers = net.layers
        self.index = net.index
        n = len(net.layers)
        self.x = [np.zeros(shape) for _ in range(n)]
        self.y = [np.zeros(shape) for _ in range(n)]
        self.u = [np.zeros(shape) for _ in range(n)]

    def set_input(self, index, values):
        self.u[index] = np.array(values, dtype=float)

    def set_state(self, index, values):
        self.x[index] = np.array(values, dtype=float)
        self.y[index] = np.clip(self.x[index], -1.0, 1.0)

    def output(self, index):
        return self.y[index].copy()

    def advance(self, steps, dt):
        for _ in range(steps):
            before = list(self.y)
            for q, layer in enumerate(self.layers):
                u = self.u[q] if layer.input is None else before[self.index[layer.input]]
                r = self.backend.run(layer.template, u, self.x[q], t_end=dt, dt=dt)
                self.x[q], self.y[q] = r.state, r.output
