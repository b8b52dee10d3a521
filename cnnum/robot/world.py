"""PyBullet worlds: one quiet DIRECT client per process, a fresh world per evaluation.

PyBullet pitfalls handled here (REFERENCE.md section 5): gravity defaults to 0, motor
force defaults to 100000 when omitted (so every motor call passes forces= and
maxVelocity), numSolverIterations changes results (it is a recorded setting), and a
DIRECT connect prints to stdout (silenced at the file-descriptor level).
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import os
import sys
from dataclasses import dataclass

import numpy as np

from .. import data
from ..errors import SettingsError
from .config import Simulation

LEGS = ("FL", "FR", "ML", "MR", "BL", "BR")   # leg order of every per-leg array


def _fflush() -> None:
    """Flush C stdio buffers, so buffered chatter lands while stdout is silenced."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # pragma: no cover - no libc symbols
        pass


@contextlib.contextmanager
def quiet():
    """Silence C-level stdout and stderr (PyBullet's banner and connect chatter)."""
    saved = []
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        _fflush()
        devnull = os.open(os.devnull, os.O_WRONLY)
        for fd in (1, 2):
            saved.append((fd, os.dup(fd)))
            os.dup2(devnull, fd)
        os.close(devnull)
    except (AttributeError, OSError, ValueError):  # no real file descriptors (embedded)
        pass
    try:
        yield
    finally:
        _fflush()
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)


with quiet():
    import pybullet as p

_CLIENT: int | None = None
_PID: int | None = None


def client() -> int:
    """This process's DIRECT client (made on first use; a forked child makes its own)."""
    global _CLIENT, _PID
    if _CLIENT is None or _PID != os.getpid() or not p.isConnected(_CLIENT):
        with quiet():
            _CLIENT = p.connect(p.DIRECT)
        _PID = os.getpid()
    return _CLIENT


def use_gui() -> int:
    """Make this process's client a PyBullet GUI window (needs a display)."""
    global _CLIENT, _PID
    from ..errors import InputError

    if os.name == "posix" and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise InputError("--gui needs a display (DISPLAY is not set); use --gif instead")
    try:
        _CLIENT = p.connect(p.GUI)
    except p.error as exc:
        raise InputError(f"cannot open a PyBullet GUI window: {exc}") from None
    _PID = os.getpid()
    return _CLIENT


@dataclass
class Robot:
    body: int
    cid: int
    internal: list[int]      # joint indices in LEGS order
    external: list[int]
    internal_range: tuple[float, float]   # radians
    external_range: tuple[float, float]

    @property
    def joints(self) -> list[int]:
        return self.internal + self.external


def urdf_path(robot: str):
    path = data.path("sim", f"{robot}.urdf")
    if not path.is_file():
        known = sorted(f.stem for f in data.folder("sim").glob("*.urdf"))
        raise SettingsError(f"unknown robot model {robot!r}; bundled: {', '.join(known)}",
                            field="simulation.robot")
    return path


def physics_record(sim: Simulation) -> dict:
    """Every setting that fixes a result, as recorded with it."""
    rec = sim.to_dict()
    rec["timestep"] = 1.0 / sim.physics_hz
    rec["pybullet_api"] = p.getAPIVersion()
    return rec


