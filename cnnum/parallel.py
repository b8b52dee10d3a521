"""Where independent tasks run: in this process, on a local process pool, or on Dask.

Sweeps, tuning and evolution hand pure, picklable functions of plain data to one of these,
so results do not depend on where they ran. Each executor offers ``submit(fn, *args)``
(a concurrent.futures Future, for callers that use results as they finish) and
``map(fn, genomes, settings, seeds, done=None)`` (results in submission order, for a
generation of evaluations). Both survive lost workers the same way: tasks are
deterministic, so an unfinished one is simply run again.
"""

from __future__ import annotations

import multiprocessing
import os
import re
import select
import socket
import threading
import time
from concurrent.futures import CancelledError, Future, InvalidStateError, as_completed
from concurrent.futures import ProcessPoolExecutor as _Pool
from concurrent.futures.process import BrokenProcessPool

from .errors import ExecutorError

_RESUME = "the run can be continued with --resume"


class _Executor:
    """``map`` on top of ``submit``, closing, and context-manager use."""

    name = "executor"
    workers = 1

    def submit(self, fn, *args, **kwargs) -> Future:
        raise NotImplementedError

    def map(self, fn, genomes, settings, seeds, done=None) -> list:
        jobs = list(zip(genomes, seeds, strict=True))
        futures = {self.submit(fn, g, settings, s): i for i, (g, s) in enumerate(jobs)}
        out = [None] * len(jobs)
        for f in as_completed(futures):
            out[futures[f]] = f.result()
            if done:
                done()
        return out

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _running() -> Future:
    # Marked running at once: these futures cannot be cancelled once handed out, and
    # saying so keeps as_completed() from waiting on a cancel it is never told about.
    f: Future = Future()
    f.set_running_or_notify_cancel()
    return f


def _deliver(dst: Future, src: Future, translate=lambda exc: exc) -> None:
    try:
        exc = CancelledError() if src.cancelled() else src.exception()
        if exc is None:
            dst.set_result(src.result())
        else:
            dst.set_exception(translate(exc))
    except InvalidStateError:  # already settled (the executor was closed meanwhile)
        pass


class InlineExecutor(_Executor):
    """Runs each task at once in this process (workers=1): easy to debug and profile."""

    name = "serial"

    def submit(self, fn, *args, **kwargs) -> Future:
        f = _running()
        try:
            f.set_result(fn(*args, **kwargs))
        except Exception as exc:  # through the future, as a pool would; Ctrl-C is not caught
            f.set_exception(exc)
        return f

    def map(self, fn, genomes, settings, seeds, done=None) -> list:
        # One at a time rather than all submitted first: done() ticks as each finishes,
        # and an error stops the rest.
        out = []
        for g, s in zip(genomes, seeds, strict=True):
            out.append(fn(g, settings, s))
            if done:
                done()
        return out


def _die_with(pid: int) -> None:
    """End this worker when process ``pid`` (the one that made the pool) ends, however it
    ends: a SIGKILLed parent runs no clean-up, and a forkserver's workers are not even its
    children. Once the workers are gone the forkserver and the resource tracker, which
    wait on pipes the workers hold, end too."""
    try:
        handle = os.pidfd_open(pid)
    except ProcessLookupError:
        os._exit(1)
    except (AttributeError, OSError):    # no pidfds here: poll instead
        handle = None

    def watch():
        if handle is not None:
            select.select([handle], [], [])      # readable once the process has ended
        else:
            while _alive(pid):
                time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="cnnum-die-with-parent", daemon=True).start()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    return True


def _single_threaded_worker(parent: int | None = None):
    if parent is not None:
        _die_with(parent)
    # One worker process per core: numba's own threads in each would oversubscribe.
    # The variable covers what the task imports later; importing cnnum (which unpickling
    # this function did) already read it, so numba is told directly too.
    os.environ["CNNUM_PARALLEL"] = "0"
    try:
        import numba

        numba.set_num_threads(1)
    except Exception:  # noqa: BLE001 - numba absent or its threads fixed already: harmless
        pass


def _check_workers(workers: int | None) -> int:
    if workers is None:
        return os.cpu_count() or 1
    if workers < 1:
        raise ExecutorError(f"need at least 1 worker, got {workers}", field="--workers")
    return int(workers)


