"""Hexapod controllers as data: small CNNs (cnnum.network) plus wiring to sensors and motors.

A :class:`Controller` is a :class:`~cnnum.network.Network` on a small grid, the cell of
each leg (the arrangement), which layer reads the normalised internal-joint angles, which
layers drive the internal and external joints (with a gain), and the integration settings
(the CNN's tau in seconds and the Euler steps per control tick). Two kinds build one:

- ``cnn``: the paper's two 6-cell CNNs (CNN1 reads its own joint's angle and drives the
  internal azimuth joints; CNN2 reads CNN1's outputs and drives the external elevation
  joints). Each CNN is 19 genes: A (9, row-major), B (9), z.
- ``cpg``: the reaction-diffusion CPG of REFERENCE.md section 5 (Arena/Fortuna), a ring of
  six two-layer cells with inhibitory coupling, locking into a tripod gait without sensors.

Everything a compiler needs (templates, wiring, scaling, timing) is in the record.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ControllerError, did_you_mean
from ..network import Coupling, Layer, Network
from ..template import Template
from .world import LEGS

GENES = 19
# Named arrangements: grid shape and the (row, col) of each leg's cell.
ARRANGEMENTS = {
    # the paper's figure 14: rows = left/right side, columns = front/middle/back
    "torus-2x3": ((2, 3), {"FL": (0, 0), "ML": (0, 1), "BL": (0, 2),
                           "FR": (1, 0), "MR": (1, 1), "BR": (1, 2)}),
    # the paper's table 1: rows = front/middle/back, columns = left/right
    "torus-3x2": ((3, 2), {"FL": (0, 0), "FR": (0, 1), "ML": (1, 0),
                           "MR": (1, 1), "BL": (2, 0), "BR": (2, 1)}),
    # a ring around the body
    "ring-1x6": ((1, 6), {"FL": (0, 0), "ML": (0, 1), "BL": (0, 2),
                          "BR": (0, 3), "MR": (0, 4), "FR": (0, 5)}),
    # a ring whose neighbours alternate between the two tripods (FL MR BL | FR ML BR)
    "tripod-ring-1x6": ((1, 6), {"FL": (0, 0), "FR": (0, 1), "MR": (0, 2),
                                 "ML": (0, 3), "BL": (0, 4), "BR": (0, 5)}),
}


@dataclass(frozen=True)
class Arrangement:
    shape: tuple[int, int]
    cells: dict                      # leg -> (row, col)
    name: str = "custom"

    @property
    def index(self) -> np.ndarray:
        """Flat cell index of each leg, in LEGS order."""
        w = self.shape[1]
        return np.array([self.cells[leg][0] * w + self.cells[leg][1] for leg in LEGS])

    def to_data(self):
        if self.name in ARRANGEMENTS:
            return self.name
        return {"shape": list(self.shape), "cells": {k: list(v) for k, v in self.cells.items()}}

    @classmethod
    def parse(cls, spec, where="arrangement") -> Arrangement:
        if isinstance(spec, str):
            if spec not in ARRANGEMENTS:
                raise ControllerError(f"unknown arrangement {spec!r}"
                                      f"{did_you_mean(spec, ARRANGEMENTS)}; known: "
                                      f"{', '.join(ARRANGEMENTS)}", field=where)
            shape, cells = ARRANGEMENTS[spec]
            return cls(shape, dict(cells), spec)
        if not isinstance(spec, dict) or set(spec) != {"shape", "cells"}:
            raise ControllerError("an arrangement is a name or {shape: [h, w], cells: "
                                  "{FL: [row, col], ...}}", field=where)
        try:
            shape = tuple(int(s) for s in spec["shape"])
            cells = {str(k): tuple(int(c) for c in v) for k, v in spec["cells"].items()}
        except (TypeError, ValueError, AttributeError):
            raise ControllerError("shape and cells must be lists of integers",
                                  field=where) from None
        if len(shape) != 2 or set(cells) != set(LEGS):
            raise ControllerError(f"need a 2-D shape and a cell for each leg of "
                                  f"{', '.join(LEGS)}", field=where)
        flat = {r * shape[1] + c for r, c in cells.values()
                if 0 <= r < shape[0] and 0 <= c < shape[1]}
        if len(flat) != 6 or shape[0] * shape[1] != 6:
            raise ControllerError("the six legs need six distinct cells of a 6-cell grid",
                                  field=where)
        return cls(shape, cells)


@dataclass(frozen=True)
class Controller:
    """A network plus its wiring to the robot. ``drive`` maps 'internal'/'external' to
    (layer name, gain): joint target (normalised) = gain * layer output."""

    kind: str
    network: Network
    arrangement: Arrangement
    drive: dict
    sensor_layer: str | None      # layer whose input is the normalised internal angles
    tau_s: float
    euler_steps: int
    initial_state_noise: float = 0.1
    params: dict = field(default_factory=dict)   # the kind's own parameters, for to_data
    initial_state: dict = field(default_factory=dict)  # layer -> cell values (row-major),
    #                                                    added to the seeded noise
    # "discrete" (v1 files): the network is defined by its Euler map at euler_steps per
    # tick. "continuous": the network is an ODE; each chip integrates it its own way
    # (see integration()), and dt_tau, when set, is the ideal model's step.
    time: str = "discrete"
    dt_tau: float | None = None

    def x0(self, rng: np.random.Generator) -> np.ndarray:
        """Initial states (layers, cells): the explicit part plus seeded uniform noise."""
        n = self.arrangement.shape[0] * self.arrangement.shape[1]
        x = np.zeros((len(self.network.layers), n))
        if self.initial_state_noise > 0:
            x = self.initial_state_noise * rng.uniform(-1, 1, x.shape)
        for name, values in self.initial_state.items():
            x[self.network.index[name]] += np.asarray(values, float)
        return x

    def dt(self, control_hz: float) -> float:
        """The Euler step in units of tau (discrete time: the step that defines it)."""
        return 1.0 / (control_hz * self.tau_s * self.euler_steps)

    def tick_tau(self, control_hz: float) -> float:
        """One control tick in units of tau."""
        return 1.0 / (control_hz * self.tau_s)


# The ideal model's default RK4 step for continuous-time controllers (tau). A numerical
# choice, measured (tests/test_time_semantics.py): fed the same sensors for 20 s, the
# CPG and random CNN controllers give joint targets within 1e-4 of a 16x finer step.
# Walks themselves are chaotic (a 1e-7 change moves a single 20 s walk by up to 13 %),
# so walk-level convergence is judged on means over episode seeds (README).
IDEAL_DT = 0.0125


def integration(ctrl: Controller, control_hz: float, chip_step: float | None = None,
                dt: float | None = None) -> tuple[float, int]:
    """(dt, steps per control tick) for a controller on a chip.

    ``dt`` (a user's --dt) wins; otherwise a discrete-time controller keeps the Euler
    step that defines it, and a continuous one takes the chip's step (``chip_step``:
    castle12's h, an analog chip's sub-step) or the ideal model's (the controller's
    ``dt_tau``, else IDEAL_DT). The step is shrunk to divide the tick evenly."""
    tick = ctrl.tick_tau(control_hz)
    if dt is None:
        if ctrl.time == "discrete":
            return ctrl.dt(control_hz), int(ctrl.euler_steps)
        dt = chip_step if chip_step is not None else (ctrl.dt_tau or IDEAL_DT)
    steps = max(1, int(np.ceil(tick / float(dt) - 1e-9)))
    return tick / steps, steps


def _kernel(v):
    return np.asarray(v, float).reshape(3, 3)


def genes_to_template(genes, model="cy", boundary="periodic", name="cnn") -> Template:
    g = np.asarray(genes, float)
    if g.shape != (GENES,):
        raise ControllerError(f"a CNN genome has {GENES} genes (9 A, 9 B, z), got {g.shape}")
    return Template(A=g[:9].reshape(3, 3), B=g[9:18].reshape(3, 3), z=float(g[18]),
                    boundary=boundary, model=model, name=name, u="sensors", x0=0.0)


def template_to_genes(t: Template) -> np.ndarray:
    return np.concatenate([t.A.ravel(), t.B.ravel(), [float(t.z)]])


def cnn_controller(cnn1, cnn2, *, arrangement="torus-2x3", model="cy", tau_s=0.05,
                   euler_steps=4, initial_state_noise=0.1, initial_state=None,
                   time="discrete", dt_tau=None) -> Controller:
    """The paper's controller from two 19-gene genomes."""
    arr = arrangement if isinstance(arrangement, Arrangement) else Arrangement.parse(arrangement)
    t1 = genes_to_template(cnn1, model, name="cnn1")
    t2 = genes_to_template(cnn2, model, name="cnn2")
    net = Network([Layer("cnn1", t1), Layer("cnn2", t2, input="cnn1")])
    return Controller("cnn", net, arr, {"internal": ("cnn1", 1.0), "external": ("cnn2", 1.0)},
                      "cnn1", float(tau_s), int(euler_steps), float(initial_state_noise),
                      {"model": model}, _check_state(initial_state, net, arr),
                      _check_time(time), _check_dt_tau(dt_tau))


