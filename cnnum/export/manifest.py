"""A JSON manifest: target, versions, every coefficient as chip code and value with its
quantisation error, ports, code size, CRC, and the image itself (base64) for reading back.

Quantisation errors (chip value minus the value the source asked for) need the source:
exporting a ``.cnnasm`` (or a ``.cnnb`` with ``--source``) gives them; exporting a bare
image writes ``"requested": null, "error": null`` and ``quantisation.known: false``.
"""

from __future__ import annotations

import base64
import binascii
import json
from pathlib import Path

from .. import __version__
from ..errors import ExportError
from ..isa.image import FORMAT_VERSION
from . import onchip
from .common import Export, read_text, write_atomic

NAME = "json"
SUFFIXES = (".json",)
SUMMARY = "JSON manifest: versions, coefficients (codes, values, errors), ports, CRC, image"
KIND = "cnnum-export-manifest"
VERSION = 1


def default_output(stem: str) -> Path:
    return Path(stem + ".json")


def write(exp: Export, out: Path) -> list[Path]:
    return write_atomic({out: text(exp)})


def text(exp: Export) -> str:
    return dumps(manifest(exp)) + "\n"


def manifest(exp: Export) -> dict:
    p, blob = exp.program, exp.blob
    known = exp.requested is not None
    backend = onchip.chip_of(exp)
    templates = [_template(exp, i, backend) for i in range(len(p.templates))]
    errors = [t["max_abs_error"] for t in templates if known]
    grid = [t["max_abs_grid_error"] for t in templates if known]
    return {
        "format": KIND, "manifest_version": VERSION, "program": exp.name,
        "cnnum_version": __version__, "isa_version": p.isa_version,
        "image_format_version": FORMAT_VERSION,
        "target": {"profile": p.target, "version": p.target_version, "backend": exp.backend_kind,
                   "coef_format": p.coef_format, "coef_frac": p.coef_frac,
                   "code_meaning": ("int32 code = value * 2^coef_frac" if exp.fixed else
                                    "IEEE-754 float64 bit pattern of the value")},
        "datapath": onchip.datapath(exp, backend),
        "array": list(p.array) if p.array else None, "dt": p.dt, "tol": p.tol,
        "code": {"words": len(p.code), "bytes": 8 * len(p.code),
                 "hex": [f"{w:016x}" for w in p.code]},
        "image": {"bytes": len(blob), "crc32": f"0x{exp.crc:08x}", "symbols": exp.symbols,
                  "encoding": "base64", "data": base64.b64encode(blob).decode("ascii")},
        "quantisation": {"known": known,
                         "source": exp.source if known else None,
                         "max_abs_error": max(errors, default=0.0) if known else None,
                         "max_abs_grid_error": max(grid, default=0.0) if known else None,
                         "note": ("on_chip_errors (max_abs_error) = value as the chip runs "
                                  "it (folded with h on a fixed-point chip) - value in the "
                                  "source; errors (max_abs_grid_error) = value on the image's "
                                  "storage grid - value in the source" if known
                                  else "only an image was given: the requested values are "
                                  "unknown (export the source, or pass --source)")},
        "ports": [{"index": i, "name": port.name, "direction": port.direction,
                   "kind": port.kind} for i, port in enumerate(p.ports)],
        "templates": templates,
        "pool": list(p.pool),
        "networks": [{"name": n.name, "layers": [{"name": name, "template": t, "input": src}
                                                 for name, t, src in n.layers]}
                     for n in p.networks],
    }


def _template(exp: Export, index: int, backend) -> dict:
    t = exp.program.templates[index]
    coefs = exp.coefficients(index)
    chip = onchip.on_chip(exp, index, backend)
    grid = [abs(c.error) for c in coefs if c.error is not None]
    realised = [abs(_at(chip.values[c.part], c.index) - c.requested) for c in coefs
                if c.requested is not None]
    parts = {}
    for part in ("A", "B", "z", "boundary"):
        cells = [c for c in coefs if c.part == part]
        parts[part] = {key: _shaped([getter(c) for c in cells], part, t.radius)
                       for key, getter in _fields(exp)}
        parts[part]["on_chip"] = _shaped([_at(chip.values[part], c.index) for c in cells],
                                         part, t.radius)
        parts[part]["on_chip_errors"] = _shaped(
            [None if c.requested is None else _at(chip.values[part], c.index) - c.requested
             for c in cells], part, t.radius)
    known = exp.requested is not None
    return {"index": index, "name": t.name, "radius": t.radius,
            "boundary": t.boundary.kind, "model": chip.model, "image_model": t.model,
            "time": {"base": t.time.base, "per_pixel": t.time.per_pixel,
                     "extent": t.time.extent},
            "max_abs_error": max(realised, default=0.0) if known else None,
            "max_abs_grid_error": max(grid, default=0.0) if known else None,
            "folded": chip.folded,
            "coefficients": parts}


def _at(values, index) -> float:
    return float(values[index]) if index else float(values)


def _fields(exp: Export):
    code = (lambda c: c.code) if exp.fixed else (lambda c: f"{c.code:016x}")
    return (("codes", code), ("values", lambda c: c.value),
            ("requested", lambda c: c.requested), ("errors", lambda c: c.error))


def _shaped(items: list, part: str, radius: int):
    if all(item is None for item in items):
        return None
    if part in ("z", "boundary"):
        return items[0]
    k = 2 * radius + 1
    return [items[row * k:(row + 1) * k] for row in range(k)]


def dumps(value, indent: str = "") -> str:
    """JSON with objects spread over lines and lists of numbers (or of such lists) on one."""
    inner = indent + " "
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {dumps(v, inner)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + indent + "}"
    if isinstance(value, list) and not _flat(value):
        if not value:
            return "[]"
        return "[\n" + ",\n".join(inner + dumps(v, inner) for v in value) + "\n" + indent + "]"
    return json.dumps(value, allow_nan=False, separators=(", ", ": "))


def _flat(value) -> bool:
    return all(not isinstance(v, (dict, list)) or (isinstance(v, list) and _flat(v))
               for v in value) and not any(isinstance(v, dict) for v in value)


# --- reading ------------------------------------------------------------------------------

def read(path: Path) -> bytes:
    return decode(read_text(path), str(path))


def decode(source: str, origin: str = "<json>") -> bytes:
    """The image a manifest embeds, checked against its byte count and CRC."""
    import zlib

    try:
        doc = json.loads(source)
    except (ValueError, RecursionError) as exc:
        raise ExportError(f"not JSON: {str(exc)[:80]}", file=origin) from None
    if not isinstance(doc, dict) or doc.get("format") != KIND:
        raise ExportError(f"not a cnnum export manifest (no \"format\": \"{KIND}\")",
                          file=origin)
    image = doc.get("image")
    if not isinstance(image, dict) or not isinstance(image.get("data"), str):
        raise ExportError("the manifest embeds no image (image.data)", file=origin)
    try:
        blob = base64.b64decode(image["data"].encode("ascii"), validate=True)
    except (ValueError, binascii.Error, UnicodeEncodeError):
        raise ExportError("image.data is not base64", file=origin) from None
    if image.get("bytes") != len(blob):
        raise ExportError(f"truncated or edited manifest: image.bytes says "
                          f"{image.get('bytes')!r}, the data holds {len(blob)}", file=origin)
    if len(blob) >= 4 and image.get("crc32") != f"0x{zlib.crc32(blob[:-4]):08x}":
        raise ExportError(f"image.crc32 {image.get('crc32')!r} does not match the data",
                          file=origin)
    return blob
