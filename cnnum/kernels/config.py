"""Numba settings, decided once for every kernel.

- ``cache=True``: compile cost is a user-visible cost, so compiled kernels persist on disk.
- ``fastmath`` stays off: results must not depend on reassociation, and the fixed-point
  kernels must be bit-exact.
- ``CNNUM_PARALLEL=0`` in the environment makes the parallel kernels use one thread
  (useful when an outer process pool already uses every core). It changes how many
  threads run, never how a kernel is compiled: numba's on-disk cache does not key on the
  ``parallel`` option, so a serial build cached by one process would be loaded by every
  later one.
- Compiling is the first run's cost (a minute for the demo, most of it in the parallel
  launchers): a kernel loop is compiled once per launcher (:func:`twin` with ``bind``) and
  Python picks the one a run needs, so a run compiles only what it runs;
  :func:`one_thread` keeps small work off the parallel builds altogether. Every compile
  is timed (:func:`compile_seconds`) and, from the command line, said on stderr.
- Processes that compile into one cache at once (a first run's background warm-up,
  cnnum.warmup; a process pool's workers) save one function's entries at a time: a lock
  file per function beside numba's index (see "Two processes compiling into one cache").
- numba checks a cached function against its own file only, so after an edit to a
  function it calls from another file (a ``git pull`` in a checkout) the caller would
  load its old machine code; :func:`clear_stale_caches` drops every kernel's cache files
  when any kernel source changes.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import numba
from numba.core import event

from .. import progress

# OpenMP worker threads spin-wait for the next parallel region. GOMP's default spin
# (300000) lasts milliseconds, and on a shared machine the spinning threads take the cores
# from the threads that have work (measured here: 10x slower launches under load). Too
# short a spin (100) lets a worker fall asleep between two k-step launches, and waking a
# sleeping virtual CPU costs more than a step (measured: 2.4 instead of 3.6 G
# cell-steps/s at 256x256). 30000 keeps the worker awake across the microseconds between
# launches. Takes effect if set before the OpenMP runtime loads (at the first parallel
# launch, not at import); an explicit setting wins.
os.environ.setdefault("GOMP_SPINCOUNT", "30000")

PARALLEL = os.environ.get("CNNUM_PARALLEL", "1") != "0"


def clear_stale_caches(sources: Path, cache: Path) -> bool:
    """Delete numba's cache files in ``cache`` unless they were compiled from the ``*.py``
    files of ``sources`` as they are now (their names and bytes, hashed into a stamp file
    beside them). numba invalidates a function's entry when its own file changes, not when
    a callee's does: kernels call each other across files, and a stale entry would run the
    old arithmetic silently. Returns whether it cleared. A cache it cannot write (a
    read-only install) is left alone.

    Processes starting together (a pool's workers) check under one lock, and the stamp is
    written before this process compiles anything: a second process finds it and keeps the
    first one's new entries."""
    digest = hashlib.sha256()
    for path in sorted(sources.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    stamp = cache / "cnnum-sources.sha256"
    try:
        if stamp.read_text() == digest.hexdigest():
            return False                        # the usual case: no lock needed
    except OSError:
        pass
    try:
        cache.mkdir(parents=True, exist_ok=True)
        with open(cache / "cnnum-sources.lock", "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                if stamp.read_text() == digest.hexdigest():
                    return False                # another process stamped it meanwhile
            except OSError:
                pass
            stale = list(cache.glob("*.nbi")) + list(cache.glob("*.nbc"))
            for f in stale:
                f.unlink(missing_ok=True)
            part = cache / f"{stamp.name}.{os.getpid()}"
            part.write_text(digest.hexdigest())
            os.replace(part, stamp)
    except OSError:
        return False
    return bool(stale)


def kernel_cache_dir(sources: Path) -> Path:
    """Where numba keeps the cache files of the functions defined in ``sources``: beside
    them, or under ``NUMBA_CACHE_DIR`` where the user set one (numba's own sub-path)."""
    from numba.core import caching
    from numba.core import config as numba_config

    if numba_config.CACHE_DIR:
        try:
            sub = caching._CacheLocator.get_suitable_cache_subpath(str(sources / "x.py"))
            return Path(numba_config.CACHE_DIR) / sub
        except AttributeError:     # another numba: its beside-the-source default then
            pass
    return sources / "__pycache__"


clear_stale_caches(Path(__file__).parent, kernel_cache_dir(Path(__file__).parent))


# Boundary kinds as small integers for the kernels (mirrors cnnum.boundary).
FIXED = 0
ZERO_FLUX = 1
PERIODIC = 2


def jit(**options):
    """``numba.njit`` with the project's settings; ``options`` override them."""
    settings = {"cache": True, "nogil": True, "fastmath": False}
    settings.update(options)
    return numba.njit(**settings)


def twin(fn, tag: str, **bind):
    """A copy of the Python function ``fn`` under another name, to compile a second variant.

    numba names a function's cache files after its qualified name and line, and does not
    key them on options such as ``parallel``: compiling one function twice (a serial and a
    parallel build) would let whichever was cached first stand in for both. A renamed
    copy gets cache files of its own.

    ``bind``: global names the copy sees bound to other objects (``_launch=serial_launch``),
    so that a loop calls one launcher, chosen in Python, and only that one is compiled
    (numba compiles every callee a function names, whichever branch runs).
    """
    import types

    name = f"{fn.__name__}_{tag}"
    code = fn.__code__.replace(co_name=name, co_qualname=f"{fn.__qualname__}_{tag}")
    unknown = set(bind) - set(fn.__code__.co_names)
    if unknown:
        raise ValueError(f"twin: {fn.__name__} names no global {sorted(unknown)}")
    scope = {**fn.__globals__, **bind} if bind else fn.__globals__
    copy = types.FunctionType(code, scope, name, fn.__defaults__, fn.__closure__)
    copy.__qualname__ = code.co_qualname
    copy.__module__ = fn.__module__
    return copy


def pjit(**options):
    """Like :func:`jit` for kernels that use ``prange`` (always compiled parallel)."""
    return jit(parallel=True, **options)


# How long a verdict of free_threads stands (seconds). A look at /proc costs tens of
# microseconds, more when the machine looks busy (benchmarks/bench_guard.py prints it),
# and every run asked; the load does not change that fast, and a stale verdict costs
# speed only.
GUARD_SECONDS = 0.05


def free_threads(threads: int, counts=None) -> int:
    """How many of ``threads`` are worth using for a parallel launch right now.

    A launch ends when its slowest thread does: when other processes keep the cores busy,
    a descheduled thread stalls the launch for a whole time slice, and one thread is
    faster (measured here: 0.07 G cell-steps/s on two threads against 1.8 on one). Counts
    the runnable tasks of the machine (/proc/loadavg) less this process's own: our OpenMP
    workers spin between launches and are runnable, and counting them as other processes
    made a loop of launches run on one thread on an idle machine (issue 14). Results
    never depend on this, only speed. A verdict is reused for GUARD_SECONDS
    (:class:`LoadGuard`). ``CNNUM_LOAD_CHECK=0`` turns the check off. ``counts``:
    (runnable tasks, ours, cpus) instead of reading them (tests; never kept).
    """
    if os.environ.get("CNNUM_LOAD_CHECK", "1") == "0":
        return threads
    if counts is not None:
        running, own, cpus = counts
        return _verdict(threads, running, lambda: own, cpus)
    return _GUARD(threads)


def _verdict(threads: int, running: int, own, cpus: int) -> int:
    """The threads a launch takes with ``running`` runnable tasks on ``cpus``; ``own()``
    (our runnable threads) is asked only when the machine looks busy."""
    if threads_to_use(threads, cpus, running - 1) < threads:
        # busy, or only our own threads are: ask which (a few /proc reads more)
        return threads_to_use(threads, cpus, running - own())
    return threads


class LoadGuard:
    """free_threads' verdicts from the machine's counts, each kept for ``seconds``
    (``clock``, ``running``, ``own``, ``cpus``: where the time and the counts come
    from)."""

    def __init__(self, seconds=GUARD_SECONDS, clock=time.monotonic, running=None,
                 own=None, cpus=None):
        self.seconds, self.clock = seconds, clock
        self.running = running or running_tasks
        self.own = own or own_running_tasks
        self.cpus = cpus or (lambda: len(os.sched_getaffinity(0)))
        self.kept: dict[int, tuple[float, int]] = {}   # threads -> (valid until, verdict)

    def __call__(self, threads: int) -> int:
        now = self.clock()
        kept = self.kept.get(threads)
        if kept is not None and now < kept[0]:
            return kept[1]
        try:
            verdict = _verdict(threads, self.running(), self.own, self.cpus())
        except (OSError, ValueError, IndexError, AttributeError):
            verdict = threads
        self.kept[threads] = (now + self.seconds, verdict)
        return verdict


def threads_to_use(threads: int, cpus: int, others: int) -> int:
    """The threads a launch takes with ``others`` runnable tasks of other processes."""
    return max(1, min(threads, cpus - max(others, 0)))


def running_tasks() -> int:
    """Runnable tasks of the whole machine now (the 4th field of /proc/loadavg)."""
    with open("/proc/loadavg") as f:
        return int(f.read().split()[3].split("/")[0])


def own_running_tasks() -> int:
    """Runnable threads of this process (state R in /proc/self/task/*/stat), the caller
    included."""
    n = 0
    for task in os.scandir("/proc/self/task"):
        try:
            with open(f"/proc/self/task/{task.name}/stat", "rb") as f:
                stat = f.read()
        except OSError:            # a thread that ended meanwhile
            continue
        n += stat[stat.rindex(b")") + 2:stat.rindex(b")") + 3] == b"R"
    return max(n, 1)


_GUARD = LoadGuard(running=lambda: running_tasks(), own=lambda: own_running_tasks())


def threads() -> int:
    """Threads a parallel kernel may use now (1 when CNNUM_PARALLEL=0 or under load)."""
    return free_threads(numba.get_num_threads()) if PARALLEL else 1


@contextmanager
def one_thread():
    """Inside the block the kernels plan for one thread, so no parallel kernel runs, and
    none is compiled (a parallel build compiles several times slower than a serial one).
    For work on small arrays, where a second thread saves less than its compile costs."""
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(before)


# ---------------------------------------------------------------------------------------
# Compiling, seen from outside. A kernel's first call compiles it (seconds); numba caches
# the machine code on disk, so a later process loads it instead. numba reports each
# compile as an event; one that starts while none is running is one kernel as its caller
# sees it (its callees compile inside it). The command line asks for a word on stderr
# each time (progress.announce_compiles); the time is kept either way.

COMPILE_NOTICE = "compiling kernels, first run only (numba caches them on disk)"


class _CompileWatch(event.Listener):
    def __init__(self):
        self.depth = 0
        self.started = 0.0
        self.total = 0.0
        self.kernels = 0
        self.noticed = False
        self.hooks: list = []

    def on_start(self, ev):
        if self.depth == 0:
            self.started = time.perf_counter()
            hooks, self.hooks = self.hooks, []
            for hook in hooks:
                try:
                    hook()
                except Exception:  # noqa: BLE001 - a hook must not break the compile
                    pass
            if progress.announcing_compiles() and not self.noticed:
                self.noticed = True
                _say(f"cnnum: {COMPILE_NOTICE} ...")
        self.depth += 1

    def on_end(self, ev):
        self.depth -= 1
        if self.depth:
            return
        took = time.perf_counter() - self.started
        self.total += took
        self.kernels += 1
        if progress.announcing_compiles():
            fn = ev.data["dispatcher"].py_func
            name = f"{fn.__module__.rpartition('.')[2]}.{fn.__name__.lstrip('_')}"
            _say(f"cnnum:   kernel {self.kernels} compiled, {name} in {took:.1f} s "
                 f"({self.total:.0f} s so far)")


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


_WATCH = _CompileWatch()
event.register("numba:compile", _WATCH)


def compile_seconds() -> float:
    """Seconds this process has spent compiling kernels so far (to leave out of the
    host times a caller reports)."""
    return _WATCH.total


def on_next_compile(hook) -> None:
    """Call ``hook()`` once, when this process next starts compiling a kernel (never, if
    everything it runs is in the on-disk cache already). It runs inside numba's compile:
    it must be quick and compile nothing."""
    _WATCH.hooks.append(hook)


# ---------------------------------------------------------------------------------------
# Two processes compiling into one cache (a background warm-up, a process pool's workers
# on a first run). numba writes each cache file atomically (a temporary file, then a
# rename), but it saves a new entry by reading the function's index, adding the entry
# and writing the index back, then the entry's data file, under a name picked from the
# index it read: two processes saving two signatures of one function at once can lose an
# entry, or leave an index that names the other's data file as its own (numba does not
# check: the wrong machine code would be loaded). So a process holds a lock per cached
# function (a file next to its index) from the start of that function's compile until
# its entry is saved, and saves of one function come one at a time. Locks are taken in
# call order (a function before its callees, which compile inside it) and a callee's lock
# is let go as soon as it is saved, so a process waits only while holding the locks of
# the functions it is in the middle of compiling: two processes waiting on each other
# would need a function that calls itself through its callees. (Loading needs no lock:
# each file is replaced whole.)

LOCK_WAIT_S = 600.0     # past this, compile without the lock (a stuck holder)


class _SaveLocks(event.Listener):
    """On "numba:compile": lock the function's index; on its end, mark it saved-soon."""

    def __init__(self):
        self.held: dict = {}                 # lock path -> [fd, times taken]
        self.local = threading.local()       # per thread: compiling (a stack), ended

    def _mine(self):
        if not hasattr(self.local, "stack"):
            self.local.stack, self.local.ended, self.local.depth = [], [], 0
        return self.local

    def on_start(self, ev):
        mine = self._mine()
        self.release_ended()        # saved by now: their compile returned before this one
        path = _lock_path(ev.data.get("dispatcher"))
        if path is not None and not self._take(path):
            path = None
        mine.stack.append(path)

    def on_end(self, ev):
        mine = self._mine()
        self.release_ended()        # this function's callees, saved before it ended
        path = mine.stack.pop()
        if path is not None:
            mine.ended.append(path)     # its own save comes after this event

    def release_ended(self) -> None:
        mine = self._mine()
        while mine.ended:
            self._give(mine.ended.pop())

    def _take(self, path: str) -> bool:
        if path in self.held:            # one function twice in one tree: ours already
            self.held[path][1] += 1
            return True
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError:
            return False
        deadline = time.monotonic() + LOCK_WAIT_S
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    os.close(fd)
                    return False
                time.sleep(0.01)
            except OSError:              # a file system without locks
                os.close(fd)
                return False
        self.held[path] = [fd, 1]
        return True

    def _give(self, path: str) -> None:
        entry = self.held[path]
        entry[1] -= 1
        if entry[1] == 0:
            del self.held[path]
            os.close(entry[0])           # closing lets the lock go


class _CompilerLockDepth(event.Listener):
    """The outermost release of numba's compiler lock comes after the last save of a
    compile: every lock still held for saving can go then."""

    def __init__(self, locks: _SaveLocks):
        self.locks = locks

    def on_start(self, ev):
        self.locks._mine().depth += 1

    def on_end(self, ev):
        mine = self.locks._mine()
        mine.depth -= 1
        if mine.depth == 0:
            self.locks.release_ended()


def _lock_path(dispatcher) -> str | None:
    """The lock file of a cached function (None: not cached on disk)."""
    index = getattr(getattr(getattr(dispatcher, "_cache", None), "_cache_file", None),
                    "_index_path", None)
    return f"{index}.lock" if isinstance(index, str) else None


def save_locks_held() -> int:
    """How many functions' cache locks this process holds now (tests)."""
    return len(_LOCKS.held)


_LOCKS = _SaveLocks()
event.register("numba:compile", _LOCKS)
event.register("numba:compiler_lock", _CompilerLockDepth(_LOCKS))
