"""Export programs for hardware: the image, Intel HEX, ``$readmemh`` files, a C header and a
JSON manifest; read every format that holds the image back (docs/export.md).

    >>> from cnnum import export
    >>> export.export_file("programs/edge_corner.cnnasm", "castle12", "ihex", "edge.hex")
    >>> program = export.read_program("edge.hex")       # a checked Program, as load_image
    >>> export.formats()                                  # name -> one-line summary
"""

from __future__ import annotations

from pathlib import Path

from .common import Coefficient, Export, check_identifier, identifier
from .prepare import check_target, from_compiled, prepare
from .registry import FORMATS, READABLE, detect, get, image_bytes, load_program, read_program


def formats() -> dict[str, str]:
    return {name: module.SUMMARY for name, module in FORMATS.items()}


def write(exp: Export, format: str, out=None) -> list[Path]:
    """Write ``exp`` in ``format`` to ``out`` (default: the program name plus the format's
    suffix); every file is written atomically. Returns the files written."""
    module = get(format)
    return module.write(exp, Path(out) if out is not None else module.default_output(exp.name))


def export_file(program, chip, format: str, out=None, **options) -> list[Path]:
    """Export a ``.cnnasm``/``.cnnb`` (or exported) program for ``chip``; ``options`` as
    :func:`prepare` (``source``, ``name``, ``symbols``, ``format`` of the input)."""
    get(format)   # an unknown format fails before anything is assembled
    return write(prepare(program, chip, **options), format, out)


__all__ = ["FORMATS", "READABLE", "Coefficient", "Export", "check_identifier",
           "check_target", "detect", "export_file", "formats", "from_compiled", "get",
           "identifier", "image_bytes", "load_program", "prepare", "read_program", "write"]
