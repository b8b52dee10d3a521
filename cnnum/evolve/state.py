"""The state of an evolution run: what ``checkpoint.json`` holds.

Format 2 (written now) keeps the optimiser's own ``state()`` under ``optimizer_state``;
format 1 (cnnum before the optimisers' ask/tell) kept the GA's generator under ``rng`` and
CMA-ES's asked/told lists under ``cma``, and is still read.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from ..errors import CheckpointError
from ..robot.controller import genes_of
from ..robot.files import controller_from_data
from .ask_tell import Individual
from .checkpoint import nan_array, plain
from .optimizers import CMAES, GA

FORMAT = 2


@dataclass
class RunState:
    """A run between two generations; ``to_data`` / ``from_data`` are its checkpoint."""

    experiment: dict                  # the experiment's data (resume checks it is the same)
    versions: dict
    git: str | None                   # the checkout's revision, for provenance
    optimizer: str
    optimizer_state: dict | None = None   # the current stage's optimiser, after its last tell
    stage: int = 0
    generation: int = -1              # the stage's last evaluated generation
    controller: dict | None = None    # the stage's base controller (the best of the last one)
    population: np.ndarray | None = None   # the last evaluated generation and its
    fitness: np.ndarray | None = None      # fitness (None until a stage has one)
    evaluations: int = 0
    wall_s: float = 0.0
    history: list = field(default_factory=list)   # a row per generation (log.csv)
    best: dict | None = None
    done: bool = False

    def __getitem__(self, key: str):
        """Read as the checkpoint's mapping: ``state["best"]`` is ``state.best``."""
        return getattr(self, key)

    def start(self, exp) -> Individual:
        """What the current stage starts from: its base controller's genes, with their
        fitness after the first stage (the base controller is then the best so far)."""
        genes = genes_of(controller_from_data(self.controller), exp.stages[self.stage].evolve)
        return Individual(genes, self.best["fitness"] if self.stage > 0 else None)

    def to_data(self) -> dict:
        return plain({"format": FORMAT, **{f.name: getattr(self, f.name) for f in fields(self)}})

    @classmethod
    def from_data(cls, data: dict, exp, file: str | None = None) -> RunState:
        """A checkpoint's state; ``exp``: the experiment it belongs to (format 1 needs it)."""
        if data.get("format") == 1:
            data = _from_format1(data, exp)
        elif data.get("format") != FORMAT:
            raise CheckpointError(f"checkpoint format {data.get('format')!r}, this cnnum reads "
                                  f"1 and {FORMAT}", file=file)
        missing = [f.name for f in fields(cls) if f.name not in data]
        if missing:
            raise CheckpointError(f"checkpoint lacks {', '.join(missing)}", file=file)
        state = cls(**{f.name: data[f.name] for f in fields(cls)})
        if state.population is not None:
            state.population = np.asarray(state.population, float)
            state.fitness = nan_array(state.fitness)
        return state


def _from_format1(old: dict, exp) -> dict:
    new = {**old, "format": FORMAT, "git": old.get("git")}
    state = RunState(**{f.name: new.get(f.name) for f in fields(RunState)
                        if f.name != "optimizer_state"})
    opt = _FORMAT1[old["optimizer"]](old, exp, state.start(exp))
    return {**new, "optimizer_state": opt.state()}


def _ga_from_format1(old, exp, start):
    opt = GA.for_stage(exp, old["stage"], start, None)
    opt.rng.bit_generator.state = old["rng"]
    if old["population"] is not None:
        opt.tell(old["population"], nan_array(old["fitness"]))
    return opt


def _cma_from_format1(old, exp, start):
    opt = CMAES.for_stage(exp, old["stage"], start, None)
    opt.replay((old["cma"] or {}).get("asked", []), (old["cma"] or {}).get("told", []))
    return opt


_FORMAT1 = {"ga": _ga_from_format1, "cma": _cma_from_format1}
