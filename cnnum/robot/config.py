"""Small validated settings records, read from YAML with errors that name file, line and key.

Every record is plain data (numbers, strings, tuples): it pickles to worker processes,
goes into checkpoints as JSON, and is recorded beside each result.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from ..errors import did_you_mean
from ..yamlio import Located
from .errors import SettingsError


@dataclass(frozen=True)
class Simulation:
    """Physics, motors and episode: everything besides the controller that fixes a result."""

    robot: str = "hexapod_v1"          # sim/<robot>.urdf
    physics_hz: float = 240.0
    solver_iterations: int = 20
    gravity: float = -9.81
    deterministic_overlapping_pairs: bool = True
    ground_friction: float = 1.0
    foot_friction: float = 1.0
    restitution: float = 0.0
    spawn_height: float = 0.16         # m, body centre at load time
    settle_s: float = 0.5              # s of holding the neutral pose before measuring
    seconds: float = 20.0              # s measured after settling
    control_every: int = 4             # physics steps per control tick (240/4 = 60 Hz)
    motor_force: float = 1.5           # N m, every joint, always passed explicitly
    motor_max_velocity: float = 6.0    # rad/s, every joint, always passed explicitly
    position_gain: float = 0.3
    velocity_gain: float = 1.0
    # "v1": PyBullet position control, whose maxVelocity is a soft cap (joints overshoot
    # it); "v2": a velocity servo with the position loop in our code, speed commands clipped
    # to motor_max_velocity and the joint speed clamped there (see world.Motors).
    motors: str = "v1"
    servo_gain: float = 40.0           # 1/s, v2: commanded speed = servo_gain * angle error
    mass_factor: float = 1.0           # every link's mass and inertia times this
    initial_yaw_deg: float = 0.0       # body heading at load time (fitness axis stays fixed)
    fitness_axis: str = "x"            # distance along this axis (signed) is the fitness
    flip_up_z: float = 0.2             # body up-vector z below this counts as flipped
    invalid_fitness: float = 0.0       # fitness given to a flipped / NaN run

    @property
    def control_hz(self) -> float:
        return self.physics_hz / self.control_every

    def to_dict(self) -> dict:
        return asdict(self)


_CHECKS = {
    "physics_hz": lambda v: v > 0, "solver_iterations": lambda v: v >= 1,
    "ground_friction": lambda v: v >= 0, "foot_friction": lambda v: v >= 0,
    "restitution": lambda v: 0 <= v <= 1, "spawn_height": lambda v: v > 0,
    "settle_s": lambda v: v >= 0, "seconds": lambda v: v > 0, "control_every": lambda v: v >= 1,
    "motor_force": lambda v: v > 0, "motor_max_velocity": lambda v: v > 0,
    "position_gain": lambda v: v > 0, "velocity_gain": lambda v: v >= 0,
    "fitness_axis": lambda v: v in ("x", "y", "-x", "-y"), "flip_up_z": lambda v: -1 <= v <= 1,
    "motors": lambda v: v in MOTOR_MODELS, "servo_gain": lambda v: v > 0,
    "mass_factor": lambda v: 0.1 <= v <= 10, "initial_yaw_deg": lambda v: -180 <= v <= 180,
}
MOTOR_MODELS = ("v1", "v2")


def at_least(low, *, at_most=None):
    """A range check for a settings record's CHECKS that says what it wants."""
    def check(v):
        return v >= low and (at_most is None or v <= at_most)
    check.wanted = f"in [{low}, {at_most}]" if at_most is not None else f">= {low}"
    return check


def record(cls, data, doc: Located | None = None, path=()):
    """Build a settings record from a mapping, checking keys, types and ranges."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise _err(doc, path, f"must be a mapping, got {type(data).__name__}")
    known = {f.name: f for f in fields(cls)}
    out = {}
    for key, value in data.items():
        if key not in known:
            raise _err(doc, path + (key,), f"unknown key{did_you_mean(str(key), known)}")
        default = getattr(cls, key, None) if not callable(getattr(cls, key, None)) else None
        out[key] = _coerce(value, default, doc, path + (key,))
        check = getattr(cls, "CHECKS", _CHECKS).get(key)
        if check and not check(out[key]):
            wanted = getattr(check, "wanted", None)
            raise _err(doc, path + (key,), f"must be {wanted}, got {value!r}" if wanted
                       else f"value {value!r} is out of range")
    return cls(**out)


def _coerce(value, default, doc, path):
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise _err(doc, path, f"must be true or false, got {value!r}")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise _err(doc, path, f"must be an integer, got {value!r}")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise _err(doc, path, f"must be a finite number, got {value!r}")
        return float(value)
    if isinstance(default, str) and not isinstance(value, str):
        raise _err(doc, path, f"must be text, got {value!r}")
    return value


def _err(doc: Located | None, path, message: str) -> SettingsError:
    if doc is None:
        return SettingsError(message, field=".".join(map(str, path)) or None)
    return doc.error(SettingsError, message, *path)
