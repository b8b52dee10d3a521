"""Evolution runs: checkpoints, exact resume, CSV, plot, best controller, CMA-ES, and a
recorded run pinned to its numbers."""

import json

import numpy as np
import pytest

from cnnum.errors import CheckpointError, SettingsError
from cnnum.evolve.executors import SerialExecutor
from cnnum.evolve.experiment import loads_experiment
from cnnum.evolve.log import read_csv
from cnnum.evolve.run import Interrupted, Run, total_budget
from cnnum.robot import load_controller_file, run_episode
from tests.robot_helpers import tiny_experiment_text


def _run(tmp_path, name, text, stop_after=None, resume=False):
    exp = loads_experiment(text)
    return Run(exp, tmp_path / name, SerialExecutor(), progress=False, stop_after=stop_after,
               log=lambda *a: None).start(resume=resume)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("evo")
    return tmp, _run(tmp, "full", tiny_experiment_text())


def test_run_outputs(uninterrupted):
    tmp, state = uninterrupted
    d = tmp / "full"
    exp = loads_experiment(tiny_experiment_text())
    assert state.done and state.evaluations == total_budget(exp) == 6 + 2 * 4 + 5 + 4
    rows = read_csv(d / "log.csv")
    assert [r["stage"] for r in rows] == ["0", "0", "0", "1", "1"]
    best = [float(r["best"]) for r in rows]
    assert all(b2 >= b1 for b1, b2 in zip(best, best[1:], strict=False))     # elitism: never worse
    assert (d / "fitness.png").stat().st_size > 1000
    ck = json.loads((d / "checkpoint.json").read_text())       # plain JSON, no pickle
    assert ck["format"] == 2 and "versions" in ck
    assert ck["optimizer_state"]["rng"]["bit_generator"] == "PCG64"
    f = load_controller_file(d / "best.yaml")                   # best.yaml walks as logged
    r = run_episode(f.controller, f.simulation, f.seed)
    assert r["fitness"] == pytest.approx(state.best["fitness"], abs=0, rel=0)


def test_resume_after_interruption_gives_the_same_result(uninterrupted, tmp_path):
    _, full = uninterrupted
    with pytest.raises(Interrupted):
        _run(tmp_path, "cut", tiny_experiment_text(), stop_after=2)
    with pytest.raises(Interrupted):                            # stop again, across a stage
        _run(tmp_path, "cut", tiny_experiment_text(), stop_after=2, resume=True)
    resumed = _run(tmp_path, "cut", tiny_experiment_text(), resume=True)
    _same(resumed, full)


def _same(a, b):
    np.testing.assert_array_equal(a.population, b.population)
    np.testing.assert_array_equal(a.fitness, b.fitness)
    assert a.best == b.best and a.evaluations == b.evaluations
    assert [h["best"] for h in a.history] == [h["best"] for h in b.history]


def _as_format1(path):
    """Rewrite a checkpoint in the layout cnnum wrote before format 2 (the optimiser's
    state spread over 'rng' for the GA and 'cma' for CMA-ES)."""
    ck = json.loads(path.read_text())
    opt = ck.pop("optimizer_state")
    ck["format"] = 1
    ck["rng"] = opt.get("rng")
    ck["cma"] = {"asked": opt["asked"], "told": opt["told"]} if "asked" in opt else None
    path.write_text(json.dumps(ck))


@pytest.mark.parametrize("stop_after", [2, 3])      # mid-stage; between the stages
def test_resumes_a_format1_checkpoint_exactly(uninterrupted, tmp_path, stop_after):
    _, full = uninterrupted
    with pytest.raises(Interrupted):
        _run(tmp_path, "old", tiny_experiment_text(), stop_after=stop_after)
    _as_format1(tmp_path / "old" / "checkpoint.json")
    _same(_run(tmp_path, "old", tiny_experiment_text(), resume=True), full)


def test_unknown_checkpoint_format_is_a_checkpoint_error(uninterrupted, tmp_path):
    tmp, _ = uninterrupted
    ck = json.loads((tmp / "full" / "checkpoint.json").read_text())
    (tmp_path / "new").mkdir()
    (tmp_path / "new" / "checkpoint.json").write_text(json.dumps({**ck, "format": 99}))
    with pytest.raises(CheckpointError, match="format 99"):
        _run(tmp_path, "new", tiny_experiment_text(), resume=True)


