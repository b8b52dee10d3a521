"""The CASTLE-style emulated-digital chip: bit-exact fixed-point FSR update.

Runs every template under the FSR model with h folded into the coefficients (see
:mod:`cnnum.fixedpoint` for the exact contract). ``dt=`` overrides the profile's ``h``.
Memories and I/O quantise to the state grid: ``store`` keeps q(v), ``recall`` returns it
unchanged (digital memory does not decay), ``io_in``/``io_out`` map to and from the grid.
"""

from __future__ import annotations

import numpy as np

from .. import fixedpoint as fx
from ..chips import Profile
from ..errors import StabilityError, TemplateError
from ..kernels.fixed import fixed_run
from ..kernels.fixed_grid import state_codes, state_grid
from ..remembered import Remembered
from ..result import RunResult
from ..template import Template
from .base import Backend
from .chip import ChipMixin, padded, require_euler


def exact_dtype(bound: float):
    """The cheapest dtype that carries integers up to ``bound`` exactly, or None (int64):
    the fixed-point kernel's 'float' arithmetic is exact below 2^24 (float32) or 2^53."""
    if bound < 2.0 ** 24:
        return np.float32
    if bound < 2.0 ** 53:
        return np.float64
    return None


class FixedBackend(ChipMixin, Backend):
    kind = "fixed"
    #: None: float registers where provably exact, else int64; 'int': always int64
    arithmetic: str | None = None

    def __init__(self, profile: Profile, seed: int = 0):
        super().__init__(profile.name, seed)
        self._init_profile(profile)
        p = profile.params
        acc = p["acc_bits"] or p["state_bits"] + p["template_bits"]   # null: a product's width
        self.format = fx.FixedFormat(p["state_bits"], p["template_bits"], p["template_frac"],
                                     acc, p["rounding"], p["g_int_bits"], p["g_frac"])
        self.h = p["h"]
        self.strict = p["strict"]
        self.coef_policy = p["on_coef_overflow"]
        self._folds = Remembered(entries=self.FOLDS_KEPT)

    @property
    def default_dt(self) -> float:
        return self.h

    @property
    def controller_step(self) -> float:
        return float(self.h)

    @property
    def coefficient_format(self) -> tuple[str, int]:
        """Images carry the coefficients as 32-bit codes on the template grid."""
        return "q32", self.format.Ft

    def load(self, template: Template) -> Template:
        """The chip runs every template under FSR (its state is its output)."""
        self.check_template(template)
        return template if template.model == "fsr" else template.replace(model="fsr")

    def fold(self, template: Template, h: float, sat: fx.Saturations) -> fx.FoldedTemplate:
        """The integer template for step ``h``; coefficients that do not fit are an error
        or (``on_coef_overflow: clamp``) clamped with a warning naming each (at every
        application: the folding is remembered, its report is not)."""
        folded = self._folded(template, h)
        fx.report_clamped(folded.clamped, f"template {template.name} on chip {self.name}",
                          self.coef_policy, sat, TemplateError)
        return folded

    # Folded templates remembered per backend: a program applies a few templates many
    # times, and folding one takes a dozen small numpy calls (what a run costs besides its
    # steps: benchmarks/bench_run_cost.py).
    FOLDS_KEPT = 64

    def _folded(self, template: Template, h: float) -> fx.FoldedTemplate:
        """fx.fold_template of the template's A, B, z for step h, remembered for a scalar
        z (a bias map is folded each time: its bytes would be the key). The remembered
        arrays are read-only, since every application shares them."""
        z = np.asarray(template.z)
        if z.ndim:
            return fx.fold_template(template.A, template.B, template.z, h, self.format)
        A, B = np.asarray(template.A, np.float64), np.asarray(template.B, np.float64)
        key = (A.shape, A.tobytes(), B.shape, B.tobytes(), float(z), float(h))
        folded = self._folds.get(key)
        if folded is None:
            folded = fx.fold_template(A, B, template.z, h, self.format)
            for a in (folded.Aq, folded.Bq, folded.gz):
                if isinstance(a, np.ndarray):
                    a.flags.writeable = False
            self._folds.put(key, folded)
        return folded

    def _prepared(self, template, u, x0, dt, method):
        """What every step of a run uses: the folded template, the input term g (once per
        run), the state on the grid in the register type the arithmetic needs."""
        require_euler(self, method)
        self.check_shape(x0.shape)
        h = float(dt)  # no Euler stability check: the FSR clip bounds what the chip does
        if not 0.0 < h <= 1.0:
            raise StabilityError(f"chip {self.name} folds h = dt into its templates and needs "
                                 f"0 < h <= 1, got {h:g}", field="dt")
        fmt = self.format
        sat = fx.Saturations(strict=self.strict)
        folded = self.fold(template, h, sat)
        bq = int(fx.quantize_state(template.boundary.value, fmt))
        g = self._input_term(folded, self._codes(u, np.int64), template.radius,
                             template.boundary, bq)
        g, clamped = fx.store_constant(g, fmt)
        sat.report("constant", clamped, f"template {template.name} on chip {self.name} "
                   f"({fmt.g_bits}-bit stored g)")
        half = (1 << (fmt.Ft - 1)) if fmt.rounding == "nearest" else 0
        # Worst case |acc + half|: decides whether float registers carry it exactly.
        bound = (float(np.abs(folded.Aq).sum()) * fmt.one + max(float(g.max()), -float(g.min()))
                 + half)
        dtype = None if self.arithmetic == "int" else exact_dtype(bound)
        self.last_arithmetic = "int" if dtype is None else "float"
        x = self._codes(x0, dtype or np.int64)
        return h, sat, folded, bq, g, half, x

    def _codes(self, picture, dtype) -> np.ndarray:
        """q(picture) on the state grid (fx.quantize_state's integers, no -0 in float
        registers) as ``dtype``, in one compiled pass (kernels.fixed_grid.state_codes)
        instead of numpy's five."""
        flat = np.ascontiguousarray(picture, dtype=np.float64).reshape(-1)
        out = np.empty(flat.size, dtype=dtype)
        state_codes(flat, self.format.Fs, out)
        return out.reshape(np.shape(picture))

    def _steps(self, template, prepared, x, nsteps, stop_below):
        """``nsteps`` steps of the chip from ``x`` (updated in place); saturations reported."""
        h, sat, folded, bq, g, half, _ = prepared
        fmt = self.format
        lo, hi = fmt.acc_limits
        done, acc_sat, last = fixed_run(x, g, folded.Aq, template.radius, fmt.Ft, half,
                                        fmt.one, lo, hi, template.boundary.code, bq, nsteps,
                                        stop_below, self.last_arithmetic)
        sat.report("accumulator", int(acc_sat), f"template {template.name} on chip {self.name}"
                   f" ({fmt.acc_bits}-bit accumulator)")
        return done, last

    def _frozen_steps(self, template, u, x0, t_end, dt, method, tol, frozen, limit, step):
        """The base class's masked steps (one step of the chip at a time, frozen cells put
        back), with the template folded and the input term computed once."""
        prepared = self._prepared(template, u, x0, dt, method)
        x, fmt = prepared[-1], self.format
        free, held = ~frozen, x[frozen]
        state = fx.from_state(x, fmt)
        done, rate = 0, float("inf")
        while done < limit:
            self._steps(template, prepared, x, 1, 0.0)
            x[frozen] = held
            new = fx.from_state(x, fmt)
            rate = float(np.abs(new - state)[free].max()) / step if free.any() else 0.0
            state, done = new, done + 1
            if tol is not None and rate < tol:
                break
        return state, done, rate, self._counters(prepared[1], prepared[2])

    def _run(self, template, u, x0, t_end, dt, method, tol, max_steps=None) -> RunResult:
        prepared = self._prepared(template, u, x0, dt, method)
        h, sat, folded, x = prepared[0], prepared[1], prepared[2], prepared[-1]
        fmt = self.format
        nsteps = self.plan_steps(t_end, h)[0]
        if max_steps is not None:
            nsteps = min(nsteps, max_steps)
        stop_below = 0.0 if tol is None else float(tol) * h * fmt.one
        done, last = self._steps(template, prepared, x, nsteps, stop_below)
        state = fx.from_state(x, fmt)
        rate = float(last) / fmt.one / h
        settled = None if tol is None else bool(rate < tol)
        return RunResult(output=state, state=state.copy(), time=done * h, steps=int(done),
                         dt=h, method="euler", settled=settled,
                         settle_time=done * h if settled else None, max_rate=rate,
                         chip=self.name, counters=self._counters(sat, folded))

    @staticmethod
    def _input_term(folded, uq, r, boundary, bq) -> np.ndarray:
        """g = Bq (*) uq + gz in int64, once per run."""
        h, w = uq.shape
        taps = [(di, dj, int(c)) for (di, dj), c in np.ndenumerate(folded.Bq) if c]
        if len(taps) == 1 and taps[0][:2] == (r, r):
            # A centre-only B (most templates): no padded copy of the picture, and one
            # product pass (integers: exact in any order).
            g = np.multiply(uq, taps[0][2], dtype=np.int64)
            g += folded.gz
            return g
        g = np.empty((h, w), dtype=np.int64)
        g[...] = folded.gz
        if not taps:
            return g
        upad = padded(uq, r, boundary, bq)
        for di, dj, c in taps:
            g += c * upad[di:di + h, dj:dj + w]
        return g

    @staticmethod
    def _counters(sat: fx.Saturations, folded) -> dict:
        return {"accumulator_saturations": sat.counts.get("accumulator", 0),
                "constant_saturations": sat.counts.get("constant", 0),
                "coefficient_saturations": sat.counts.get("coefficient", 0),
                "clamped_coefficients": list(folded.clamped)}

    def network_simulator(self, network, shape, dt):
        """The machine's network slot (LOADN): bit-identical to stepping each layer
        through :meth:`run`, in one compiled call (:mod:`cnnum.backends.fixed_network`)."""
        from .fixed_network import FixedNetwork

        return FixedNetwork(self, network, shape, dt)

    def controller_chain(self, slot, shape, in_layer, out_layers):
        """The network slot's control tick on the state grid:
        :class:`~cnnum.backends.fixed_network.FixedChain`. None in strict mode: a
        saturation there is an error, which the general loop locates at its instruction."""
        from .fixed_network import FixedChain, FixedNetwork

        if not isinstance(slot, FixedNetwork) or self.strict:
            return None
        return FixedChain(self, slot, in_layer, out_layers)

    # --- memories and I/O: values live on the state grid --------------------------------

    def _grid(self, values) -> np.ndarray:
        """q(v) as values: fx.from_state(fx.quantize_state(v)), in one compiled call."""
        v = np.ascontiguousarray(values, dtype=float)
        out = np.empty(v.shape)
        state_grid(v.reshape(-1), self.format.Fs, out.reshape(-1))
        return out

    def store(self, values, now: float):
        """A LAM write keeps q(v) (quantised to the state grid, clamped to [-1, 1])."""
        return self._grid(values)

    def recall(self, stored, now: float) -> np.ndarray:
        """Digital memory: exactly what was stored, at any time."""
        return np.array(stored, dtype=float)

    def io_in(self, values) -> np.ndarray:
        return self._grid(values)

    def io_out(self, values) -> np.ndarray:
        return self._grid(values)
