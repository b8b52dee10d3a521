"""Executors give the serial results: process pool, a real local Dask cluster on loopback,
and a Dask cluster that loses a worker mid-generation."""

import os
import signal
import threading
import time

import numpy as np
import pytest

from cnnum.evolve.experiment import loads_experiment
from cnnum.evolve.run import Run
from cnnum.parallel import DaskExecutor, PoolExecutor
from cnnum.parallel import InlineExecutor as SerialExecutor
from tests.robot_helpers import tiny_experiment_text


def _run(path, executor, text, **kw):
    exp = loads_experiment(text)
    return Run(exp, path, executor, progress=False, log=lambda *a: None, **kw).start()


def _same(a, b):
    np.testing.assert_array_equal(np.asarray(a["population"], float),
                                  np.asarray(b["population"], float))
    np.testing.assert_array_equal(np.asarray(a["fitness"], float),
                                  np.asarray(b["fitness"], float))
    assert a["best"] == b["best"] and a["evaluations"] == b["evaluations"]


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    d = tmp_path_factory.mktemp("serial")
    return _run(d / "s", SerialExecutor(), tiny_experiment_text(generations=(2, 1)))


def test_process_pool_gives_the_serial_result(serial, tmp_path):
    pool = PoolExecutor(2)
    try:
        _same(_run(tmp_path / "p", pool, tiny_experiment_text(generations=(2, 1))), serial)
    finally:
        pool.close()


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None,
                                  silence_logs=40) as c:
        yield c


def test_dask_cluster_gives_the_serial_result(serial, cluster, tmp_path):
    ex = DaskExecutor(cluster.scheduler_address)
    try:
        assert ex.workers == 2
        _same(_run(tmp_path / "d", ex, tiny_experiment_text(generations=(2, 1))), serial)
    finally:
        ex.close()


@pytest.mark.slow
def test_dask_worker_killed_mid_generation(cluster, tmp_path):
    text = tiny_experiment_text(seconds=1.5, generations=(3, 1))
    reference = _run(tmp_path / "ref", SerialExecutor(), text)
    ex = DaskExecutor(cluster.scheduler_address)
    pids = list(ex.client.run(os.getpid).values())
    out = {}
    run_dir = tmp_path / "killed"

    def go():
        out["state"] = _run(run_dir, ex, text)

    t = threading.Thread(target=go)
    t.start()
    deadline = time.time() + 120
    while not (run_dir / "checkpoint.json").exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)                       # into the second generation's evaluations
    assert t.is_alive()
    os.kill(pids[0], signal.SIGKILL)
    t.join(300)
    assert not t.is_alive()
    deadline = time.time() + 30           # the nanny restarts the killed worker
    while len(ex.client.scheduler_info()["workers"]) < 2 and time.time() < deadline:
        time.sleep(0.1)
    assert pids[0] not in ex.client.run(os.getpid).values()
    ex.close()
    _same(out["state"], reference)


def _die_once(genome, settings, seed):
    """An evaluation whose first call in a fresh pool kills its worker process."""
    import pathlib

    from cnnum.robot import evaluate

    flag = pathlib.Path(settings["flag"])
    if not flag.exists():
        flag.write_text("x")
        os._exit(1)
    return evaluate(genome, settings, seed)


def test_process_pool_survives_a_dying_worker(serial, tmp_path):
    from cnnum.robot.episode import evaluate

    exp = loads_experiment(tiny_experiment_text(generations=(2, 1)))
    settings = exp.eval_settings(exp.controller, "cnn2")
    genomes = np.asarray(serial["population"], float)[:3]
    pool = PoolExecutor(2)
    try:
        got = pool.map(_die_once, genomes, {**settings, "flag": str(tmp_path / "f")}, [1] * 3)
    finally:
        pool.close()
    want = [evaluate(g, settings, 1) for g in genomes]
    assert [r["fitness"] for r in got] == [r["fitness"] for r in want]
