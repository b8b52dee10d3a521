"""The export formats by name, and reading any exported file back into a Program.

Each format is a module with ``NAME``, ``SUFFIXES``, ``SUMMARY``, ``default_output(stem)``,
``write(export, out) -> [paths]`` and, where the format can be read back, ``read(path) ->
image bytes``. Reading ends in :func:`cnnum.isa.load_image`, so a read-back program passes
every check a ``.cnnb`` does (magic, versions, CRC, every table and word).
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ExportError, did_you_mean
from ..isa.image import MAGIC, Program, load_image
from . import cheader, cnnb, ihex, manifest, memh, verilog

FORMATS = {m.NAME: m for m in (cnnb, ihex, memh, cheader, manifest, verilog)}
READABLE = tuple(name for name, m in FORMATS.items() if hasattr(m, "read"))


def get(name: str):
    """The format module called ``name``; unknown names get a did-you-mean."""
    key = str(name).strip().lower()
    aliases = {"hex": "ihex", "intelhex": "ihex", "h": "c", "header": "c", "readmemh": "memh",
               "manifest": "json", "image": "cnnb", "bin": "cnnb"}
    key = aliases.get(key, key)
    if key not in FORMATS:
        raise ExportError(f"unknown export format {name!r}; formats: {', '.join(FORMATS)}"
                          + did_you_mean(str(name), list(FORMATS) + list(aliases)),
                          field="format")
    return FORMATS[key]


def detect(path) -> str | None:
    """The format a file is in, from its suffix (a folder: memh), or None."""
    path = Path(path)
    if path.is_dir():
        return "memh"
    for name, module in FORMATS.items():
        if path.suffix.lower() in module.SUFFIXES:
            return name
    return None


def image_bytes(path, format: str | None = None) -> bytes:
    """The program image an exported file holds (``format``: by suffix when None)."""
    name = get(format).NAME if format else detect(path)
    if name is None:
        raise ExportError(f"cannot tell the format from the name; pass --format (one of "
                          f"{', '.join(READABLE)})", file=str(path))
    module = FORMATS[name]
    if not hasattr(module, "read"):
        raise ExportError(f"the {name} format cannot be read back", file=str(path))
    return module.read(Path(path))


def read_program(path, format: str | None = None) -> Program:
    """The Program in an exported file (any readable format), fully checked."""
    return load_image(image_bytes(path, format), str(path))


def load_program(source, chip=None, format: str | None = None, seed: int = 0) -> Program:
    """What ``cnnum exec`` runs: a ``.cnnasm`` source (assembled for ``chip``), a ``.cnnb``
    image or any readable exported file (by suffix, or ``format``)."""
    from ..machine import load_program as machine_load

    if isinstance(source, Program):
        return source
    name = get(format).NAME if format else detect(source)
    if name is None or (name == "cnnb" and not format):
        return machine_load(source, chip=chip, seed=seed)
    return read_program(source, name)


def looks_like_image(path) -> bool:
    try:
        with open(path, "rb") as f:
            return f.read(4) == MAGIC
    except OSError:
        return False
