"""The analog chip's network slot: the same arithmetic and noise as SteppedSlot, faster.

The machine's generic slot steps every layer through ``AnalogBackend.run`` one Euler step
at a time; most of its cost is per call (checking and programming the template, looking
up the chip instance's mismatch fields). This slot does that once per LOADN and then
calls the same kernel (:func:`cnnum.kernels.analog.analog_run`) with the same arguments,
so its results are *identical* to SteppedSlot's, noise included (tests check equality):

- at LOADN, per layer: the template as programmed (``backend.load``: FSR, coefficients on
  the chip's grid), its per-cell effective coefficients on this chip instance
  (``effective_coefficients``: mismatch, offsets, time-constant spread), the Euler check;
- per step, every layer reads the previous step's states (all layers): the constant term
  g = z_eff + sum_t B_eff[t] * upad (float64, upad = the input framed by the layer's own
  boundary: the external input as set, or the source layer's state), then one
  ``analog_run`` step of dt with the noise key of the backend's next run number
  (``SeedSequence([seed, 1, runs])``), states kept in the chip's precision.

So, as on the chip model everywhere: same seed, same results; another seed, another chip
instance (and other noise).
"""

from __future__ import annotations

import numpy as np

from ..kernels.analog import NOISE_SD, analog_run
from ..kernels.analog_memory import controller_tick
from ..kernels.smallnet import fold_input, small_fsr_run
from ..stability import check_dt
from .analog import StoredLAM, kept
from .chip import padded

_NOISE = 1   # the noise stream of cnnum.backends.analog


class AnalogNetwork:
    def __init__(self, backend, net, shape, dt: float):
        backend.check_shape(shape)
        self.backend = backend
        self.shape = tuple(int(s) for s in shape)
        self.dt = float(dt)
        self.ft = backend.dtype.type
        self.layers = []
        for lay in net.layers:
            t = backend.load(lay.template)
            check_dt(t.A, self.dt, "euler", f"template {t.name}")
            # as run() does: of the loaded one, with this load's coefficient error
            eff = backend.effective_coefficients(t, self.shape, application=backend.runs)
            r = t.radius
            every = backend.multiplier_offsets
            live = [k for k, v in enumerate(t.A.reshape(-1)) if v != 0 or every]
            taps = np.array([divmod(k, 2 * r + 1) for k in live], np.int64).reshape(-1, 2)
            self.layers.append({
                "t": t, "r": r, "z": eff["z"], "B": eff["B"],
                "Bnz": [(k, di, dj) for k, (di, dj) in enumerate(np.ndindex(2 * r + 1, 2 * r + 1))
                        if t.B[di, dj] != 0 or every],
                "coef": np.ascontiguousarray(eff["A"][live], dtype=self.ft), "taps": taps,
                "inv_tau": eff["inv_tau"].astype(self.ft),
                "src": None if lay.input is None else net.index[lay.input]})
        self.noise = backend.params["noise"] * np.sqrt(self.dt) / NOISE_SD[
            backend.noise_generator]
        n = len(net.layers)
        self.x = [np.zeros(self.shape) for _ in range(n)]
        self.y = [np.zeros(self.shape) for _ in range(n)]
        self.u = [np.zeros(self.shape) for _ in range(n)]
        self.g = [self._g(q, self.u[q]) for q in range(n)]

    def _g(self, q, u):
        L = self.layers[q]
        h, w = self.shape
        r = L["r"]
        g = L["z"].copy()
        upad = padded(u, r, L["t"].boundary, L["t"].boundary.value)
        for k, di, dj in L["Bnz"]:
            g += L["B"][k] * upad[di:di + h, dj:dj + w]
        return g.astype(self.ft)

    def set_input(self, index, values):
        self.u[index] = np.broadcast_to(np.asarray(values, float), self.shape).copy()
        self.g[index] = self._g(index, self.u[index])

    def set_state(self, index, values):
        self.x[index] = np.broadcast_to(np.asarray(values, float), self.shape).copy()
        self.y[index] = np.clip(self.x[index], -1.0, 1.0)

    def output(self, index):
        return self.y[index].copy()

    def advance(self, steps, dt):
        be = self.backend
        for _ in range(steps):
            before = list(self.y)
            for q, L in enumerate(self.layers):
                g = self.g[q] if L["src"] is None else self._g(q, before[L["src"]])
                x = np.ascontiguousarray(self.x[q], dtype=self.ft)
                key = np.random.SeedSequence([be.seed, _NOISE, be.runs]).generate_state(
                    1, np.uint64)[0]
                be.runs += 1
                t = L["t"]
                analog_run(x, g, L["coef"], L["taps"], L["inv_tau"], self.dt, self.noise, key,
                           L["r"], t.boundary.code, t.boundary.value, 1, 0.0,
                           generator=be.noise_generator)
                state = x.astype(np.float64)
                self.x[q], self.y[q] = state, state.copy()