TRIPODS = ({"FL", "MR", "BL"}, {"FR", "ML", "BR"})


def tripod_state(arr: Arrangement, value: float = 0.5) -> list:
    """+value on tripod FL-MR-BL, -value on FR-ML-BR, in row-major cell order."""
    x = [0.0] * (arr.shape[0] * arr.shape[1])
    for leg, cell in zip(LEGS, arr.index, strict=True):
        x[int(cell)] = value if leg in TRIPODS[0] else -value
    return x


def cpg_controller(*, mu=0.5, s=1.0, i1=-0.3, i2=0.3, coupling=-0.1,
                   arrangement="tripod-ring-1x6", tau_s=0.04, euler_steps=2,
                   swing_gain=-1.0, lift_gain=1.0, initial_state_noise=0.1,
                   initial_state=None, time="discrete", dt_tau=None) -> Controller:
    """The reaction-diffusion CPG: per cell dx1 = -x1 + (1+mu) y1 - s y2 + i1 + c (y1 of the
    two ring neighbours), dx2 = -x2 + s y1 + (1+mu) y2 + i2. Layer 1 swings the internal
    joints, layer 2 (a quarter period apart) lifts the external ones. By default layer 1
    starts in the tripod pattern (``tripod_state``), so the gait needs no locking time."""
    arr = arrangement if isinstance(arrangement, Arrangement) else Arrangement.parse(arrangement)
    a1 = np.zeros((3, 3))
    a1[1, 1] = 1 + mu
    a1[1, 0] = a1[1, 2] = coupling
    if arr.shape[0] > 1:
        a1[0, 1] = a1[2, 1] = coupling
    a2 = np.zeros((3, 3))
    a2[1, 1] = 1 + mu
    net = Network([Layer("cpg1", Template(A=a1, z=i1, boundary="periodic", u="none")),
                   Layer("cpg2", Template(A=a2, z=i2, boundary="periodic", u="none"))],
                  [Coupling("cpg1", "cpg2", -s), Coupling("cpg2", "cpg1", s)])
    params = dict(mu=mu, s=s, i1=i1, i2=i2, coupling=coupling, swing_gain=swing_gain,
                  lift_gain=lift_gain)
    if initial_state is None:
        initial_state = {"cpg1": tripod_state(arr)}
    return Controller("cpg", net, arr, {"internal": ("cpg1", float(swing_gain)),
                                        "external": ("cpg2", float(lift_gain))},
                      None, float(tau_s), int(euler_steps), float(initial_state_noise), params,
                      _check_state(initial_state, net, arr), _check_time(time),
                      _check_dt_tau(dt_tau))


