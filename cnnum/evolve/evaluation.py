"""Robust, chip-in-the-loop fitness: one genome walked under K seeded conditions on a chip.

``evaluate(genome, settings, seed)`` is the pure, picklable function every executor maps.
It draws K conditions from ``seed`` (the same K for every genome of a run, so fitnesses
compare: common random numbers), walks the controller under each, and aggregates:

- a condition is an episode seed (the initial CNN states), a friction, a mass factor, an
  initial heading and, on a chip with per-instance variation, a fresh chip instance
  (frozen mismatch and its own noise stream);
- on ``ideal`` the controller runs on the float fast path; on any other chip it is
  compiled for that chip (:func:`cnnum.compile.compile_controller`) and run as the CNN-UM
  program on the machine, per tick, so the optimiser sees what the chip will do;
- the fitness is the mean, the minimum or a quantile of the K distances (``aggregate``).
  A genome with any invalid walk (flipped, NaN) is invalid: its fitness is
  ``invalid_fitness`` minus one per invalid walk after the first, which ranks it below every valid
  genome as long as ``invalid_fitness`` is below any distance a walk can reach (the v2
  experiments use -100 m; v1 used 0, which ranked a flipped walker above every walker
  that went backwards).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import SettingsError, did_you_mean
from ..robot.config import Simulation
from ..robot.controller import with_genes
from ..robot.episode import run_episode
from ..robot.files import ControllerFile, controller_from_data

AGGREGATES = ("mean", "min", "quantile")
RANGES = {"friction": (0.0, 10.0), "mass": (0.1, 10.0), "yaw_deg": (-180.0, 180.0)}


@dataclass(frozen=True)
class Conditions:
    """The ``evaluation:`` section of an experiment (defaults: one nominal walk)."""

    count: int = 1                        # K walks per evaluation
    aggregate: str = "mean"               # mean | min | quantile
    quantile: float = 0.25                # for aggregate: quantile
    episode_seeds: bool = False           # draw each walk's episode seed (else the run's)
    # Uniform ranges; None keeps the simulation's own value.
    friction: tuple | None = None         # ground and feet
    mass: tuple | None = None             # the mass factor
    yaw_deg: tuple | None = None          # the initial heading
    chip_instances: bool = True           # a fresh chip instance per walk (analog chips)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        for k in RANGES:
            d[k] = None if d[k] is None else [float(v) for v in d[k]]
        return d

    def draw(self, seed: int) -> list[dict]:
        """The K conditions of a run seeded ``seed``; each value is drawn in a fixed order
        whatever is switched on, so changing one option leaves the others' draws alone."""
        rng = np.random.default_rng([int(seed), 0xC0DE])
        out = []
        for _ in range(self.count):
            ep, chip = (int(v) for v in rng.integers(0, 2**31, 2))
            pick = {}
            for k, x in zip(RANGES, rng.uniform(0.0, 1.0, 3), strict=True):
                span = getattr(self, k)
                pick[k] = None if span is None else span[0] + (span[1] - span[0]) * float(x)
            out.append({"episode_seed": ep if self.episode_seeds else int(seed),
                        "chip_seed": chip if self.chip_instances else 0, **pick})
        return out

    def combine(self, distances) -> float:
        d = np.asarray(distances, float)
        if self.aggregate == "min":
            return float(d.min())
        if self.aggregate == "quantile":
            return float(np.quantile(d, self.quantile))
        return float(d.mean())


def parse_conditions(data, doc, path=("evaluation",)) -> Conditions:
    """An ``evaluation:`` mapping, every bad value a located error."""
    if data is None:
        return Conditions()
    if not isinstance(data, dict):
        raise doc.error(SettingsError, "must be a mapping", *path)
    known = {f.name for f in dataclasses.fields(Conditions)}
    out = {}
    for key, v in data.items():
        where = path + (key,)
        if key not in known:
            raise doc.error(SettingsError, f"unknown key{did_you_mean(str(key), known)}", *where)
        if key == "count":
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise doc.error(SettingsError, f"must be an integer >= 1, got {v!r}", *where)
        elif key == "aggregate":
            if v not in AGGREGATES:
                raise doc.error(SettingsError, f"must be one of {', '.join(AGGREGATES)}, got "
                                f"{v!r}{did_you_mean(str(v), AGGREGATES)}", *where)
        elif key == "quantile":
            if not _number(v) or not 0 <= v <= 1:
                raise doc.error(SettingsError, f"must be a number in [0, 1], got {v!r}", *where)
            v = float(v)
        elif key in ("episode_seeds", "chip_instances"):
            if not isinstance(v, bool):
                raise doc.error(SettingsError, f"must be true or false, got {v!r}", *where)
        else:
            v = _range(v, key, doc, where)
        out[key] = v
    return Conditions(**out)


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _range(v, key, doc, where) -> tuple:
    lo_ok, hi_ok = RANGES[key]
    if _number(v):
        v = [v, v]
    if not (isinstance(v, list) and len(v) == 2 and all(_number(x) for x in v)):
        raise doc.error(SettingsError, f"must be [low, high] (or one number), got {v!r}",
                        *where)
    lo, hi = float(v[0]), float(v[1])
    if lo > hi:
        raise doc.error(SettingsError, f"the range is inverted: low {lo:g} > high {hi:g}",
                        *where)
    if lo < lo_ok or hi > hi_ok:
        raise doc.error(SettingsError, f"must lie within [{lo_ok:g}, {hi_ok:g}], got "
                        f"[{lo:g}, {hi:g}]", *where)
    return (lo, hi)


