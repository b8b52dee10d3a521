"""Experiment files: simulation, base controller, optimiser and stages (YAML).

    version: 1
    name: paper-two-stage
    seed: 1                  # evaluation seed and optimiser seed
    simulation: {...}        # cnnum.robot.config.Simulation
    controller: {...}        # the base controller (kind: cnn); the non-evolved CNN's genes
    evolution:
      optimizer: ga          # or cma
      stages:
        - {evolve: cnn2, generations: 80}
        - {evolve: cnn1, generations: 30}
      ga: {population: 30, elite: 10, children: 10, random: 10, crossover_points: 3,
           mutation_rate: 0.03, gene_low: -1.0, gene_high: 1.0}
      cma: {sigma0: 0.3, popsize: 20}
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import SettingsError, did_you_mean
from ..robot.config import Simulation, at_least, record
from ..robot.controller import Controller
from ..robot.files import controller_from_data, controller_to_data, parse_chip
from ..yamlio import Located, load, loads
from .evaluation import Conditions, parse_conditions
from .ga import GAConfig

OPTIMIZERS = ("ga", "cma")
TOP_KEYS = {"version", "name", "seed", "simulation", "controller", "evolution", "chip",
            "evaluation"}
EVO_KEYS = {"optimizer", "stages", "ga", "cma"}


@dataclass(frozen=True)
class CMAConfig:
    sigma0: float = 0.3
    popsize: int = 20

    CHECKS = {"sigma0": lambda v: v > 0, "popsize": at_least(2)}


@dataclass(frozen=True)
class Stage:
    evolve: str
    generations: int


@dataclass
class Experiment:
    name: str
    seed: int
    simulation: Simulation
    controller: Controller
    optimizer: str
    stages: list
    ga: GAConfig = field(default_factory=GAConfig)
    cma: CMAConfig = field(default_factory=CMAConfig)
    file: str = "<string>"
    chip: dict | None = None            # {name, overrides, compile}; None: ideal
    evaluation: Conditions = field(default_factory=Conditions)

    def to_data(self) -> dict:
        from dataclasses import asdict

        out = {"version": 1, "name": self.name, "seed": self.seed,
               "simulation": self.simulation.to_dict(),
               "controller": controller_to_data(self.controller),
               "evolution": {"optimizer": self.optimizer,
                             "stages": [asdict(s) for s in self.stages],
                             "ga": asdict(self.ga),
                             "cma": {"sigma0": self.cma.sigma0, "popsize": self.cma.popsize}}}
        if self.chip is not None:          # v1 experiments have neither section
            out["chip"] = self.chip
        if self.evaluation != Conditions():
            out["evaluation"] = self.evaluation.to_dict()
        return out

    def eval_settings(self, controller: Controller, evolve: str | None) -> dict:
        return {"simulation": self.simulation.to_dict(),
                "controller": controller_to_data(controller), "evolve": evolve,
                "chip": self.chip, "evaluation": self.evaluation.to_dict()}

    @property
    def chip_name(self) -> str:
        return (self.chip or {}).get("name", "ideal")


def parse(doc: Located) -> Experiment:
    data = doc.data
    if not isinstance(data, dict):
        raise doc.error(SettingsError, "an experiment file is a mapping")
    for key in data:
        if key not in TOP_KEYS:
            raise doc.error(SettingsError, f"unknown key{did_you_mean(str(key), TOP_KEYS)}",
                            key)
    for key in ("controller", "evolution"):
        if key not in data:
            raise doc.error(SettingsError, f"an experiment needs a '{key}' section")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise doc.error(SettingsError, f"must be an integer >= 0, got {seed!r}", "seed")
    sim = record(Simulation, data.get("simulation"), doc, ("simulation",))
    ctrl = controller_from_data(data["controller"], doc)
    evo = data["evolution"]
    if not isinstance(evo, dict):
        raise doc.error(SettingsError, "must be a mapping", "evolution")
    for key in evo:
        if key not in EVO_KEYS:
            raise doc.error(SettingsError, f"unknown key{did_you_mean(str(key), EVO_KEYS)}",
                            "evolution", key)
    opt = evo.get("optimizer", "ga")
    if opt not in OPTIMIZERS:
        raise doc.error(SettingsError, f"optimizer must be one of {', '.join(OPTIMIZERS)}, got "
                        f"{opt!r}{did_you_mean(str(opt), OPTIMIZERS)}", "evolution", "optimizer")
    ga = record(GAConfig, evo.get("ga"), doc, ("evolution", "ga"))
    problem = ga.check()
    if problem:
        key, message = problem
        where = ("evolution", "ga", key) if key in (evo.get("ga") or {}) else ("evolution", "ga")
        raise doc.error(SettingsError, message, *where)
    cma = record(CMAConfig, evo.get("cma"), doc, ("evolution", "cma"))
    stages = _stages(evo.get("stages"), doc, ctrl)
    chip = parse_chip(data.get("chip"), doc)
    _check_boundaries(ctrl, chip, doc)
    evaluation = parse_conditions(data.get("evaluation"), doc)
    return Experiment(str(data.get("name", "experiment")), seed, sim, ctrl, opt, stages, ga,
                      cma, doc.file, chip, evaluation)


def _check_boundaries(ctrl, chip, doc) -> None:
    """A chip without the controller's boundary would fail every evaluation: say so now."""
    from .. import profiles
    from ..compile.compiler import missing_boundaries

    if chip is None or (chip.get("compile") or {}).get("boundary"):
        return
    resources = profiles.load(chip["name"], chip.get("overrides")).resources
    have = resources.boundaries
    missing = ", ".join(sorted(missing_boundaries(ctrl.network, resources)))
    if missing:
        raise doc.error(SettingsError, f"chip {chip['name']} has no {missing} "
                        f"boundary (it has {', '.join(have)}): add compile: {{boundary: "
                        f"{have[-1]}}}", "chip")


def _stages(spec, doc, ctrl) -> list:
    if not isinstance(spec, list) or not spec:
        raise doc.error(SettingsError, "stages must be a non-empty list of {evolve, "
                        "generations}", "evolution", "stages")
    if ctrl.kind != "cnn":
        raise doc.error(SettingsError, "evolution needs a controller of kind 'cnn'",
                        "controller", "kind")
    out = []
    for i, st in enumerate(spec):
        where = ("evolution", "stages", i)
        if not isinstance(st, dict) or set(st) != {"evolve", "generations"}:
            raise doc.error(SettingsError, "a stage is {evolve: cnn1|cnn2, generations: N}",
                            *where)
        if st["evolve"] not in ("cnn1", "cnn2"):
            raise doc.error(SettingsError, f"evolve must be cnn1 or cnn2, got {st['evolve']!r}",
                            *where, "evolve")
        g = st["generations"]
        if isinstance(g, bool) or not isinstance(g, int) or g < 1:
            raise doc.error(SettingsError, f"generations must be an integer >= 1, got {g!r}",
                            *where, "generations")
        out.append(Stage(st["evolve"], g))
    return out


def load_experiment(path) -> Experiment:
    return parse(load(path, SettingsError))


def loads_experiment(text: str, file: str = "<string>") -> Experiment:
    return parse(loads(text, file, SettingsError))
