"""Output paths, one rule for every command, checked before any work starts; and writes
that are all or nothing, so a refusal or a crash never leaves a half-written file.

The rule: an output *file* goes into a folder that exists (nothing creates it) and is not
itself a folder; an output *folder* (a run, a sweep, a demo, an exported design) is
created if missing, inside a folder that exists, and is not a file. ``--resume`` needs
the folder to hold the run it continues; without it, a folder that holds one is refused.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

from .errors import InputError


def _parent(p: Path) -> Path:
    return p.parent if str(p.parent) else Path(".")


def check_output_file(path, field: str) -> Path:
    """``path`` can be written as a file: its folder exists and it is not a folder."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"cannot write {p}: it is a folder; give a file name", field=field)
    if not _parent(p).is_dir():
        raise InputError(f"cannot write {p}: folder does not exist: {_parent(p)}",
                         field=field)
    return p


def check_output_folder(path, field: str) -> Path:
    """``path`` can be a results folder: it is not a file and its parent exists."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"cannot make the folder {p}: it is a file", field=field)
    if not p.exists() and not _parent(p).is_dir():
        raise InputError(f"cannot make the folder {p}: folder does not exist: {_parent(p)}",
                         field=field)
    return p


def check_resume(folder, marker: str, *, resume: bool, field: str = "--output",
                 error=InputError) -> Path:
    """The output folder of a resumable command: with ``resume``, it must hold ``marker``
    (the run to continue); without, it must not."""
    p = check_output_folder(folder, field)
    held = (p / marker).is_file()
    if resume and not held:
        raise error(f"nothing to resume in {p} (no {marker}); run without --resume to "
                    "start", field="--resume")
    if held and not resume:
        raise error(f"{p} already holds a run ({marker}); pass --resume to continue it, "
                    "or choose another folder", field=field)
    return p


def _umask() -> int:
    mask = os.umask(0o22)
    os.umask(mask)
    return mask


@contextmanager
def replacing(path):
    """``with replacing(path) as tmp:`` write ``tmp`` (a name in the same folder with the
    same suffix, for writers that pick the format from it); it becomes ``path`` only if
    the block finishes."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=_parent(path), prefix=f".{path.name}.",
                               suffix=f".tmp{path.suffix}")
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())      # mkstemp's 0600 would survive os.replace
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_atomic(path, data: str | bytes) -> Path:
    """Write text (UTF-8) or bytes to ``path`` via a temporary file and os.replace."""
    blob = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    with replacing(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(blob)
            f.flush()
            os.fsync(f.fileno())
    return Path(path)