def build(sim: Simulation) -> Robot:
    """Reset this process's client to a fresh world holding the ground and the robot."""
    cid = client()
    p.resetSimulation(physicsClientId=cid)
    p.setGravity(0, 0, sim.gravity, physicsClientId=cid)
    p.setPhysicsEngineParameter(fixedTimeStep=1.0 / sim.physics_hz,
                                numSolverIterations=sim.solver_iterations,
                                numSubSteps=0,
                                deterministicOverlappingPairs=int(
                                    sim.deterministic_overlapping_pairs),
                                physicsClientId=cid)
    plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
    ground = p.createMultiBody(0, plane, physicsClientId=cid)
    p.changeDynamics(ground, -1, lateralFriction=sim.ground_friction,
                     restitution=sim.restitution, physicsClientId=cid)
    yaw = math.radians(sim.initial_yaw_deg)
    body = p.loadURDF(str(urdf_path(sim.robot)), [0, 0, sim.spawn_height],
                      p.getQuaternionFromEuler([0.0, 0.0, yaw]),
                      flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
    names = {p.getJointInfo(body, j, physicsClientId=cid)[1].decode(): j
             for j in range(p.getNumJoints(body, physicsClientId=cid))}
    try:
        internal = [names[f"I{leg[0]}{leg[1]}J"] for leg in LEGS]
        external = [names[f"E{leg[0]}{leg[1]}J"] for leg in LEGS]
    except KeyError as exc:
        raise SettingsError(f"robot model {sim.robot!r} lacks joint {exc.args[0]}",
                            field="simulation.robot") from None
    for link in range(-1, len(names)):
        p.changeDynamics(body, link, lateralFriction=sim.foot_friction,
                         restitution=sim.restitution, physicsClientId=cid)
        if sim.mass_factor != 1.0:      # a heavier or lighter build of the same robot
            info = p.getDynamicsInfo(body, link, physicsClientId=cid)
            p.changeDynamics(body, link, mass=info[0] * sim.mass_factor,
                             localInertiaDiagonal=[v * sim.mass_factor for v in info[2]],
                             physicsClientId=cid)
        if sim.motors == "v2":          # the gearbox's hard limit, also under external load
            p.changeDynamics(body, link, maxJointVelocity=sim.motor_max_velocity,
                             physicsClientId=cid)
    info_i = p.getJointInfo(body, internal[0], physicsClientId=cid)
    info_e = p.getJointInfo(body, external[0], physicsClientId=cid)
    robot = Robot(body, cid, internal, external, (info_i[8], info_i[9]), (info_e[8], info_e[9]))
    # Position motors are the only drive: turn off the default velocity motors' hidden force.
    p.setJointMotorControlArray(body, robot.joints, p.VELOCITY_CONTROL,
                                targetVelocities=[0.0] * 12, forces=[0.0] * 12,
                                physicsClientId=cid)
    return robot


class Motors:
    """The 12 joint motors: targets in, physics stepped, joint speeds recorded.

    ``v1`` (the published robot's): PyBullet position control with explicit force and
    maxVelocity. PyBullet treats maxVelocity as a soft cap, so joints overshoot it (a
    third of the v1 gait's steps ran above 6 rad/s).
    ``v2``: a velocity servo. Our position loop runs every physics step, commanding
    speed = servo_gain * (target - angle) clipped to +-motor_max_velocity, which the
    motor tracks with at most motor_force; the joint speed is also clamped there
    (``maxJointVelocity``), so no load can drive a joint faster than its limit.
    Every physics step the 12 joint speeds are recorded (``speeds``) for the walk's
    p99/max report.
    """

    def __init__(self, robot: Robot, sim: Simulation):
        self.robot = robot
        self.sim = sim
        self.forces = [sim.motor_force] * 12
        self.kp = [sim.position_gain] * 12
        self.kd = [sim.velocity_gain] * 12
        self.vmax = sim.motor_max_velocity
        self.servo = sim.motors == "v2"
        lo_i, hi_i = robot.internal_range
        lo_e, hi_e = robot.external_range
        self.lo = np.array([lo_i] * 6 + [lo_e] * 6)
        self.span = np.array([hi_i - lo_i] * 6 + [hi_e - lo_e] * 6)
        self._targets = (self.lo + 0.5 * self.span).tolist()
        self._lo, self._span = self.lo.tolist(), self.span.tolist()
        self.speeds: list[float] = []     # |joint speed| peak of each physics step
        self.record = False
        self._states = None     # the joint states read since the last physics step, if any

    def to_angles(self, norm) -> np.ndarray:
        """[-1, 1] -> each joint's range, linearly (internal 6 first, then external 6)."""
        return np.array(self.angles_list(norm))

    def angles_list(self, norm) -> list[float]:
        """:meth:`to_angles` as a list of floats: the control loop's per-tick call. The
        numpy formula lo + (clip(n, -1, 1) + 1) * 0.5 * span, element by element in the
        same order (twelve Python floats cost less than five small-array numpy calls)."""
        values = norm.tolist() if isinstance(norm, np.ndarray) else list(norm)
        # the clip as np.clip's (NaN stays NaN), by comparisons rather than min/max calls
        return [lo + ((1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)) + 1.0) * 0.5 * span
                for lo, v, span in zip(self._lo, values, self._span, strict=True)]

    @property
    def targets(self) -> np.ndarray:
        """The 12 joint targets now commanded (radians)."""
        return np.array(self._targets)

    def command(self, angles) -> None:
        self._targets = (angles.tolist() if isinstance(angles, np.ndarray)
                         else [float(a) for a in angles])
        if self.servo:
            return                        # the loop runs in step()
        r = self.robot
        # setJointMotorControlArray has no maxVelocity; setJointMotorControl2 does.
        for j, t in zip(r.joints, self._targets, strict=False):
            p.setJointMotorControl2(r.body, j, p.POSITION_CONTROL, targetPosition=t,
                                    force=self.forces[0], maxVelocity=self.vmax,
                                    positionGain=self.kp[0], velocityGain=self.kd[0],
                                    physicsClientId=r.cid)

    def step(self, n: int) -> None:
        """``n`` physics steps under the current targets."""
        r = self.robot
        body, joints, cid = r.body, r.joints, r.cid
        servo, record, speeds = self.servo, self.record, self.speeds
        gain, vmax, low, forces = self.sim.servo_gain, self.vmax, -self.vmax, self.forces
        targets = self._targets
        read, drive, advance = p.getJointStates, p.setJointMotorControlArray, p.stepSimulation
        velocity = p.VELOCITY_CONTROL
        for _ in range(n):
            if servo or record:
                states = self._states or read(body, joints, physicsClientId=cid)
            if servo:
                # speed = clip(servo_gain * (target - angle), -vmax, vmax) per joint, in
                # Python floats: np.clip's arithmetic bit for bit (NaN stays NaN), without
                # its per-call cost (the loop runs every physics step)
                v = [vmax if (w := gain * (t - s[0])) > vmax else (low if w < low else w)
                     for t, s in zip(targets, states, strict=True)]
                drive(body, joints, velocity, targetVelocities=v, forces=forces,
                      physicsClientId=cid)
            if record:          # the speeds the last step left (one read serves both)
                speeds.append(max([abs(s[1]) for s in states]))
            advance(physicsClientId=cid)
            self._states = None

    def speed_report(self) -> dict:
        """99th percentile and maximum of the joints' speed over the recorded steps (rad/s):
        the p99 of each step's fastest joint, so a third of steps over the limit shows."""
        if not self.speeds:
            return {"joint_speed_p99": None, "joint_speed_max": None,
                    "joint_speed_limit": self.vmax}
        v = np.asarray(self.speeds)
        return {"joint_speed_p99": float(np.percentile(v, 99)),
                "joint_speed_max": float(v.max()), "joint_speed_limit": float(self.vmax)}

    def joint_states(self):
        """All 12 joints' states (internal first), read once between physics steps: the
        sensors and the next step's servo loop share one read."""
        r = self.robot
        self._states = p.getJointStates(r.body, r.joints, physicsClientId=r.cid)
        return self._states

    def internal_angles(self) -> np.ndarray:
        states = self._states or self.joint_states()
        return np.array([s[0] for s in states[:6]])

    def normalised_internal(self) -> np.ndarray:
        """The six internal angles mapped to [-1, 1]: 2 (a - lo) / (hi - lo) - 1, in Python
        floats (the numpy formula's arithmetic, element by element)."""
        lo, hi = self.robot.internal_range
        span = hi - lo
        states = self._states or self.joint_states()
        return np.array([2.0 * (s[0] - lo) / span - 1.0 for s in states[:6]])


def pose(robot: Robot):
    """(position, up-vector z) of the body."""
    pos, q = p.getBasePositionAndOrientation(robot.body, physicsClientId=robot.cid)
    up_z = 1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1])
    return pos, up_z


def axis_distance(start, end, axis: str) -> float:
    sign = -1.0 if axis.startswith("-") else 1.0
    k = "xy".index(axis[-1])
    d = sign * (end[k] - start[k])
    return d if math.isfinite(d) else float("nan")
