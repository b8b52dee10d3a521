"""The assembler's second pass: instructions to words.

Each operand token is resolved by its kind (from the instruction table; the kinds are
defined in :mod:`.operands`) into a code; a wrong operand is reported at its token with
what would be valid, and encoding goes on so that every error of the file is reported at
once.
"""

from __future__ import annotations

import math

from ..errors import did_you_mean
from .codec import encode
from .lexer import NAME, Token
from .operands import POOL_LIMIT, OperandError
from .table import Instruction, instruction_set


class Encoder:
    def __init__(self, decl, diagnostics):
        self.decl = decl
        self.diag = diagnostics
        self.isa = instruction_set()
        self.pool: list[float] = []
        self.code: list[int] = []
        self.lines: list[int] = []
        self.uses: list[tuple[str, int, Token]] = []   # (kind, index, token) for chip checks

    def run(self):
        for ins in self.decl.instructions:
            word = self.instruction(ins)
            self.code.append(word if word is not None else 0)
            self.lines.append(ins.mnemonic.line)
        if len(self.code) > (1 << 24):
            self.diag.at(self.decl.instructions[-1].mnemonic, "program too long (2^24 words)")
        return self.code

    def instruction(self, st) -> int | None:
        spec = self.isa.by_mnemonic.get(st.mnemonic.text.upper())
        if spec is None:
            self.diag.at(st.mnemonic, f"unknown instruction {st.mnemonic.text!r}"
                         f"{did_you_mean(st.mnemonic.text.upper(), self.isa.mnemonics())}")
            return None
        if len(st.operands) != len(spec.operands):
            where = st.operands[len(spec.operands)] if len(st.operands) > len(spec.operands) \
                else st.mnemonic
            self.diag.at(where, f"{spec.mnemonic} takes {len(spec.operands)} operand"
                         f"{'s' if len(spec.operands) != 1 else ''}: {usage(spec)}")
            return None
        codes, ok = [], True
        self.current = spec
        for op, tok in zip(spec.operands, st.operands, strict=True):
            try:
                codes.append(op.kind.rules.encode(self, op, self.resolve(tok)))
            except OperandError as exc:
                self.diag.at(tok, f"{spec.mnemonic} {op.name}: {exc}")
                ok = False
        return encode(spec, codes) if ok else None

    def resolve(self, tok: Token, depth: int = 0) -> Token:
        """Follow ``.equ`` aliases (keeping the original position for errors)."""
        alias = self.decl.equ.get(tok.text) if tok.kind == NAME else None
        if alias is None:
            return tok
        if depth > 16:
            raise OperandError(f"'.equ {tok.text}' refers to itself")
        target = self.resolve(alias, depth + 1)
        return Token(target.kind, target.text, tok.line, tok.col)

    def constant(self, value: float) -> int:
        """The pool index of ``value`` (an exact match, signed zeros apart), added if new."""
        for i, v in enumerate(self.pool):
            if v == value and math.copysign(1, v) == math.copysign(1, value):
                return i
        if len(self.pool) >= POOL_LIMIT:
            raise OperandError(f"too many distinct constants (the pool holds {POOL_LIMIT})")
        self.pool.append(value)
        return len(self.pool) - 1


def usage(spec: Instruction) -> str:
    return spec.mnemonic + " " + ", ".join(f"{o.name} ({o.kind.syntax})" for o in spec.operands)