def chip_brains(cfile, chip: dict | None):
    """A function (condition) -> what run_episode walks: the controller itself on ideal,
    else its program compiled once for ``chip`` ({name, overrides, compile}) on a chip
    instance of the condition's seed."""
    name = (chip or {}).get("name", "ideal")
    if name == "ideal" and not (chip or {}).get("overrides"):
        return lambda cond: cfile.controller
    from ..compile import CompileWarning, compile_controller
    from ..compile.brain import ProgramController
    from ..compile.harness import from_controller_file

    overrides = chip.get("overrides") or None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CompileWarning)   # the chip spec asked for them
        compiled = compile_controller(cfile, _profile(name, overrides),
                                      **(chip.get("compile") or {}))
    harness = from_controller_file(cfile)
    return lambda cond: ProgramController(compiled.program, harness, name,
                                          cond["chip_seed"], overrides)


def _profile(name, overrides):
    from .. import profiles

    return profiles.load(name, overrides) if overrides else name


def walk_conditions(cfile, chip: dict | None, conditions: Conditions, seed: int,
                    seconds: float | None = None) -> dict:
    """Walk ``cfile`` (a ControllerFile) under the conditions drawn from ``seed``."""
    brain_of = chip_brains(cfile, chip)
    sim = cfile.simulation
    walks = []
    for cond in conditions.draw(seed):
        change = {}
        if cond["friction"] is not None:
            change.update(ground_friction=cond["friction"], foot_friction=cond["friction"])
        if cond["mass"] is not None:
            change["mass_factor"] = cond["mass"]
        if cond["yaw_deg"] is not None:
            change["initial_yaw_deg"] = cond["yaw_deg"]
        s = dataclasses.replace(sim, **change)
        r = run_episode(brain_of(cond), s, cond["episode_seed"], seconds=seconds)
        walks.append({**cond, "distance": r["distance"], "valid": r["valid"],
                      "reason": r["reason"], "joint_speed_p99": r["joint_speed_p99"],
                      "joint_speed_max": r["joint_speed_max"], "wall_s": r["wall_s"]})
    return summarise(walks, conditions, sim)


def summarise(walks: list[dict], conditions: Conditions, sim: Simulation) -> dict:
    bad = [w for w in walks if not w["valid"]]
    valid = not bad
    distance = conditions.combine([w["distance"] for w in walks]) if valid else None
    speeds = [w["joint_speed_p99"] for w in walks if w["joint_speed_p99"] is not None]
    peaks = [w["joint_speed_max"] for w in walks if w["joint_speed_max"] is not None]
    # One invalid walk gives invalid_fitness (K = 1: the v1 rule), each further one a
    # metre less, so fewer failures rank higher among the invalid.
    return {"fitness": distance if valid else float(sim.invalid_fitness) - (len(bad) - 1),
            "distance": distance, "valid": valid,
            "reason": "" if valid else f"{len(bad)} of {len(walks)} walks invalid: "
                                       f"{bad[0]['reason']}",
            "joint_speed_p99": max(speeds, default=None),
            "joint_speed_max": max(peaks, default=None),
            "joint_speed_limit": sim.motor_max_velocity, "walks": walks}


def evaluate(genome, settings: dict, seed: int) -> dict:
    """Fitness of ``genome`` under ``settings``: the pure function every executor maps.

    ``settings`` = {"simulation": Simulation fields, "controller": the base controller's
    data, "evolve": "cnn1" | "cnn2" | None (the genome's 19 genes replace that CNN),
    "chip": {name, overrides, compile} or None (ideal), "evaluation": Conditions fields}."""
    sim = Simulation(**settings["simulation"])
    ctrl = controller_from_data(settings["controller"])
    if settings.get("evolve"):
        ctrl = with_genes(ctrl, settings["evolve"], np.asarray(genome, float))
    cond = Conditions(**{k: tuple(v) if isinstance(v, list) else v
                         for k, v in (settings.get("evaluation") or {}).items()})
    try:
        return walk_conditions(ControllerFile(ctrl, sim, seed), settings.get("chip"), cond,
                               seed)
    except FloatingPointError as exc:  # numpy set to raise by a caller: still a result
        return {"fitness": float(sim.invalid_fitness) - (cond.count - 1), "distance": None,
                "valid": False, "reason": f"floating-point error: {exc}", "walks": []}
