"""Fixed-point arithmetic of the CASTLE-style emulated-digital chip, as small pure functions.

Bit widths are named, never implied: ``state_bits`` (sign + 1 integer bit + Fs fraction
bits, so +-1 are exact), ``template_bits`` (signed coefficients with ``template_frac``
fraction bits), ``acc_bits`` (the multiply-accumulate register), ``g_int_bits`` and
``g_frac`` (the stored constant term g: a sign, g_int_bits integer and g_frac fraction
bits, g_bits in all; g_int_bits None: kept whole). Every saturation goes
through :meth:`Saturations.report`: counted always, an error in strict mode.

The contract, with Fs = state_bits - 2 and Ft = template_frac:
  q(v)  = clamp(rint(v * 2^Fs), -2^Fs, 2^Fs)                      states, inputs, boundary
  Aq    = clamp_t(rint((h*A + (1-h)*I_centre) * 2^Ft)),  Bq = clamp_t(rint(h*B * 2^Ft))
  gz    = rint(h*z * 2^(Fs+Ft));  g = Bq (*) uq + gz                once per run
  stored g (g_int_bits set, Fg = g_frac or Fs, S = Fs + Ft - Fg, g_bits = 1 + g_int_bits + Fg):
        g = clamp_g(round_shift(g, S)) * 2^S   a g_bits-bit word with Fg fraction bits
  acc   = clamp_acc(Aq (*) xq + g);  v = round_shift(acc, Ft);  x = clamp(v, -2^Fs, 2^Fs)
``rint`` is round-half-to-even (numpy's).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .errors import CnnumError, SaturationError

ROUNDINGS = ("nearest", "truncate")


class SaturationWarning(UserWarning):
    """A value was clamped to a chip's range (not strict mode)."""


@dataclass(frozen=True)
class FixedFormat:
    state_bits: int = 12
    template_bits: int = 12
    template_frac: int = 9
    acc_bits: int = 32
    rounding: str = "nearest"
    g_int_bits: int | None = None  # the stored constant's integer bits; None: kept whole
    g_frac: int | None = None      # its fraction bits; None: the state's (Fs)

    @property
    def Fs(self) -> int:
        return self.state_bits - 2

    @property
    def Ft(self) -> int:
        return self.template_frac

    @property
    def one(self) -> int:
        """The integer that stands for +1.0 in a state."""
        return 1 << self.Fs

    @property
    def coef_limits(self) -> tuple[int, int]:
        return signed_limits(self.template_bits)

    @property
    def acc_limits(self) -> tuple[int, int]:
        return signed_limits(self.acc_bits)

    @property
    def g_fraction(self) -> int:
        return self.Fs if self.g_frac is None else self.g_frac

    @property
    def g_bits(self) -> int | None:
        """The stored g's width (sign, integer and fraction bits); None: kept whole."""
        return None if self.g_int_bits is None else 1 + self.g_int_bits + self.g_fraction

    @property
    def g_shift(self) -> int:
        """How many low bits of g (at Fs + Ft fraction bits) the stored word drops."""
        return 0 if self.g_int_bits is None else self.Fs + self.Ft - self.g_fraction

    @property
    def g_word(self) -> tuple[int, int, int, int] | None:
        """(shift, half, lo, hi) of the stored g: the bits it drops, what the rounding adds
        before the shift, the word's range; None where g is kept whole. The one place the
        stored word is defined (store_constant and the network kernel read it)."""
        if self.g_int_bits is None:
            return None
        shift = self.g_shift
        half = (1 << (shift - 1)) if self.rounding == "nearest" and shift > 0 else 0
        return (shift, half, *signed_limits(self.g_bits))


def signed_limits(bits: int) -> tuple[int, int]:
    """The range of a two's-complement integer of ``bits`` bits."""
    return -(1 << (bits - 1)), (1 << (bits - 1)) - 1


def to_fixed(v, frac_bits: int) -> np.ndarray:
    """rint(v * 2^frac_bits) as int64 (round half to even), no clamping."""
    return np.rint(np.asarray(v, dtype=np.float64) * float(1 << frac_bits)).astype(np.int64)


def saturate(a, lo: int, hi: int) -> tuple[np.ndarray, int]:
    """``a`` clamped to [lo, hi] and how many values were clamped."""
    a = np.asarray(a, dtype=np.int64)
    n = int(np.count_nonzero((a < lo) | (a > hi)))
    return np.clip(a, lo, hi), n


def round_shift(a, shift: int, rounding: str = "nearest") -> np.ndarray:
    """a / 2^shift rounded to an integer: floor((a + 2^(shift-1)) / 2^shift) for 'nearest'
    (ties towards +inf), floor(a / 2^shift) for 'truncate'."""
    a = np.asarray(a, dtype=np.int64)
    if rounding == "nearest" and shift > 0:
        a = a + (1 << (shift - 1))
    return a >> shift  # arithmetic shift = floor division by 2^shift


