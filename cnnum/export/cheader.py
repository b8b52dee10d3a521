"""A C header for a host microcontroller: the image, the code words, coefficient tables.

With ``P`` the program name as a C identifier (``--name``, default the file stem):
``P_image`` (``uint8_t[P_IMAGE_SIZE]``, the whole ``.cnnb`` image: what a host sends to
the chip), ``P_code`` (``uint64_t[P_CODE_WORDS]``), per template ``P_<T>_A`` and ``P_<T>_B``
(``[k][k]``, row-major) and ``P_<T>_Z``, ``P_<T>_BOUNDARY``: ``int32_t`` chip codes with
``P_COEF_FRAC`` fraction bits on fixed-point chips (the real values in comments), ``double``
values on float chips (``P_COEF_FIXED`` says which), ``enum P_port`` with the port indices
the IN/OUT instructions use. The reader takes the image array back out.
"""

from __future__ import annotations

import re
from pathlib import Path

from .. import __version__
from ..errors import ExportError
from ..isa.disasm import instruction_text
from ..isa.image import FORMAT_VERSION
from .common import Export, identifier, read_text, write_atomic

NAME = "c"
SUFFIXES = (".h",)
SUMMARY = "C header: image array, code words, coefficient tables, port enum"
BYTES_PER_LINE = 12


def default_output(stem: str) -> Path:
    return Path(stem + ".h")


def write(exp: Export, out: Path) -> list[Path]:
    return write_atomic({out: text(exp)})


def text(exp: Export) -> str:
    p, prefix = exp.program, identifier(exp.name).lower()
    macro = prefix.upper()
    lines = _preamble(exp, prefix, macro) + _macros(exp, macro) + _ports(exp, prefix, macro)
    lines += _image(exp, prefix, macro) + _code(exp, prefix, macro)
    for index, ident in enumerate(template_idents(p)):
        lines += _template(exp, index, f"{prefix}_{ident}", macro + "_TEMPLATE_" + ident.upper())
    lines += ["", f"#endif /* CNNUM_{macro}_H */"]
    return "\n".join(lines) + "\n"


def _preamble(exp: Export, prefix: str, macro: str) -> list[str]:
    p = exp.program
    grid = (f"int32_t chip codes, value = code / 2^{macro}_COEF_FRAC" if exp.fixed
            else "double values (a float chip)")
    name = exp.name.replace("*/", "*_/")   # a file name never closes the comment
    return [f"/* cnnum program {name} for chip {p.target} v{p.target_version}, exported by",
            f" * cnnum {__version__} (ISA v{p.isa_version}, image format v{FORMAT_VERSION}). "
            "Generated: do not edit.",
            f" * {prefix}_image is the whole program image (read back with cnnum exec FILE.h);",
            f" * coefficient tables are {grid}.",
            " * Layout: docs/export.md. */",
            f"#ifndef CNNUM_{macro}_H", f"#define CNNUM_{macro}_H", "", "#include <stdint.h>",
            ""]


def _macros(exp: Export, macro: str) -> list[str]:
    p = exp.program
    return [f'#define {macro}_TARGET "{p.target}"',
            f"#define {macro}_TARGET_VERSION {p.target_version}u",
            f"#define {macro}_ISA_VERSION {p.isa_version}u",
            f"#define {macro}_IMAGE_FORMAT_VERSION {FORMAT_VERSION}u",
            f"#define {macro}_IMAGE_SIZE {len(exp.blob)}u",
            f"#define {macro}_IMAGE_CRC32 0x{exp.crc:08x}u  /* zlib CRC-32 of all bytes but the "
            "last 4 */",
            f"#define {macro}_CODE_WORDS {len(p.code)}u",
            f"#define {macro}_TEMPLATES {len(p.templates)}u",
            f"#define {macro}_COEF_FIXED {1 if exp.fixed else 0}",
            f"#define {macro}_COEF_FRAC {p.coef_frac}", ""]


def _ports(exp: Export, prefix: str, macro: str) -> list[str]:
    lines = [f"enum {prefix}_port {{"]
    for i, port in enumerate(exp.program.ports):
        lines.append(f"    {macro}_PORT_{identifier(port.name).upper()} = {i},  "
                     f"/* {port.direction}, {port.kind} */")
    lines += [f"    {macro}_PORT_COUNT = {len(exp.program.ports)}", "};", ""]
    return lines


