"""The paper's genetic algorithm (section 5.2): pure functions of a numpy Generator, and
:class:`GA`, the same operators behind the optimisers' ask/tell protocol.

Population 30 = the elite (the 10 fittest, kept unchanged and not re-evaluated) + 10
children of the elite (two distinct elite parents, k-point crossover with k = 3, then each
gene mutated with probability 3% to a fresh uniform value) + 10 new random individuals.
Genes and threshold lie in [-1, 1].
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..robot.config import at_least
from .ask_tell import Individual, Optimizer, Population
from .checkpoint import nan_array, plain


@dataclass(frozen=True)
class GAConfig:
    population: int = 30
    elite: int = 10
    children: int = 10
    random: int = 10
    crossover_points: int = 3
    mutation_rate: float = 0.03
    gene_low: float = -1.0
    gene_high: float = 1.0

    # Each value alone (settings records check these key by key); check() relates them.
    CHECKS = {"population": at_least(1), "elite": at_least(0), "children": at_least(0),
              "random": at_least(0), "crossover_points": at_least(1),
              "mutation_rate": at_least(0, at_most=1)}

    def check(self) -> tuple[str, str] | None:
        """(key, what is wrong) where the values do not fit together, else None."""
        if self.elite + self.children + self.random != self.population:
            return "population", "elite + children + random must equal population"
        if self.elite < 2 and self.children > 0:
            return "elite", "crossover needs an elite of at least 2"
        if self.gene_low >= self.gene_high:
            return "gene_low", "gene range must have low < high"
        return None


def random_genomes(rng: np.random.Generator, n: int, genes: int, cfg: GAConfig) -> np.ndarray:
    return rng.uniform(cfg.gene_low, cfg.gene_high, (n, genes))


def rank(fitness: np.ndarray) -> np.ndarray:
    """Indices from fittest to least fit; ties keep population order (stable)."""
    return np.argsort(-np.asarray(fitness, float), kind="stable")


def crossover(rng, a: np.ndarray, b: np.ndarray, points: int) -> np.ndarray:
    """k-point crossover: cut at ``points`` distinct positions, alternate the parents."""
    n = a.size
    k = min(points, n - 1)
    cuts = np.sort(rng.choice(np.arange(1, n), size=k, replace=False))
    child = a.copy()
    take_b = False
    prev = 0
    for c in list(cuts) + [n]:
        if take_b:
            child[prev:c] = b[prev:c]
        take_b = not take_b
        prev = c
    return child


def mutate(rng, g: np.ndarray, cfg: GAConfig) -> np.ndarray:
    mask = rng.random(g.size) < cfg.mutation_rate
    g = g.copy()
    g[mask] = rng.uniform(cfg.gene_low, cfg.gene_high, int(mask.sum()))
    return g


def next_generation(rng, population: np.ndarray, fitness: np.ndarray, cfg: GAConfig):
    """(new population, known fitness with NaN for the new individuals)."""
    order = rank(fitness)[:cfg.elite]
    elite = population[order]
    kids = []
    for _ in range(cfg.children):
        i, j = rng.choice(cfg.elite, size=2, replace=False)
        kids.append(mutate(rng, crossover(rng, elite[i], elite[j], cfg.crossover_points), cfg))
    fresh = random_genomes(rng, cfg.random, population.shape[1], cfg)
    new = np.concatenate([elite] + ([np.array(kids)] if kids else []) + [fresh])
    known = np.concatenate([np.asarray(fitness, float)[order],
                            np.full(cfg.children + cfg.random, np.nan)])
    return new, known


def stage_budget(exp, s: int) -> int:
    """Evaluations the GA spends in stage ``s`` of ``exp`` (CMA-ES is given the same)."""
    c = exp.ga
    first = c.population if s == 0 else c.population - 1
    return first + (exp.stages[s].generations - 1) * (c.children + c.random)


def total_budget(exp) -> int:
    return sum(stage_budget(exp, s) for s in range(len(exp.stages)))


class GA(Optimizer):
    """The paper's GA. The first generation is random, but for ``start`` when its fitness
    is known (the best of the previous stage, carried on without re-evaluation). One
    generator runs through all stages of a run: a stage continues the previous one's."""

    name = "ga"

    def __init__(self, cfg: GAConfig, genes: int, rng: np.random.Generator,
                 start: Individual | None = None):
        self.cfg, self.genes, self.rng, self.start = cfg, genes, rng, start
        self.population: np.ndarray | None = None       # the generation told last
        self.fitness: np.ndarray | None = None

    @classmethod
    def for_stage(cls, exp, stage, start, before):
        rng = before.rng if before is not None else np.random.default_rng(exp.seed)
        carried = start if start.fitness is not None else None
        return cls(exp.ga, len(start.genes), rng, carried)

    @classmethod
    def generations(cls, exp, stage):
        return exp.stages[stage].generations

    @classmethod
    def evaluations(cls, exp, stage):
        return stage_budget(exp, stage)

    def ask(self) -> Population:
        if self.population is not None:
            return Population(*next_generation(self.rng, self.population, self.fitness,
                                               self.cfg))
        n = self.cfg.population
        pop = random_genomes(self.rng, n, self.genes, self.cfg)
        fit = np.full(n, np.nan)
        if self.start is not None:       # the carried individual replaces the first draw
            pop[0], fit[0] = self.start.genes, self.start.fitness
            pop[1:] = random_genomes(self.rng, n - 1, self.genes, self.cfg)
        return Population(pop, fit)

    def tell(self, genomes, fitness) -> None:
        self.population = np.array(genomes, float)
        self.fitness = np.array(fitness, float)

    def state(self) -> dict:
        s = self.start
        return {"config": asdict(self.cfg), "genes": self.genes,
                "rng": self.rng.bit_generator.state,
                "start": None if s is None else {"genes": [float(v) for v in s.genes],
                                                 "fitness": float(s.fitness)},
                "population": plain(self.population), "fitness": plain(self.fitness)}

    @classmethod
    def from_state(cls, state):
        rng = np.random.default_rng(0)
        rng.bit_generator.state = state["rng"]
        s = state["start"]
        start = None if s is None else Individual(np.asarray(s["genes"], float), s["fitness"])
        opt = cls(GAConfig(**state["config"]), state["genes"], rng, start)
        if state["population"] is not None:
            opt.tell(state["population"], nan_array(state["fitness"]))
        return opt

