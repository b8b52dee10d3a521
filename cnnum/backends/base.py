"""The one interface every chip model implements.

A backend is a chip instance: it loads templates (checking and converting them to the
chip's precision), runs transients on arrays, and reports the chip time of what it did.
Users reach backends through ``chip=`` (see :func:`cnnum.backends.get`), never directly.

Everything other packages read from a backend is declared here, with the default a bare
model has (``profile``, ``dtype``, ``auto_io``, ``coefficient_format``,
``network_simulator``, ``controller_chain``, ``chip_time``): a subclass overrides what it
does differently, and nobody outside this package needs ``hasattr`` to find out what a
chip can do.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..chips import Profile, Resources, Timing
from ..result import RunResult
from ..signals import prepare
from ..template import Template

METHODS = ("euler", "rk4")


class Backend(ABC):
    """Base class of the chip models. Subclasses implement :meth:`_run`."""

    #: registry name of the backend kind ('ideal', 'fixed', 'analog')
    kind: str = ""
    #: the chip profile this instance was built from (None: a bare model)
    profile: Profile | None = None
    #: the float type the model computes in (results are float64 whatever it is)
    dtype = np.float64
    #: True: :meth:`run` takes ``u``/``x0`` in through the chip's DAC (:meth:`io_in`) and
    #: gives the output out through its ADC (:meth:`io_out`), as ``cnnum.apply`` wants.
    #: The CNN-UM machine keeps values on chip between operations: it sets False and calls
    #: ``io_in``/``io_out`` itself. Models without converters ignore it.
    auto_io: bool = True

    def __init__(self, name: str = "ideal", seed: int = 0, resources: Resources | None = None,
                 timing: Timing | None = None):
        self.name = name
        self.seed = seed
        self.resources = resources or Resources()
        self.timing = timing or Timing()

    @property
    def default_dt(self) -> float:
        return 0.1

    @property
    def controller_step(self) -> float | None:
        """The network step (tau) this chip gives a continuous-time controller: None on
        the ideal model (the controller's own or the default step, a numerical choice);
        an emulated-digital chip's h (part of what it computes); an analog chip's
        sub-step (a simulation setting: the array integrates continuously)."""
        return None

    @property
    def coefficient_format(self) -> tuple[str, int]:
        """How an image assembled for this chip codes template coefficients: ('f64', 0),
        float64 bit patterns; ('q32', F), 32-bit integers with F fraction bits."""
        return "f64", 0

    def load(self, template: Template) -> Template:
        """Check a template against the chip and return what the chip will actually run."""
        return template

    def run(self, template: Template, u=None, x0=None, *, t_end: float | None = None,
            dt: float | None = None, method: str = "euler", tol: float | None = None,
            shape=None, chip_time_limit: float | None = None, frozen=None) -> RunResult:
        """Run one transient of ``template``; see :func:`cnnum.run` for the arguments.

        ``chip_time_limit`` (chip seconds): stop the transient after the last step that
        fits; a transient it stops has ``counters["budget_stop"] = (steps done, steps
        planned)``. Where the whole transient fits, the run is exactly the run without it.
        ``frozen``: a boolean mask of the cells that keep their initial state (the
        fixed-state mask; see :meth:`_run_frozen`)."""
        from ..errors import InputError

        if method not in METHODS:
            raise InputError(f"unknown integration method {method!r}; allowed: "
                             + ", ".join(METHODS), field="method")
        loaded = self.load(template)
        u_arr, x0_arr = prepare(loaded, u, x0, shape)
        if t_end is None:
            t_end = loaded.time.for_shape(x0_arr.shape)
        if not (np.isfinite(t_end) and t_end > 0):
            raise InputError(f"run time must be a positive number of tau, got {t_end}",
                             field="t_end")
        if tol is not None and not (np.isfinite(tol) and tol > 0):
            raise InputError(f"settling tolerance must be a positive number, got {tol}",
                             field="tol")
        dt = self.default_dt if dt is None else float(dt)
        planned, step = self.plan_steps(float(t_end), dt)
        cap = (None if chip_time_limit is None
               else self.steps_within(chip_time_limit, step, x0_arr.size))
        if frozen is not None:
            result = self._run_frozen(loaded, u_arr, x0_arr, float(t_end), dt, method, tol,
                                      np.asarray(frozen, dtype=bool), cap)
        elif cap is None or cap >= planned:
            result = self._run(loaded, u_arr, x0_arr, float(t_end), dt, method, tol)
        else:
            result = self._run(loaded, u_arr, x0_arr, float(t_end), dt, method, tol,
                               max_steps=cap)
            if result.steps >= cap and not result.settled:
                result.counters["budget_stop"] = (result.steps, planned)
        result.chip_time = self.chip_time(result)
        return result

    def _run_frozen(self, template, u, x0, t_end, dt, method, tol, frozen, cap) -> RunResult:
        """A transient in which the cells of ``frozen`` keep x0 (their output still feeds
        their neighbours): the chip's own step, one at a time, with the frozen cells' state
        put back after each. Settling (``tol``) is max |change of x| / step over the free
        cells; each step is a run of its own for the chip's noise stream."""
        from ..errors import InputError

        if frozen.shape != x0.shape:
            raise InputError(f"fixed-state mask {frozen.shape} for an array of {x0.shape}")
        planned, step = self.plan_steps(t_end, dt)
        limit = planned if cap is None else min(planned, cap)
        io, self.auto_io = self.auto_io, False   # values cross the DAC once, not per step
        try:
            if io:
                u, x0 = self.io_in(u), self.io_in(x0)
            x, done, rate, counters = self._frozen_steps(template, u, x0, t_end, dt, method,
                                                         tol, frozen, limit, step)
        finally:
            self.auto_io = io
        output = np.clip(x, -1.0, 1.0)
        if io:
            output = self.io_out(output)
        settled = None if tol is None else bool(rate < tol)
        if cap is not None and done >= cap and done < planned and not settled:
            counters["budget_stop"] = (done, planned)
        return RunResult(output=output, state=x, time=done * step, steps=done, dt=step,
                         method=method, settled=settled,
                         settle_time=done * step if settled else None, max_rate=rate,
                         chip=self.name, counters=counters)

    def _frozen_steps(self, template, u, x0, t_end, dt, method, tol, frozen, limit, step):
        free, held = ~frozen, x0[frozen]
        x, done, rate = x0.copy(), 0, float("inf")
        counters: dict = {}
        while done < limit:
            last = self._run(template, u, x, t_end, dt, method, None, max_steps=1)
            new = np.array(last.state, dtype=float)
            new[frozen] = held
            rate = float(np.abs(new - x)[free].max()) / step if free.any() else 0.0
            x, done = new, done + 1
            for key, value in last.counters.items():   # saturation counts add up
                counters[key] = (counters.get(key, 0) + value
                                 if key.endswith("saturations") else value)
            if tol is not None and rate < tol:
                break
        return x, done, rate, counters

    def plan_steps(self, t_end: float, dt: float) -> tuple[int, float]:
        """``(steps, step)`` a transient of ``t_end`` tau at ``dt`` takes on this chip."""
        return max(1, int(round(t_end / dt))), dt

    def step_cost(self, step: float, cells: int) -> float:
        """Chip seconds of one step of a transient (as :meth:`chip_time` prices it)."""
        return self.timing.transient(step)

    def steps_within(self, seconds: float, step: float, cells: int) -> int | None:
        """How many steps fit ``seconds`` of chip time (at least one; None: steps cost
        nothing on this chip, so no budget can bound them)."""
        cost = self.step_cost(step, cells)
        if not cost > 0:
            return None
        return max(1, int(max(seconds, 0.0) // cost))

    #: how network runs are integrated ('euler'; the ideal v2 chip: 'rk4')
    network_method = "euler"

    def network_simulator(self, network, shape, dt: float):
        """The machine's network slot (LOADN) for ``network`` on an array of ``shape`` at
        step ``dt``, or None: the machine then uses its general slot
        (:mod:`cnnum.machine.networks`). Chips override this with a faster model of the
        same arithmetic, and may decline a network by returning None."""
        return None

    def controller_chain(self, slot, shape, in_layer: int, out_layers) -> object | None:
        """A fused form of a control tick on network ``slot`` (the inner slot this
        backend's :meth:`network_simulator` made), for the machine's tick plan
        (:mod:`cnnum.machine.plan`), or None: the machine runs the instructions one by one.
        The chain's ``tick(values, t_write, t_read, times, steps, dt)`` is IN (``io_in``,
        ``store`` at chip time ``t_write``), NIN (``recall`` at ``t_read``, ``set_input``
        of ``in_layer``), NRUN (the slot's ``advance(steps, dt)``), then per layer of
        ``out_layers`` with its ``(t_write, t_read)`` of ``times`` NOUT (``output``,
        ``store``) and OUT (``recall``, ``io_out``); it returns the LAM IN wrote, the
        LAMs the NOUTs wrote and the output vectors. It must compute exactly what those
        methods compute, draws and counters included."""
        return None

    # --- memories and I/O: how values are kept and moved on this chip -----------------
    # The CNN-UM machine stores every local analog memory (LAM) write through these, so a
    # chip can quantise (fixed point), or add write error and retention decay (analog).

    def store(self, values: np.ndarray, now: float) -> object:
        """Write ``values`` into a local analog memory at chip time ``now`` (seconds);
        returns what the memory holds (opaque to the caller)."""
        return np.array(values, dtype=float)

    def recall(self, stored: object, now: float) -> np.ndarray:
        """Read a local analog memory written by :meth:`store` at chip time ``now``."""
        return np.array(stored, dtype=float)

    def io_in(self, values: np.ndarray) -> np.ndarray:
        """A picture or sensor vector entering the array (the chip's DAC)."""
        return np.asarray(values, dtype=float)

    def io_out(self, values: np.ndarray) -> np.ndarray:
        """An array leaving the chip (its ADC)."""
        return np.asarray(values, dtype=float)

    def compare(self, values: np.ndarray, level: float = 0.0) -> np.ndarray:
        """Binary read-out of an analog picture: True where values > level (an analog
        chip's comparators add their offsets)."""
        return np.asarray(values, dtype=float) > level

    def chip_time(self, result: RunResult) -> float:
        """Seconds the chip needs for a transient like ``result``."""
        return self.timing.transient(result.time)

    @abstractmethod
    def _run(self, template: Template, u: np.ndarray, x0: np.ndarray, t_end: float,
             dt: float, method: str, tol: float | None, max_steps: int | None = None
             ) -> RunResult:
        """Run with validated float64 arrays: the steps of :meth:`plan_steps`, or the first
        ``max_steps`` of them (the same arithmetic: a prefix of the whole run)."""

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r} seed={self.seed}>"
