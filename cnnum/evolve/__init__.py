"""Evolving hexapod controllers: the paper's GA, CMA-ES, executors, checkpointed runs.

    from cnnum.evolve import load_experiment, make_executor, Run
    exp = load_experiment(cnnum.data.path("sim", "experiments", "paper_v1.yaml"))
    state = Run(exp, "runs/paper", make_executor()).start()

Optimisers (found by name in :data:`OPTIMIZERS`) only ask for genomes and are told their
fitnesses (:mod:`.ask_tell`); evaluation is :func:`cnnum.evolve.evaluation.evaluate`
(pure, picklable), mapped by an executor (serial, local process pool, Dask).
"""

from .ask_tell import Optimizer
from .executors import DaskExecutor, PoolExecutor, SerialExecutor, make_executor
from .experiment import Experiment, load_experiment, loads_experiment
from .optimizers import OPTIMIZERS
from .run import Run, total_budget
from .state import RunState

__all__ = ["OPTIMIZERS", "DaskExecutor", "Experiment", "Optimizer", "PoolExecutor", "Run",
           "RunState", "SerialExecutor", "load_experiment", "loads_experiment",
           "make_executor", "total_budget"]