class ContinuousAnalogNetwork:
    """The network slot of an analog chip in continuous time (``analog.time: continuous``).

    An analog array has no time step: a run of T tau is integrated here at the profile's
    ``substep`` (T is split into ceil(T / substep) equal steps), whatever dt the program
    or the compiler wrote, so a program's dt is only a hint. The temporal noise keeps its
    intensity per sqrt(tau) at any step. All layers and steps of a run are one kernel call
    (:func:`cnnum.kernels.smallnet.small_fsr_run`), with this chip instance's per-cell
    coefficients (``effective_coefficients``) and its own counter-based noise stream.
    """

    def __init__(self, backend, net, shape, dt: float):
        backend.check_shape(shape)
        self.backend = backend
        self.shape = tuple(int(s) for s in shape)
        self.substep = float(backend.params.get("network_substep") or backend.params["substep"])
        n = len(net.layers)
        cells = self.shape[0] * self.shape[1]
        loaded = [backend.load(lay.template) for lay in net.layers]
        flat = net.flat(self.shape)
        r = flat.radius
        k = (2 * r + 1) ** 2
        self.A = np.zeros((n, k, cells))
        self.B = np.zeros((n, k, cells))
        self.z = np.zeros((n, cells))
        self.inv_tau = np.zeros((n, cells))
        self.tables, self.src = flat.tables, flat.inputs
        self.fills = np.zeros(n)
        for q, t in enumerate(loaded):
            eff = backend.effective_coefficients(t, self.shape, application=backend.runs)
            at = _embed(t.radius, r)
            self.A[q, at] = eff["A"].reshape(len(at), cells)
            self.B[q, at] = eff["B"].reshape(len(at), cells)
            self.z[q] = np.ravel(eff["z"])
            self.inv_tau[q] = np.ravel(eff["inv_tau"])
            self.fills[q] = t.boundary.value
        self.noise = float(backend.params["noise"])
        self.key = np.random.SeedSequence([backend.seed, _NOISE, 1 << 20, backend.runs]) \
            .generate_state(1, np.uint64)[0]
        backend.runs += 1          # a network load takes one run number of the chip's noise
        self._plans = {}           # (steps, dt) of an advance: (substeps, substep, noise)
        self.step = 0
        self.x = np.zeros((n, cells))
        self.g0 = self.z.copy()

    def set_input(self, index, values):
        v = np.asarray(values, float)
        u = (np.ascontiguousarray(v).reshape(-1) if v.shape == self.shape   # per tick: cheap
             else np.ascontiguousarray(np.broadcast_to(v, self.shape)).reshape(-1))
        fold_input(u, self.B[index], self.z[index], self.tables[index],
                   float(self.fills[index]), self.g0[index])

    def set_state(self, index, values):
        self.x[index] = np.broadcast_to(np.asarray(values, float), self.shape).ravel()

    def output(self, index):
        # np.maximum/np.minimum: np.clip's result, without its per-call checks
        return np.minimum(np.maximum(self.x[index], -1.0), 1.0).reshape(self.shape)

    def advance(self, steps, dt):
        plan = self._plans.get((steps, dt))
        if plan is None:        # a control loop advances by the same run every tick
            total = steps * dt
            n = max(1, int(np.ceil(total / self.substep - 1e-9)))
            h = total / n
            plan = self._plans[steps, dt] = (n, h, np.full(len(self.x),
                                                            self.noise * np.sqrt(h)))
        n, h, amp = plan
        self.step = small_fsr_run(self.x, self.g0, self.A, self.B, self.z, self.inv_tau,
                                  self.tables, self.fills, self.src, amp, h, n,
                                  self.key, self.step)


