"""The contention guard: threads a parallel launch takes, counting only other processes'
runnable tasks (our own spinning OpenMP workers are not contention)."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from cnnum.kernels import config


@pytest.mark.parametrize("threads, cpus, others, want", [
    (2, 2, 0, 2), (2, 2, 1, 1), (2, 2, 5, 1), (4, 8, 2, 4), (8, 4, 1, 3), (2, 2, -1, 2),
])
def test_threads_to_use(threads, cpus, others, want):
    assert config.threads_to_use(threads, cpus, others) == want


def test_our_own_runnable_threads_are_not_counted_as_other_processes(monkeypatch):
    """The machine shows 1 + 2 runnable tasks, all of them ours (the caller and two
    spinning workers): the launch takes both threads; when the two are another process's,
    one. (The guard on, whatever the environment running the tests says.)"""
    monkeypatch.delenv("CNNUM_LOAD_CHECK", raising=False)
    assert config.free_threads(2, counts=(3, 3, 2)) == 2
    assert config.free_threads(2, counts=(3, 1, 2)) == 1
    assert config.free_threads(2, counts=(1, 1, 2)) == 2          # an idle machine
    assert config.free_threads(4, counts=(5, 2, 4)) == 1


def test_the_guard_can_be_turned_off(monkeypatch):
    monkeypatch.setenv("CNNUM_LOAD_CHECK", "0")
    assert config.free_threads(2, counts=(3, 1, 2)) == 2          # busy, yet both threads


def test_a_verdict_stands_for_guard_seconds_then_the_load_is_read_again():
    """Every run asks the guard: a verdict is reused for GUARD_SECONDS,
    then the guard looks again (and sees the machine has become idle); our own threads
    are read only when the machine looks busy."""
    clock, reads, runnable, own = [100.0], [], [99], []
    guard = config.LoadGuard(clock=lambda: clock[0], cpus=lambda: 2,
                             running=lambda: reads.append(1) or runnable[0],
                             own=lambda: own.append(1) or 1)
    assert guard(2) == 1 and len(reads) == 1 and len(own) == 1       # busy
    runnable[0] = 1
    clock[0] += config.GUARD_SECONDS * 0.99
    assert guard(2) == 1 and len(reads) == 1                         # the verdict stands
    clock[0] += config.GUARD_SECONDS * 0.02
    assert guard(2) == 2 and len(reads) == 2 and len(own) == 1       # read again: idle
    assert guard(1) == 1 and len(reads) == 3                         # per thread count
    assert config.free_threads(2, counts=(99, 1, 2)) == 1            # counts: never kept


def test_an_unreadable_machine_leaves_every_thread():
    def broken():
        raise OSError("no /proc")

    assert config.LoadGuard(running=broken)(2) == 2


def test_own_running_tasks_sees_our_busy_threads():
    stop = threading.Event()
    a = np.random.default_rng(0).random((400, 400))

    def busy():                        # numpy releases the GIL: the thread stays runnable
        while not stop.is_set():
            a @ a

    workers = [threading.Thread(target=busy) for _ in range(2)]
    for w in workers:
        w.start()
    try:
        seen = max(config.own_running_tasks() for _ in range(200))
    finally:
        stop.set()
        for w in workers:
            w.join()
    assert seen >= 2                   # the caller and at least one busy thread
    assert config.own_running_tasks() >= 1
