"""Checks on output paths, made before any work starts, so a refusal leaves nothing."""

from __future__ import annotations

from pathlib import Path

from .errors import InputError


def check_output_file(path, field: str) -> Path:
    """``path`` can be written as a file: its folder exists and it is not a folder."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{p} is a folder; give a file name", field=field)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"folder {parent} does not exist", field=field)
    return p


def check_output_folder(path, field: str) -> Path:
    """``path`` can be a results folder: it is not a file and its parent exists."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{p} is a file; give a folder", field=field)
    if not p.exists() and not (p.parent if str(p.parent) else Path(".")).is_dir():
        raise InputError(f"folder {p.parent} does not exist", field=field)
    return p
