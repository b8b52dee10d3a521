"""Controller -> CNN-UM program, with every chip constraint checked in the open.

:func:`compile_controller` turns a controller file (its network, wiring, drive gains and
integration settings) into an ordinary ``.cnnasm`` program for one chip and a report:

- layer wiring: a layer reading another layer is ``LAYER: T <- SRC``; a coupling term
  (the CPG's) becomes the input of a layer with B = 0 (exact: both are a kernel on the
  source layer's output added to the derivative); anything else is an error;
- boundaries the chip lacks (ace16k and ace4k have no periodic wiring): an error; with
  ``boundary=`` every other boundary is replaced by that one (on any chip, so its effect
  can be measured apart from the chip's), with a warning that the dynamics change (embedding
  the torus in a larger array is not exact here: states persist between ticks, so the
  error of the array's edge travels one cell per Euler step into any finite tiling);
- array size, radius, memories (one LAM, one slot) and drive gains (|gain| <= 1, the cell
  range) against the chip: errors;
- coefficients outside the chip's range, or (fixed point) folded coefficients that do
  not fit the template bits: an error, or with ``clamp=True`` clamped with a warning;
- the control rate: the chip time of one tick from the chip's timing model (measured by
  running the program on the machine) must fit the control period, else an error;
- the quantisation error of every coefficient on the chip's grid (fixed point: through the
  image's 2^-frac codes and the folding with h = dt; analog: the programmable grid).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .. import backends
from .. import fixedpoint as fx
from ..boundary import Boundary
from ..errors import AssemblyError, CnnumError, CompileError, MachineError
from ..isa import assemble
from ..robot.controller import integration
from . import emit
from .harness import from_controller_file


class CompileWarning(UserWarning):
    """A transformation the user asked for that changes the controller's dynamics."""


@dataclass
class Plan:
    shape: tuple
    cells: dict
    layers: list            # (layer name, template name, source layer or None)
    templates: list         # (template name, Template)
    sensor_layer: str | None
    drive: dict
    dt: float
    steps: int

    @property
    def time(self) -> float:
        return self.steps * self.dt

    @property
    def layer_names(self) -> list[str]:
        return [name for name, _, _ in self.layers]


@dataclass
class Compiled:
    source: str
    program: object
    chip: str
    changes: list = field(default_factory=list)
    coefficients: list = field(default_factory=list)   # dicts: template, name, nominal, chip
    chip_time_per_tick: float = 0.0
    control_period: float = 0.0
    requested: list = field(default_factory=list)      # Templates as asked, before clamping

    def report(self) -> str:
        lines = [f"compiled for chip {self.chip}: {len(self.program.code)} instructions, "
                 f"{len(self.program.templates)} templates"]
        lines.append("changes: " + ("none" if not self.changes else ""))
        lines += [f"  - {c}" for c in self.changes]
        lines.append(f"chip time per tick {self.chip_time_per_tick * 1e6:.3f} us of a "
                     f"{self.control_period * 1e3:.3f} ms control period "
                     f"({self.chip_time_per_tick / self.control_period:.2%})")
        worst = max((abs(c["error"]) for c in self.coefficients), default=0.0)
        lines.append(f"coefficient quantisation on {self.chip} (requested -> on chip, error; "
                     f"worst {worst:.3g}):")
        for c in self.coefficients:
            lines.append(f"  {c['template']:6s} {c['name']:8s} {c['nominal']: .6f} -> "
                         f"{c['chip']: .6f}  {c['error']: .2e}")
        return "\n".join(lines)


def compile_controller(cfile, chip="ideal", *, boundary: str | None = None,
                       clamp: bool = False, source_name: str = "",
                       dt: float | None = None) -> Compiled:
    """A :class:`Compiled` program for ``cfile`` (a ControllerFile) on ``chip``.

    The network's step follows the chip's time semantics
    (:func:`cnnum.robot.controller.integration`): a discrete-time controller keeps its
    Euler step; a continuous one gets castle12's h, an analog chip's sub-step (a hint:
    the chip integrates continuously) or the ideal model's step; ``dt`` overrides."""
    backend = backends.get(chip)
    ctrl = cfile.controller
    if ctrl.kind == "openloop":
        raise CompileError("an open-loop gait has no network to compile")
    changes: list[str] = []
    sim = cfile.simulation
    dt, steps = integration(ctrl, sim.control_hz, backend.controller_step, dt)
    if ctrl.time == "discrete" and backend.network_method != "euler":
        note = (f"a discrete-time (v1) controller is its Euler map, and chip {backend.name} "
                f"integrates networks with {backend.network_method}: the dynamics change "
                "(chip ideal@1 runs the map itself)")
        warnings.warn(note, CompileWarning, stacklevel=2)
        changes.append(note)
    plan = Plan(tuple(ctrl.arrangement.shape), dict(ctrl.arrangement.cells),
                *_wiring(ctrl.network), ctrl.sensor_layer, dict(ctrl.drive), dt, steps)
    _check_resources(plan, backend)
    _check_gains(plan)
    plan.templates = [(n, _boundary(t, backend, boundary, changes)) for n, t in plan.templates]
    requested = [t for _, t in plan.templates]
    plan.templates = [(n, _range(t, backend, clamp, changes)) for n, t in plan.templates]
    plan.templates = [(n, _folded_fit(t, backend, dt, clamp, changes))
                      for n, t in plan.templates]
    harness = from_controller_file(cfile, source_name)
    title = f"{ctrl.kind} controller{' from ' + source_name if source_name else ''} " \
            f"for chip {backend.name}"
    text = emit.source(plan, harness.header(), title)
    try:
        program = assemble(text, file="<compiled>", chip=backend)
    except AssemblyError as exc:
        raise CompileError(f"the compiled program does not assemble for chip {backend.name}: "
                           f"{str(exc).splitlines()[0]}") from None
    out = Compiled(text, program, backend.name, changes,
                   _quantisation(requested, program, backend, dt),
                   control_period=1.0 / sim.control_hz, requested=requested)
    out.chip_time_per_tick = _measured_tick(program, backend, plan, dt)
    if out.chip_time_per_tick > out.control_period:
        raise CompileError(f"chip {backend.name} needs {out.chip_time_per_tick * 1e3:.3f} ms "
                           f"per control tick (timing model), more than the "
                           f"{out.control_period * 1e3:.3f} ms period of "
                           f"{sim.control_hz:g} Hz control")
    return out


