"""Chip models behind one interface, chosen by one argument: ``chip="castle12"``.

``chip`` is a bundled profile name (``ideal``, ``castle12``, ``ace16k``, ``ace4k``, ...;
``name@2`` picks a version), a path to a user's profile YAML, a :class:`Profile`, or a
:class:`Backend` (returned as is). ``ideal32`` is the float32 ideal model. The profile's
``backend`` key picks the class from :data:`KINDS`: ideal, fixed (CASTLE-style) or analog
(ACE-style).
"""

from __future__ import annotations

from dataclasses import replace
from importlib import import_module

from .. import chips
from ..chips import Profile
from ..errors import ProfileError, did_you_mean
from .base import Backend
from .ideal import IdealBackend

#: backend kind (a profile's ``backend`` key) -> "module:Class" in this package; a kind's
#: module is imported when a chip of that kind is first made
KINDS = {"ideal": ".chip:ProfiledIdealBackend",
         "fixed": ".fixed:FixedBackend",
         "analog": ".analog:AnalogBackend"}

_ALIASES = {"ideal32": ("ideal", {"ideal.dtype": "float32"})}


def backend_class(name: str) -> type[Backend]:
    """The backend class of a kind; unknown kinds get a did-you-mean."""
    if name not in KINDS:
        raise ProfileError(f"unknown backend kind {name!r}{did_you_mean(str(name), KINDS)}; "
                           f"known: {', '.join(KINDS)}", field="backend")
    module, _, cls = KINDS[name].partition(":")
    return getattr(import_module(module, __name__), cls)


def names() -> list[str]:
    """Every chip name ``get`` accepts without a path."""
    return sorted(set(chips.names()) | set(_ALIASES))


def get(chip="ideal", seed: int = 0, overrides=None) -> Backend:
    """A backend (one chip instance) for ``chip``; ``seed`` picks the instance of chips
    with random mismatch, ``overrides`` ('section.key=value' strings or a dict) adjust
    the profile through its validation."""
    if isinstance(chip, Backend):
        if overrides:
            raise ProfileError("overrides need a chip name or profile, not a backend object",
                               field="chip")
        return chip
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ProfileError(f"seed must be an integer, got {seed!r}", field="seed")
    if isinstance(chip, str) and chip.strip().lower() in _ALIASES:
        base, extra = _ALIASES[chip.strip().lower()]
        profile = chips.load(base, extra).with_overrides(overrides)
        profile = replace(profile, name=chip.strip().lower())
    elif isinstance(chip, (str, Profile)) or hasattr(chip, "__fspath__"):
        try:
            profile = chips.load(chip, overrides)
        except ProfileError as exc:
            if exc.field == "chip" and isinstance(chip, str) and "did you mean" not in str(exc):
                exc = ProfileError(exc.message + did_you_mean(chip, _ALIASES), field="chip")
            raise exc from None
    else:
        raise ProfileError(f"chip must be a name, a profile path or a Backend, got {chip!r}",
                           field="chip")
    return backend_class(profile.backend)(profile, seed)


__all__ = ["KINDS", "Backend", "IdealBackend", "backend_class", "get", "names"]