def test_refuses_to_overwrite_or_resume_a_different_experiment(uninterrupted, tmp_path):
    tmp, _ = uninterrupted
    with pytest.raises(CheckpointError):
        _run(tmp, "full", tiny_experiment_text())
    with pytest.raises(CheckpointError):
        _run(tmp, "full", tiny_experiment_text(seed=2), resume=True)
    with pytest.raises(CheckpointError):
        _run(tmp_path, "nothing", tiny_experiment_text(), resume=True)


def test_cma_runs_and_resumes_exactly(tmp_path):
    text = tiny_experiment_text(optimizer="cma", generations=(2, 1))
    full = _run(tmp_path, "a", text)
    assert full.done and full.evaluations == 4 * (3 + 2)   # ceil(budget / popsize)
    with pytest.raises(Interrupted):
        _run(tmp_path, "b", text, stop_after=2)
    _same(_run(tmp_path, "b", text, resume=True), full)
    with pytest.raises(Interrupted):
        _run(tmp_path, "c", text, stop_after=2)
    _as_format1(tmp_path / "c" / "checkpoint.json")
    _same(_run(tmp_path, "c", text, resume=True), full)


def test_experiment_errors_name_the_line():
    bad = tiny_experiment_text().replace("{evolve: cnn2, generations: 3}",
                                         "{evolve: cnn3, generations: 3}")
    with pytest.raises(SettingsError) as info:
        loads_experiment(bad, "exp.yaml")
    line = next(i for i, s in enumerate(bad.splitlines(), 1) if "cnn3" in s)
    assert info.value.line == line and "evolve must be cnn1 or cnn2" in str(info.value)
    bad = tiny_experiment_text().replace("elite: 2,", "elite: 3,")
    with pytest.raises(SettingsError, match="must equal population"):
        loads_experiment(bad)


def test_population_values_in_gene_range(uninterrupted):
    _, state = uninterrupted
    assert state.population.shape == (6, 19) and np.all(np.abs(state.population) <= 1)


# A run recorded before the optimisers moved behind ask/tell (same numbers since): one
# stage of 2 generations, population 6 (elite 2 + 2 children + 2 random), 0.5 s walks.
GEN0_FITNESS = [0.025505724334181613, 0.013688812913736628, 0.013712104690429603,
                0.014787897558020811, 0.032985959602750484, 0.009012480599214228]
GEN1_FITNESS = [0.032985959602750484, 0.025505724334181613, 0.014922918840744375,
                0.03165403215918957, 0.027326051145213574, 0.014454437118186418]
BEST_GENES = [0.34691977430587784, 0.838177239267645, 0.6536506591134421,
              0.7710405334198935, 0.3207107610410467, -0.5088954655136448,
              0.5370339977925087, -0.576650514784979, 0.6625496693289223,
              -0.8745641548584635, 0.6509756267871116, -0.6709854670517974,
              -0.2497060070067163, -0.3665236668860714, 0.3826740705554825,
              -0.6428562436512562, -0.2074876755660271, -0.9883508097840381,
              -0.475010574499797]


def test_recorded_ga_run_gives_the_same_numbers(tmp_path):
    text = tiny_experiment_text(seconds=0.5, generations=(2, 1))
    text = text.replace("    - {evolve: cnn1, generations: 1}\n", "")      # one stage
    assert len(loads_experiment(text).stages) == 1
    with pytest.raises(Interrupted):
        _run(tmp_path, "rec", text, stop_after=1)
    gen0 = json.loads((tmp_path / "rec" / "checkpoint.json").read_text())
    assert gen0["fitness"] == GEN0_FITNESS
    state = _run(tmp_path, "rec", text, resume=True)
    assert state.done and state.evaluations == 6 + 4
    assert state.fitness.tolist() == GEN1_FITNESS
    assert state.best["genes"] == BEST_GENES and state.best["generation"] == 0