def _wiring(net):
    """Layers (name, template name, source) and templates; couplings become inputs."""
    inputs = {lay.name: lay.input for lay in net.layers}
    extra_B = {}
    for c in net.couplings:
        lay = net.layers[net.index[c.dst]]
        if c.signal != "output" or inputs[c.dst] is not None or np.any(lay.template.B != 0) \
                or c.dst in extra_B:
            raise CompileError(f"coupling {c.src} -> {c.dst} cannot be written as a layer "
                               "input (the CNN-UM network has one input per layer)")
        inputs[c.dst] = c.src
        extra_B[c.dst] = c.kernel
    layers, templates = [], []
    for lay in net.layers:
        t = lay.template
        if lay.name in extra_B:
            B = np.zeros_like(t.A)
            k = np.atleast_2d(np.asarray(extra_B[lay.name], float))
            if k.shape == (1, 1):
                B[t.radius, t.radius] = k[0, 0]
            else:
                B = k
            t = t.replace(B=B)
        name = lay.name.upper()
        templates.append((name, t.replace(name=name)))
        layers.append((lay.name, name, inputs[lay.name]))
    return layers, templates


def _check_resources(plan, backend):
    res = backend.resources
    h, w = plan.shape
    if res.array_shape and (h > res.array_shape[0] or w > res.array_shape[1]):
        raise CompileError(f"the controller's {h}x{w} grid does not fit chip {backend.name}'s "
                           f"{res.array_shape[0]}x{res.array_shape[1]} array")
    if res.lams < 1 or res.template_slots < 1:
        raise CompileError(f"the program needs 1 LAM and 1 template slot; chip {backend.name} "
                           f"has {res.lams} LAMs and {res.template_slots} slots")
    for name, t in plan.templates:
        if t.radius > res.radius:
            raise CompileError(f"template {name} has radius {t.radius}; chip {backend.name} "
                               f"supports radius <= {res.radius}")


def _check_gains(plan):
    for side, (layer, gain) in plan.drive.items():
        if abs(gain) > 1.0:
            raise CompileError(f"the {side} drive gain {gain:g} of layer {layer} exceeds the "
                               "cell range [-1, 1]: the chip would clip the targets")


def missing_boundaries(network, resources) -> set[str]:
    """The boundary kinds ``network``'s layers use that a chip with ``resources`` lacks
    (an analog array has no wrap-around wiring): what ``boundary=`` must replace."""
    used = {lay.template.boundary.kind for lay in network.layers}
    return used - set(resources.boundaries)


def _boundary(t, backend, boundary, changes):
    allowed = backend.resources.boundaries
    if boundary is None and t.boundary.kind in allowed:
        return t
    if boundary is None:
        raise CompileError(f"template {t.name}: chip {backend.name} has no {t.boundary.kind} "
                           f"boundary (supported: {', '.join(allowed)}); pass --boundary "
                           "zero-flux (or 'fixed V') to replace it, which changes the dynamics")
    t2 = t.replace(boundary=Boundary.parse(boundary))
    if t2.boundary.kind not in allowed:
        raise CompileError(f"--boundary {boundary}: chip {backend.name} supports "
                           f"{', '.join(allowed)}")
    if t2.boundary == t.boundary:
        return t
    msg = (f"template {t.name}: boundary {t.boundary.kind} replaced by {boundary} "
           "(the network's dynamics change)")
    changes.append(msg)
    warnings.warn(msg, CompileWarning, stacklevel=3)
    return t2


