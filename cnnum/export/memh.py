"""``$readmemh`` memory files for an FPGA: code, coefficients, constant pool, whole image.

``-o DIR`` writes ``DIR/code.memh``, ``DIR/coef.memh``, ``DIR/pool.memh`` and
``DIR/image.memh``; ``-o NAME.memh`` writes ``NAME.code.memh``, ``NAME.coef.memh``,
``NAME.pool.memh`` and ``NAME.image.memh`` beside each other. One word per line, no
address directives, ``//`` comments (a header saying what the file holds, and the meaning
of each word). Layouts are in docs/export.md; in short:

- code: one 64-bit instruction word per line (16 hex digits), address 0 first.
- coef: per template, in table order, a record of ``2 * k * k + 2`` words: A row-major
  (north-west first), B row-major, z, the fixed-boundary value, where ``k = 2 * R + 1`` and
  R is the largest radius in the program (smaller templates sit centred, zeros around).
  Template t starts at word ``t * (2 * k * k + 2)``. Words are the chip codes: 32-bit two's
  complement (8 hex digits) with ``coef_frac`` fraction bits on fixed-point chips, IEEE-754
  float64 bit patterns (16 hex digits) on float chips.
- pool: one IEEE-754 float64 bit pattern per constant (16 hex digits).
- image: the whole ``.cnnb`` image, 8 bytes per 64-bit word, little-endian (image byte
  ``8 i + j`` is bits ``8 j + 7 .. 8 j`` of word i), zero-padded to a whole word; the
  header's ``// bytes: N`` line gives the image length, which the reader needs.
"""

from __future__ import annotations

import re
import struct
from pathlib import Path

import numpy as np

from ..errors import ExportError
from ..fileio import check_output_folder
from ..isa.disasm import instruction_text, label_names
from ..isa.image import FORMAT_VERSION
from .common import Export, read_text, signed32_hex, write_atomic

NAME = "memh"
SUFFIXES = (".memh",)
SUMMARY = "$readmemh files: code, coefficient and pool memories, and the whole image"
KINDS = ("code", "coef", "pool", "image")
MARKER = "// cnnum memh: "
BYTES_RE = re.compile(r"^//\s*bytes:\s*([0-9]+)\s*$", re.M)


def default_output(stem: str) -> Path:
    return Path(stem + "_memh")


def paths(out: Path) -> dict[str, Path]:
    """The four files for ``-o out`` (a folder, or a base name ending in .memh)."""
    out = Path(out)
    if out.suffix == ".memh":
        base = out.with_suffix("")
        return {kind: base.with_name(f"{base.name}.{kind}.memh") for kind in KINDS}
    return {kind: out / f"{kind}.memh" for kind in KINDS}


def write(exp: Export, out: Path) -> list[Path]:
    files = paths(out)
    if Path(out).suffix != ".memh":
        try:
            check_output_folder(out, "--output").mkdir(exist_ok=True)
        except OSError as exc:
            raise ExportError(f"cannot make the folder: {exc.strerror}", file=str(out)) from None
    texts = {"code": code_text(exp, files["code"].name),
             "coef": coef_text(exp, files["coef"].name),
             "pool": pool_text(exp, files["pool"].name),
             "image": image_text(exp, files["image"].name)}
    return write_atomic({files[k]: texts[k] for k in KINDS})


def _header(exp: Export, kind: str, lines: list[str]) -> list[str]:
    p = exp.program
    return [f"{MARKER}{kind}",
            f"// program {exp.name} for chip {p.target} v{p.target_version} "
            f"(ISA v{p.isa_version}, image format v{FORMAT_VERSION}, "
            f"CRC-32 0x{exp.crc:08x})"] + \
        ["// " + line if line else "//" for line in lines]


def code_text(exp: Export, filename: str = "code.memh") -> str:
    p = exp.program
    out = _header(exp, "code", [
        "Code memory: one 64-bit instruction word per line (16 hex digits), address 0",
        f"first; {len(p.code)} words. Fields: isa/instructions.yaml (opcode in bits 63..56).",
        f"Read with: reg [63:0] code_mem [0:{max(len(p.code) - 1, 0)}]; "
        f'$readmemh("{filename}", code_mem);'])
    labels = label_names(p)
    for address, word in enumerate(p.code):
        names = "".join(f"{n}: " for n in labels.get(address, []))
        out.append(f"{word:016x}  // {address:04d} {names}{instruction_text(p, word)}")
    return "\n".join(out) + "\n"


def record_size(exp: Export) -> tuple[int, int]:
    """(k, words per template record) of the coefficient memory."""
    radius = max((t.radius for t in exp.program.templates), default=1)
    k = 2 * radius + 1
    return k, 2 * k * k + 2


