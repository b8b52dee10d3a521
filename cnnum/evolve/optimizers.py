"""The optimisers of evolution runs, found by name: the paper's GA and CMA-ES (pycma).

    OPTIMIZERS = {"ga": GA, "cma": CMAES}      # each follows ask_tell.Optimizer

CMA-ES holds no pickled ``cma`` object in its state: it is the list of populations it
asked and the fitnesses it was told. ``from_state`` rebuilds the optimiser with the same
seed and replays ask/tell, which restores it exactly. pycma draws from numpy's global
generator (seeded by its ``seed`` option); :class:`CMAES` keeps that generator's state as
its own and puts back the caller's after each call, so nothing drawn elsewhere in the
process between two calls changes what it asks.
"""

from __future__ import annotations

import math
from contextlib import contextmanager

import numpy as np

from ..errors import CheckpointError, SettingsError, did_you_mean
from .ask_tell import Optimizer, Population
from .ga import GA, stage_budget

# A run's CMA-ES spends its budget: it never stops early on a flat or converged fitness.
RUN_OPTIONS = {"CMA_diagonal": False, "tolfun": 0, "tolx": 0, "tolstagnation": 10**9,
               "tolflatfitness": 10**9}


def cma_generations(budget: int, popsize: int) -> int:
    """CMA-ES generations that spend (at least) the GA's evaluations of a stage."""
    return max(1, math.ceil(budget / popsize))


class CMAES(Optimizer):
    """CMA-ES maximising the fitness told. ``seed``: pycma's seed is ``seed + 1`` (it reads
    0 as "from the clock"); ``bounds``: (low, high) for every coordinate, or None."""

    name = "cma"

    def __init__(self, x0, sigma0: float, *, seed: int, popsize: int | None = None,
                 bounds=None, options: dict | None = None):
        import cma

        self.x0 = np.asarray(x0, float)
        self.sigma0 = float(sigma0)
        self.seed, self.popsize_option = int(seed), popsize
        self.bounds = None if bounds is None else [float(b) for b in bounds]
        self.options = {k: np.asarray(v).tolist() for k, v in (options or {}).items()}
        opts = {"seed": self.seed + 1, "verbose": -9,
                "bounds": self.bounds or [None, None], **(options or {})}
        if popsize:
            opts["popsize"] = int(popsize)
        self._global = np.random.get_state()         # overwritten by pycma's seeding
        with self._own_generator():
            self.es = cma.CMAEvolutionStrategy(self.x0, self.sigma0, opts)
        self.asked: list = []
        self.told: list = []

    @property
    def popsize(self) -> int:
        return self.es.popsize

    @classmethod
    def for_stage(cls, exp, stage, start, before):
        low, high = exp.ga.gene_low, exp.ga.gene_high
        return cls(np.clip(start.genes, low, high), exp.cma.sigma0,
                   seed=exp.seed + 1000 * stage, popsize=exp.cma.popsize,
                   bounds=(low, high), options=RUN_OPTIONS)

    @classmethod
    def generations(cls, exp, stage):
        return cma_generations(stage_budget(exp, stage), exp.cma.popsize)

    @classmethod
    def evaluations(cls, exp, stage):
        return cls.generations(exp, stage) * exp.cma.popsize

    def ask(self) -> Population:
        """Every individual is new: the fitness is all NaN."""
        with self._own_generator():
            X = np.asarray(self.es.ask(), float)
        return Population(X, np.full(len(X), np.nan))

    def tell(self, genomes, fitness) -> None:
        X = np.asarray(genomes, float)
        with self._own_generator():
            self.es.tell(list(X), list(-np.asarray(fitness, float)))   # cma minimises
        self.asked.append(X.tolist())
        self.told.append([float(f) for f in fitness])

    def state(self) -> dict:
        return {"x0": self.x0.tolist(), "sigma0": self.sigma0, "seed": self.seed,
                "popsize": self.popsize_option, "bounds": self.bounds,
                "options": self.options, "asked": self.asked, "told": self.told}

    @classmethod
    def from_state(cls, state):
        opt = cls(state["x0"], state["sigma0"], seed=state["seed"], popsize=state["popsize"],
                  bounds=state["bounds"], options=state["options"])
        opt.replay(state["asked"], state["told"])
        return opt

    def replay(self, asked, told) -> None:
        """Ask and tell again what a checkpoint recorded (it must ask the same)."""
        for X, F in zip(asked, told, strict=True):
            again = self.ask().genomes
            if not np.allclose(again, X, rtol=0, atol=1e-12):
                raise CheckpointError("CMA-ES replay diverged from the checkpoint")
            self.tell(again, np.asarray(F, float))

    @contextmanager
    def _own_generator(self):
        outside = np.random.get_state()
        np.random.set_state(self._global)
        try:
            yield
        finally:
            self._global = np.random.get_state()
            np.random.set_state(outside)


OPTIMIZERS: dict[str, type[Optimizer]] = {"ga": GA, "cma": CMAES}


def get_optimizer(name: str) -> type[Optimizer]:
    """The optimiser class called ``name``."""
    try:
        return OPTIMIZERS[name]
    except KeyError:
        raise SettingsError(f"unknown optimizer {name!r}{did_you_mean(name, OPTIMIZERS)}",
                            field="optimizer") from None
