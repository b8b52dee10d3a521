"""The analog-VLSI chip (ACE16k-style): FSR dynamics in continuous time, with nonidealities.

Every nonideality is a profile parameter (``analog:`` section) that can be zero:
- coefficient grid: A, B and a scalar z are programmed on a grid of ``coef_bits`` over
  ``resources.coef_range`` (out of range: an error, or clamped with a warning);
- frozen mismatch, drawn once per chip instance from ``seed``: relative gain error of
  every A and B coefficient of every cell (``weight_mismatch``), absolute bias offset per
  cell (``bias_offset``), relative time-constant spread (``tau_spread``), and a
  systematic ``gain_gradient`` across the array;
- temporal noise on the state, Euler-Maruyama, ``noise`` per sqrt(tau), fresh each run
  (run k of a chip instance always gets the same noise, so same seed = same results);
- DAC / ADC quantisation (``dac_bits``, ``adc_bits``) in ``io_in`` / ``io_out``, applied by
  ``run`` itself while ``auto_io`` is True (see :mod:`cnnum.backends.chip`);
- analog memories: ``store`` adds a write error (``lam_write_error``), ``recall`` applies
  retention decay exp(-lam_decay_per_s * seconds stored) towards 0.
"""

from __future__ import annotations

import math
from functools import cached_property

import numpy as np

from .. import fixedpoint as fx
from ..chips import Profile
from ..errors import InputError, TemplateError
from ..kernels.analog import NOISE_SD, add_input_term, analog_run, realise_taps
from ..kernels.analog_memory import quantise, recalled, written
from ..remembered import Remembered
from ..result import RunResult
from ..stability import check_dt
from ..template import Template
from .base import Backend
from .chip import ChipMixin, padded, require_euler

#: every analog parameter whose value 0 turns a non-ideality off (with every one of them
#: at 0 the model decides every binary library template as the ideal model does)
NONIDEALITIES = ("coef_bits", "weight_mismatch", "bias_offset", "tau_spread", "gain_gradient",
                 "noise", "dac_bits", "adc_bits", "lam_write_error", "lam_decay_per_s",
                 "multiplier_offset", "coef_error_chip", "coef_error_load", "field_mismatch",
                 "comparator_offset", "sat_spread", "sat_slope", "tau_loading")

# Streams of one chip instance's generator: frozen mismatch, per-run noise, LAM writes,
# per-application coefficient errors, and the frozen fields added in profile v4 (their
# own stream, so v1-v3 instances draw exactly what they drew before).
_MISMATCH, _NOISE, _LAM, _LOAD, _EXTRA = 0, 1, 2, 3, 4


class StoredLAM:
    """What an analog memory holds: the written values and when they were written.
    Written once, never changed (a plain slotted class rather than a frozen dataclass,
    whose checked construction costs more: a control tick makes three)."""

    __slots__ = ("values", "written_at")

    def __init__(self, values: np.ndarray, written_at: float):
        self.values = values
        self.written_at = written_at

    def __repr__(self) -> str:
        return f"StoredLAM(values={self.values!r}, written_at={self.written_at!r})"


