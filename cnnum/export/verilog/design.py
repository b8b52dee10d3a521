"""A controller's networks as the integers the RTL holds: folded coefficients, wiring, widths.

:func:`design_from_controller` folds every layer's template for the chip's fixed-point
format at the controller's Euler step ``h = dt`` (exactly as ``backend.run(..., dt=dt)``
folds it: :func:`cnnum.fixedpoint.fold_template`), and records each cell's nine neighbours
(flat cell indices in correlation order, -1 for a fixed boundary's virtual cell), the
leg -> cell arrangement, the quantised initial states and the Euler steps per tick.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ... import backends
from ... import fixedpoint as fx
from ...errors import ExportError
from ...kernels.padding import neighbour_table


@dataclass(frozen=True)
class LayerRTL:
    name: str
    Aq: tuple            # 9 ints, correlation (row-major) order
    Bq: tuple
    gz: int
    table: tuple         # per cell: 9 neighbour cell indices (-1: boundary value bq)
    bq: int              # fixed boundary value on the state grid (0 when not fixed)
    source: int | None   # layer whose output is this layer's input; None: external input
    x0: tuple            # initial state codes, one per cell


@dataclass(frozen=True)
class Design:
    """Everything the generator writes; integers only."""

    name: str
    fmt: fx.FixedFormat
    h: float
    shape: tuple
    layers: tuple        # LayerRTL
    cells: tuple         # flat cell of each leg, LEGS order
    sensor_layer: int | None
    drive: tuple         # (internal layer, external layer)
    gains: tuple         # (internal gain, external gain): joint target = gain * code / 2^Fs
    steps: int
    chip: str
    chip_version: int

    @property
    def n_cells(self) -> int:
        return self.shape[0] * self.shape[1]

    @property
    def gz_bits(self) -> int:
        """Signed width that holds every layer's gz (at least template + state bits)."""
        big = max(abs(lay.gz) for lay in self.layers)
        return max(self.fmt.template_bits + self.fmt.state_bits, int(big).bit_length() + 1)


def fixed_backend(chip, seed: int = 0):
    backend = backends.get(chip, seed=seed)     # a Backend comes back as it is
    if backend.kind != "fixed":
        raise ExportError(f"the verilog export needs a fixed-point chip (e.g. castle12); "
                          f"{backend.name} is {backend.kind}", field="chip")
    return backend


def design_from_controller(ctrl, backend, control_hz: float, seed: int = 0,
                           name: str = "cnnum_ctrl") -> Design:
    """The integer design of ``ctrl`` on ``backend`` (a fixed-point chip)."""
    backend = fixed_backend(backend, seed)
    net = ctrl.network
    if net.couplings:
        raise ExportError(f"the verilog export handles layer-to-layer inputs only; this "
                          f"{ctrl.kind} controller has couplings", field="controller")
    if net.radius != 1:
        raise ExportError(f"the verilog export needs radius-1 templates, got {net.radius}",
                          field="controller")
    if ctrl.arrangement.shape[0] * ctrl.arrangement.shape[1] != 6:
        raise ExportError("the verilog export needs a 6-cell arrangement", field="controller")
    if not 1 <= int(ctrl.euler_steps) < (1 << 16):
        raise ExportError(f"the verilog export counts 1 to 65535 Euler steps per tick, got "
                          f"{ctrl.euler_steps}", field="controller")
    dt = float(ctrl.dt(control_hz))
    fmt = backend.format
    x0 = fx.quantize_state(ctrl.x0(np.random.default_rng(seed)), fmt)
    layers = tuple(_layer(lay, q, net, backend, dt, ctrl.arrangement.shape, x0[q])
                   for q, lay in enumerate(net.layers))
    idx = net.index
    (li, gi), (le, ge) = ctrl.drive["internal"], ctrl.drive["external"]
    sensor = None if ctrl.sensor_layer is None else idx[ctrl.sensor_layer]
    return Design(name, fmt, dt, tuple(ctrl.arrangement.shape), layers,
                  tuple(int(c) for c in ctrl.arrangement.index), sensor, (idx[li], idx[le]),
                  (float(gi), float(ge)), int(ctrl.euler_steps), backend.name,
                  int(backend.profile.version) if backend.profile is not None else 1)


def _layer(lay, q, net, backend, dt, shape, x0) -> LayerRTL:
    t = backend.load(lay.template)
    if not np.isscalar(t.z) and np.ndim(t.z) != 0:
        raise ExportError(f"layer {lay.name!r}: a bias map cannot be exported, only a "
                          "scalar z", field="controller")
    folded = backend.fold(t, dt, fx.Saturations(strict=backend.strict))
    code = t.boundary.code
    bq = int(fx.quantize_state(t.boundary.value, backend.format)) if t.boundary.kind == "fixed" \
        else 0
    table = neighbour_table(shape, 1, code)
    source = None if lay.input is None else net.index[lay.input]
    return LayerRTL(lay.name, tuple(int(v) for v in folded.Aq.ravel()),
                    tuple(int(v) for v in folded.Bq.ravel()), int(folded.gz),
                    tuple(tuple(int(v) for v in row) for row in table), bq, source,
                    tuple(int(v) for v in x0))
