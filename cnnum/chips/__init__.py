"""Chip models as data: versioned profiles, their schema, and what a chip offers and costs.

- :mod:`.profiles`: finding, loading and validating ``chips/<name>.v<N>.yaml`` (and
  ``--set`` overrides) into a :class:`Profile`;
- :mod:`.schema`: every key a profile may hold, its type, range and default;
- :mod:`.spec`: :class:`Resources` and :class:`Timing`, what the machine and the compiler
  read from a chip.

This layer sits below the backends: it knows nothing about running a chip.
"""

from __future__ import annotations

from .profiles import Profile, bundled, load, load_file, names, parse_overrides
from .spec import Resources, Timing

__all__ = ["Profile", "Resources", "Timing", "bundled", "load", "load_file", "names",
           "parse_overrides"]
