"""From a program file and a chip to an :class:`~cnnum.export.common.Export`.

A ``.cnnasm`` source is assembled for the chip (its coefficients land on the chip's grid)
and once more without a chip, which keeps the values the source asked for: the difference
is each coefficient's quantisation error. An image (``.cnnb`` or any readable exported
file) must have been assembled for this very chip: same profile name, version and
coefficient precision; ``source=`` adds the requested values when the source is at hand
and assembles to that image.
"""

from __future__ import annotations

from pathlib import Path

from .. import backends
from ..errors import ExportError
from ..isa import assemble_file, target
from ..isa.image import Program
from . import registry
from .common import Export, check_identifier


def prepare(program, chip="ideal", *, source=None, name: str | None = None,
            symbols: bool = True, format: str | None = None, seed: int = 0) -> Export:
    """An Export of ``program`` (a path, or a Program already assembled for the chip) for
    ``chip`` (a name or backend)."""
    backend = backends.get(chip, seed=seed)
    if isinstance(program, Program):
        check_target(program, backend, "<program>")
        return _export(program, name or "program", backend, None, None,
                       symbols and bool(program.symbols))
    if name is not None:
        check_identifier(name)
    path = Path(program)
    stem = name or path.name.split(".")[0] or "program"
    if _is_source(path, format):
        compiled = assemble_file(path, chip=backend, seed=seed)
        requested = _requested(path, compiled)
        return _export(compiled, stem, backend, requested, path.name, symbols,
                       _harness(path))
    image = registry.read_program(path, format or registry.detect(path) or "cnnb")
    check_target(image, backend, str(path))
    requested, src_name = None, None
    if source is not None:
        compiled = assemble_file(source, chip=backend, seed=seed)
        if compiled.to_bytes(symbols=False) != image.to_bytes(symbols=False):
            raise ExportError(f"the source {source} does not assemble to this image for chip "
                              f"{backend.name}", file=str(path))
        requested, src_name = _requested(Path(source), compiled), Path(source).name
    return _export(image, stem, backend, requested, src_name, symbols and bool(image.symbols))


def _is_source(path: Path, format: str | None) -> bool:
    if format or registry.detect(path) is not None:
        return False
    return path.suffix.lower() == ".cnnasm" or not registry.looks_like_image(path)


def _requested(path: Path, compiled: Program) -> list:
    """The templates as the source wrote them (assembled with no chip: float64, unrounded)."""
    raw = assemble_file(path)
    if [t.name for t in raw.templates] != [t.name for t in compiled.templates]:
        raise ExportError("the source's templates differ between assemblies", file=str(path))
    return raw.templates


def _harness(path: Path):
    """The hexapod harness in a compiled controller's header, or None."""
    from ..compile import harness
    from ..errors import SettingsError

    try:
        return harness.parse(path.read_text(), str(path))
    except (SettingsError, OSError, UnicodeDecodeError):
        return None


def from_compiled(compiled, backend, name: str, source: str | None = None) -> Export:
    """An Export of a compiled controller (:class:`cnnum.compile.Compiled`): its image, the
    values the controller asked for and its harness."""
    from ..compile.harness import parse

    check_identifier(name)
    return _export(compiled.program, name, backend, list(compiled.requested), source, True,
                   parse(compiled.source, source or "<compiled>"))


def _export(program, stem, backend, requested, source, symbols, harness=None) -> Export:
    return Export(program=program, name=stem, chip=backend.name,
                  backend_kind=backend.kind or "ideal",
                  requested=requested, source=source, symbols=symbols, backend=backend,
                  harness=harness)


def check_target(program: Program, backend, origin: str) -> None:
    """An image exports for the chip it was assembled for, and no other."""
    want_version = target.version(backend)
    fmt, frac = target.coefficient_format(backend)
    how = (f"; reassemble the source for it (cnnum asm PROG.cnnasm --chip {backend.name}) "
           "or export the source")
    if program.target != backend.name:
        made = ("no chip" if program.target == "any"
                else f"chip {program.target} v{program.target_version}")
        raise ExportError(f"the image was assembled for {made}, not {backend.name}" + how,
                          file=origin)
    if program.target_version != want_version:
        raise ExportError(f"the image was assembled for {backend.name} "
                          f"v{program.target_version}, not v{want_version}" + how, file=origin)
    if (program.coef_format, program.coef_frac) != (fmt, frac):
        raise ExportError(f"the image stores coefficients as {program.coef_format} with "
                          f"{program.coef_frac} fraction bits; {backend.name} as given uses "
                          f"{fmt} with {frac}" + how, file=origin)
