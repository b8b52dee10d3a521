"""The optimisers' ask/tell/state protocol and their registry."""

import json

import numpy as np
import pytest

from cnnum.errors import SettingsError
from cnnum.evolve import experiment
from cnnum.evolve.ask_tell import Individual, Optimizer
from cnnum.evolve.optimizers import CMAES, OPTIMIZERS, get_optimizer
from tests.robot_helpers import tiny_experiment_text


def test_the_registry_holds_every_optimizer_an_experiment_may_name():
    assert tuple(OPTIMIZERS) == experiment.OPTIMIZERS
    for name, cls in OPTIMIZERS.items():
        assert issubclass(cls, Optimizer) and cls.name == name and get_optimizer(name) is cls
    with pytest.raises(SettingsError, match="did you mean 'cma'"):
        get_optimizer("cmaa")


def _told(opt, generations=2):
    """Ask and tell a few generations of a smooth fitness (higher near 0.3)."""
    for _ in range(generations):
        pop, known = opt.ask()
        todo = np.isnan(known)
        known[todo] = -np.sum((pop[todo] - 0.3) ** 2, axis=1)
        opt.tell(pop, known)
    return opt


@pytest.mark.parametrize("name", sorted(OPTIMIZERS))
def test_every_optimizer_resumes_from_its_json_state(name):
    exp = experiment.loads_experiment(tiny_experiment_text(optimizer=name))
    opt = _told(OPTIMIZERS[name].for_stage(exp, 0, Individual(np.zeros(19)), None))
    again = OPTIMIZERS[name].from_state(json.loads(json.dumps(opt.state())))
    a, b = opt.ask(), again.ask()
    np.testing.assert_array_equal(a.genomes, b.genomes)
    np.testing.assert_array_equal(a.fitness, b.fitness)
    assert OPTIMIZERS[name].generations(exp, 0) >= 1
    assert OPTIMIZERS[name].evaluations(exp, 0) >= len(a.genomes)


def test_cma_es_ignores_draws_from_the_global_generator_between_calls():
    def run(disturb):
        opt = CMAES(np.zeros(5), 0.3, seed=4, popsize=6, bounds=(-1, 1))
        out = []
        for _ in range(3):
            if disturb:
                np.random.seed(99)
                np.random.random(7)
            out.append(opt.ask().genomes)
            opt.tell(out[-1], -np.sum(out[-1] ** 2, axis=1))
        return np.array(out)

    np.random.seed(1)
    outside = np.random.get_state()[1].copy()
    quiet = run(False)
    assert np.array_equal(np.random.get_state()[1], outside)    # the caller's is kept
    np.testing.assert_array_equal(quiet, run(True))


def test_cma_es_maximises():
    opt = _told(CMAES(np.zeros(3), 0.5, seed=0, popsize=8), generations=30)
    assert np.abs(opt.ask().genomes.mean(axis=0) - 0.3).max() < 0.1
