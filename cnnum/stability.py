"""Is an integration step stable for a template?

Forward Euler and RK4 applied to a linear system dx/dt = lambda x grow only if
|R(dt * lambda)| > 1, with R(s) = 1 + s (Euler) or the degree-4 Taylor polynomial (RK4).
A CNN is piecewise linear: where outputs are saturated, lambda = -1; in the linear region
the spectrum of  -x + A (*) x  is  lambda(w) = -1 + sum_kl A_kl exp(i (k w1 + l w2))
over spatial frequencies w. Modes with Re(lambda) >= 0 grow in the true dynamics too (that
is how bistable templates decide), so only decaying modes that the integrator would
amplify count as numerical instability. Weakly damped oscillatory modes are amplified a
little by any explicit step; those are tolerated while the spurious growth rate
(numerical rate minus true rate) stays below ``SPURIOUS_RATE`` per tau, so that only
steps that make a decaying mode blow up are refused.
"""

from __future__ import annotations

import functools

import numpy as np

from .errors import StabilityError

_GRID = 32
SPURIOUS_RATE = 0.5


def amplification(s: np.ndarray, method: str) -> np.ndarray:
    if method == "euler":
        return 1 + s
    if method == "rk4":
        return 1 + s + s**2 / 2 + s**3 / 6 + s**4 / 24
    raise ValueError(method)


def spectrum(A: np.ndarray) -> np.ndarray:
    """Eigenvalues of the linearised CNN (-1 + A's symbol) on a grid of frequencies."""
    r = A.shape[0] // 2
    w = np.linspace(-np.pi, np.pi, _GRID, endpoint=False)
    w1, w2 = np.meshgrid(w, w, indexing="ij")
    symbol = np.zeros_like(w1, dtype=complex)
    for k in range(-r, r + 1):
        for l in range(-r, r + 1):
            symbol += A[k + r, l + r] * np.exp(1j * (k * w1 + l * w2))
    return np.concatenate([[-1.0 + 0j], (-1 + symbol).ravel()])


def max_stable_dt(A: np.ndarray, method: str = "euler") -> float:
    """The largest dt (to 1%) at which no decaying mode is amplified."""
    lam = spectrum(A)
    lam = lam[lam.real < -1e-12]
    lo, hi = 0.0, 8.0
    if not _unstable(lam, hi, method):
        return hi
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if _unstable(lam, mid, method):
            hi = mid
        else:
            lo = mid
    return lo


def _unstable(lam, dt, method) -> bool:
    gain = np.abs(amplification(dt * lam, method))
    growing = gain > 1 + 1e-9
    if not np.any(growing):
        return False
    rate = np.log(gain[growing]) / dt
    return bool(np.any(rate - lam.real[growing] > SPURIOUS_RATE))


def check_dt(A: np.ndarray, dt: float, method: str, what: str = "template") -> None:
    """Raise :class:`StabilityError` if ``dt`` would make ``method`` diverge for ``A``."""
    if not (np.isfinite(dt) and dt > 0):
        raise StabilityError(f"dt must be a positive number, got {dt}", field="dt")
    A = np.asarray(A, dtype=float)
    if _diverges(A.shape, A.tobytes(), float(dt), method):
        limit = max_stable_dt(A, method)
        raise StabilityError(f"dt={dt:g} makes {method} integration of {what} unstable; "
                             f"use dt <= {limit:.3g}", field="dt")


# Remembered by the template's bytes, step and method: a chip backend checks every run,
# and the spectrum costs about a millisecond (a 128x128 analog run of 1,200 steps takes
# 30 ms).
@functools.lru_cache(maxsize=256)
def _diverges(shape, data: bytes, dt: float, method: str) -> bool:
    lam = spectrum(np.frombuffer(data).reshape(shape))
    return _unstable(lam[lam.real < -1e-12], dt, method)
