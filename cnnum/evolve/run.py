"""An evolution run: stages, optimiser, executor, checkpoints, CSV log, plot, best controller.

The run folder holds ``experiment.yaml`` (a copy of the experiment), ``checkpoint.json``
(written atomically after every evaluated generation: population, fitnesses, RNG states,
the history, versions), ``log.csv``, ``fitness.png`` and ``best.yaml`` (the best controller,
a controller file ``cnnum walk`` reads). A run resumed from the checkpoint replays exactly
what the uninterrupted run does: the checkpoint is taken after evaluation and before any
random draw of the next generation, and evaluations are deterministic.
"""

from __future__ import annotations

import math
import shutil
import time
from pathlib import Path

import numpy as np

from ..errors import CheckpointError
from ..robot.controller import GENES, genes_of, with_genes
from ..robot.files import ControllerFile, controller_from_data, dump_yaml
from . import checkpoint, ga
from .evaluation import evaluate
from .experiment import Experiment
from .log import write_csv
from .optimizers import CMAStage, cma_generations

CHECKPOINT = "checkpoint.json"


class Interrupted(Exception):
    """Raised by ``stop_after`` (tests): the run stops as if killed after a checkpoint."""


def versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    from .. import __version__
    from ..robot.world import p

    out = {"cnnum": __version__, "pybullet_api": p.getAPIVersion()}
    for dist in ("numpy", "numba", "pybullet", "cma"):
        try:
            out[dist] = version(dist)
        except PackageNotFoundError:  # pragma: no cover
            out[dist] = None
    return out


def git_revision() -> str | None:
    """The checkout's commit (with '+dirty' for local changes), for provenance; None
    outside a git checkout."""
    import subprocess

    root = Path(__file__).resolve().parents[2]
    try:
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=5, check=True)
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "-uno"],
                               capture_output=True, text=True, timeout=5, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return rev.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def stage_budget(exp: Experiment, s: int) -> int:
    """Evaluations the GA spends in stage ``s`` (CMA-ES is given the same)."""
    c = exp.ga
    first = c.population if s == 0 else c.population - 1
    return first + (exp.stages[s].generations - 1) * (c.children + c.random)


def total_budget(exp: Experiment) -> int:
    return sum(stage_budget(exp, s) for s in range(len(exp.stages)))


