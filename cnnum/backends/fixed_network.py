"""A fast network slot for the CASTLE-style fixed-point chip, bit-identical to SteppedSlot.

The CNN-UM machine's generic network slot (:class:`cnnum.machine.networks.SteppedSlot`)
steps every layer through ``FixedBackend.run`` one Euler step at a time: exact, but about
27 ms per control tick on castle12. This module runs the same integer arithmetic for a
whole network in one compiled call per ``advance``. Another engineer generates Verilog
test vectors from it, so here is the contract, with Fs = state_bits - 2, Ft =
template_frac, h = the machine's dt, and ``q``, ``fold_template`` of :mod:`cnnum.fixedpoint`:

Once per slot (LOADN): each layer's template is checked by ``backend.load`` (radius and
boundary against the chip) and folded with ``backend.fold(template, h)``:
``Aq = rint((h*A + (1-h)*I) 2^Ft)``, ``Bq = rint(h*B 2^Ft)`` (clamped to template_bits;
a coefficient that does not fit is an error or, with ``on_coef_overflow: clamp``, a
warning), ``gz = rint(h*z 2^(Fs+Ft))``. The boundary value is ``bq = q(boundary.value)``.

Per input set (NIN), for a layer with an external input: ``uq = q(u)`` (the value is
quantised once, when it is set), ``g = Bq (*) uq + gz`` in int64, then stored as the
chip stores a run's constant: ``fx.store_constant`` (rounded to ``g_frac`` fraction bits
and clamped to ``g_bits`` = 1 + g_int_bits + g_frac, counted; unchanged when the profile
keeps g whole). A layer that reads another layer stores its g the same way every step
(each step of it is one run of the chip, as in SteppedSlot).

Per step, every layer q reads the states of the *previous* step (``prev``, all layers):

    g   = g_external[q]                     if the layer's input is external (unset: u = 0)
        = store(Bq (*) prev[src] + gz)      if the layer reads layer ``src``
    acc = Aq (*) prev[q] + g                int64, then clamped to acc_bits (counted)
    v   = (acc + half) >> Ft                half = 2^(Ft-1) for 'nearest', 0 for 'truncate'
    x[q] = clamp(v, -2^Fs, 2^Fs)

Both correlations read neighbours outside the array through layer q's own template
boundary (fixed: ``bq``; zero-flux: the edge cell; periodic: modulo), exactly as
``FixedBackend._run`` pads input and state with the running template's boundary.
Correlation order: ``K[di][dj]`` weights the cell at (i+di-r, j+dj-r).

States live as integers; ``output`` returns ``x / 2^Fs`` (exact in float64). Before the
first step after ``set_state`` the output is ``clip(values, -1, 1)`` as given, as in
SteppedSlot (the state is quantised with ``q`` when stepping starts). Accumulator
saturations go through :class:`cnnum.fixedpoint.Saturations` (an error in strict mode).
"""

from __future__ import annotations

import numpy as np

from .. import fixedpoint as fx
from ..errors import StabilityError
from ..kernels.fixed_grid import state_codes
from ..kernels.smallnet import fixed_advance, fixed_input_term, fixed_tick
from ..template import _grow

# the kernel's stored-g word where g is kept whole: no bits dropped, the int64 range
_WHOLE = (0, 0, int(np.iinfo(np.int64).min), int(np.iinfo(np.int64).max))


class FixedChain:
    """A control tick's memory and I/O chain on a :class:`FixedNetwork` (see
    :meth:`cnnum.backends.base.Backend.controller_chain`), in one compiled call
    (:func:`cnnum.kernels.smallnet.fixed_tick`): values live on the state grid, so IN, a
    LAM write and OUT are each ``FixedBackend._grid``, a LAM read is a copy, NIN is the
    slot's ``set_input`` and NOUT reads its outputs; saturations are counted as those
    calls count them (a strict chip has no chain: see ``FixedBackend.controller_chain``)."""

    def __init__(self, backend, slot, in_layer: int, out_layers):
        self.slot, self.shape, k = slot, slot.shape, len(out_layers)
        cells = self.shape[0] * self.shape[1]
        self._k, self._lams, self._outs = k, (1 + k, *self.shape), (k, cells)
        # The kernel's arguments but the values and the step count, gathered once: the
        # slot's arrays change in place, never rebound, and a tick's cost is mostly per call.
        self._net = (backend.format.Fs, int(in_layer), slot.x, slot.prev, slot.gext, slot.gz,
                     slot.Aq, slot.Bq, slot.src, slot.tables, slot.fills, slot.fmt.Ft,
                     slot.half, slot.fmt.one, slot.lo, slot.hi, slot.g_word)
        self._io = (np.array(out_layers, np.int64), slot.y, np.empty(cells))

    def tick(self, values, t_write, t_read, times, steps, dt):
        slot = self.slot
        lams, outs = np.empty(self._lams), np.empty(self._outs)   # the LAMs, OUT's vectors
        nin, nsat, gsat = fixed_tick(np.ascontiguousarray(values, dtype=float).reshape(-1),
                                     *self._net, int(steps), *self._io, lams, outs)
        if nin or nsat or gsat:            # as set_input, then advance, report them
            sat = slot.sat
            sat.report("constant", int(nin), slot._g_detail)
            slot.saturations += int(nsat)
            sat.report("accumulator", int(nsat), slot._acc_detail)
            sat.report("constant", int(gsat), slot._g_detail)
        return lams[0], lams[1:], outs      # (the rows: the NOUTs' LAMs, OUT's vectors)


