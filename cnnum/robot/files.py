"""Controller files (YAML): the controller, the simulation it was made for, provenance.

    version: 1
    seed: 1                     # evaluation seed (initial CNN states)
    simulation: {...}           # cnnum.robot.config.Simulation fields
    controller:
      kind: cnn                 # or cpg
      arrangement: torus-2x3
      tau_s: 0.05
      euler_steps: 4
      cnn1: {A: [[..], [..], [..]], B: [[..], [..], [..]], z: 0.0}
      cnn2: {...}
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from ..errors import ControllerError, SettingsError, TemplateError, did_you_mean
from ..yamlio import Located, load, loads
from .config import Simulation, record
from .controller import Arrangement, Controller, cnn_controller, cpg_controller, genes_of

KINDS = ("cnn", "cpg", "openloop")
_CNN_KEYS = {"kind", "arrangement", "model", "tau_s", "euler_steps", "initial_state_noise",
             "initial_state", "cnn1", "cnn2", "time", "dt_tau"}
_CPG_KEYS = {"kind", "arrangement", "tau_s", "euler_steps", "initial_state_noise",
             "initial_state", "mu", "s", "i1", "i2", "coupling", "swing_gain", "lift_gain",
             "time", "dt_tau"}
_NUMBERS = {"tau_s", "initial_state_noise", "mu", "s", "i1", "i2", "coupling", "swing_gain",
            "lift_gain"}
FILE_KEYS = {"version", "seed", "simulation", "controller", "provenance", "chip"}
CHIP_KEYS = {"name", "overrides", "compile"}


def controller_to_data(ctrl: Controller) -> dict:
    if ctrl.kind == "openloop":
        return {"kind": "openloop", "period_s": float(ctrl.period_s),
                "params": [float(v) for v in ctrl.params]}
    out = {"kind": ctrl.kind, "arrangement": ctrl.arrangement.to_data(),
           "tau_s": ctrl.tau_s, "euler_steps": ctrl.euler_steps,
           "initial_state_noise": ctrl.initial_state_noise}
    if ctrl.kind == "cnn":
        out["model"] = ctrl.params.get("model", "cy")
        for name in ("cnn1", "cnn2"):
            g = [float(v) for v in genes_of(ctrl, name)]
            out[name] = {"A": [g[0:3], g[3:6], g[6:9]], "B": [g[9:12], g[12:15], g[15:18]],
                         "z": g[18]}
    else:
        out.update({k: float(v) for k, v in ctrl.params.items()})
    if ctrl.initial_state:
        out["initial_state"] = {k: list(v) for k, v in ctrl.initial_state.items()}
    if ctrl.time != "discrete":          # v1 files have neither key
        out["time"] = ctrl.time
        out.pop("euler_steps")
        if ctrl.dt_tau is not None:
            out["dt_tau"] = ctrl.dt_tau
    return out


def _genes(spec, doc, path) -> np.ndarray:
    if isinstance(spec, list):
        g = np.asarray(spec, float) if all(isinstance(v, (int, float)) for v in spec) else None
        if g is None or g.shape != (19,):
            raise _err(doc, path, "a genome list needs 19 numbers (9 A, 9 B, z)")
        return g
    if not isinstance(spec, dict) or not set(spec) <= {"A", "B", "z"} or "A" not in spec:
        raise _err(doc, path, "a CNN is {A: 3x3, B: 3x3, z: number} or a list of 19 genes")
    try:
        a = np.asarray(spec["A"], float).reshape(9)
        b = np.asarray(spec.get("B", [[0] * 3] * 3), float).reshape(9)
        z = float(spec.get("z", 0.0))
    except (TypeError, ValueError):
        raise _err(doc, path, "A and B must be 3x3 matrices of numbers, z a number") from None
    return np.concatenate([a, b, [z]])


def controller_from_data(data, doc: Located | None = None, path=("controller",)) -> Controller:
    if not isinstance(data, dict):
        raise _err(doc, path, "must be a mapping with a 'kind'")
    kind = data.get("kind")
    if kind not in KINDS:
        raise _err(doc, path + ("kind",), f"kind must be one of {', '.join(KINDS)}, got "
                   f"{kind!r}{did_you_mean(str(kind), KINDS)}")
    if kind == "openloop":
        return _openloop(data, doc, path)
    allowed = _CNN_KEYS if kind == "cnn" else _CPG_KEYS
    for key, value in data.items():
        if key not in allowed:
            raise _err(doc, path + (key,), f"unknown key for a {kind} controller"
                       f"{did_you_mean(str(key), allowed)}")
        if key in _NUMBERS and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise _err(doc, path + (key,), f"must be a number, got {value!r}")
    if "euler_steps" in data and (not isinstance(data["euler_steps"], int)
                                  or isinstance(data["euler_steps"], bool)
                                  or data["euler_steps"] < 1):
        raise _err(doc, path + ("euler_steps",), "must be an integer >= 1")
    if not data.get("tau_s", 1.0) > 0 or not np.isfinite(data.get("tau_s", 1.0)):
        raise _err(doc, path + ("tau_s",), "must be a finite number > 0")
    for key in ("initial_state_noise", "mu", "s", "i1", "i2", "coupling", "swing_gain",
                "lift_gain"):
        if key in data and not np.isfinite(data[key]):
            raise _err(doc, path + (key,), f"must be a finite number, got {data[key]!r}")
    if data.get("time", "discrete") == "continuous" and "euler_steps" in data:
        raise _err(doc, path + ("euler_steps",), "a continuous-time controller has no Euler "
                   "steps: each chip integrates it (set dt_tau for the ideal model's step)")
    kw = {k: v for k, v in data.items() if k not in ("kind", "cnn1", "cnn2", "arrangement")}
    try:
        arr = Arrangement.parse(data.get("arrangement", "torus-2x3" if kind == "cnn"
                                         else "tripod-ring-1x6"))
        if kind == "cnn":
            for name in ("cnn1", "cnn2"):
                if name not in data:
                    raise _err(doc, path, f"a cnn controller needs {name}")
            return cnn_controller(_genes(data["cnn1"], doc, path + ("cnn1",)),
                                  _genes(data["cnn2"], doc, path + ("cnn2",)),
                                  arrangement=arr, **kw)
        return cpg_controller(arrangement=arr, **kw)
    except (TemplateError, ControllerError) as exc:
        if exc.file:                       # already located (an error of ours above)
            raise
        where = path + (exc.field,) if exc.field in ("arrangement", "initial_state", "time",
                                                      "dt_tau") else path
        raise _err(doc, where, exc.message) from None


def _openloop(data, doc, path):
    from .openloop import OpenLoop

    for key in data:
        if key not in ("kind", "params", "period_s"):
            raise _err(doc, path + (key,), "unknown key for an openloop controller"
                       f"{did_you_mean(str(key), ('params', 'period_s'))}")
    params = data.get("params")
    if not isinstance(params, list) or len(params) != 36 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and 0 <= v <= 1
            for v in params):
        raise _err(doc, path + ("params",), "needs 36 numbers in [0, 1] (per leg: hip "
                   "amplitude, phase, duty cycle, knee amplitude, phase, duty cycle)")
    period = data.get("period_s", 1.0)
    if isinstance(period, bool) or not isinstance(period, (int, float)) or period <= 0:
        raise _err(doc, path + ("period_s",), "must be a number > 0")
    return OpenLoop(tuple(float(v) for v in params), float(period))


def _err(doc, path, message):
    if doc is None:
        return ControllerError(message, field=".".join(map(str, path)))
    return doc.error(ControllerError, message, *path)




class ControllerFile:
    """A loaded controller file."""

    def __init__(self, controller: Controller, simulation: Simulation, seed: int = 0,
                 provenance: dict | None = None, chip: dict | None = None):
        self.controller = controller
        self.simulation = simulation
        self.seed = int(seed)
        self.provenance = provenance or {}
        self.chip = chip          # the chip it was evolved for ({name, overrides, compile})

    def to_data(self) -> dict:
        out = {"version": 1, "seed": self.seed, "simulation": self.simulation.to_dict(),
               "controller": controller_to_data(self.controller)}
        if self.chip is not None:
            out["chip"] = self.chip
        out["provenance"] = self.provenance
        return out

    def save(self, path) -> None:
        from ..fileio import write_atomic

        write_atomic(path, dump_yaml(self.to_data()))


class _Dumper(yaml.SafeDumper):
    """Mappings in block style, lists (matrices, vectors) in flow style."""


_Dumper.add_representer(list, lambda d, v: d.represent_sequence(
    "tag:yaml.org,2002:seq", v, flow_style=True))
_Dumper.add_representer(tuple, lambda d, v: d.represent_sequence(
    "tag:yaml.org,2002:seq", list(v), flow_style=True))


def dump_yaml(data) -> str:
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, default_flow_style=False, width=100)


def parse_controller_file(doc: Located) -> ControllerFile:
    data = doc.data
    if not isinstance(data, dict) or "controller" not in data:
        raise doc.error(SettingsError, "a controller file needs a 'controller' section")
    for key in data:
        if key not in FILE_KEYS:
            raise doc.error(SettingsError, f"unknown key{did_you_mean(str(key), FILE_KEYS)}",
                            key)
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise doc.error(SettingsError, f"must be an integer, got {seed!r}", "seed")
    sim = record(Simulation, data.get("simulation"), doc, ("simulation",))
    ctrl = controller_from_data(data["controller"], doc)
    chip = None
    if data.get("chip") is not None:
        chip = parse_chip(data["chip"], doc)
    return ControllerFile(ctrl, sim, seed, data.get("provenance") or {}, chip)


def controller_path(name) -> Path:
    """A controller file: a path as given, or a bundled name (``evolved_v1`` ->
    sim/evolved_v1.yaml)."""
    from .. import data

    p = Path(name)
    if p.suffix or p.exists():
        return p
    return data.path("sim", f"{name}.yaml")


def load_controller_file(path) -> ControllerFile:
    return parse_controller_file(load(path, SettingsError))


def loads_controller_file(text: str, file="<string>") -> ControllerFile:
    return parse_controller_file(loads(text, file, SettingsError))


def parse_chip(spec, doc, path=("chip",)) -> dict | None:
    """``chip: NAME`` or ``{name: NAME, overrides: {section.key: value}, compile:
    {boundary: ..., clamp: ...}}``: the chip every candidate runs on."""
    if spec is None:
        return None
    if isinstance(spec, str):
        spec = {"name": spec}
    if not isinstance(spec, dict) or "name" not in spec:
        raise doc.error(SettingsError, "a chip is a name or {name, overrides, compile}", *path)
    for key in spec:
        if key not in CHIP_KEYS:
            raise doc.error(SettingsError, f"unknown key{did_you_mean(str(key), CHIP_KEYS)}",
                            *path, key)
    return check_chip(spec, lambda msg, *where: doc.error(SettingsError, msg, *path, *where))


def check_chip(spec: dict, error) -> dict:
    """Normalise a chip spec; ``error(message, *where)`` builds the located error."""
    from .. import profiles
    from ..errors import CnnumError

    name = spec["name"]
    if not isinstance(name, str):
        raise error(f"must be a chip name, got {name!r}", "name")
    overrides = spec.get("overrides") or {}
    if not isinstance(overrides, dict):
        raise error("must be a mapping of section.key: value", "overrides")
    try:
        profile = profiles.load(name, overrides or None)
    except CnnumError as exc:
        raise error(exc.message, "name" if not overrides else "overrides") from None
    comp = spec.get("compile") or {}
    if not isinstance(comp, dict) or set(comp) - {"boundary", "clamp"}:
        raise error("must be {boundary: ..., clamp: true|false} (options of cnnum compile)",
                    "compile")
    # The values too, here: a bad one would otherwise pass and fail every evaluation.
    if "clamp" in comp and not isinstance(comp["clamp"], bool):
        raise error(f"must be true or false, got {comp['clamp']!r}", "compile", "clamp")
    if comp.get("boundary") is not None:
        from ..boundary import Boundary

        try:
            kind = Boundary.parse(comp["boundary"]).kind
        except CnnumError as exc:
            raise error(exc.message, "compile", "boundary") from None
        allowed = profile.resources.boundaries
        if kind not in allowed:
            raise error(f"chip {name} has no {kind} boundary (supported: "
                        f"{', '.join(allowed)})", "compile", "boundary")
    out = {"name": name}
    if overrides:
        out["overrides"] = dict(overrides)
    if comp:
        out["compile"] = dict(comp)
    return out
