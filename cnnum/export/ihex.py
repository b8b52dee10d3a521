"""Intel HEX: the image bytes from address 0, 16 data bytes a record.

Records: ``:LLAAAATT<data>CC`` with ``LL`` the data length, ``AAAA`` the low 16 address
bits, ``TT`` the type and ``CC`` the two's-complement checksum of every byte before it.
Types written: 00 data, 04 extended linear address (the upper 16 address bits, emitted
before the first record past each 64 KiB boundary) and 01 end of file. The reader also
accepts 02 (extended segment address) and ignores 03/05 (start addresses); the data must
cover addresses 0..N-1 exactly once, with no gaps.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ExportError
from .common import Export, read_text, write_atomic

NAME = "ihex"
SUFFIXES = (".hex", ".ihex")
SUMMARY = "Intel HEX of the image bytes (records 00, 04, 01)"
RECORD_BYTES = 16


def default_output(stem: str) -> Path:
    return Path(stem + ".hex")


def write(exp: Export, out: Path) -> list[Path]:
    return write_atomic({out: encode(exp.blob)})


def _record(rtype: int, address: int, data: bytes = b"") -> str:
    body = bytes([len(data), (address >> 8) & 0xFF, address & 0xFF, rtype]) + data
    return ":" + (body + bytes([-sum(body) & 0xFF])).hex().upper()


def encode(blob: bytes, record_bytes: int = RECORD_BYTES) -> str:
    """The Intel HEX text of ``blob`` at address 0."""
    lines, upper = [], 0
    for start in range(0, len(blob), record_bytes):
        if start >> 16 != upper:
            upper = start >> 16
            lines.append(_record(4, 0, upper.to_bytes(2, "big")))
        chunk = blob[start:start + record_bytes]
        if (start & 0xFFFF) + len(chunk) > 0x10000:   # never straddle a 64 KiB boundary
            raise ValueError("record_bytes must divide 65536")
        lines.append(_record(0, start & 0xFFFF, chunk))
    lines.append(_record(1, 0))
    return "\n".join(lines) + "\n"


def decode(text: str, origin: str = "<hex>") -> bytes:
    """The bytes an Intel HEX text holds (from address 0, contiguous)."""
    data: dict[int, int] = {}
    base, ended = 0, False
    for number, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line:
            continue
        if ended:
            raise ExportError("data after the end-of-file record", file=origin, line=number)
        rtype, address, payload = _parse(line, origin, number)
        if rtype == 0:
            for i, byte in enumerate(payload):
                at = base + address + i
                if at in data:
                    raise ExportError(f"address 0x{at:X} is written twice", file=origin,
                                      line=number)
                data[at] = byte
        elif rtype == 1:
            ended = True
        elif rtype in (2, 4):
            if len(payload) != 2:
                raise ExportError(f"record type {rtype:02X} needs 2 data bytes", file=origin,
                                  line=number)
            value = int.from_bytes(payload, "big")
            base = value << 16 if rtype == 4 else value << 4
    if not ended:
        raise ExportError("truncated Intel HEX: no end-of-file record (type 01)", file=origin)
    if not data:
        raise ExportError("the Intel HEX file holds no data", file=origin)
    size = max(data) + 1
    if len(data) != size:
        gap = next(i for i in range(size) if i not in data)
        raise ExportError(f"the data has a gap at address 0x{gap:X}; an image is contiguous "
                          "from address 0", file=origin)
    return bytes(data[i] for i in range(size))


def _parse(line: str, origin: str, number: int):
    def bad(message):
        return ExportError(message, file=origin, line=number)

    if not line.startswith(":"):
        raise bad("not an Intel HEX record (a record starts with ':')")
    try:
        raw = bytes.fromhex(line[1:])
    except ValueError:
        raise bad("a record holds hexadecimal digits in pairs only") from None
    if len(raw) < 5 or len(raw) != raw[0] + 5:
        raise bad(f"record length {len(raw)} bytes does not match its count field")
    if sum(raw) & 0xFF:
        want = -sum(raw[:-1]) & 0xFF
        raise bad(f"checksum mismatch: record says 0x{raw[-1]:02X}, its bytes give "
                  f"0x{want:02X}")
    rtype, address = raw[3], int.from_bytes(raw[1:3], "big")
    if rtype > 5:
        raise bad(f"unknown record type {rtype:02X} (known: 00 to 05)")
    return rtype, address, raw[4:-1] if rtype in (0, 2, 4) else b""


def read(path: Path) -> bytes:
    return decode(read_text(path), str(path))
