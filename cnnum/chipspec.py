"""Kept for importers of ``cnnum.chipspec``: the chip's resources and timing live in
:mod:`cnnum.chips.spec`."""

from __future__ import annotations

from .chips.spec import Resources, Timing

__all__ = ["Resources", "Timing"]