def coef_words(exp: Export) -> list[tuple[int, str]]:
    """The coefficient memory as (code, comment) pairs, padding included."""
    k, _ = record_size(exp)
    words = []
    for index, t in enumerate(exp.program.templates):
        coefs = exp.coefficients(index)
        pad = (k - (2 * t.radius + 1)) // 2
        for part in ("A", "B"):
            grid = {c.index: c for c in coefs if c.part == part}
            for pos in np.ndindex(k, k):
                c = grid.get((pos[0] - pad, pos[1] - pad))
                words.append((c.code, f"{t.name} {c.label} = {c.value!r}") if c else
                             (exp.code_of(0.0), f"{t.name} {part} padding"))
        words += [(c.code, f"{t.name} {c.label} = {c.value!r}") for c in coefs
                  if c.part in ("z", "boundary")]
    return words


def coef_text(exp: Export, filename: str = "coef.memh") -> str:
    p = exp.program
    k, size = record_size(exp)
    width = 32 if exp.fixed else 64
    grid = (f"32-bit two's complement codes with {p.coef_frac} fraction bits "
            f"(value = code / 2^{p.coef_frac})" if exp.fixed
            else "IEEE-754 float64 bit patterns")
    out = _header(exp, "coef", [
        f"Coefficient memory: {grid}, one per line.",
        f"Per template a record of {size} words: A ({k}x{k} row-major, north-west first),",
        f"B ({k}x{k}), z, fixed-boundary value; template t starts at word t*{size}.",
        f"Read with: reg [{width - 1}:0] coef_mem [0:{max(size * len(p.templates) - 1, 0)}]; "
        f'$readmemh("{filename}", coef_mem);',
        "Templates:"] + [
        f"  {i} {t.name}: base {i * size}, radius {t.radius}, boundary {t.boundary.kind}, "
        f"model {t.model}" for i, t in enumerate(p.templates)])
    for code, comment in coef_words(exp):
        digits = signed32_hex(code) if exp.fixed else f"{code:016x}"
        out.append(f"{digits}  // {comment}")
    return "\n".join(out) + "\n"


def pool_text(exp: Export, filename: str = "pool.memh") -> str:
    p = exp.program
    out = _header(exp, "pool", [
        f"Constant pool: {len(p.pool)} IEEE-754 float64 bit patterns, one per line "
        "(index 0 first;", "lamc operand codes 128+i and num operands i refer to entry i).",
        f"Read with: reg [63:0] pool_mem [0:{max(len(p.pool) - 1, 0)}]; "
        f'$readmemh("{filename}", pool_mem);'])
    for i, v in enumerate(p.pool):
        out.append(f"{struct.unpack('<Q', struct.pack('<d', v))[0]:016x}  // [{i}] {v!r}")
    return "\n".join(out) + "\n"


def image_text(exp: Export, filename: str = "image.memh") -> str:
    blob = exp.blob
    n_words = (len(blob) + 7) // 8
    out = _header(exp, "image", [
        "The whole program image (.cnnb), 8 bytes per 64-bit word, little-endian",
        "(image byte 8i+j is bits 8j+7..8j of word i), zero-padded to a whole word.",
        f"bytes: {len(blob)}",
        f"Read with: reg [63:0] image_mem [0:{n_words - 1}]; "
        f'$readmemh("{filename}", image_mem);',
        "Read back with: cnnum exec THIS_FILE --chip CHIP (or cnnum.export.read_program)."])
    padded = blob + bytes(-len(blob) % 8)
    for i in range(n_words):
        out.append(f"{int.from_bytes(padded[8 * i:8 * i + 8], 'little'):016x}")
    return "\n".join(out) + "\n"


# --- reading ------------------------------------------------------------------------------

def read(path: Path) -> bytes:
    """The image bytes of an image memory file (or of ``image.memh`` in a folder)."""
    path = Path(path)
    if path.is_dir():
        path = path / "image.memh"
    text = read_text(path)
    origin = str(path)
    first = text.split("\n", 1)[0].strip()
    if first.startswith(MARKER) and first[len(MARKER):] != "image":
        kind = first[len(MARKER):]
        suffix = f".{kind}.memh"
        sibling = (path.name[:-len(suffix)] + ".image.memh" if path.name.endswith(suffix)
                   else "image.memh")
        raise ExportError(f"this is the {kind} memory, not the image; read {sibling} "
                          "beside it", file=origin)
    found = BYTES_RE.search(text)
    if not found:
        raise ExportError("not a cnnum image memory file (no '// bytes: N' header line)",
                          file=origin)
    return decode_words(text, int(found.group(1)), origin)


def decode_words(text: str, size: int, origin: str = "<memh>") -> bytes:
    words = []
    for number, line in enumerate(text.splitlines(), 1):
        body = line.split("//", 1)[0].strip()
        for token in body.split():
            if not re.fullmatch(r"[0-9a-fA-F]{1,16}", token):
                raise ExportError(f"{token[:20]!r} is not a 64-bit hex word (address "
                                  "directives are not used in these files)", file=origin,
                                  line=number)
            words.append(int(token, 16))
    if len(words) != (size + 7) // 8:
        raise ExportError(f"truncated or padded memory: {len(words)} words for an image "
                          f"of {size} bytes (needs {(size + 7) // 8})", file=origin)
    blob = b"".join(w.to_bytes(8, "little") for w in words)
    if any(blob[size:]):
        raise ExportError("the padding after the image is not zero", file=origin)
    return blob[:size]