class AnalogBackend(ChipMixin, Backend):
    kind = "analog"

    def __init__(self, profile: Profile, seed: int = 0):
        super().__init__(profile.name, seed)
        self._init_profile(profile)
        self.params = dict(profile.params)
        self.dtype = np.dtype(self.params["precision"])
        self._fields: dict = {}
        self._taps_kept = Remembered(entries=4)                 # see _tap_fields
        self._parts_kept = Remembered(nbytes=self.PARTS_BYTES)  # see _template_part
        self.runs = 0      # transients run so far: picks each run's noise stream
        self.writes = 0    # LAM writes so far: picks each write's error

    @property
    def default_dt(self) -> float:
        return self.params["substep"]

    def load(self, template: Template) -> Template:
        """The template as programmed: FSR model, coefficients on the chip's grid."""
        self.check_template(template)
        sat = fx.Saturations()
        A, names_a = self._program(template.A, "A")
        B, names_b = self._program(template.B, "B")
        z, names_z = (self._program(np.array([[template.z]]), "z") if np.ndim(template.z) == 0
                      else (template.z, []))
        fx.report_clamped(names_a + names_b + names_z, f"template {template.name} on chip "
                          f"{self.name}", self.params["on_coef_overflow"], sat, TemplateError)
        z = float(z[0, 0]) if np.ndim(template.z) == 0 else z
        return template.replace(A=A, B=B, z=z, model="fsr")

    def _program(self, K, which):
        """Clamp to the coefficient range (listing what was out) and round to the grid."""
        lo, hi = self.resources.coef_range
        K = np.asarray(K, dtype=float)
        out = [f"{which}[{i}][{j}]={v:g} (outside [{lo:g}, {hi:g}])" if which != "z"
               else f"z={v:g} (outside [{lo:g}, {hi:g}])"
               for (i, j), v in np.ndenumerate(K) if v < lo or v > hi]
        K = np.clip(K, lo, hi)
        bits = self.params["coef_bits"]
        if bits:
            step = max(abs(lo), abs(hi)) / 2 ** (bits - 1)
            K = np.clip(np.round(K / step) * step, lo, hi)
        return K, out

    # --- the frozen chip instance -----------------------------------------------------

    def chip_fields(self, shape) -> dict:
        """Frozen per-cell deviations for a picture of ``shape`` (a corner of the array):
        'a_gain', 'b_gain' ((2R+1)^2, H, W) relative gains (mismatch and gradient),
        'offset' (H, W) bias offsets, 'inv_tau' (H, W)."""
        full = self.resources.array_shape or tuple(shape)
        if full not in self._fields:
            self._fields[full] = _drawn(self, full)
        h, w = shape
        return {k: v if k == "coef_chip" else v[..., :h, :w]
                for k, v in self._fields[full].items()}

    def _draw(self, full) -> dict:
        p = self.params
        taps = (2 * self.resources.radius + 1) ** 2
        rng = np.random.default_rng([self.seed, _MISMATCH])
        # Drawn at unit sigma in a fixed order, then scaled: a larger sigma on the same seed
        # scales the same deviations, so sweeps over sigma are smooth.
        a = rng.standard_normal((taps, *full))
        b = rng.standard_normal((taps, *full))
        offset = rng.standard_normal(full) * p["bias_offset"]
        tau = np.maximum(1.0 + rng.standard_normal(full) * p["tau_spread"], 0.1)
        rows = np.linspace(0.0, 1.0, full[0])[:, None] if full[0] > 1 else np.zeros((1, 1))
        cols = np.linspace(0.0, 1.0, full[1])[None, :] if full[1] > 1 else np.zeros((1, 1))
        gradient = 1.0 + p["gain_gradient"] * ((rows + cols) / 2 - 0.5)
        fields = {"a_gain": (1.0 + a * p["weight_mismatch"]) * gradient,
                  "b_gain": (1.0 + b * p["weight_mismatch"]) * gradient,
                  "offset": offset, "inv_tau": 1.0 / tau}
        fields.update(self._draw_extra(full, taps))
        return fields

    def _draw_extra(self, full, taps) -> dict:
        """The v4 forms, at unit sigma in a fixed order, then scaled (see :meth:`_draw`):
        'a_offset', 'b_offset' ((taps, H, W) additive per multiplier), 'field' (H, W,
        smooth gain field, unit sd over the array before scaling), 'comparator' (H, W),
        'sat' (H, W) saturation levels, 'coef_chip' (2 taps + 1: A taps, B taps, z)."""
        p = self.params
        rng = np.random.default_rng([self.seed, _EXTRA])
        a_off = rng.standard_normal((taps, *full))
        b_off = rng.standard_normal((taps, *full))
        white = rng.standard_normal(full)
        comparator = rng.standard_normal(full)
        sat = rng.standard_normal(full)
        coef_chip = rng.standard_normal(2 * taps + 1)
        field = np.ones(full)
        if p["field_mismatch"]:
            field = 1.0 + p["field_mismatch"] * smooth_field(white, p["field_length"])
        return {"a_offset": a_off * p["multiplier_offset"],
                "b_offset": b_off * p["multiplier_offset"], "field": field,
                "comparator": comparator * p["comparator_offset"],
                "sat": np.clip(1.0 + sat * p["sat_spread"], 0.5, 1.5),
                "coef_chip": 1.0 + coef_chip * p["coef_error_chip"]}

    def effective_coefficients(self, template: Template, shape, application=None) -> dict:
        """The per-cell template this chip instance realises: 'A', 'B' ((2r+1)^2, H, W),
        'z' (H, W, with offsets) and 'inv_tau' (H, W), after programming and mismatch.
        ``application``: the run number whose per-application coefficient error
        (``coef_error_load``) to include; None: none (the chip's systematic template)."""
        A, B, z, g, f, inv_tau = self._realisation(template, shape, application)
        eff = {"A": A[:, None, None] * g["a_gain"], "B": B[:, None, None] * g["b_gain"],
               "z": np.broadcast_to(z, shape) + f["offset"], "inv_tau": inv_tau}
        if self.params["multiplier_offset"]:
            eff["A"] += g["a_offset"]
            eff["B"] += g["b_offset"]
        return eff

    def _realisation(self, template: Template, shape, application, loaded=False):
        """What the per-cell template is made of: the A, B (flat, per tap position) and z
        values with the errors shared by all cells, the taps' fields (:meth:`_tap_fields`),
        the chip's fields and the cells' 1/tau. :meth:`effective_coefficients` and a run
        (:meth:`_template_part`, :meth:`_prepared`) build the planes from these.
        ``loaded``: the template is the chip's own already (:meth:`load`, which a run's
        caller has done)."""
        t = template if loaded else self.load(template)
        f = self.chip_fields(shape)
        p = self.params
        idx = self._tap_index(t.radius)
        A, B, z = t.A.reshape(-1), t.B.reshape(-1), t.z
        if p["coef_error_chip"] or (p["coef_error_load"] and application is not None):
            A, B, z = self._shared_errors(A, B, z, idx, f["coef_chip"], application)
        inv_tau = f["inv_tau"]
        if p["tau_loading"]:
            inv_tau = f["inv_tau"] / (1.0 + p["tau_loading"] * np.abs(t.A).sum())
        return (np.asarray(A, np.float64), np.asarray(B, np.float64), z,
                self._tap_fields(shape, t.radius, f, idx), f, inv_tau)

    def _tap_fields(self, shape, r, f, idx) -> dict:
        """The per-cell fields of a radius-r template's taps for a picture of ``shape``:
        'a_gain', 'b_gain' (the smooth field's gain folded in) and, with multiplier
        offsets, 'a_offset', 'b_offset'. They change with the shape and radius only, so
        they are remembered (picked and multiplied once, not at every run). Read-only."""
        key = (tuple(shape), r)
        kept = self._taps_kept.get(key)
        if kept is None:
            gain = f["field"] if self.params["field_mismatch"] else None
            kept = {"a_gain": f["a_gain"][idx] if gain is None else f["a_gain"][idx] * gain,
                    "b_gain": f["b_gain"][idx] if gain is None else f["b_gain"][idx] * gain}
            if self.params["multiplier_offset"]:
                kept.update(a_offset=f["a_offset"][idx], b_offset=f["b_offset"][idx])
            for v in kept.values():
                v.setflags(write=False)
            self._taps_kept.put(key, kept)
        return kept

    def _shared_errors(self, A, B, z, idx, chip, application):
        """A, B, z with the errors shared by all cells: the chip's (frozen, one per
        coefficient position) and, for run ``application``, that application's."""
        taps = (2 * self.resources.radius + 1) ** 2
        ea, eb, ez = chip[idx], chip[taps + idx], chip[2 * taps]
        if self.params["coef_error_load"] and application is not None:
            rng = np.random.default_rng([self.seed, _LOAD, application])
            load = 1.0 + rng.standard_normal(2 * taps + 1) * self.params["coef_error_load"]
            ea, eb, ez = ea * load[idx], eb * load[taps + idx], ez * load[2 * taps]
        return A * ea, B * eb, z * ez

    @property
    def shaped_rails(self) -> bool:
        """True when cells saturate at their own level or softly (``sat_spread``,
        ``sat_slope``), not at the FSR clip of +-1."""
        return bool(self.params["sat_spread"] or self.params["sat_slope"])

    @property
    def multiplier_offsets(self) -> bool:
        """True when programmed zeros carry an offset, so every tap is live."""
        return bool(self.params["multiplier_offset"])

    def _tap_index(self, r: int) -> np.ndarray:
        """Positions of a radius-r template's taps in the chip's radius-R tap list."""
        R = self.resources.radius
        return np.array([(di + R - r) * (2 * R + 1) + dj + R - r
                         for di in range(2 * r + 1) for dj in range(2 * r + 1)])

    # --- running ----------------------------------------------------------------------

    def _prepared(self, template, u, shape, t_end, dt, method):
        """What every step of a run uses: the per-cell coefficients of this chip instance,
        g = B (*) u + z + offsets (once per run), the step and its noise amplitude."""
        require_euler(self, method)
        self.check_shape(shape)
        ft = self.dtype.type
        r = template.radius
        B, z, taps, coef, inv_tau, fields = self._template_part(template, shape)
        g = np.array(z, dtype=np.float64)       # a fresh copy: the sums go into it
        every = self.multiplier_offsets
        used = np.array([t for t, v in enumerate(template.B.reshape(-1)) if v != 0 or every],
                        dtype=np.int64)
        if used.size:
            add_input_term(g, B, fields["b_gain"], fields.get("b_offset", fields["b_gain"]),
                           used, 2 * r + 1, padded(u, r, template.boundary,
                                                   template.boundary.value), every)
        nsteps, dt = self.plan_steps(t_end, dt)
        check_dt(template.A, dt, "euler", f"template {template.name}")
        return dict(g=g.astype(ft), coef=coef, taps=taps, inv_tau=inv_tau, dt=dt,
                    nsteps=nsteps,
                    amp=self.params["noise"] * np.sqrt(dt) / NOISE_SD[self.noise_generator])

    # What one template's runs share, remembered up to this many bytes (see
    # _template_part): 2 MB for a dense 3x3 on the 128x128 array.
    PARTS_BYTES = 64 << 20

    def _template_part(self, template: Template, shape):
        """(the B values with their shared errors, the cells' z with their offsets, the
        live A taps, the kernel's per-cell A of those taps and 1/tau in the run's dtype,
        the taps' fields) of a loaded template on a picture of ``shape``: what its runs
        share but the input. Without a per-application coefficient error
        (``coef_error_load``) every run of a template realises the same coefficients, so
        they are remembered (what a run costs besides its steps:
        benchmarks/bench_run_cost.py): shared, never written. A bias map is not
        remembered."""
        remember = not self.params["coef_error_load"] and np.ndim(template.z) == 0
        if remember:
            key = (template.radius, template.A.tobytes(), template.B.tobytes(),
                   float(template.z), tuple(shape))
            kept = self._parts_kept.get(key)
            if kept is not None:
                return kept
        r = template.radius
        every = self.multiplier_offsets
        A, B, z, fields, f, inv_tau = self._realisation(template, shape, self.runs,
                                                        loaded=True)
        live = [t for t, v in enumerate(template.A.reshape(-1)) if v != 0 or every]
        taps = np.array([divmod(t, 2 * r + 1) for t in live], dtype=np.int64).reshape(-1, 2)
        coef = np.empty((len(live), *shape), dtype=self.dtype)
        # (A and B copied: they may be the template's own, read-only, arrays; the kernels
        # get read-only values always, like the fields, so each compiles once)
        A, B = np.array(A, dtype=np.float64), np.array(B, dtype=np.float64)
        A.setflags(write=False)
        B.setflags(write=False)
        realise_taps(coef, A, fields["a_gain"], fields.get("a_offset", fields["a_gain"]),
                     np.array(live, dtype=np.int64), every)
        z = np.broadcast_to(z, shape) + f["offset"]
        part = (B, z, taps, coef, inv_tau.astype(self.dtype), fields)
        if remember:
            # Shared by the template's runs: z read-only; taps, coef and 1/tau go to the
            # picture kernel, which never writes them, and stay writable (a read-only
            # array would compile it a second time).
            z.setflags(write=False)
            self._parts_kept.put(key, part, sum(a.nbytes for a in (B, z, taps, coef,
                                                                    part[4])))
        return part

    def _steps(self, template, p, x, nsteps, tol):
        """``nsteps`` sub-steps from ``x`` (updated in place) on the next run's noise."""
        key = np.random.SeedSequence([self.seed, _NOISE, self.runs]).generate_state(
            1, np.uint64)[0]
        self.runs += 1
        return analog_run(x, p["g"], p["coef"], p["taps"], p["inv_tau"], p["dt"], p["amp"],
                          key, template.radius, template.boundary.code,
                          template.boundary.value, nsteps, 0.0 if tol is None else float(tol),
                          folded=self.params.get("integrator", "folded") == "folded",
                          generator=self.noise_generator, **self.rail_arguments(x.shape))

    def _frozen_steps(self, template, u, x0, t_end, dt, method, tol, frozen, limit, step):
        """The base class's masked steps (each sub-step a run of its own for the noise,
        frozen cells put back), with the coefficients and input term computed once."""
        p = self._prepared(template, u, x0.shape, t_end, dt, method)
        free, held = ~frozen, x0[frozen]
        state, done, rate = x0.copy(), 0, float("inf")
        while done < limit:
            x = np.ascontiguousarray(state, dtype=self.dtype.type)
            self._steps(template, p, x, 1, None)
            new = x.astype(np.float64)
            new[frozen] = held
            rate = float(np.abs(new - state)[free].max()) / step if free.any() else 0.0
            state, done = new, done + 1
            if tol is not None and rate < tol:
                break
        return state, done, rate, {"run": self.runs - 1}

    def _run(self, template, u, x0, t_end, dt, method, tol, max_steps=None) -> RunResult:
        if self.auto_io:
            u, x0 = self.io_in(u), self.io_in(x0)
        p = self._prepared(template, u, x0.shape, t_end, dt, method)
        x = np.ascontiguousarray(x0, dtype=self.dtype.type)
        nsteps, dt = p["nsteps"], p["dt"]
        if max_steps is not None:
            nsteps = min(nsteps, max_steps)
        done, rate = self._steps(template, p, x, nsteps, tol)
        state = x.astype(np.float64)
        output = self.io_out(state) if self.auto_io else state.copy()
        settled = None if tol is None else bool(rate < tol)
        return RunResult(output=output, state=state, time=done * dt, steps=int(done), dt=dt,
                         method="euler", settled=settled,
                         settle_time=done * dt if settled else None, max_rate=float(rate),
                         chip=self.name, counters={"run": self.runs - 1})

    @property
    def noise_generator(self) -> str:
        """The picture kernel's noise generator (``analog.noise_generator``)."""
        return self.params.get("noise_generator", "splitmix64")

    def rail_arguments(self, shape) -> dict:
        """The kernel's ``sat``/``slope`` arguments for a picture of ``shape``: empty
        (the FSR clip) unless the rails are shaped."""
        if not self.shaped_rails:
            return {}
        return {"sat": self.chip_fields(shape)["sat"], "slope": self.params["sat_slope"]}

    def compare(self, values, level: float = 0.0) -> np.ndarray:
        """Binary read-out: each cell's comparator, with its frozen offset
        (``comparator_offset``), decides values > level."""
        v = np.asarray(values, dtype=float)
        if not self.params["comparator_offset"] or v.ndim != 2:
            return v > level
        return v > level + self.chip_fields(v.shape)["comparator"]

    def network_simulator(self, network, shape, dt):
        """The machine's network slot (LOADN): identical results to stepping each layer
        through :meth:`run`, with the per-call set-up done once
        (:mod:`cnnum.backends.analog_network`)."""
        from .analog_network import AnalogNetwork, ContinuousAnalogNetwork

        if self.shaped_rails:
            raise InputError(f"chip {self.name}: analog.sat_spread and analog.sat_slope are "
                             "modelled in picture transients only, not in network runs "
                             "(LOADN); set them to 0 for networks", field="analog.sat_spread")
        if self.continuous:
            return ContinuousAnalogNetwork(self, network, shape, dt)
        return AnalogNetwork(self, network, shape, dt)

    def controller_chain(self, slot, shape, in_layer, out_layers):
        """The continuous-time network slot's control tick with counter-based LAM write
        errors (v4 profiles): :class:`~cnnum.backends.analog_network.ControllerChain`."""
        from .analog_network import ContinuousAnalogNetwork, ControllerChain

        if not isinstance(slot, ContinuousAnalogNetwork) or \
                self.params.get("lam_write_noise", "generator") != "counter":
            return None
        return ControllerChain(self, slot, in_layer, out_layers)

    def plan_steps(self, t_end: float, dt: float) -> tuple[int, float]:
        if self.continuous:     # no step on an analog array: integrate at the sub-step
            nsteps = max(1, int(np.ceil(t_end / self.params["substep"] - 1e-9)))
            return nsteps, t_end / nsteps
        return super().plan_steps(t_end, dt)

    @property
    def controller_step(self) -> float | None:
        return float(self.params.get("network_substep") or self.params["substep"])

    @property
    def continuous(self) -> bool:
        """True when the model integrates at its own sub-step whatever dt a program asks
        for (``analog.time: continuous``, the v2 profiles); False: the v1 model, which
        steps at the requested dt."""
        return self.params.get("time", "program-step") == "continuous"

    # --- memories and I/O ---------------------------------------------------------------

    def store(self, values, now: float) -> StoredLAM:
        """A LAM write: the values plus a frozen write error, time-stamped. The error of
        write k is drawn from numpy's generator seeded (seed, LAM stream, k) where
        ``analog.lam_write_noise`` is 'generator' (v1-v3), from the counter-based noise of
        (this instance's LAM key, k, cell) where it is 'counter' (one compiled call; a
        generator built per write costs 12x more for six cells, 3x for 128x128:
        benchmarks/bench_lam_write.py)."""
        v = np.asarray(values, dtype=float)
        sigma = self.params["lam_write_error"]
        k = self.writes
        self.writes += 1
        if self.params.get("lam_write_noise", "generator") == "counter":
            out = np.empty(v.shape)
            written(np.ascontiguousarray(v).reshape(-1), float(sigma), self._lam_key, k,
                    out.reshape(-1))
            return StoredLAM(out, float(now))
        rng = np.random.default_rng([self.seed, _LAM, k])
        if sigma > 0:
            v = v + rng.standard_normal(v.shape) * sigma
        return StoredLAM(np.clip(v, -1.0, 1.0), float(now))

    @cached_property
    def _lam_key(self) -> np.uint64:
        return np.random.SeedSequence([self.seed, _LAM]).generate_state(1, np.uint64)[0]

    def recall(self, stored: StoredLAM, now: float) -> np.ndarray:
        """A LAM read at chip time ``now``: the stored values decayed towards
        ``lam_droop_to`` (0 up to v3; a rail where the storage node leaks to a supply)."""
        v = stored.values
        out = np.empty(v.shape)
        recalled(v.reshape(-1), self.retention(stored.written_at, now),
                 float(self.params["lam_droop_to"]), out.reshape(-1))
        return out

    def retention(self, written_at: float, now: float) -> float:
        """The fraction of a LAM value written at ``written_at`` kept at chip time ``now``
        (towards ``lam_droop_to``): exp(-lam_decay_per_s * age), the C library's exp,
        which the recorded walks were made with through numpy's exp of a float (numpy
        without AVX-512 calls the C library: ``tests/test_backend_analog.py`` compares
        the two on random ages, and the recorded ace16k walks are tested); math.exp
        skips numpy's per-call cost, and a control tick reads three."""
        return kept(self.params["lam_decay_per_s"], written_at, float(now))

    def io_in(self, values) -> np.ndarray:
        return _quantise(values, self.params["dac_bits"])

    def io_out(self, values) -> np.ndarray:
        return _quantise(values, self.params["adc_bits"])