class PoolExecutor(_Executor):
    """A local process pool that outlives its workers.

    A worker that dies (killed, out of memory) breaks a concurrent.futures pool for good
    and fails every task on it; each such task is resubmitted to a fresh pool, at most
    RETRIES times, before it fails with an ExecutorError.
    """

    name = "process-pool"
    RETRIES = 2

    def __init__(self, workers: int | None = None):
        self.workers = _check_workers(workers)
        self._lock = threading.Lock()   # callbacks from a broken pool's thread renew it
        self._closed = False
        self._pool = self._start()

    def _start(self) -> _Pool:
        # forkserver: workers start clean, not as forks of a parent that runs threads.
        method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() \
            else "spawn"
        return _Pool(self.workers, mp_context=multiprocessing.get_context(method),
                     initializer=_single_threaded_worker, initargs=(os.getpid(),))

    def submit(self, fn, *args, **kwargs) -> Future:
        outer = _running()
        self._attempt(outer, (fn, args, kwargs), 0)
        return outer

    def _attempt(self, outer: Future, task, tries: int) -> None:
        with self._lock:
            pool, closed = self._pool, self._closed
        if closed:
            outer.set_exception(CancelledError())
            return
        fn, args, kwargs = task
        try:
            inner = pool.submit(fn, *args, **kwargs)
        except BrokenProcessPool as exc:   # broken by another task, not yet renewed
            inner = Future()
            inner.set_exception(exc)
        inner.add_done_callback(lambda f: self._settle(outer, f, pool, task, tries))

    def _settle(self, outer: Future, inner: Future, pool: _Pool, task, tries: int) -> None:
        if inner.cancelled() or not isinstance(inner.exception(), BrokenProcessPool):
            _deliver(outer, inner)
        elif tries >= self.RETRIES:
            outer.set_exception(ExecutorError(
                f"worker processes kept dying ({self.RETRIES + 1} pools); {_RESUME}"))
        else:
            with self._lock:
                if self._pool is pool and not self._closed:  # the first of its tasks renews
                    self._pool = self._start()
            self._attempt(outer, task, tries + 1)

    def close(self) -> None:
        with self._lock:
            self._closed = True
        self._pool.shutdown(cancel_futures=True)


# What Dask's Client accepts here, checked first: a malformed address would otherwise be
# retried until the connect timeout.
_ADDRESS = re.compile(r"(?:(?:tcp|tls)://)?(\[[0-9A-Fa-f:.]+\]|[\w.-]+):(\d{1,5})")


def scheduler_address_problem(address: str) -> str | None:
    """What is wrong with the form of a scheduler address, or None."""
    if address.startswith("inproc://") or _ADDRESS.fullmatch(address):
        return None
    return (f"{address!r} is not a scheduler address (tcp://host:port, tls://host:port, "
            "inproc://... or host:port)")


def _probe(address: str, timeout: float) -> None:
    """Fail at once on a malformed address or a refused connection."""
    problem = scheduler_address_problem(address)
    if problem:
        raise ExecutorError(problem, field="--scheduler")
    if address.startswith("inproc://"):
        return
    m = _ADDRESS.fullmatch(address)
    try:
        socket.create_connection((m[1].strip("[]"), int(m[2])), timeout=timeout).close()
    except OSError as exc:
        raise ExecutorError(f"cannot reach the Dask scheduler at {address}: {exc}",
                            field="--scheduler") from None


class DaskExecutor(_Executor):
    """A Dask cluster at ``address``. The scheduler reruns a dead worker's tasks elsewhere;
    a task whose workers keep dying fails with an ExecutorError."""

    name = "dask"

    def __init__(self, address: str, timeout: float = 10):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - a declared dependency
            raise ExecutorError("dask[distributed] is not installed", field="--scheduler") \
                from None
        _probe(address, timeout)
        try:
            self.client = Client(address, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise ExecutorError(f"cannot reach the Dask scheduler at {address}: {exc}",
                                field="--scheduler") from None
        # pure=False: equal arguments are still separate tasks, never one shared result.
        self._executor = self.client.get_executor(pure=False)
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))

    def submit(self, fn, *args, **kwargs) -> Future:
        from distributed import KilledWorker

        def translate(exc):
            if isinstance(exc, KilledWorker):
                return ExecutorError(f"Dask gave up on a task after its workers died "
                                     f"({exc}); {_RESUME}")
            return exc

        outer = _running()
        self._executor.submit(fn, *args, **kwargs).add_done_callback(
            lambda f: _deliver(outer, f, translate))
        return outer

    def close(self) -> None:
        self._executor.shutdown(wait=False)
        self.client.close()


def make_executor(workers: int | None = None, scheduler: str | None = None) -> _Executor:
    """The Dask cluster at ``scheduler`` if given, else ``workers`` local processes
    (default: one per core; 1 runs inline)."""
    workers = _check_workers(workers)     # a bad --workers is an error even with Dask
    if scheduler:
        return DaskExecutor(scheduler)
    return InlineExecutor() if workers == 1 else PoolExecutor(workers)
