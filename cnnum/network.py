"""Multi-layer CNNs: several coupled layers on one grid.

Each :class:`Layer` has its own template (A on its own output, B on its input, z, boundary,
model). A layer's input is either external (a picture, a sensor vector) or another layer's
output, named by ``input=``: the hexapod controller's CNN2 reads CNN1's outputs this way.
Further inter-layer templates are :class:`Coupling` terms: layer ``src``'s output (or
input) feeding layer ``dst`` through a kernel. The reaction-diffusion CPG is two layers
coupled both ways.

The boundary rule, one for every backend: every term of layer ``q`` (its own feedback,
its input, a coupling from another layer) reads its signal through layer ``q``'s
boundary, as when ``q``'s template runs on a chip with that signal as its input. So a
network is the composition of its layers' template runs, on any backend.

    net = Network([Layer("cnn1", t1), Layer("cnn2", t2, input="cnn1")])
    sim = net.simulator(shape=(2, 3))
    sim.set_input("cnn1", sensors)
    sim.advance(steps=4, dt=0.1)
    sim.output("cnn2")
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dtypes import DTYPES
from .errors import InputError, TemplateError
from .kernels import layered, planar
from .kernels.padding import neighbour_table
from .signals import as_picture
from .stability import check_dt
from .template import Template, _grow, as_kernel

METHODS = {"euler": layered.EULER, "rk4": layered.RK4}


@dataclass(frozen=True)
class Layer:
    """One layer: ``template`` gives A (on this layer's output), B (on its input), z,
    boundary and model. ``input`` is None for an external input, or the name of the layer
    whose output is this layer's input."""

    name: str
    template: Template
    input: str | None = None


@dataclass(frozen=True)
class Coupling:
    """An inter-layer template: ``kernel`` (*) (output or input of ``src``) added to the
    derivative of ``dst``. ``signal`` is 'output' or 'input'."""

    dst: str
    src: str
    kernel: object
    signal: str = "output"


class Network:
    def __init__(self, layers, couplings=()):
        self.layers = list(layers)
        self.couplings = list(couplings)
        names = [lay.name for lay in self.layers]
        if not names:
            raise TemplateError("a network needs at least one layer")
        if len(set(names)) != len(names):
            raise TemplateError(f"layer names must be unique, got {names}")
        self.index = {n: i for i, n in enumerate(names)}
        self.radius = max([lay.template.radius for lay in self.layers]
                          + [as_kernel(c.kernel, "kernel").shape[0] // 2 for c in self.couplings])
        for lay in self.layers:
            if lay.input is not None and lay.input not in self.index:
                raise TemplateError(f"layer {lay.name!r} reads unknown layer {lay.input!r}; "
                                    f"layers: {', '.join(names)}", field="input")
        for c in self.couplings:
            for end in (c.dst, c.src):
                if end not in self.index:
                    raise TemplateError(f"coupling names unknown layer {end!r}; layers: "
                                        f"{', '.join(names)}", field="couplings")
            if c.signal not in ("output", "input"):
                raise TemplateError(f"coupling signal must be 'output' or 'input', got "
                                    f"{c.signal!r}", field="couplings")
        self._build_terms()

    def _build_terms(self):
        r = self.radius
        dynamic = []   # (dst, src, kernel): kernels on layer outputs, every step
        constant = []  # (dst, src, kernel): kernels on external inputs, once per input change
        for q, lay in enumerate(self.layers):
            t = lay.template
            dynamic.append((q, q, _grow(t.A, r)))
            if np.any(t.B != 0):
                if lay.input is None:
                    constant.append((q, q, _grow(t.B, r)))
                else:
                    dynamic.append((q, self.index[lay.input], _grow(t.B, r)))
        for c in self.couplings:
            k = _grow(as_kernel(c.kernel, "kernel"), r)
            (dynamic if c.signal == "output" else constant).append(
                (self.index[c.dst], self.index[c.src], k))
        self.dynamic = dynamic
        self.constant = constant

    @property
    def names(self) -> list[str]:
        return [lay.name for lay in self.layers]

    def flat(self, shape) -> FlatNetwork:
        """The network on an array of ``shape`` as flat tables: what every small-network
        slot (ideal, fixed-point, analog) runs its own arithmetic over."""
        return FlatNetwork.of(self, shape)

    def simulator(self, shape, dtype: str = "float64", parallel: bool | None = None):
        return NetworkSimulator(self, shape, dtype, parallel)

    def run(self, inputs=None, x0=None, *, shape=None, t_end: float = 10.0, dt: float = 0.1,
            method: str = "euler", tol: float | None = None, dtype: str = "float64"):
        """Run a transient; returns the simulator (outputs, states, time, settling)."""
        inputs = inputs or {}
        x0 = x0 or {}
        arrays = [a for a in list(inputs.values()) + list(x0.values())
                  if not np.isscalar(a)]
        if shape is None:
            if not arrays:
                raise InputError("give shape=, or an input or initial state array")
            shape = np.shape(arrays[0])
        sim = self.simulator(shape, dtype)
        for name, u in inputs.items():
            sim.set_input(name, u)
        for name, x in x0.items():
            sim.set_state(name, x)
        sim.advance(t=t_end, dt=dt, method=method, tol=tol)
        return sim


@dataclass(frozen=True)
class FlatNetwork:
    """A network on a small array, flattened for one-call kernels
    (:mod:`cnnum.kernels.smallnet`). Cells are numbered row-major; a tap list has
    (2r+1)^2 entries in correlation order (tap n weights the cell at offset
    divmod(n, 2r+1) - r).

    ``tables[q]`` (cells, taps): the neighbour index of each tap through layer q's
    boundary (the boundary rule: every term of layer q reads through it), -1 for a virtual
    cell of a fixed boundary, whose value is ``fills[q]``; ``inputs[q]``: the layer whose
    output is layer q's input, -1 for an external one; ``K``/``dst``/``src``: the terms on
    layer outputs (own feedback, a coupled input, output couplings); ``Kc``/``cdst``/
    ``csrc``: the terms on external inputs."""

    shape: tuple
    radius: int
    tables: np.ndarray
    fills: np.ndarray
    inputs: np.ndarray
    fsr: np.ndarray
    bias: np.ndarray
    K: np.ndarray
    dst: np.ndarray
    src: np.ndarray
    Kc: np.ndarray
    cdst: np.ndarray
    csrc: np.ndarray

    @classmethod
    def of(cls, net: Network, shape) -> FlatNetwork:
        shape = tuple(int(s) for s in shape)
        r = net.radius
        taps = (2 * r + 1) ** 2
        bounds = [lay.template.boundary for lay in net.layers]

        def kernels(terms):
            return np.array([k.reshape(taps) for *_, k in terms], float).reshape(-1, taps)

        return cls(
            shape=shape, radius=r,
            tables=np.stack([neighbour_table(shape, r, b.code) for b in bounds]),
            fills=np.array([b.value if b.kind == "fixed" else 0.0 for b in bounds]),
            inputs=np.array([-1 if lay.input is None else net.index[lay.input]
                             for lay in net.layers], np.int64),
            fsr=np.array([lay.template.model == "fsr" for lay in net.layers]),
            bias=np.array([np.broadcast_to(np.asarray(lay.template.z, float), shape).ravel()
                           for lay in net.layers]),
            K=kernels(net.dynamic), dst=np.array([d for d, *_ in net.dynamic], np.int64),
            src=np.array([s for _, s, _ in net.dynamic], np.int64),
            Kc=kernels(net.constant), cdst=np.array([d for d, *_ in net.constant], np.int64),
            csrc=np.array([s for _, s, _ in net.constant], np.int64))


class NetworkSimulator:
    """The state of a network in time; cheap to advance in small steps (closed loop)."""

    def __init__(self, net: Network, shape, dtype="float64", parallel=None):
        if dtype not in DTYPES:
            raise InputError(f"unknown dtype {dtype!r}; allowed: float64, float32", field="dtype")
        ft = self.ft = DTYPES[dtype]
        self.net = net
        h, w = self.shape = tuple(int(s) for s in shape)
        if h < 1 or w < 1:
            raise InputError(f"network shape must be positive, got {shape}")
        n, r = len(net.layers), net.radius
        self.r = r
        self.x = np.zeros((n, h, w), ft)
        self.src, self.copy_of, frames = _planes(net)
        self.ypad = np.zeros((len(frames), h + 2 * r, w + 2 * r), ft)
        self.g = np.zeros((n, h, w), ft)
        self.u = np.zeros((n, h, w), ft)
        self.upad = np.zeros((n, h + 2 * r, w + 2 * r), ft)
        self.K = np.array([k for _, _, k in net.dynamic], dtype=ft)
        self.dst = np.array([d for d, _, _ in net.dynamic], dtype=np.int64)
        self.Kc = [(d, s, k.astype(ft)) for d, s, k in net.constant]
        self.fsr = np.array([lay.template.model == "fsr" for lay in net.layers])
        self.kinds = np.array([b.code for b in frames], np.int64)
        self.values = np.array([b.value for b in frames], ft)
        self.bias = [np.broadcast_to(np.asarray(lay.template.z, dtype=ft), (h, w))
                     for lay in net.layers]
        big = h * w >= 64 * 64
        self._parallel = bool(big if parallel is None else parallel)
        self._correlate = planar.correlate_into if big else planar.correlate_into_serial
        self.time = 0.0
        self.steps = 0
        self.settled = None
        self.max_rate = float("nan")
        self._checked_dt = {}
        self._refresh_g()
        self._refresh_outputs()

    def _layer(self, name) -> int:
        if name not in self.net.index:
            raise InputError(f"unknown layer {name!r}; layers: {', '.join(self.net.names)}")
        return self.net.index[name]

    def _array(self, value, what):
        if np.isscalar(value):
            if not np.isfinite(value):
                raise InputError(f"{what} must be finite, got {value}")
            return np.full(self.shape, value, dtype=self.ft)
        a = as_picture(value, what)
        if a.shape != self.shape:
            raise InputError(f"{what} has shape {a.shape}, the network {self.shape}")
        return a.astype(self.ft)

    def set_input(self, name, u) -> None:
        """Set an external input; its constant terms are recomputed once here."""
        q = self._layer(name)
        self.u[q] = self._array(u, f"input of layer {name!r}")
        self._refresh_g()

    def set_state(self, name, x) -> None:
        q = self._layer(name)
        self.x[q] = self._array(x, f"state of layer {name!r}")
        self._refresh_outputs()

    def _refresh_outputs(self) -> None:
        layered.refresh_outputs(self.x, self.ypad, self.r, self.fsr, self.kinds, self.values,
                                self.copy_of)

    def _refresh_g(self) -> None:
        r = self.r
        for q in range(len(self.net.layers)):
            self.g[q] = self.bias[q]
        for q in range(len(self.net.layers)):
            planar.set_interior(self.upad[q], self.u[q], r, False)
            planar.fill_frame(self.upad[q], r, int(self.kinds[q]), self.values[q])
        tmp = np.empty(self.shape, self.ft)
        for d, s, k in self.Kc:
            upad = self.upad[s]
            if d != s:      # another layer's input, read through this layer's boundary
                upad = upad.copy()
                planar.fill_frame(upad, r, int(self.kinds[d]), self.values[d])
            self._correlate(tmp, upad, k, r, False)
            self.g[d] += tmp

    def advance(self, t: float | None = None, *, steps: int | None = None, dt: float = 0.1,
                method: str = "euler", tol: float | None = None) -> int:
        """Integrate for time ``t`` (tau) or ``steps`` steps of ``dt``; returns steps done."""
        if method not in METHODS:
            raise InputError(f"unknown method {method!r}; allowed: euler, rk4", field="method")
        key = (dt, method)
        if key not in self._checked_dt:
            for d, s, k in self.net.dynamic:
                if d == s:
                    check_dt(k, dt, method, f"layer {self.net.names[d]!r}")
            self._checked_dt[key] = True
        if steps is None:
            if t is None:
                raise InputError("give t= or steps=")
            steps = max(1, int(round(t / dt)))
        done, rate = layered.run(self.x, self.ypad, self.g, self.K, self.dst, self.src,
                                 self.r, self.fsr, self.kinds, self.values, self.copy_of,
                                 self.ft(dt), steps,
                                 METHODS[method], 0.0 if tol is None else float(tol),
                                 self._parallel)
        self.steps += done
        self.time += done * dt
        self.max_rate = float(rate)
        self.settled = None if tol is None else bool(rate < tol)
        return done

    def output(self, name) -> np.ndarray:
        q = self._layer(name)
        return np.clip(self.x[q], -1.0, 1.0).astype(np.float64)

    def state(self, name) -> np.ndarray:
        return self.x[self._layer(name)].astype(np.float64)


def _planes(net: Network):
    """The padded planes a network's terms read (see :mod:`cnnum.kernels.layered`): each
    layer's own, framed by its boundary, then a reframed copy for each coupling from a
    layer with another boundary. Returns (source plane per dynamic term, copy_of, the
    boundary of every plane)."""
    frames = [lay.template.boundary for lay in net.layers]
    copies: dict = {}
    src = []
    for d, s, _ in net.dynamic:
        b = frames[d]
        if s == d or _same(frames[s], b):
            src.append(s)
            continue
        key = (s, b.code, float(b.value))
        if key not in copies:
            copies[key] = len(frames)
            frames.append(b)
        src.append(copies[key])
    copy_of = np.array([s for s, *_ in copies], np.int64)
    return np.array(src, np.int64), copy_of, frames


def _same(a, b) -> bool:
    return a.code == b.code and float(a.value) == float(b.value)
