"""What an image records about its target chip: name, profile version, coefficient precision.

Coded against the Backend interface only: the profile's version (1 for a bare model) and
the backend's declared ``coefficient_format``.
"""

from __future__ import annotations

import numpy as np

from .. import backends
from ..errors import ProfileError

Q32_LIMIT = 2 ** 31


def backend_for(chip, seed: int = 0):
    return backends.get(chip if chip is not None else "ideal", seed=seed)


def version(backend) -> int:
    v = None if backend.profile is None else backend.profile.version
    return int(v) if isinstance(v, int) and 0 <= v < 65536 else 1


def coefficient_format(backend) -> tuple[str, int]:
    """('f64', 0) for float chips; ('q32', fraction bits) for fixed-point chips."""
    fmt, frac = backend.coefficient_format
    if fmt != "q32" or not isinstance(frac, int) or not 0 <= frac <= 30:
        return "f64", 0
    return "q32", frac


def quantise(template, frac: int):
    """The template with A, B, z and the boundary value on the 2^-frac grid."""
    scale = float(1 << frac)

    def q(v):
        v = np.asarray(v, dtype=float)
        if np.any(np.abs(v) * scale >= Q32_LIMIT):
            raise ProfileError(f"template {template.name}: a coefficient does not fit 32-bit "
                               f"codes with {frac} fraction bits")
        return np.rint(v * scale) / scale

    boundary = template.boundary
    return template.replace(A=q(template.A), B=q(template.B), z=float(q(template.z)),
                            boundary=type(boundary)(boundary.kind, float(q(boundary.value))))
