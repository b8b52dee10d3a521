"""Machine state and the dispatch loop.

State: local analog memories (LAMs, kept through the backend's ``store``/``recall`` so a
chip can quantise them or let them decay), local logic memories (LLMs, boolean arrays),
template slots, integer registers, the flag, the program counter, the call stack and the
I/O ports. The code is decoded once into ``(bound handler, operands)`` pairs; each
handler returns the next program counter (negative: halt or yield).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import backends
from ..errors import BudgetError, CnnumError, MachineError
from ..isa import chipcheck
from ..isa.codec import LAM_LIMIT, decode
from ..isa.disasm import instruction_text
from ..isa.image import MAGIC, Program, read_image
from .ops import HALT, REG_BITS, YIELD, Operations

MAX_CELLS = 1 << 24   # a 4096x4096 array; every LAM of it is 128 MiB of float64
STATUS = {HALT: "halt", YIELD: "yield"}


def load_program(source, chip=None, seed: int = 0) -> Program:
    """A Program from a Program, a ``.cnnb`` image or a ``.cnnasm`` source path.

    The name decides first (``*.cnnb``, the file ``.cnnb`` included, is an image, and a
    damaged one is refused as one; ``*.cnnasm`` is source); any other name is an image if
    it starts with the image's magic number, else source."""
    if isinstance(source, Program):
        return source
    path = Path(source)
    name = path.name.lower()
    if name.endswith(".cnnb"):
        return read_image(path)
    if not name.endswith(".cnnasm"):
        with open(path, "rb") as f:
            if f.read(4) == MAGIC:
                return read_image(path)
    from ..isa import assemble_file

    return assemble_file(path, chip=chip, seed=seed)


