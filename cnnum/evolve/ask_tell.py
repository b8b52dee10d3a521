"""The protocol every optimiser of an evolution run follows: ask, tell, state.

    opt = OPTIMIZERS[exp.optimizer].for_stage(exp, 0, start, None)
    genomes, fitness = opt.ask()        # fitness: known values, NaN where to evaluate
    ...evaluate the NaN entries...
    opt.tell(genomes, fitness)
    checkpoint = opt.state()            # plain JSON data
    opt = type(opt).from_state(checkpoint)

Optimisers never evaluate: the run maps the evaluation over an executor and tells the
fitnesses (higher is better). ``state()`` is taken after ``tell`` and before the next
``ask``; ``from_state`` rebuilds an optimiser whose next ``ask`` is exactly the one the
original would have made.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, NamedTuple

import numpy as np


class Individual(NamedTuple):
    """A genome and its fitness (None when not evaluated)."""

    genes: np.ndarray
    fitness: float | None = None


class Population(NamedTuple):
    """What ``ask`` returns: genomes (one a row) and their fitness, NaN where unknown."""

    genomes: np.ndarray
    fitness: np.ndarray


class Optimizer(ABC):
    """Proposes genomes and takes their fitnesses; one instance per stage of a run."""

    name: ClassVar[str]

    @classmethod
    @abstractmethod
    def for_stage(cls, exp, stage: int, start: Individual,
                  before: Optimizer | None) -> Optimizer:
        """The optimiser of ``exp``'s stage ``stage``, starting from ``start`` (the stage's
        base controller; its fitness is known after the first stage), following ``before``
        (the previous stage's optimiser; None in the first stage)."""

    @classmethod
    @abstractmethod
    def generations(cls, exp, stage: int) -> int:
        """How many generations stage ``stage`` runs."""

    @classmethod
    @abstractmethod
    def evaluations(cls, exp, stage: int) -> int:
        """How many evaluations stage ``stage`` spends."""

    @abstractmethod
    def ask(self) -> Population:
        """The next generation, with the fitnesses already known (NaN for the new ones)."""

    @abstractmethod
    def tell(self, genomes, fitness) -> None:
        """The generation ``ask`` gave, with every fitness known."""

    @abstractmethod
    def state(self) -> dict:
        """Plain JSON data from which :meth:`from_state` rebuilds this optimiser."""

    @classmethod
    @abstractmethod
    def from_state(cls, state: dict) -> Optimizer:
        """The optimiser ``state()`` described."""
