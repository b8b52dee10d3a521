"""The instruction table (``isa/instructions.yaml``) as validated, typed data.

Everything that knows about instructions (assembler, disassembler, machine dispatch,
reference page) asks :func:`instruction_set` instead of hard-coding them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache

from .. import data, yamlio
from ..errors import IsaError
from .costs import FORMULAS
from .operands import KINDS, Kind

# The operand kinds and costs the toolchain knows how to handle; the table may use only these.
KNOWN_KINDS = set(KINDS)
KNOWN_COSTS = set(FORMULAS)
TOP_KEYS = {"isa", "version", "word_bits", "fields", "operand_kinds", "costs", "groups",
            "instructions", "semantics"}
OPTIONAL_KEYS = {"semantics"}
INSTRUCTION_KEYS = {"mnemonic", "opcode", "group", "cost", "operands", "doc"}


@dataclass(frozen=True)
class Field:
    name: str
    lsb: int
    width: int
    doc: str

    @property
    def mask(self) -> int:
        return (1 << self.width) - 1


@dataclass(frozen=True)
class OperandKind:
    name: str
    bits: int
    syntax: str
    doc: str
    rules: Kind = field(compare=False, repr=False)   # how it is encoded, checked, bound, shown


@dataclass(frozen=True)
class Operand:
    name: str
    kind: OperandKind
    field: Field


@dataclass(frozen=True)
class Instruction:
    mnemonic: str
    opcode: int
    group: str
    cost: str
    operands: tuple[Operand, ...]
    doc: str

    @property
    def signature(self) -> str:
        return self.mnemonic + (" " + ", ".join(o.name for o in self.operands)
                                if self.operands else "")


@dataclass(frozen=True)
class InstructionSet:
    name: str
    version: int
    word_bits: int
    fields: dict[str, Field]
    kinds: dict[str, OperandKind]
    costs: dict[str, str]
    groups: dict[str, str]
    instructions: tuple[Instruction, ...]
    semantics: tuple[tuple[str, str], ...] = ()   # (title, text): what holds on every chip

    def __post_init__(self):
        object.__setattr__(self, "by_mnemonic", {i.mnemonic: i for i in self.instructions})
        object.__setattr__(self, "by_opcode", {i.opcode: i for i in self.instructions})

    @property
    def opcode_field(self) -> Field:
        return self.fields["op"]

    def mnemonics(self) -> list[str]:
        return [i.mnemonic for i in self.instructions]


@cache
def instruction_set() -> InstructionSet:
    """The bundled instruction set, loaded and validated once."""
    return load(data.path("isa", "instructions.yaml"))


def load(path) -> InstructionSet:
    return build(yamlio.load(path, IsaError))


def build(doc: yamlio.Located) -> InstructionSet:
    """Validate a table document (see isa/instructions.yaml) into an :class:`InstructionSet`."""
    top = doc.data
    if not isinstance(top, dict):
        raise doc.error(IsaError, "the instruction table is a mapping")
    for key in top:
        if key not in TOP_KEYS:
            raise doc.error(IsaError, f"unknown key {key!r}; allowed: "
                            f"{', '.join(sorted(TOP_KEYS))}", key)
    for key in TOP_KEYS - OPTIONAL_KEYS:
        if key not in top:
            raise doc.error(IsaError, f"missing key {key!r}")
    word_bits = _int(doc, top["word_bits"], 8, 128, "word_bits")
    fields = _fields(doc, top["fields"], word_bits)
    kinds = _kinds(doc, top["operand_kinds"])
    costs = _names(doc, top["costs"], KNOWN_COSTS, "costs")
    groups = _names(doc, top["groups"], None, "groups")
    if not isinstance(top["instructions"], list) or not top["instructions"]:
        raise doc.error(IsaError, "'instructions' must be a non-empty list", "instructions")
    instructions = tuple(_instruction(doc, i, entry, fields, kinds, costs, groups)
                         for i, entry in enumerate(top["instructions"]))
    _check_unique(doc, instructions)
    return InstructionSet(str(top["isa"]), _int(doc, top["version"], 1, 65535, "version"),
                          word_bits, fields, kinds, costs, groups, instructions,
                          _semantics(doc, top.get("semantics", [])))


def _semantics(doc, spec) -> tuple[tuple[str, str], ...]:
    if not isinstance(spec, list):
        raise doc.error(IsaError, "'semantics' must be a list of {title, text}", "semantics")
    out = []
    for i, entry in enumerate(spec):
        if not isinstance(entry, dict) or set(entry) != {"title", "text"}:
            raise doc.error(IsaError, "a semantics entry is {title, text}", "semantics", i)
        out.append((_text(doc, entry["title"], "semantics", i, "title"),
                    _text(doc, entry["text"], "semantics", i, "text").strip()))
    return tuple(out)


def _int(doc, value, lo, hi, *path) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise doc.error(IsaError, f"must be an integer in {lo}..{hi}, got {value!r}", *path)
    return value


def _text(doc, value, *path) -> str:
    if not isinstance(value, str) or not value.strip():
        raise doc.error(IsaError, "must be non-empty text", *path)
    return value


def _fields(doc, spec, word_bits) -> dict[str, Field]:
    if not isinstance(spec, dict) or "op" not in spec:
        raise doc.error(IsaError, "'fields' must be a mapping that includes 'op'", "fields")
    fields, used = {}, 0
    for name, f in spec.items():
        path = ("fields", name)
        if not isinstance(f, dict) or set(f) != {"lsb", "width", "doc"}:
            raise doc.error(IsaError, "a field is {lsb, width, doc}", *path)
        lsb = _int(doc, f["lsb"], 0, word_bits - 1, *path, "lsb")
        width = _int(doc, f["width"], 1, word_bits, *path, "width")
        if lsb + width > word_bits:
            raise doc.error(IsaError, f"bits {lsb}..{lsb + width - 1} run past the "
                            f"{word_bits}-bit word", *path)
        bits = ((1 << width) - 1) << lsb
        if bits & used:
            raise doc.error(IsaError, "overlaps another field", *path)
        used |= bits
        fields[str(name)] = Field(str(name), lsb, width, _text(doc, f["doc"], *path, "doc"))
    return fields


def _kinds(doc, spec) -> dict[str, OperandKind]:
    if not isinstance(spec, dict):
        raise doc.error(IsaError, "'operand_kinds' must be a mapping", "operand_kinds")
    kinds = {}
    for name, k in spec.items():
        path = ("operand_kinds", name)
        if name not in KNOWN_KINDS:
            raise doc.error(IsaError, f"unknown operand kind {name!r}; the toolchain knows: "
                            f"{', '.join(sorted(KNOWN_KINDS))}", *path)
        if not isinstance(k, dict) or set(k) != {"bits", "syntax", "doc"}:
            raise doc.error(IsaError, "an operand kind is {bits, syntax, doc}", *path)
        kinds[name] = OperandKind(name, _int(doc, k["bits"], 1, 64, *path, "bits"),
                                  _text(doc, k["syntax"], *path, "syntax"),
                                  _text(doc, k["doc"], *path, "doc"), KINDS[name])
    return kinds


def _names(doc, spec, allowed, key) -> dict[str, str]:
    if not isinstance(spec, dict) or not spec:
        raise doc.error(IsaError, f"'{key}' must be a non-empty mapping", key)
    for name, text in spec.items():
        if allowed is not None and name not in allowed:
            raise doc.error(IsaError, f"unknown {key[:-1]} {name!r}; the machine knows: "
                            f"{', '.join(sorted(allowed))}", key, name)
        _text(doc, text, key, name)
    return {str(k): v for k, v in spec.items()}


def _instruction(doc, i, entry, fields, kinds, costs, groups) -> Instruction:
    path = ("instructions", i)
    if not isinstance(entry, dict) or set(entry) != INSTRUCTION_KEYS:
        raise doc.error(IsaError, "an instruction has exactly the keys "
                        + ", ".join(sorted(INSTRUCTION_KEYS)), *path)
    mnemonic = _text(doc, entry["mnemonic"], *path, "mnemonic")
    if not mnemonic.isalpha() or not mnemonic.isupper():
        raise doc.error(IsaError, f"mnemonic {mnemonic!r} must be upper-case letters", *path)
    opcode = _int(doc, entry["opcode"], 0, fields["op"].mask, *path, "opcode")
    if entry["cost"] not in costs:
        raise doc.error(IsaError, f"unknown cost {entry['cost']!r}; allowed: "
                        f"{', '.join(costs)}", *path, "cost")
    if entry["group"] not in groups:
        raise doc.error(IsaError, f"unknown group {entry['group']!r}; allowed: "
                        f"{', '.join(groups)}", *path, "group")
    operands = _operands(doc, entry["operands"], fields, kinds, path)
    return Instruction(mnemonic, opcode, entry["group"], entry["cost"], operands,
                       _text(doc, entry["doc"], *path, "doc"))


def _operands(doc, spec, fields, kinds, path) -> tuple[Operand, ...]:
    if not isinstance(spec, list):
        raise doc.error(IsaError, "operands must be a list of [name, kind, field]", *path)
    out, taken = [], set()
    for j, op in enumerate(spec):
        where = (*path, "operands", j)
        if not (isinstance(op, list) and len(op) == 3 and all(isinstance(x, str) for x in op)):
            raise doc.error(IsaError, "an operand is [name, kind, field]", *where)
        name, kind, field = op
        if kind not in kinds:
            raise doc.error(IsaError, f"unknown operand kind {kind!r}; allowed: "
                            f"{', '.join(kinds)}", *where)
        if field not in fields or field == "op":
            raise doc.error(IsaError, f"unknown field {field!r}; allowed: "
                            f"{', '.join(f for f in fields if f != 'op')}", *where)
        if field in taken:
            raise doc.error(IsaError, f"two operands share field {field!r}", *where)
        if kinds[kind].bits > fields[field].width:
            raise doc.error(IsaError, f"a {kind} needs {kinds[kind].bits} bits; field "
                            f"{field!r} has {fields[field].width}", *where)
        taken.add(field)
        out.append(Operand(name, kinds[kind], fields[field]))
    return tuple(out)


def _check_unique(doc, instructions) -> None:
    seen_op, seen_name = {}, {}
    for i, ins in enumerate(instructions):
        if ins.opcode in seen_op:
            raise doc.error(IsaError, f"opcode 0x{ins.opcode:02X} of {ins.mnemonic} overlaps "
                            f"{seen_op[ins.opcode]}", "instructions", i, "opcode")
        if ins.mnemonic in seen_name:
            raise doc.error(IsaError, f"mnemonic {ins.mnemonic} is defined twice",
                            "instructions", i, "mnemonic")
        seen_op[ins.opcode] = ins.mnemonic
        seen_name[ins.mnemonic] = i