def _range(t, backend, clamp, changes):
    lo, hi = backend.resources.coef_range
    bad = [f"{w}[{i}][{j}]={v:g}" for w, K in (("A", t.A), ("B", t.B))
           for (i, j), v in np.ndenumerate(K) if not lo <= v <= hi]
    if not lo <= float(t.z) <= hi:
        bad.append(f"z={float(t.z):g}")
    if not bad:
        return t
    if not clamp:
        raise CompileError(f"template {t.name}: coefficient(s) outside chip {backend.name}'s "
                           f"range [{lo:g}, {hi:g}]: {', '.join(bad)} (--clamp clamps them)")
    msg = f"template {t.name}: clamped to [{lo:g}, {hi:g}]: {', '.join(bad)}"
    changes.append(msg)
    warnings.warn(msg, CompileWarning, stacklevel=3)
    return t.replace(A=np.clip(t.A, lo, hi), B=np.clip(t.B, lo, hi),
                     z=float(np.clip(t.z, lo, hi)))


def _folded_fit(t, backend, dt, clamp, changes):
    """Fixed point: the folded A, B must fit the template bits at h = dt."""
    if backend.kind != "fixed":
        return t
    if not 0.0 < dt <= 1.0:
        raise CompileError(f"chip {backend.name} folds h = dt into its templates and needs "
                           f"0 < h <= 1; the controller's dt is {dt:g} tau (raise euler_steps)")
    fmt = backend.format
    f = fx.fold_template(t.A, t.B, t.z, dt, fmt)
    if not f.clamped:
        return t
    if not clamp:
        raise CompileError(f"template {t.name} on chip {backend.name}: folded coefficient(s) "
                           f"do not fit: {'; '.join(f.clamped)} (--clamp clamps them)")
    one = float(1 << fmt.Ft)
    centre = np.zeros_like(t.A)
    centre[t.radius, t.radius] = 1.0
    A = (f.Aq / one - (1.0 - dt) * centre) / dt
    B = f.Bq / one / dt
    msg = f"template {t.name}: folded coefficient(s) clamped: {'; '.join(f.clamped)}"
    changes.append(msg)
    warnings.warn(msg, CompileWarning, stacklevel=3)
    return t.replace(A=A, B=B)


def on_chip(t, backend, dt):
    """(A, B, z) as the chip realises them (nominal values, before any instance mismatch)."""
    if backend.kind == "fixed":
        fmt = backend.format
        f = fx.fold_template(t.A, t.B, t.z, dt, fmt)
        one = float(1 << fmt.Ft)
        centre = np.zeros_like(t.A)
        centre[t.radius, t.radius] = 1.0
        return ((f.Aq / one - (1.0 - dt) * centre) / dt, f.Bq / one / dt,
                float(f.gz) / float(1 << (fmt.Fs + fmt.Ft)) / dt)
    loaded = backend.load(t)
    return loaded.A, loaded.B, float(loaded.z)


def _quantisation(requested, program, backend, dt):
    """Every coefficient as the controller asked for it (before any clamping) and as the
    chip realises it."""
    rows = []
    for nominal, chip_t in zip(requested, program.templates, strict=True):
        name = chip_t.name
        A, B, z = on_chip(chip_t, backend, dt)
        for which, K0, K1 in (("A", nominal.A, A), ("B", nominal.B, B)):
            for (i, j), v in np.ndenumerate(K0):
                rows.append({"template": name, "name": f"{which}[{i}][{j}]",
                             "nominal": float(v), "chip": float(K1[i, j]),
                             "error": float(K1[i, j] - v)})
        rows.append({"template": name, "name": "z", "nominal": float(nominal.z),
                     "chip": z, "error": z - float(nominal.z)})
    return rows


def _measured_tick(program, backend, plan, dt) -> float:
    """The chip time of one tick; a program the chip cannot run is a CompileError that says
    why in the controller's terms, not a machine error at an address."""
    try:
        return tick_chip_time(program, fresh(backend), plan)
    except CompileError:
        raise
    except CnnumError as exc:
        why = exc.message if isinstance(exc, MachineError) else str(exc)
        why = why.split(": ", 1)[1] if why.startswith("at ") and ": " in why else why
        raise CompileError(f"the compiled controller does not run on chip {backend.name} "
                           f"at dt = {dt:.6g} tau ({plan.steps} Euler step(s) per tick): "
                           f"{why}") from None


def fresh(backend):
    """Another instance of the same chip (profile and seed), untouched by this compile."""
    profile = backend.profile
    return backend if profile is None else backends.get(profile, seed=backend.seed)


def tick_chip_time(program, chip, plan) -> float:
    """Chip seconds of one control tick, by the timing model (run on the machine)."""
    from ..machine import Machine

    m = Machine(program, chip)
    cells = plan.shape[0] * plan.shape[1]
    for name in plan.layer_names:
        m.bind(f"x0_{name}", np.zeros(cells))
    if plan.sensor_layer is not None:
        m.bind("sensors", np.zeros(cells))
    m.run()
    t0 = m.chip_time
    m.run()
    return m.chip_time - t0