TIMES = ("discrete", "continuous")


def _check_time(time) -> str:
    if time not in TIMES:
        raise ControllerError(f"time must be one of {', '.join(TIMES)}, got {time!r}"
                              f"{did_you_mean(str(time), TIMES)}", field="time")
    return time


def _check_dt_tau(dt_tau):
    if dt_tau is None:
        return None
    if isinstance(dt_tau, bool) or not isinstance(dt_tau, (int, float)) \
            or not 0 < dt_tau <= 1 or not np.isfinite(dt_tau):
        raise ControllerError(f"dt_tau must be a number in (0, 1] tau, got {dt_tau!r}",
                              field="dt_tau")
    return float(dt_tau)


def _check_state(state, net: Network, arr: Arrangement) -> dict:
    n = arr.shape[0] * arr.shape[1]
    out = {}
    for name, values in (state or {}).items():
        if name not in net.index:
            raise ControllerError(f"initial_state names unknown layer {name!r}; layers: "
                                  f"{', '.join(net.names)}", field="initial_state")
        try:
            v = [float(x) for x in values]
        except (TypeError, ValueError):
            v = []
        if len(v) != n or not all(np.isfinite(v)):
            raise ControllerError(f"initial_state of {name!r} needs {n} numbers (row-major "
                                  "cells)", field="initial_state")
        out[name] = v
    return out


def with_genes(ctrl: Controller, which: str, genes) -> Controller:
    """A copy of a ``cnn`` controller with one CNN ('cnn1' or 'cnn2') replaced by genes."""
    if ctrl.kind != "cnn" or which not in ("cnn1", "cnn2"):
        raise ControllerError(f"can only evolve cnn1 or cnn2 of a 'cnn' controller, not "
                              f"{which!r} of a {ctrl.kind!r} one")
    g = {name: template_to_genes(ctrl.network.layers[ctrl.network.index[name]].template)
         for name in ("cnn1", "cnn2")}
    g[which] = np.asarray(genes, float)
    return cnn_controller(g["cnn1"], g["cnn2"], arrangement=ctrl.arrangement,
                          model=ctrl.params.get("model", "cy"), tau_s=ctrl.tau_s,
                          euler_steps=ctrl.euler_steps,
                          initial_state_noise=ctrl.initial_state_noise,
                          initial_state=ctrl.initial_state, time=ctrl.time,
                          dt_tau=ctrl.dt_tau)


def genes_of(ctrl: Controller, which: str) -> np.ndarray:
    return template_to_genes(ctrl.network.layers[ctrl.network.index[which]].template)


__all__ = ["ARRANGEMENTS", "Arrangement", "Controller", "GENES", "IDEAL_DT", "cnn_controller",
           "cpg_controller", "genes_of", "genes_to_template", "template_to_genes",
           "integration", "with_genes"]