class Run:
    def __init__(self, exp: Experiment, out_dir, executor, *, progress: bool = True,
                 stop_after: int | None = None, log=print):
        self.exp = exp
        self.dir = Path(out_dir)
        self.executor = executor
        self.progress = progress
        self.stop_after = stop_after
        self.log = log
        self._generations_done = 0

    # ---- public -------------------------------------------------------------------------
    def start(self, resume: bool = False) -> dict:
        self.dir.mkdir(parents=True, exist_ok=True)
        ck = self.dir / CHECKPOINT
        if resume:
            state = checkpoint.load(ck)
            if state["experiment"] != self.exp.to_data():
                raise CheckpointError("the experiment differs from the one this run was "
                                      "started with (see experiment.yaml in the run folder)",
                                      file=str(ck))
            if state.get("done"):
                self.log(f"run already finished: best fitness {state['best']['fitness']:.4f}")
                self._finish(state)
                return state
        else:
            if ck.exists():
                raise CheckpointError(f"{self.dir} already holds a run; use --resume to "
                                      "continue it or choose another folder", file=str(ck))
            state = self._fresh()
            (self.dir / "experiment.yaml").write_text(dump_yaml(self.exp.to_data()),
                                                      encoding="utf-8")
        bar = self._bar(state)
        try:
            while not state.get("done"):
                self._step(state, bar)
        finally:
            if bar is not None:
                bar.close()
        self._finish(state)
        return state

    # ---- the state machine --------------------------------------------------------------
    def _fresh(self) -> dict:
        return {"experiment": self.exp.to_data(), "versions": versions(), "git": git_revision(),
                "optimizer": self.exp.optimizer, "stage": 0, "generation": -1,
                "controller": self.exp.to_data()["controller"], "population": None,
                "fitness": None, "rng": None, "cma": None,
                "evaluations": 0, "wall_s": 0.0, "history": [], "best": None, "done": False}

    def _step(self, state: dict, bar) -> None:
        """Make and evaluate the next generation, then checkpoint."""
        t0 = time.perf_counter()
        s = state["stage"]
        stage = self.exp.stages[s]
        if self.exp.optimizer == "ga":
            pop, fit = self._next_ga(state)
        else:
            pop, fit, cma_stage = self._next_cma(state)
        ctrl = controller_from_data(state["controller"])
        settings = self.exp.eval_settings(ctrl, stage.evolve)
        todo = [i for i in range(len(pop)) if not math.isfinite(fit[i])]
        results = self.executor.map(evaluate, [pop[i] for i in todo], settings,
                                    [self.exp.seed] * len(todo),
                                    done=(bar.update if bar is not None else None))
        valid = np.ones(len(pop), bool)         # carried-over entries were valid before
        for i, r in zip(todo, results, strict=False):
            fit[i] = r["fitness"]
            valid[i] = r["valid"]
        if self.exp.optimizer == "cma":
            cma_stage.tell(pop, fit)
            state["cma"] = cma_stage.to_state()
        state["generation"] += 1
        state["population"], state["fitness"] = pop, fit
        state["evaluations"] += len(todo)
        self._record(state, stage, ctrl, pop, fit, valid, len(todo))
        state["wall_s"] += time.perf_counter() - t0
        state["history"][-1]["wall_s"] = round(state["wall_s"], 3)
        last = self._last_generation(state)
        if last:
            if s + 1 < len(self.exp.stages):
                state["controller"] = state["best"]["controller"]
                state.update(stage=s + 1, generation=-1, population=None, fitness=None,
                             cma=None)
            else:
                state["done"] = True
        checkpoint.save(self.dir / CHECKPOINT, state)
        write_csv(self.dir / "log.csv", state["history"])
        self._generations_done += 1
        if self.stop_after is not None and self._generations_done >= self.stop_after \
                and not state["done"]:
            raise Interrupted(f"stopped after {self._generations_done} generations")

    def _last_generation(self, state) -> bool:
        s = state["stage"]
        if self.exp.optimizer == "ga":
            return state["generation"] + 1 >= self.exp.stages[s].generations
        return state["generation"] + 1 >= cma_generations(stage_budget(self.exp, s),
                                                          self.exp.cma.popsize, s > 0)

    def _rng(self, state) -> np.random.Generator:
        rng = np.random.default_rng(self.exp.seed)
        if state["rng"] is not None:
            rng.bit_generator.state = state["rng"]
        return rng

    def _next_ga(self, state):
        rng = self._rng(state)
        cfg = self.exp.ga
        s = state["stage"]
        if state["population"] is None:             # first generation of a stage
            pop = ga.random_genomes(rng, cfg.population, GENES, cfg)
            fit = np.full(cfg.population, np.nan)
            if s > 0:                               # carry the best on (its fitness is known)
                evolve = self.exp.stages[s].evolve
                pop[0] = genes_of(controller_from_data(state["controller"]), evolve)
                fit[0] = state["best"]["fitness"]
                pop[1:] = ga.random_genomes(rng, cfg.population - 1, GENES, cfg)
        else:
            pop, fit = ga.next_generation(rng, np.asarray(state["population"], float),
                                          checkpoint.nan_array(state["fitness"]), cfg)
        state["rng"] = rng.bit_generator.state
        return pop, fit

    def _next_cma(self, state):
        s = state["stage"]
        evolve = self.exp.stages[s].evolve
        x0 = genes_of(controller_from_data(state["controller"]), evolve)
        cma_stage = CMAStage(x0, self.exp.cma, self.exp.ga, self.exp.seed + 1000 * s,
                             state.get("cma"))
        pop = cma_stage.ask()
        # CMA-ES starts each stage at the best so far (x0); every individual is new.
        return pop, np.full(len(pop), np.nan), cma_stage

    def _record(self, state, stage, ctrl, pop, fit, valid, n_new) -> None:
        order = ga.rank(fit)
        k = min(self.exp.ga.elite, len(fit))
        i_best = int(order[0])
        if state["best"] is None or fit[i_best] > state["best"]["fitness"]:
            best_ctrl = with_genes(ctrl, stage.evolve, pop[i_best])
            from ..robot.files import controller_to_data

            state["best"] = {"fitness": float(fit[i_best]), "stage": state["stage"],
                             "generation": state["generation"], "evolve": stage.evolve,
                             "genes": [float(v) for v in pop[i_best]],
                             "controller": controller_to_data(best_ctrl)}
        state["history"].append({
            "stage": state["stage"], "evolve": stage.evolve,
            "generation": state["generation"], "index": len(state["history"]),
            "best": float(fit[i_best]), "best_ever": state["best"]["fitness"],
            "elite_mean": float(np.mean(fit[order[:k]])),
            "population_mean": float(np.mean(fit)), "invalid": int(np.sum(~valid)),  # new ones
            "new_evaluations": n_new, "evaluations": state["evaluations"], "wall_s": 0.0})
        h = state["history"][-1]
        if not self.progress:
            self.log(f"stage {h['stage']} ({h['evolve']}) gen {h['generation']:3d}: best "
                     f"{h['best']:.4f} elite {h['elite_mean']:.4f} pop "
                     f"{h['population_mean']:.4f} evals {h['evaluations']}")

    # ---- output -------------------------------------------------------------------------
    def _bar(self, state):
        if not self.progress:
            return None
        from tqdm import tqdm

        total = total_budget(self.exp) if self.exp.optimizer == "ga" else None
        return tqdm(total=total, initial=state["evaluations"], unit="eval",
                    desc=f"evolve {self.exp.name}", dynamic_ncols=True)

    def _finish(self, state) -> None:
        best = state["best"]
        if best is None:
            return
        ctrl = controller_from_data(best["controller"])
        prov = {"experiment": self.exp.name, "optimizer": self.exp.optimizer,
                "stage": best["stage"], "evolve": best["evolve"],
                "generation": best["generation"], "fitness": best["fitness"],
                "evaluations": state["evaluations"], "chip": self.exp.chip_name,
                "evaluation": self.exp.evaluation.to_dict(), "versions": state["versions"]}
        if state.get("git"):
            prov["git_revision"] = state["git"]
        ControllerFile(ctrl, self.exp.simulation, self.exp.seed, prov,
                       chip=self.exp.chip).save(self.dir / "best.yaml")
        write_csv(self.dir / "log.csv", state["history"])
        try:
            from .plot import fitness_plot

            fitness_plot(state["history"], self.dir / "fitness.png", title=self.exp.name)
        except Exception as exc:  # pragma: no cover - a plot must never lose a run
            self.log(f"warning: could not draw the fitness plot: {exc}")


def copy_experiment(src, dst) -> None:
    shutil.copyfile(src, dst)