def param_value(port: str, value) -> int:
    """A host parameter as a register holds it: an integer in the 32-bit signed range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise MachineError(f"param port {port} takes an integer, got {value!r}")
    lo, hi = -(1 << (REG_BITS - 1)), (1 << (REG_BITS - 1)) - 1
    if not lo <= int(value) <= hi:
        raise MachineError(f"param port {port}: {value} is outside the registers' range "
                           f"{lo}..{hi}")
    return int(value)


class Machine(Operations):
    """One program on one chip instance.

    ``chip``: a backend name (or Backend); ``max_instructions`` and ``max_chip_time``
    (seconds) bound each :meth:`run`; ``stack_depth`` bounds CALL nesting (default: the
    chip's ``call_stack_depth``); ``tracer``: a
    recorder wrapped around every instruction (:mod:`.observe`, :mod:`.vcd`), or a list. The program
    must have been assembled for this chip, or for none (``check_target``).
    """

    def __init__(self, program: Program, chip="ideal", seed: int = 0, *,
                 max_instructions: int = 10_000_000, max_chip_time: float | None = None,
                 stack_depth: int | None = None, tracer=None, profiler=None,
                 check_target: bool = True):
        if not isinstance(program, Program):
            raise MachineError(f"expected an assembled Program, got {type(program).__name__}")
        self.program = program
        self.backend = backends.get(chip, seed=seed)
        self.backend.auto_io = False   # values stay on chip; IN/OUT do the DAC/ADC
        if check_target:
            self.check_target()
        self.check_chip()
        res = self.backend.resources
        self.lams = [None] * min(res.lams, LAM_LIMIT)
        self.llms = [None] * min(res.llms, 256)
        self.slots = [None] * min(res.template_slots, 256)
        self.regs = [0] * 256
        self.flag = False
        self.mask = None   # the fixed-state mask (MASK): cells that keep their state
        self.pc = 0
        self.stack: list[int] = []
        self.stack_depth = res.call_stack_depth if stack_depth is None else stack_depth
        self.shape = tuple(program.array) if program.array else None
        self.inputs: dict[str, np.ndarray] = {}
        self.outputs: dict[str, object] = {}
        self.chip_time = 0.0
        self.executed = 0
        self.halted = False
        self.max_instructions = max_instructions
        self.max_chip_time = max_chip_time
        self._budget_end = None   # chip time at which the running budget ends
        if max_chip_time is not None:
            self.check_budget_possible()
        self.dt = program.dt or None
        self._ports = {p.name: p for p in program.ports}
        self.tracer, self.profiler = tracer, profiler
        self._appended: set[str] = set()   # ports OUTR appended to in the current run
        self._ops = self.decode_all()
        self._plan = None   # the control loop as one call (plan_ticks), once asked for

    # --- set-up ------------------------------------------------------------------------

    def check_target(self) -> None:
        """An image assembled for one chip runs on that chip (its coefficients are at that
        chip's precision); images assembled without a chip ('any') run anywhere."""
        target = self.program.target
        if target not in ("any", self.backend.name):
            raise MachineError(f"the program was assembled for chip {target} "
                               f"v{self.program.target_version}, not {self.backend.name}; "
                               "reassemble it for this chip (or pass check_target=False)")

    def check_chip(self) -> None:
        found = chipcheck.problems(self.program, self.backend.resources, self.backend.name)
        if self.program.array and self.program.array[0] * self.program.array[1] > MAX_CELLS:
            found.append((None, f"array {self.program.array[0]}x{self.program.array[1]} has "
                          f"more than {MAX_CELLS} cells"))
        if found:
            raise MachineError("program does not fit the chip: "
                               + "; ".join(message for _, message in found))

    def check_budget_possible(self) -> None:
        """A chip-time budget on a chip whose timing model prices no transient would
        never stop one: refused rather than silently unbounded."""
        if self.backend.steps_within(1.0, 1.0, 1) is None:
            name = (self.backend.profile.label if self.backend.profile is not None
                    else self.backend.name)
            raise MachineError(f"chip {name} charges no chip time for transients, so a "
                               "chip-time budget cannot bound them; use a chip with a timing "
                               "model (ideal v3 or later, castle12, ace16k)")

    def decode_all(self) -> list:
        ops = []
        for address, word in enumerate(self.program.code):
            ins, codes = decode(word)
            handler = getattr(self, "op_" + ins.mnemonic.lower())
            args = tuple(self.operand(op, code)
                         for op, code in zip(ins.operands, codes, strict=True))
            tracers = self.tracer if isinstance(self.tracer, (list, tuple)) else [self.tracer]
            for wrap in (self.profiler, *tracers):
                if wrap is not None:
                    handler = wrap.wrap(self, address, ins, handler)
            ops.append((handler, args))
        ops.append((self.op_past_end, ()))
        return ops

    def operand(self, op, code: int):
        """What the handler is given for an operand: its kind decides (cnnum.isa.operands)."""
        return op.kind.rules.bind(code, self.program)

    def text(self, address: int) -> str:
        """The instruction at ``address`` as source text."""
        return instruction_text(self.program, self.program.code[address])

    # --- the host's side -----------------------------------------------------------------

    def bind(self, port: str, value) -> None:
        """Give an input port its picture (2-D array), sensor vector (1-D) or host
        parameter (an integer of the registers' 32-bit range)."""
        p = self._ports.get(port)
        if p is None or p.direction != "in":
            names = [n for n, q in self._ports.items() if q.direction == "in"]
            raise MachineError(f"no input port {port!r}; input ports: "
                               f"{', '.join(names) or 'none'}")
        if p.kind == "param":
            self.inputs[port] = param_value(port, value)
            return
        a = np.asarray(value, dtype=float)
        if a.ndim != (2 if p.kind == "picture" else 1) or a.size == 0:
            want = "2-D picture" if p.kind == "picture" else "1-D vector"
            raise MachineError(f"port {port} takes a {want}, got shape {a.shape}")
        finite = (all(map(math.isfinite, a.ravel().tolist())) if a.size <= 64
                  else bool(np.isfinite(a).all()))
        if not finite:
            raise MachineError(f"port {port}: NaN or infinite values")
        self.inputs[port] = a

    def output(self, port: str):
        if port not in self._ports or self._ports[port].direction != "out":
            names = [n for n, q in self._ports.items() if q.direction == "out"]
            raise MachineError(f"no output port {port!r}; output ports: "
                               f"{', '.join(names) or 'none'}")
        if port not in self.outputs:
            raise MachineError(f"port {port} has not been written yet")
        return self.outputs[port]

    def lam(self, index: int) -> np.ndarray:
        """What LAM ``index`` holds now (through the chip's memory model)."""
        return self.read_lam(index)

    def llm(self, index: int) -> np.ndarray:
        return self.read_llm(index).copy()

    def reg(self, index: int) -> int:
        return self.regs[index]

    def reset(self) -> None:
        """Start the program again from address 0 (memories are kept; the fixed-state
        mask, a setting of the run, is cleared)."""
        self.pc, self.halted, self.stack, self.mask = 0, False, [], None

    # --- running -----------------------------------------------------------------------

    def plan_ticks(self) -> bool:
        """From now on, run the loop the machine stands at (after a YIELD) as one call per
        tick where it is a controller's tick and the chip offers the chain for it
        (:mod:`.plan`: the same results, bit for bit); returns whether it will."""
        from .plan import TickPlan

        self._plan = TickPlan.build(self)
        return self._plan is not None

    def run(self) -> str:
        """Run to HALT or to the next YIELD; returns 'halt' or 'yield'."""
        if self.halted:
            raise MachineError("the program has halted; call reset() to run it again")
        if self._plan is not None and self._plan.usable():
            return self._plan.run()
        if self._appended:
            self._clear_appended()
        if self.max_chip_time is not None:
            return self._run_budgeted()
        ops = self._ops
        pc = self.pc
        left = self.max_instructions
        try:
            while pc >= 0 and left:
                self.pc = pc
                fn, args = ops[pc]
                pc = fn(pc, *args)
                left -= 1
        except CnnumError as exc:
            self.executed += self.max_instructions - left
            raise self.located(exc) from None
        return self._stopped(pc, left)

    def _clear_appended(self) -> None:
        """OUTR values are those of the latest run (one control tick)."""
        for name in self._appended:
            self.outputs.pop(name, None)
        self._appended = set()

    def _run_budgeted(self) -> str:
        ops, pc, left = self._ops, self.pc, self.max_instructions
        self._budget_end = end = self.chip_time + self.max_chip_time
        try:
            while pc >= 0 and left:
                self.pc = pc
                fn, args = ops[pc]
                pc = fn(pc, *args)
                left -= 1
                if self.chip_time > end:
                    raise BudgetError(f"chip-time budget of {self.max_chip_time:g} s exhausted")
        except CnnumError as exc:
            self.executed += self.max_instructions - left
            raise self.located(exc) from None
        finally:
            self._budget_end = None
        return self._stopped(pc, left)

    def budget_left(self) -> float | None:
        """Chip seconds the running instruction may still spend (None: no budget)."""
        return None if self._budget_end is None else self._budget_end - self.chip_time

    def budget_stop(self, what: str, steps: tuple[int, int]) -> None:
        """A transient the budget stopped: the fault, after its chip time was charged."""
        done, planned = steps
        raise BudgetError(f"chip-time budget of {self.max_chip_time:g} s exhausted during "
                          f"the {what} (stopped after {done} of {planned} steps)")

    def _stopped(self, pc: int, left: int) -> str:
        self.executed += self.max_instructions - left
        if pc >= 0:
            self.pc = pc
            raise self.located(BudgetError(f"instruction budget of {self.max_instructions} "
                                           "exhausted (runaway program?)"))
        if pc == HALT:
            self.halted = True
        return STATUS[pc]

    def where(self, address: int) -> str:
        """An address and the instruction there, as faults name them."""
        if 0 <= address < len(self.program.code):
            return f"at {address} ({self.text(address)})"
        return f"at {address}"

    def located(self, exc: CnnumError) -> MachineError:
        """``exc`` as one line naming the faulting instruction and its address (a budget
        fault stays a BudgetError)."""
        message = exc.message if isinstance(exc, MachineError) else str(exc)
        cls = type(exc) if isinstance(exc, MachineError) else MachineError
        return cls(f"{self.where(self.pc)}: {message}")

    def run_to_halt(self, max_yields: int = 1_000_000) -> int:
        """Run through yields until HALT; returns the number of yields passed."""
        for n in range(max_yields + 1):
            if self.run() == "halt":
                return n
        raise BudgetError(f"no HALT after {max_yields} yields")

    def _repr_html_(self) -> str:
        """Jupyter shows a machine as its output ports: pictures inline, vectors as text."""
        from .observe import outputs_html

        return outputs_html(self)
