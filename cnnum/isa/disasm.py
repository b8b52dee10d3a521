"""Program image to source text that assembles back to the same image."""

from __future__ import annotations

from .codec import decode
from .image import Program
from .operands import label_names, number

DEFAULT_TOL = 1e-3


def disassemble(program: Program, origin: str = "") -> str:
    lines = [f"; disassembled by cnnum{' from ' + origin if origin else ''}: target "
             f"{program.target} v{program.target_version}, coefficients {program.coef_format}"
             + (f" ({program.coef_frac} fraction bits)" if program.coef_format == "q32" else "")]
    lines += _settings(program) + _ports(program)
    for t in program.templates:
        lines += template_block(t)
    for net in program.networks:
        lines.append(f".network {net.name}")
        for name, tindex, src in net.layers:
            arrow = f" <- {net.layers[src][0]}" if src is not None else ""
            lines.append(f"    {name}: {program.templates[tindex].name}{arrow}")
        lines.append(".end")
    lines += code_lines(program)
    return "\n".join(lines) + "\n"


def _settings(p: Program) -> list[str]:
    out = []
    if p.array:
        out.append(f".array {p.array[0]} {p.array[1]}")
    if p.dt:
        out.append(f".dt {number(p.dt)}")
    if p.tol != DEFAULT_TOL:
        out.append(f".tol {number(p.tol)}")
    return out


def _ports(p: Program) -> list[str]:
    return [f".port {port.name} {port.direction} {port.kind}" for port in p.ports]


def template_block(t) -> list[str]:
    def matrix(k):
        return "[" + ", ".join(" ".join(number(v) for v in row) for row in k) + "]"

    boundary = (f"fixed {number(t.boundary.value)}" if t.boundary.kind == "fixed"
                else t.boundary.kind)
    time = number(t.time.base)
    if t.time.extent != "none" or t.time.per_pixel:
        time += f" {number(t.time.per_pixel)} {t.time.extent}"
    return [f".template {t.name}", f"    A: {matrix(t.A)}", f"    B: {matrix(t.B)}",
            f"    z: {number(t.z)}", f"    boundary: {boundary}", f"    model: {t.model}",
            f"    time: {time}", ".end"]


def code_lines(p: Program) -> list[str]:
    labels = label_names(p)
    targets = {}
    for word in p.code:
        ins, codes = decode(word)
        for op, code in zip(ins.operands, codes, strict=True):
            if op.kind.rules.address and code not in labels:
                targets[code] = [f"L{code}"]
    labels.update(targets)
    out = []
    for address, word in enumerate(p.code):
        out += [f"{name}:" for name in labels.get(address, [])]
        out.append("    " + instruction_text(p, word, labels))
    out += [f"{name}:" for name in labels.get(len(p.code), [])]
    return out


def instruction_text(p: Program, word: int, labels=None) -> str:
    """One instruction as source text, e.g. ``RUN s0, lam0, 0.0, lam1, auto``."""
    ins, codes = decode(word)
    ops = [op.kind.rules.format(code, p, op, labels)
           for op, code in zip(ins.operands, codes, strict=True)]
    return ins.mnemonic + (" " + ", ".join(ops) if ops else "")
