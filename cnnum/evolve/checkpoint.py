"""Atomic JSON checkpoints: plain data only (no pickled code), written every generation.
What a run's checkpoint holds is :class:`cnnum.evolve.state.RunState`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import fileio
from ..errors import CheckpointError


def plain(obj):
    """``obj`` as JSON data: numpy arrays and scalars as lists and numbers, NaN as None."""
    if isinstance(obj, dict):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist())
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        obj = float(obj)
    if isinstance(obj, float) and not np.isfinite(obj):
        return None          # NaN (not yet evaluated) is stored as null
    return obj


def write_atomic(path, text: str) -> None:
    """Write via a temporary file in the same folder and os.replace (all or nothing)."""
    fileio.write_atomic(path, text)


def save(path, data: dict) -> None:
    write_atomic(path, json.dumps(plain(data), indent=1))


def load(path) -> dict:
    try:
        state = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CheckpointError("no checkpoint to resume from", file=str(path)) from None
    except (OSError, ValueError) as exc:
        raise CheckpointError(f"unreadable checkpoint: {exc}", file=str(path)) from None
    if not isinstance(state, dict):
        raise CheckpointError("a checkpoint is a JSON object", file=str(path))
    return state


def nan_array(values) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in values], float)

