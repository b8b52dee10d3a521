"""Instruction words: encode operand codes into a word, decode and check a word.

Operand codes are small integers whose meaning depends on the operand kind (see the
``operand_kinds`` of isa/instructions.yaml and :mod:`.operands`, which checks them): memory,
slot and register indices, indices into the image's tables (templates, networks, ports,
constant pool), code addresses, integers.
"""

from __future__ import annotations

from ..errors import ImageError
from .operands import LAM_LIMIT, POOL_LIMIT
from .table import Instruction, InstructionSet, instruction_set

__all__ = ["LAM_LIMIT", "POOL_LIMIT", "check_program", "decode", "encode", "to_signed"]


def to_signed(code: int, bits: int) -> int:
    return code - (1 << bits) if code >= 1 << (bits - 1) else code


def encode(ins: Instruction, codes) -> int:
    """The word of ``ins`` with operand codes ``codes`` (already range-checked)."""
    isa = instruction_set()
    word = ins.opcode << isa.opcode_field.lsb
    for op, code in zip(ins.operands, codes, strict=True):
        word |= (code & op.field.mask) << op.field.lsb
    return word


def decode(word: int, isa: InstructionSet | None = None):
    """``(instruction, codes)`` of a word, or ImageError for a word no instruction makes."""
    isa = isa or instruction_set()
    opf = isa.opcode_field
    opcode = (word >> opf.lsb) & opf.mask
    ins = isa.by_opcode.get(opcode)
    if ins is None:
        raise ImageError(f"unknown opcode 0x{opcode:02X} in word 0x{word:016X}")
    used = opf.mask << opf.lsb
    codes = []
    for op in ins.operands:
        code = (word >> op.field.lsb) & op.field.mask
        if op.kind.rules.signed:
            code = to_signed(code, op.field.width)
        codes.append(code)
        used |= op.field.mask << op.field.lsb
    if word & ~used & ((1 << isa.word_bits) - 1):
        raise ImageError(f"{ins.mnemonic}: bits set outside its operand fields in word "
                         f"0x{word:016X}")
    return ins, tuple(codes)


def check_program(program, origin: str = "<image>") -> None:
    """Every word decodes and every reference points into the image's tables."""
    isa = instruction_set()
    if program.isa_version != isa.version:
        raise ImageError(f"made for ISA version {program.isa_version}; this cnnum runs "
                         f"version {isa.version}", file=origin)
    for what, names in (("template", [t.name for t in program.templates]),
                        ("port", [p.name for p in program.ports]),
                        ("network", [n.name for n in program.networks])):
        if len(set(names)) != len(names):
            raise ImageError(f"two {what}s have the same name", file=origin)
    for tname, tindex in _network_refs(program):
        if tindex >= len(program.templates):
            raise ImageError(f"network {tname}: template {tindex} is not in the table",
                             file=origin)
    for address, word in enumerate(program.code):
        try:
            ins, codes = decode(word, isa)
        except ImageError as exc:
            raise ImageError(f"word {address}: {exc.message}", file=origin) from None
        for op, code in zip(ins.operands, codes, strict=True):
            problem = op.kind.rules.check(code, program, ins.mnemonic, op)
            if problem:
                raise ImageError(f"word {address} ({ins.mnemonic}): {problem}", file=origin)
    for name, address in program.symbols.items():
        if address > len(program.code):
            raise ImageError(f"symbol {name} points past the code ({address})", file=origin)


def _network_refs(program):
    for net in program.networks:
        names = [name for name, _, _ in net.layers]
        if not names or len(set(names)) != len(names):
            raise ImageError(f"network {net.name}: layer names must be unique and present")
        for _, tindex, src in net.layers:
            if src is not None and src >= len(net.layers):
                raise ImageError(f"network {net.name}: input layer {src} does not exist")
            yield net.name, tindex
