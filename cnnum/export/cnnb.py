"""The binary program image itself (``.cnnb``, layout in :mod:`cnnum.isa.image`)."""

from __future__ import annotations

from pathlib import Path

from .common import Export, read_bytes, write_atomic

NAME = "cnnb"
SUFFIXES = (".cnnb",)
SUMMARY = "the binary program image (.cnnb), as cnnum asm writes it"


def default_output(stem: str) -> Path:
    return Path(stem + ".cnnb")


def write(exp: Export, out: Path) -> list[Path]:
    return write_atomic({out: exp.blob})


def read(path: Path) -> bytes:
    return read_bytes(path)
