"""Kept for importers of ``cnnum.profiles``: the chip profiles live in :mod:`cnnum.chips`."""

from __future__ import annotations

from .chips.profiles import Profile, bundled, load, load_file, names, parse_overrides

__all__ = ["Profile", "bundled", "load", "load_file", "names", "parse_overrides"]