class ControllerChain:
    """A control tick on a :class:`ContinuousAnalogNetwork` with counter-based LAM write
    errors (see :meth:`cnnum.backends.base.Backend.controller_chain`) in one compiled
    call (:func:`cnnum.kernels.analog_memory.controller_tick`): the kernels ``io_in``,
    ``store``, ``recall``, ``set_input``, ``advance``, ``output`` and ``io_out`` call, in
    their order, on the same values, without their per-call set-up. The decay factors are
    the backend's ``retention`` (its formula, :func:`~cnnum.backends.analog.kept`), as
    ``recall``'s; OUT's vectors are the rows of one array; the backend's write
    counter and the slot's noise step advance as theirs do."""

    def __init__(self, backend, slot, in_layer: int, out_layers):
        p = backend.params
        self.backend, self.slot, self.shape, k = backend, slot, slot.shape, len(out_layers)
        cells = slot.shape[0] * slot.shape[1]
        self._k, self._lams, self._outs = k, (1 + k, *self.shape), (k, cells)
        self._keeps = np.empty(1 + k)
        self._decay = float(p["lam_decay_per_s"])      # the backend's retention, per read
        # The kernel's arguments that stay the same objects tick after tick (the slot's
        # arrays change in place, never rebound), gathered once: a tick's cost is mostly
        # per call.
        self._chip = (int(p["dac_bits"]), int(p["adc_bits"]), float(p["lam_write_error"]),
                      backend._lam_key)
        self._net = (float(p["lam_droop_to"]), int(in_layer), slot.x, slot.g0, slot.A,
                     slot.B, slot.z, slot.inv_tau, slot.tables, slot.fills, slot.src)
        self._out_layers = np.array(out_layers, np.int64)
        self._scratch = np.empty((2, cells))

    def tick(self, values, t_write, t_read, times, steps, dt):
        slot, backend, keeps, k, decay = self.slot, self.backend, self._keeps, self._k, \
            self._decay
        n, h, amp = slot._plans[steps, dt]
        t_in = float(t_write)
        keeps[0] = kept(decay, t_in, float(t_read))
        for i, (t_w, t_r) in enumerate(times, 1):
            keeps[i] = kept(decay, float(t_w), float(t_r))
        lams, outs = np.empty(self._lams), np.empty(self._outs)   # the LAMs, OUT's vectors
        write = backend.writes
        backend.writes += 1 + k
        slot.step = controller_tick(
            np.ascontiguousarray(values, dtype=float).reshape(-1), *self._chip, write, keeps,
            *self._net, amp, h, n, slot.key, slot.step, self._out_layers, lams, outs,
            self._scratch)
        return (StoredLAM(lams[0], t_in),
                [StoredLAM(lams[i], float(times[i - 1][0])) for i in range(1, k + 1)], outs)


def _embed(r: int, R: int) -> np.ndarray:
    """Positions of a radius-r template's taps in a radius-R tap list."""
    return np.array([(di + R - r) * (2 * R + 1) + dj + R - r
                     for di in range(2 * r + 1) for dj in range(2 * r + 1)])