class FixedNetwork:
    """The network slot of :class:`~cnnum.backends.fixed.FixedBackend` (module doc)."""

    def __init__(self, backend, net, shape, dt: float):
        h = float(dt)
        if not 0.0 < h <= 1.0:
            raise StabilityError(f"chip {backend.name} folds h = dt into its templates and "
                                 f"needs 0 < h <= 1, got {h:g}", field="dt")
        backend.check_shape(shape)
        self.backend = backend
        self.fmt = fmt = backend.format
        # what a saturation report says (made once: set_input and advance run every tick)
        self._g_detail = f"network on chip {backend.name} ({fmt.g_bits}-bit stored g)"
        self._acc_detail = f"network on chip {backend.name} ({fmt.acc_bits}-bit accumulator)"
        self._Fs = fmt.Fs
        self.shape = tuple(int(s) for s in shape)
        cells = self.shape[0] * self.shape[1]
        n, r = len(net.layers), net.radius
        self.sat = fx.Saturations(strict=backend.strict)
        k2 = (2 * r + 1) ** 2
        flat = net.flat(self.shape)
        self.tables, self.src = flat.tables, flat.inputs
        self.Aq = np.zeros((n, k2), np.int64)
        self.Bq = np.zeros((n, k2), np.int64)
        self.gz = np.zeros((n, cells), np.int64)
        self.fills = np.zeros(n, np.int64)
        self.folded = []
        for q, lay in enumerate(net.layers):
            t = backend.load(lay.template)
            f = backend.fold(t, h, self.sat)
            self.folded.append(f)
            self.Aq[q] = _grow(f.Aq, r).astype(np.int64).ravel()
            self.Bq[q] = _grow(f.Bq, r).astype(np.int64).ravel()
            self.gz[q] = np.broadcast_to(np.asarray(f.gz, np.int64), self.shape).ravel()
            self.fills[q] = int(fx.quantize_state(t.boundary.value, fmt))
        self.gext = self.gz.copy()
        for q in range(n):
            self.set_input(q, 0.0)   # an unset input is zero (a fixed boundary still counts)
        self.x = np.zeros((n, cells), np.int64)
        self.prev = np.zeros_like(self.x)
        self.y = np.zeros((n, cells))       # outputs as float (see the module doc)
        self.half = (1 << (fmt.Ft - 1)) if fmt.rounding == "nearest" else 0
        self.lo, self.hi = fmt.acc_limits
        self.g_word = fmt.g_word or _WHOLE
        self.names = net.names
        self.saturations = 0

    def _quantised(self, values) -> np.ndarray:
        """The state codes of ``values`` (fx.quantize_state), in one compiled call."""
        v = np.asarray(values, float)
        a = (np.ascontiguousarray(v).reshape(-1) if v.shape == self.shape
             else np.ascontiguousarray(np.broadcast_to(v, self.shape)).reshape(-1))
        out = np.empty(a.size, np.int64)
        state_codes(a, self._Fs, out)
        return out

    def set_input(self, index, values):
        uq = self._quantised(values)
        fixed_input_term(self.Bq[index], uq, self.tables[index], self.fills[index],
                    self.gz[index], self.gext[index])
        if self.fmt.g_int_bits is not None:
            self.gext[index], n = fx.store_constant(self.gext[index], self.fmt)
            self.sat.report("constant", n, self._g_detail)

    def set_state(self, index, values):
        a = np.broadcast_to(np.asarray(values, float), self.shape).ravel()
        self.x[index] = fx.quantize_state(a, self.fmt)
        self.y[index] = np.clip(a, -1.0, 1.0)

    def output(self, index):
        return self.y[index].reshape(self.shape).copy()

    def states(self) -> np.ndarray:
        """The integer states (layers, cells): what a hardware model holds."""
        return self.x.copy()

    def advance(self, steps, dt):
        n, ng = fixed_advance(self.x, self.prev, self.gext, self.gz, self.Aq, self.Bq,
                              self.src, self.tables, self.fills, self.fmt.Ft, self.half,
                              self.fmt.one, self.lo, self.hi, *self.g_word, int(steps))
        self.saturations += int(n)
        self.sat.report("accumulator", int(n), self._acc_detail)
        self.sat.report("constant", int(ng), self._g_detail)
        np.divide(self.x, float(self.fmt.one), out=self.y)
