"""What every export format shares: the program being exported, its chip codes, atomic writes
and reading files back.

An :class:`Export` holds the program (as assembled for, or checked against, one chip), its
image bytes, and, when the source is known, the template values the source asked for, so
formats can report each coefficient's quantisation error.
"""

from __future__ import annotations

import os
import re
import struct
import tempfile
import zlib
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import ExportError
from ..isa.image import Program

PARTS = ("A", "B", "z", "boundary")


@dataclass(frozen=True)
class Coefficient:
    """One template coefficient: where it is, its chip code, its value on the chip's grid
    and the value the source asked for (None when unknown)."""

    part: str            # 'A' | 'B' | 'z' | 'boundary'
    index: tuple         # (row, col) for A and B, () for z and boundary
    code: int            # q32: the int32 code; f64: the IEEE-754 bit pattern (u64)
    value: float
    requested: float | None

    @property
    def error(self) -> float | None:
        return None if self.requested is None else self.value - self.requested

    @property
    def label(self) -> str:
        return self.part + "".join(f"[{i}]" for i in self.index)


@dataclass(frozen=True)
class Export:
    """A program ready to export. ``requested``: the source's templates (same order as the
    program's) or None when only an image was given."""

    program: Program
    name: str                    # program name (file stem), used for identifiers
    chip: str                    # chip profile name
    backend_kind: str            # 'ideal' | 'fixed' | 'analog'
    requested: list | None = None
    source: str | None = None    # file name of the source, when known
    symbols: bool = True
    # the chip as given (profile overrides included) and, for a compiled hexapod
    # controller, its harness (the wiring the RTL needs besides the image)
    backend: object = field(default=None, compare=False, repr=False)
    harness: object = field(default=None, compare=False, repr=False)

    @cached_property
    def blob(self) -> bytes:
        return self.program.to_bytes(self.symbols)

    @cached_property
    def crc(self) -> int:
        return zlib.crc32(self.blob[:-4])

    @property
    def fixed(self) -> bool:
        return self.program.coef_format == "q32"

    def code_of(self, value: float) -> int:
        """The chip code of a coefficient value, as the image stores it."""
        if self.fixed:
            return int(round(value * (1 << self.program.coef_frac)))
        return struct.unpack("<Q", struct.pack("<d", value))[0]

    def coefficients(self, index: int) -> list[Coefficient]:
        """Every coefficient of template ``index`` in the documented order: A row-major,
        B row-major, z, the fixed-boundary value."""
        t = self.program.templates[index]
        want = self.requested[index] if self.requested is not None else None
        out = []
        for part in PARTS:
            values = _part(t, part)
            asked = _part(want, part) if want is not None else None
            for pos in np.ndindex(values.shape):
                v = float(values[pos])
                r = float(asked[pos]) if asked is not None else None
                out.append(Coefficient(part, tuple(int(i) for i in pos), self.code_of(v), v, r))
        return out


def _part(t, part: str) -> np.ndarray:
    if part == "A":
        return np.asarray(t.A, dtype=float)
    if part == "B":
        return np.asarray(t.B, dtype=float)
    if part == "z":
        return np.asarray(float(t.z))
    return np.asarray(float(t.boundary.value))


def identifier(name: str) -> str:
    """A C identifier made from a name (letters, digits and _; not starting with a digit)."""
    ident = re.sub(r"[^A-Za-z0-9_]", "_", name) or "program"
    return "_" + ident if ident[0].isdigit() else ident


IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def check_identifier(name: str, what: str = "--name") -> str:
    """``name`` itself when it is a C (and Verilog) identifier; else an ExportError: a
    name given by the user goes into code and comments as it is, never rewritten."""
    if not IDENTIFIER.fullmatch(str(name)):
        raise ExportError(f"{what} {name!r} is not an identifier (letters, digits and _, "
                          "not starting with a digit)", field=what)
    return str(name)


def signed32_hex(code: int) -> str:
    return f"{code & 0xFFFFFFFF:08x}"


# --- reading back ---------------------------------------------------------------------------

def read_bytes(path) -> bytes:
    try:
        return Path(path).read_bytes()
    except OSError as exc:
        raise ExportError(f"cannot read: {exc.strerror}", file=str(path)) from None


def read_text(path) -> str:
    blob = read_bytes(path)
    try:
        return blob.decode("utf-8")
    except UnicodeDecodeError:
        raise ExportError("not a text file (not UTF-8)", file=str(path)) from None


# --- writing atomically ---------------------------------------------------------------------

def write_atomic(files: dict) -> list[Path]:
    """Write ``{path: bytes | str}``: every file goes to a temporary name beside it first and
    is renamed into place only once all are written, so no output is ever half-written."""
    staged = []
    try:
        for path, data in files.items():
            blob = data.encode("utf-8") if isinstance(data, str) else bytes(data)
            staged.append((_stage(Path(path), blob), Path(path)))
        for tmp, path in staged:
            _guard(os.replace, path, tmp, path)
    except ExportError:
        for tmp, _ in staged:
            _remove(tmp)
        raise
    return [path for _, path in staged]


def _guard(call, path, *args):
    try:
        return call(*args)
    except OSError as exc:
        raise ExportError(f"cannot write: {exc.strerror or exc}", file=str(path)) from None


def _stage(path: Path, blob: bytes) -> str:
    if path.is_dir():
        raise ExportError("cannot write: it is a folder", file=str(path))
    fd, tmp = _guard(tempfile.mkstemp, path, ".tmp", "." + path.name + ".",
                     str(path.parent))
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(blob)
        os.chmod(tmp, 0o666 & ~_umask())   # mkstemp makes 0600; outputs get the usual mode
    except OSError as exc:
        _remove(tmp)
        raise ExportError(f"cannot write: {exc.strerror or exc}", file=str(path)) from None
    return tmp


def _umask() -> int:
    mask = os.umask(0o22)
    os.umask(mask)
    return mask


def _remove(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass
