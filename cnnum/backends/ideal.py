"""The ideal model: exact template values, float64 (or float32) arithmetic."""

from __future__ import annotations

import numpy as np

from ..dtypes import DTYPES
from ..errors import InputError
from ..kernels import layered, planar
from ..kernels.banding import MIN_PARALLEL_CELLS
from ..kernels.config import threads
from ..result import RunResult
from ..stability import check_dt
from ..template import Template
from .base import Backend


def padded(a: np.ndarray, r: int, boundary, dtype, saturate: bool) -> np.ndarray:
    """``a`` in an r-wide frame filled by the boundary rule."""
    p = np.empty((a.shape[0] + 2 * r, a.shape[1] + 2 * r), dtype=dtype)
    planar.set_interior(p, a.astype(dtype, copy=False), r, saturate)
    planar.fill_frame(p, r, boundary.code, dtype(boundary.value))
    return p


class IdealBackend(Backend):
    kind = "ideal"

    def __init__(self, name: str = "ideal", seed: int = 0, dtype: str = "float64"):
        super().__init__(name, seed)
        if dtype not in DTYPES:
            raise InputError(f"unknown dtype {dtype!r}; allowed: float64, float32", field="dtype")
        self.dtype = DTYPES[dtype]

    def network_simulator(self, network, shape, dt):
        """Small float64 networks on the robot's own kernel, so a compiled controller
        matches the direct one bit for bit; others on cnnum.network (:mod:`.ideal_network`)."""
        from .ideal_network import ideal_network_slot

        return ideal_network_slot(self, network, shape, dt)

    def _prepared(self, template: Template, u, x0, dt, method):
        """What every step of a run uses: the state, g = B (*) u + z (computed once per
        run) and the kernel's settings."""
        check_dt(template.A, dt, method, f"template {template.name}")
        ft = self.dtype
        r = template.radius
        fsr = template.model == "fsr"
        g = np.empty(x0.shape, dtype=ft)
        # The same sums either way; the threaded one only on pictures the kernels split
        # and where threads are to be had (under kernels.config.one_thread it is neither
        # run nor compiled).
        split = x0.size >= MIN_PARALLEL_CELLS and threads() > 1
        correlate = planar.correlate_into if split else planar.correlate_into_serial
        correlate(g, padded(u, r, template.boundary, ft, False), template.B.astype(ft), r,
                  False)
        g += np.asarray(template.z, dtype=ft)
        x = (np.clip(x0, -1, 1) if fsr else x0).astype(ft)
        return x, g, template.A.astype(ft), fsr, ft

    def _frozen_steps(self, template, u, x0, t_end, dt, method, tol, frozen, limit, step):
        """The base class's masked steps (one Euler step of the kernel at a time, frozen
        cells put back), with the input term computed once instead of once per step."""
        if method != "euler":
            return super()._frozen_steps(template, u, x0, t_end, dt, method, tol, frozen,
                                         limit, step)
        x, g, A, fsr, ft = self._prepared(template, u, x0, dt, method)
        kind, value = template.boundary.code, ft(template.boundary.value)
        free, held = ~frozen, x0[frozen]
        done, rate = 0, float("inf")
        state = x0.copy()
        while done < limit:
            planar.euler_run(x, g, A, ft(dt), 1, fsr, kind, value, 0.0)
            new = x.astype(np.float64)
            new[frozen] = held
            rate = float(np.abs(new - state)[free].max()) / step if free.any() else 0.0
            state, done = new, done + 1
            x = (np.clip(state, -1, 1) if fsr else state).astype(ft)
            if tol is not None and rate < tol:
                break
        return state, done, rate, {}

    def _run(self, template: Template, u, x0, t_end, dt, method, tol,
             max_steps=None) -> RunResult:
        nsteps = self.plan_steps(t_end, dt)[0]
        if max_steps is not None:
            nsteps = min(nsteps, max_steps)
        x, g, A, fsr, ft = self._prepared(template, u, x0, dt, method)
        r = template.radius
        kind, value = template.boundary.code, ft(template.boundary.value)
        tolerance = 0.0 if tol is None else float(tol)
        if method == "euler":
            done, rate = planar.euler_run(x, g, A, ft(dt), nsteps, fsr, kind, value, tolerance)
        else:
            ypad = padded(x, r, template.boundary, ft, True)
            X, Y = x[None].copy(), ypad[None].copy()
            done, rate = layered.run(
                X, Y, g[None], A[None], np.zeros(1, np.int64), np.zeros(1, np.int64), r,
                np.array([fsr]), np.array([kind], np.int64), np.array([value], dtype=ft),
                np.zeros(0, np.int64), ft(dt), nsteps, layered.RK4, tolerance, x.size >= 64 * 64)
            x, ypad = X[0], Y[0]
        settled = None if tol is None else bool(rate < tol)
        output = np.clip(x, -1.0, 1.0).astype(np.float64)
        return RunResult(output=output, state=x.astype(np.float64), time=done * dt, steps=done,
                         dt=dt, method=method, settled=settled,
                         settle_time=done * dt if settled else None, max_rate=float(rate),
                         chip=self.name)
