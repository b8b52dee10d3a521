"""A controller program's control tick as a plan: the closed loop's fast path.

A compiled controller runs the same loop every control tick::

    tick: IN lamA, sensors        ; the host's sensor vector through the DAC into a LAM
          NIN s, L, lamA          ; the network's input layer reads it
          NRUN s, T               ; the network runs T tau
          NOUT lamB, s, L1        ; each driven layer into a LAM ...
          OUT port1, lamB         ; ... and out through the ADC (one pair per port)
          ...
          YIELD
          JMP tick

Run instruction by instruction, most of a tick's cost is per call (dispatch, operand
checks, small arrays made and reshaped). :class:`TickPlan` recognises that loop where the
machine stands after a YIELD and runs it as one call: the chip time each instruction
charges is worked out once (the same table formulas, the same increments added in the
same order), and the chip's converters, LAM writes and reads, the network's input, run
and outputs go through the backend's :meth:`~cnnum.backends.base.Backend.controller_chain`
(analog v4 and fixed point: one compiled call of the kernels the general handlers call),
on the same values. A chip that offers no chain (a fixed-point chip in strict mode, whose
saturation error names its instruction), a tracer or profiler, a chip-time budget, or any
other loop: no plan, the general dispatch loop runs. The results are the general path's
bit for bit: states, LAMs, outputs, chip time, counters, saturation counts
(tests/test_machine_plan.py runs both side by side).
"""

from __future__ import annotations

from .networks import CheckedSlot


class _Charges:
    """Stands in for the machine while a cost formula runs: records what it adds."""

    def __init__(self, machine):
        self.backend = machine.backend
        self.shape = machine.shape
        self.added: list[float] = []

    @property
    def chip_time(self) -> float:
        return 0.0

    @chip_time.setter
    def chip_time(self, value: float) -> None:
        self.added.append(value)      # 0.0 + x is x: the increment, exactly


def _charges(machine, pc: int, measured=None) -> tuple[float, ...]:
    probe = _Charges(machine)
    machine.cost_at[pc](probe, measured)
    return tuple(probe.added)


class TickPlan:
    """The loop at ``machine.pc`` as one call, or :meth:`build` says None."""

    @classmethod
    def build(cls, machine) -> TickPlan | None:
        m = machine
        if (m.tracer is not None or m.profiler is not None or m.max_chip_time is not None
                or m.mask is not None or m.halted or m.shape is None):
            return None
        ops, start = m._ops, m.pc
        if not 0 <= start < len(ops) - 1:
            return None
        fn, args = ops[start]
        if fn != m.op_jmp:
            return None
        pc = args[0]
        body = []                               # (handler, args, address) from the target
        while 0 <= pc < len(ops) - 1 and len(body) < 64:
            fn, args = ops[pc]
            body.append((fn, args, pc))
            if fn == m.op_yield:
                break
            pc += 1
        if not body or body[-1][0] != m.op_yield or body[-1][2] + 1 != start:
            return None
        return cls._from_body(m, start, body)

    @classmethod
    def _from_body(cls, m, start, body) -> TickPlan | None:
        names = [fn.__name__ for fn, _, _ in body]
        pairs = (len(body) - 4) // 2
        if (len(body) < 6 or names[:3] != ["op_in", "op_nin", "op_nrun"]
                or names[3:-1] != ["op_nout", "op_out"] * pairs):
            return None
        (_, (lam_in, port), a_in), (_, (s, layer, src), a_nin), (_, (s2, time), a_run) = body[:3]
        if port.kind != "vector" or src != (False, lam_in) or s2 != s:
            return None
        slot = m.slots[s] if s < len(m.slots) else None
        if not isinstance(slot, CheckedSlot) or layer >= slot.n:
            return None
        outs = []
        for k in range(pairs):
            (_, (dst, s3, lay), a_nout), (_, (oport, osrc), a_out) = body[3 + 2 * k:5 + 2 * k]
            if s3 != s or osrc != dst or oport.kind != "vector" or lay >= slot.n:
                return None
            outs.append((dst, lay, oport.name, a_nout, a_out))
        lams = [lam_in] + [o[0] for o in outs]
        if max(lams) >= len(m.lams):
            return None
        chain = m.backend.controller_chain(slot.inner, m.shape, layer,
                                           [o[1] for o in outs])
        if chain is None:
            return None
        cells = m.shape[0] * m.shape[1]
        # What the instructions charge per tick: NRUN's measure is its advance's, which a
        # fixed T makes the same every tick (the slot caches its steps).
        steps = slot._steps.get(time)
        if steps is None:
            return None
        tau = steps * slot.dt
        plan = cls()
        plan.machine, plan.start, plan.count = m, start, len(body) + 1
        plan.port, plan.lam_in, plan.layer, plan.slot, plan.time = (port.name, lam_in,
                                                                    layer, slot, time)
        plan.chain, plan.cells, plan.outs, plan.s, plan.steps = chain, cells, outs, s, steps
        plan.c_in = _charges(m, a_in, cells)
        plan.c_nin = _charges(m, a_nin)
        plan.c_run = _charges(m, a_run, (tau, steps, slot.cells))
        plan.c_outs = [(_charges(m, a_nout), _charges(m, a_out, cells))
                       for _, _, _, a_nout, a_out in outs]
        plan.yield_pc = body[-1][2] + 1
        return plan

    def usable(self) -> bool:
        """Whether this run may take the plan (else the general loop runs, and faults
        where it should): at the loop's start, no budget, the sensor port bound."""
        m = self.machine
        if m.pc != self.start or m.max_chip_time is not None or m._appended \
                or m.max_instructions < self.count or m.slots[self.s] is not self.slot:
            return False
        values = m.inputs.get(self.port)
        return values is not None and values.size == self.cells

    def run(self) -> str:
        """One tick: what the general loop does from the JMP to the YIELD."""
        m = self.machine
        t = m.chip_time
        t_in = t
        for c in self.c_in:
            t += c
        t_nin = t
        for c in self.c_nin:
            t += c
        for c in self.c_run:
            t += c
        times = []
        for c_nout, c_out in self.c_outs:
            t_w = t
            for c in c_nout:
                t += c
            times.append((t_w, t))
            for c in c_out:
                t += c
        stored, written, values = self.chain.tick(m.inputs[self.port], t_in, t_nin, times,
                                                  self.steps, self.slot.dt)
        slot = self.slot                 # what its advance records (budgets cut none)
        slot.cut, slot.last_steps = None, self.steps
        m.lams[self.lam_in] = stored
        for (dst, _, name, _, _), lam, v in zip(self.outs, written, values, strict=True):
            m.lams[dst] = lam
            m.outputs[name] = v
        m.chip_time = t
        m.executed += self.count
        m.pc = self.yield_pc
        return "yield"


__all__ = ["TickPlan"]
