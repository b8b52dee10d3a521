"""CMA-ES over a template's coefficients against many chip instances, and its output file.

The optimiser is evolution's CMA-ES (:class:`cnnum.evolve.optimizers.CMAES`, pycma behind
ask/tell), minimising by telling the negated objective; candidates are scored by the pure
:func:`cnnum.tune.objective.score` on an executor from :mod:`cnnum.parallel`, so the
result does not depend on where they ran. The same seed and settings give the same tuned
template.
"""

from __future__ import annotations

import datetime
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from .. import __version__, library
from ..errors import TuneError
from ..evolve.optimizers import CMAES
from ..parallel import make_executor
from .objective import Objective, score


@dataclass
class TuneResult:
    objective: Objective
    x: np.ndarray                 # best parameter vector (group values)
    start: dict                   # scores of the original template
    best: dict                    # scores of the best candidate
    evaluations: int
    history: list = field(default_factory=list)   # per generation: evals, best, mean
    seed: int = 0
    sigma: float = 0.15
    validation: dict | None = None                # held-out instances: before / after

    @property
    def template(self):
        return self.objective.candidate(self.x)


def tune(objective: Objective, *, budget: int = 120, seed: int = 0, sigma: float = 0.15,
         popsize: int | None = None, workers: int | None = 1, scheduler=None,
         progress=None) -> TuneResult:
    """Minimise ``objective`` from the original coefficients with at most ``budget``
    evaluations (the original's own evaluation included). ``sigma``: the initial step,
    relative to each coefficient's size (at least 0.5)."""
    if budget < 2:
        raise TuneError(f"budget must be at least 2 evaluations, got {budget}",
                        field="--budget")
    x0 = objective.start()
    es = CMAES(x0, sigma, seed=seed, popsize=popsize, bounds=objective.coef_range(),
               options={"CMA_stds": np.maximum(np.abs(x0), 0.5)})
    start = score(objective, x0)
    best_x, best, evals, history = x0.copy(), start, 1, []
    with make_executor(workers, scheduler) as pool:
        while evals + es.popsize <= budget:
            xs = es.ask().genomes
            futures = [pool.submit(score, objective, x) for x in xs]
            scores = [f.result() for f in futures]
            objective_values = np.array([s["objective"] for s in scores])
            es.tell(xs, -objective_values)              # CMAES maximises
            evals += len(xs)
            for x, s in zip(xs, scores, strict=True):
                if s["objective"] < best["objective"]:
                    best_x, best = x.copy(), s
            history.append(dict(evaluations=evals, best=best["objective"],
                                mean=float(np.mean(objective_values))))
            if progress:
                progress(history[-1])
    return TuneResult(objective, best_x, start, best, evals, history, seed, sigma)


def validate(result: TuneResult, instances: int = 4) -> dict:
    """Before/after on held-out chip instances (seeds 0..instances-1, the sweeps' seeds)."""
    from dataclasses import replace

    held = replace(result.objective, seed_base=0, instances=instances)
    before = score(held, result.objective.start())
    after = score(held, result.x)
    result.validation = dict(instances=instances, before=before, after=after)
    return result.validation


def library_document(result: TuneResult, name: str, command: str = "") -> tuple[str, dict]:
    """(header comment, library data) of a one-template library file."""
    obj = result.objective
    original = library.get(obj.template)
    entry = dict(_original_entry(obj.template))
    t = result.template
    entry["A"] = _matrix(t.A)
    entry["B"] = _matrix(t.B)
    entry["z"] = float(t.z)
    entry["description"] = f"{original.description} (robust-tuned for {obj.chip})"
    entry["source"] = (f"{original.name} re-optimised by cnnum tune against {obj.instances} "
                       f"instances of {obj.chip}; see notes and the file header")
    entry["notes"] = _notes(result)
    data = {"library": f"tuned-{original.name.lower()}-{obj.chip}", "version": 1,
            "description": f"{original.name} tuned for robustness on {obj.chip} "
            "(chip-specific robust template tuning, REFERENCE.md section 3)",
            "templates": {name: entry}}
    return _header(result, name, command), data


def write_library(result: TuneResult, path, name: str, command: str = "") -> Path:
    header, data = library_document(result, name, command)
    from ..fileio import write_atomic
    from ..robot.files import dump_yaml

    return write_atomic(path, header + dump_yaml(data))


def _original_entry(name: str) -> dict:
    t = library.get(name)
    raw = yaml.safe_load(library.origin(name).read_text(encoding="utf-8"))
    return raw["templates"][t.name]


def _matrix(K) -> list:
    return [[float(v) for v in row] for row in np.asarray(K, float)]


def _notes(r: TuneResult) -> str:
    o = r.objective
    text = (f"Tuned with CMA-ES (seed {r.seed}, sigma {r.sigma}, {r.evaluations} "
            f"evaluations) on {o.chip}{_fmt_overrides(o.overrides)}: {o.instances} training "
            f"instances (seeds {o.seed_base}..{o.seed_base + o.instances - 1}), "
            f"{o.pictures} random {o.shape[0]}x{o.shape[1]} pictures (seed "
            f"{o.picture_seed}); objective = error rate vs the ideal model of "
            f"{o.template} + {o.margin_weight} x margin shortfall (margin {o.margin}). "
            f"Training error rate {r.start['error_rate']:.4g} -> {r.best['error_rate']:.4g}.")
    if r.validation:
        v = r.validation
        text += (f" Held-out instances (seeds 0..{v['instances'] - 1}): error rate "
                 f"{v['before']['error_rate']:.4g} -> {v['after']['error_rate']:.4g}.")
    return text


def _fmt_overrides(ov: dict) -> str:
    return (" with " + ", ".join(f"{k}={v}" for k, v in ov.items())) if ov else ""


def _header(r: TuneResult, name: str, command: str) -> str:
    o = r.objective
    lines = [f"# {name}: {o.template} re-optimised for robustness on {o.chip}.",
             "# Provenance:",
             f"#   produced_by: {command or 'cnnum.tune.tune'}",
             f"#   date: {datetime.date.today().isoformat()}",
             f"#   cnnum: {__version__}",
             f"#   chip: {o.chip}{_fmt_overrides(o.overrides)}",
             f"#   training instances: seeds {o.seed_base}..{o.seed_base + o.instances - 1}",
             f"#   pictures: {o.pictures} random {o.shape[0]}x{o.shape[1]}, seed "
             f"{o.picture_seed}",
             f"#   optimiser: CMA-ES (pycma), seed {r.seed}, sigma {r.sigma}, "
             f"{r.evaluations} evaluations",
             f"#   original: {_vec(o.start())}  objective {r.start['objective']:.5g}, "
             f"error rate {r.start['error_rate']:.5g}",
             f"#   tuned:    {_vec(r.x)}  objective {r.best['objective']:.5g}, "
             f"error rate {r.best['error_rate']:.5g}",
             "#   parameters: " + ", ".join(g.label for g in o.groups())]
    if r.validation:
        v = r.validation
        lines.append(f"#   held-out seeds 0..{v['instances'] - 1}: error rate "
                     f"{v['before']['error_rate']:.5g} -> {v['after']['error_rate']:.5g}")
    lines.append("# Load it with --library FILE (or a sweep's workload 'library:' key).")
    return "\n".join(lines) + "\n"


def _vec(x) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in np.round(np.asarray(x, float), 6)) + "]"