def kept(decay_per_s: float, written_at: float, now: float) -> float:
    """:meth:`AnalogBackend.retention` of a chip whose LAMs decay at ``decay_per_s``."""
    return math.exp(-decay_per_s * max(0.0, now - written_at))


# The frozen fields of recent chip instances, by what decides them: a walk on an ace16k
# builds the instance twice (the compiler measures a tick on a fresh one), a sweep or an
# evolution many times, and drawing a 128x128 array's fields costs ~25 ms. Read-only, so
# no caller can change another instance's chip.
_DRAWN = Remembered(entries=4)


def _drawn(backend: AnalogBackend, full) -> dict:
    key = (type(backend), backend.seed, tuple(full), backend.resources.radius,
           repr(sorted(backend.params.items())))
    fields = _DRAWN.get(key)
    if fields is None:
        fields = backend._draw(full)
        for v in fields.values():
            v.setflags(write=False)
        _DRAWN.put(key, fields)
    return fields


def _quantise(values, bits: int) -> np.ndarray:
    """Clip to [-1, 1] and round to 2^bits evenly spaced levels (bits = 0: clip only);
    8 bits give exactly the picture grid 1 - 2p/255."""
    v = np.ascontiguousarray(values, dtype=float)
    out = np.empty(v.shape)
    quantise(v.reshape(-1), int(bits), out.reshape(-1))
    return out


def smooth_field(white: np.ndarray, length: float) -> np.ndarray:
    """A smooth random field: white noise smoothed by a Gaussian of sigma ``length`` cells
    (reflected at the array's edges), rescaled to zero mean and unit sd over the array."""
    from scipy.ndimage import gaussian_filter

    f = gaussian_filter(white, sigma=length, mode="reflect")
    sd = float(np.std(f))
    return (f - f.mean()) / sd if sd > 0 else np.zeros_like(f)
