"""The executor layer: map order and progress, lost-worker recovery for submit and map,
and argument errors that come at once."""

import os
import socket
import time
from concurrent.futures import as_completed

import pytest

from cnnum.errors import ExecutorError
from cnnum.parallel import DaskExecutor, InlineExecutor, PoolExecutor, make_executor


def _late_first(x, settings, seed):
    """Earlier tasks finish later, so completion order is not submission order."""
    import numba

    time.sleep(settings["delay"] * (settings["n"] - x))
    return (x, seed, os.environ.get("CNNUM_PARALLEL"), numba.get_num_threads())


def _die_once(x, flag, seed=0):
    """Kills its worker the first time any task runs (the marker file says it happened)."""
    try:
        open(flag, "x").close()
    except FileExistsError:
        return x * 10 + seed
    os._exit(1)


def _always_die(x, settings, seed):
    os._exit(1)


def _fail(x):
    raise ValueError(f"bad {x}")


def _check_map(ex, n=6):
    ticks = []
    got = ex.map(_late_first, range(n), {"delay": 0.03, "n": n}, range(100, 100 + n),
                 done=lambda: ticks.append(1))
    assert [g[:2] for g in got] == [(i, 100 + i) for i in range(n)]
    assert len(ticks) == n
    return got


def test_inline_map_keeps_order_and_counts_done():
    with make_executor(1) as ex:
        assert isinstance(ex, InlineExecutor) and ex.workers == 1 and ex.name == "serial"
        _check_map(ex)
        f = ex.submit(_fail, 3)                # errors come through the future
        with pytest.raises(ValueError, match="bad 3"):
            f.result()


def test_pool_map_keeps_order_counts_done_and_runs_single_threaded():
    with make_executor(2) as ex:
        assert isinstance(ex, PoolExecutor) and ex.workers == 2
        got = _check_map(ex)
        assert {g[2:] for g in got} == {("0", 1)}
        assert sorted(f.result() for f in as_completed([ex.submit(abs, -i) for i in range(4)])) \
            == [0, 1, 2, 3]
        with pytest.raises(ValueError, match="bad 1"):
            ex.submit(_fail, 1).result()


def test_pool_map_survives_a_killed_worker(tmp_path):
    with PoolExecutor(2) as ex:
        ticks = []
        got = ex.map(_die_once, range(5), str(tmp_path / "flag"), [1] * 5,
                     done=lambda: ticks.append(1))
    assert (tmp_path / "flag").exists()
    assert got == [i * 10 + 1 for i in range(5)] and len(ticks) == 5


def test_pool_submit_survives_a_killed_worker(tmp_path):
    # As a sweep uses it: submit everything, take results as they finish.
    with PoolExecutor(2) as ex:
        futures = {ex.submit(_die_once, i, str(tmp_path / "flag")): i for i in range(5)}
        got = {futures[f]: f.result() for f in as_completed(futures)}
        assert (tmp_path / "flag").exists()
        assert ex.submit(_die_once, 7, str(tmp_path / "flag")).result() == 70  # pool renewed
    assert got == {i: i * 10 for i in range(5)}


def test_pool_gives_up_on_workers_that_keep_dying():
    with PoolExecutor(2) as ex:
        with pytest.raises(ExecutorError, match="--resume"):
            ex.map(_always_die, range(3), {}, [0] * 3)


@pytest.mark.parametrize("n", [0, -2])
def test_too_few_workers_names_the_option(n):
    for make in (lambda: make_executor(n), lambda: PoolExecutor(n)):
        with pytest.raises(ExecutorError, match="--workers"):
            make()


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("address", ["not a scheduler", "http://127.0.0.1:8786", "tcp://host",
                                     f"tcp://127.0.0.1:{_closed_port()}"])
def test_bad_scheduler_fails_fast_naming_the_option(address):
    t0 = time.perf_counter()
    with pytest.raises(ExecutorError, match="--scheduler"):
        make_executor(scheduler=address)
    assert time.perf_counter() - t0 < 3


def test_dask_map_and_submit():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None, silence_logs=40) as cluster:
        with DaskExecutor(cluster.scheduler_address) as ex:
            assert ex.workers == 2 and ex.name == "dask"
            _check_map(ex)
            assert ex.submit(abs, -4).result() == 4
            with pytest.raises(ValueError, match="bad 2"):
                ex.submit(_fail, 2).result()