def _image(exp: Export, prefix: str, macro: str) -> list[str]:
    blob = exp.blob
    lines = [f"static const uint8_t {prefix}_image[{macro}_IMAGE_SIZE] = {{"]
    for start in range(0, len(blob), BYTES_PER_LINE):
        chunk = blob[start:start + BYTES_PER_LINE]
        lines.append("    " + " ".join(f"0x{b:02x}," for b in chunk))
    return lines + ["};", ""]


def _code(exp: Export, prefix: str, macro: str) -> list[str]:
    p = exp.program
    lines = [f"static const uint64_t {prefix}_code[{macro}_CODE_WORDS] = {{"]
    for address, word in enumerate(p.code):
        lines.append(f"    UINT64_C(0x{word:016x}),  /* {address:04d} "
                     f"{instruction_text(p, word)} */")
    return lines + ["};"]


def template_idents(program) -> list[str]:
    """C identifiers of the templates: the name made an identifier, unique (else + index)."""
    idents = [identifier(t.name) for t in program.templates]
    lowered = [i.lower() for i in idents]
    return [i if lowered.count(i.lower()) == 1 else f"{i}_{n}" for n, i in enumerate(idents)]


def _template(exp: Export, index: int, name: str, index_macro: str) -> list[str]:
    t = exp.program.templates[index]
    ctype = "int32_t" if exp.fixed else "double"
    coefs = exp.coefficients(index)
    k = 2 * t.radius + 1
    lines = ["", f"/* template {index} {t.name}: radius {t.radius}, boundary {t.boundary.kind}, "
             f"model {t.model}; A and B row-major, north-west first */",
             f"#define {index_macro} {index}u"]
    for part in ("A", "B"):
        cells = [c for c in coefs if c.part == part]
        lines.append(f"static const {ctype} {name}_{part}[{k}][{k}] = {{")
        for row in range(k):
            items = cells[row * k:(row + 1) * k]
            values = " ".join(repr(c.value) for c in items)
            lines.append("    { " + ", ".join(_literal(exp, c) for c in items) + " },"
                         + (f"  /* {values} */" if exp.fixed else ""))
        lines.append("};")
    for c in coefs:
        if c.part in ("z", "boundary"):
            note = f"  /* {c.value!r} */" if exp.fixed else ""
            lines.append(f"static const {ctype} {name}_{c.part.upper()} = "
                         f"{_literal(exp, c)};{note}")
    return lines


def _literal(exp: Export, c) -> str:
    return str(c.code) if exp.fixed else repr(c.value)


# --- reading ------------------------------------------------------------------------------

COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)
ARRAY = re.compile(r"uint8_t\s+([A-Za-z_]\w*)_image\s*\[[^\]]*\]\s*=\s*\{([^{}]*)\}\s*;")
BYTE = re.compile(r"0[xX]([0-9a-fA-F]{1,2})")


def read(path: Path) -> bytes:
    return decode(read_text(path), str(path))


def decode(source: str, origin: str = "<header>") -> bytes:
    """The image bytes of a header's ``*_image`` array, checked against its size and CRC."""
    code = COMMENT.sub(" ", source)
    arrays = ARRAY.findall(code)
    if len(arrays) != 1:
        raise ExportError("not a cnnum C header: expected one 'uint8_t NAME_image[...] = "
                          f"{{...}};' array, found {len(arrays)}", file=origin)
    prefix, body = arrays[0]
    items = [item.strip() for item in body.split(",")]
    if items and items[-1] == "":
        items.pop()
    blob = bytearray()
    for i, item in enumerate(items):
        m = BYTE.fullmatch(item)
        if not m:
            raise ExportError(f"image byte {i}: {item[:20]!r} is not a hex byte like 0x4e",
                              file=origin)
        blob.append(int(m.group(1), 16))
    _check_macro(code, prefix, "IMAGE_SIZE", len(blob), origin, "image size")
    import zlib

    if len(blob) >= 4:
        _check_macro(code, prefix, "IMAGE_CRC32", zlib.crc32(blob[:-4]), origin, "CRC-32")
    return bytes(blob)


def _check_macro(code: str, prefix: str, name: str, actual: int, origin: str, what: str):
    m = re.search(rf"#define\s+{re.escape(prefix.upper())}_{name}\s+(0[xX][0-9a-fA-F]+|[0-9]+)"
                  r"[uU]?\b", code)
    if not m:
        raise ExportError(f"the header has no {prefix.upper()}_{name} macro", file=origin)
    if int(m.group(1), 0) != actual:
        raise ExportError(f"truncated or edited header: the array's {what} is {actual}, "
                          f"{prefix.upper()}_{name} says {m.group(1)}", file=origin)
