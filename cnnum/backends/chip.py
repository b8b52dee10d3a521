"""What every profile-backed chip model shares: its profile, limits checks and chip time
(transient plus iteration cost). The I/O switch ``auto_io`` is declared on
:class:`~cnnum.backends.base.Backend`.
"""

from __future__ import annotations

import numpy as np

from ..chips import Profile
from ..errors import InputError, TemplateError
from ..result import RunResult
from ..template import Template
from .base import Backend
from .ideal import IdealBackend


class ChipMixin:
    """Mixed into a :class:`Backend` subclass built from a :class:`Profile`."""

    profile: Profile

    def _init_profile(self, profile: Profile) -> None:
        self.profile = profile
        self.resources = profile.resources
        self.timing = profile.timing

    def check_template(self, template: Template) -> None:
        """Radius and boundary against the chip's resources (coefficients: per backend)."""
        res = self.resources
        if template.radius > res.radius:
            raise TemplateError(f"template {template.name} has radius {template.radius}; chip "
                                f"{self.name} supports radius <= {res.radius}", field="A")
        if template.boundary.kind not in res.boundaries:
            raise TemplateError(f"template {template.name}: chip {self.name} does not support "
                                f"the {template.boundary.kind} boundary; supported: "
                                f"{', '.join(res.boundaries)}", field="boundary")

    def check_shape(self, shape) -> None:
        """A picture larger than the array is an error (tiling is not modelled)."""
        limit = self.resources.array_shape
        if limit is not None and (shape[0] > limit[0] or shape[1] > limit[1]):
            raise InputError(f"picture of {shape[0]}x{shape[1]} cells does not fit chip "
                             f"{self.name}'s {limit[0]}x{limit[1]} array (tiling is not "
                             "supported)", field="u")

    def chip_time(self, result: RunResult) -> float:
        """Transient time (tau_s per tau) plus iteration time (cell_step_s per cell-step)."""
        return (self.timing.transient(result.time)
                + self.timing.iterations(result.steps, int(np.size(result.output))))

    def step_cost(self, step: float, cells: int) -> float:
        return self.timing.transient(step) + self.timing.iterations(1, cells)


class ProfiledIdealBackend(ChipMixin, IdealBackend):
    """The ideal model carrying a profile (resources, zero-cost timing)."""

    def __init__(self, profile: Profile, seed: int = 0):
        IdealBackend.__init__(self, profile.name, seed, profile.params["dtype"])
        self._init_profile(profile)
        self.network_method = profile.params.get("network_method", "euler")

    def load(self, template: Template) -> Template:
        self.check_template(template)
        return template

    def _run(self, template, u, x0, t_end, dt, method, tol, max_steps=None) -> RunResult:
        self.check_shape(x0.shape)
        return IdealBackend._run(self, template, u, x0, t_end, dt, method, tol, max_steps)


def require_euler(backend: Backend, method: str) -> None:
    if method != "euler":
        raise InputError(f"chip {backend.name} integrates with its own update rule (Euler "
                         f"steps); method={method!r} is only available on the ideal chip",
                         field="method")


def padded(a: np.ndarray, r: int, boundary, fixed_value) -> np.ndarray:
    """``a`` framed by the boundary rule (numpy; used once per run, not per step)."""
    if boundary.kind == "fixed":
        return np.pad(a, r, mode="constant", constant_values=fixed_value)
    return np.pad(a, r, mode="edge" if boundary.kind == "zero-flux" else "wrap")