def store_constant(g, fmt: FixedFormat) -> tuple[np.ndarray, int]:
    """g as the chip stores it (module doc): rounded to ``g_frac`` fraction bits, clamped
    to ``g_bits``, back on the accumulator's scale; and how many values were clamped.
    Without ``g_int_bits`` g comes back unchanged."""
    g = np.asarray(g, dtype=np.int64)
    if fmt.g_word is None:
        return g, 0
    shift, half, lo, hi = fmt.g_word
    word = (g + half) >> shift
    n = int(np.count_nonzero((word < lo) | (word > hi)))
    # saturate()'s clamp, skipped where nothing is out of range (a control tick's case:
    # np.clip with integer limits costs more than the rest of the store)
    return (np.clip(word, lo, hi) if n else word) << shift, n


def quantize_state(v, fmt: FixedFormat) -> np.ndarray:
    """q(v): a state, input or boundary value on the state grid (clamped to +-1, not a
    saturation: FSR states live in [-1, 1]), as int64. The rounding of :func:`to_fixed`;
    clamped before the conversion, which gives the same integers for every value whose
    rounding fits int64 (a run's pictures are checked to lie in [-1, 1]), in fewer
    passes. (A picture's run converts with ``kernels.fixed_grid.state_codes``, the same
    integers in one compiled pass.)"""
    one = fmt.one
    if np.ndim(v) == 0:
        # a boundary value: Python arithmetic, not numpy's scalar paths (microseconds)
        q = float(np.rint(float(v) * float(1 << fmt.Fs)))
        return np.int64(min(max(q, -one), one))
    t = np.multiply(v, float(1 << fmt.Fs), dtype=np.float64)
    np.rint(t, out=t)
    np.minimum(np.maximum(t, -one, out=t), one, out=t)
    return t.astype(np.int64, order="C")


def from_state(xq, fmt: FixedFormat) -> np.ndarray:
    """xq / 2^Fs, exact in float64."""
    return np.divide(xq, float(fmt.one), dtype=np.float64)   # one pass, whatever xq's type


@dataclass
class Saturations:
    """The one reporting point for saturations: counts per kind, error in strict mode."""

    strict: bool = False
    counts: dict = field(default_factory=dict)

    def report(self, kind: str, n: int, detail: str = "") -> None:
        if n <= 0:
            return
        self.counts[kind] = self.counts.get(kind, 0) + int(n)
        if self.strict:
            raise SaturationError(f"{n} {kind.replace('_', ' ')} saturation(s) in strict "
                                  f"mode{': ' + detail if detail else ''}")


@dataclass(frozen=True)
class FoldedTemplate:
    """The integer template the chip runs: Aq, Bq (int64 kernels), gz (int64 scalar or map)."""

    Aq: np.ndarray
    Bq: np.ndarray
    gz: np.ndarray
    clamped: tuple[str, ...] = ()


def fold_template(A, B, z, h: float, fmt: FixedFormat) -> FoldedTemplate:
    """Fold h and (1-h) into the coefficients and quantise them (clamped, not reported:
    the caller decides whether a clamped coefficient is an error or a warning)."""
    A = np.asarray(A, dtype=np.float64)
    r = A.shape[0] // 2
    centre = np.zeros_like(A)
    centre[r, r] = 1.0
    lo, hi = fmt.coef_limits
    a_raw = to_fixed(h * A + (1.0 - h) * centre, fmt.Ft)
    b_raw = to_fixed(h * np.asarray(B, dtype=np.float64), fmt.Ft)
    clamped = tuple(_clamped_names("A", a_raw, lo, hi, A, h, fmt)
                    + _clamped_names("B", b_raw, lo, hi, np.asarray(B), h, fmt))
    gz = to_fixed(h * np.asarray(z, dtype=np.float64), fmt.Fs + fmt.Ft)
    return FoldedTemplate(np.clip(a_raw, lo, hi), np.clip(b_raw, lo, hi), gz, clamped)


def _clamped_names(which, raw, lo, hi, nominal, h, fmt) -> list[str]:
    out = []
    for (i, j), v in np.ndenumerate(raw):
        if v < lo or v > hi:
            out.append(f"{which}[{i}][{j}]={nominal[i, j]:g} (folded h={h:g}: "
                       f"{v / (1 << fmt.Ft):g}, outside the {fmt.template_bits}-bit range "
                       f"[{lo / (1 << fmt.Ft):g}, {hi / (1 << fmt.Ft):g}])")
    return out


def report_clamped(names, what: str, policy: str, sat: Saturations, error_cls=CnnumError):
    """Coefficients that do not fit: an error (policy 'error'), or clamped with a warning
    naming each one (policy 'clamp'; still an error in strict mode)."""
    if not names:
        return
    listing = "; ".join(names)
    if policy != "clamp":
        raise error_cls(f"{what}: coefficient(s) do not fit the chip: {listing} (set "
                        "on_coef_overflow=clamp to clamp them with a warning)")
    sat.report("coefficient", len(names), f"{what}: {listing}")
    warnings.warn(f"{what}: clamped coefficient(s): {listing}", SaturationWarning,
                  stacklevel=3)
