"""Motors: v1 (PyBullet position control, soft cap) stays as published; v2 (our servo loop,
hard limit) keeps every joint within its speed limit; the robust-evaluation conditions
(mass, heading) really change the world."""

from __future__ import annotations

import dataclasses

import numpy as np
import pybullet as p
import pytest

from cnnum import data
from cnnum.robot import load_controller_file, run_episode
from cnnum.robot.world import build


@pytest.fixture(scope="module")
def files():
    return {n: load_controller_file(data.path("sim", f"{n}.yaml"))
            for n in ("evolved_v1", "cpg_v1", "cpg_v2", "anchor_v1")}


def test_the_v1_robot_and_its_recorded_walk_reproduce(files):
    f = files["evolved_v1"]
    assert f.simulation.motors == "v1"
    r = run_episode(f.controller, f.simulation, f.seed)
    assert r["distance"] == 14.656790707603188
    # ... and v1's maxVelocity is the soft cap the v2 motors fix: joints overshoot it
    assert r["joint_speed_p99"] > 1.3 * r["joint_speed_limit"]


@pytest.mark.parametrize("name", ["evolved_v1", "cpg_v1", "anchor_v1", "cpg_v2"])
def test_v2_motors_keep_every_joint_within_its_limit(files, name):
    f = files[name]
    sim = dataclasses.replace(f.simulation, motors="v2", seconds=6.0)
    r = run_episode(f.controller, sim, f.seed)
    assert r["valid"]
    assert r["joint_speed_limit"] == sim.motor_max_velocity
    assert r["joint_speed_p99"] <= 1.05 * sim.motor_max_velocity
    assert r["joint_speed_max"] <= 1.05 * sim.motor_max_velocity


def test_a_lower_limit_is_held_too(files):
    f = files["cpg_v2"]
    sim = dataclasses.replace(f.simulation, motor_max_velocity=3.0, seconds=4.0)
    r = run_episode(f.controller, sim, f.seed)
    assert r["joint_speed_max"] <= 1.05 * 3.0


def test_the_servo_loop_commands_no_speed_beyond_the_limit(files, monkeypatch):
    """Two guards hold the v2 limit: the servo loop clips the velocity it commands, and
    PyBullet clamps each joint (maxJointVelocity). The joint speeds above show the pair;
    here the servo loop's own clip, on every command of a walk that pushes against it."""
    from cnnum.robot import world

    f = files["evolved_v1"]          # the gait that overshot 6 rad/s on v1 motors
    sim = dataclasses.replace(f.simulation, motors="v2", seconds=2.0)
    commanded = []
    real = world.p.setJointMotorControlArray

    def spy(*args, **kw):
        commanded.append(max(abs(v) for v in kw["targetVelocities"]))
        return real(*args, **kw)

    monkeypatch.setattr(world.p, "setJointMotorControlArray", spy)
    run_episode(f.controller, sim, f.seed)
    assert commanded and max(commanded) <= sim.motor_max_velocity
    assert max(commanded) == sim.motor_max_velocity      # the loop does reach the limit


def test_mass_factor_and_heading_change_the_world(files):
    sim = files["cpg_v2"].simulation
    base = build(sim)
    masses = [p.getDynamicsInfo(base.body, k, physicsClientId=base.cid)[0]
              for k in range(-1, 12)]
    heavy = build(dataclasses.replace(sim, mass_factor=1.1))
    assert [p.getDynamicsInfo(heavy.body, k, physicsClientId=heavy.cid)[0]
            for k in range(-1, 12)] == pytest.approx([1.1 * m for m in masses])
    turned = build(dataclasses.replace(sim, initial_yaw_deg=30.0))
    q = p.getBasePositionAndOrientation(turned.body, physicsClientId=turned.cid)[1]
    assert np.degrees(p.getEulerFromQuaternion(q)[2]) == pytest.approx(30.0)


def test_the_sensors_read_joint_angles_normalised_to_their_range(files):
    """Set each internal joint to its range's ends, middle and a quarter: the sensors read
    -1, +1, 0 and -0.5 (an independent statement of the normalisation)."""
    from cnnum.robot.world import Motors

    sim = files["cpg_v2"].simulation
    robot = build(sim)
    motors = Motors(robot, sim)
    lo, hi = robot.internal_range
    for angle, want in ((lo, -1.0), (hi, 1.0), ((lo + hi) / 2, 0.0),
                        (lo + (hi - lo) / 4, -0.5)):
        for j in robot.internal:
            p.resetJointState(robot.body, j, angle, physicsClientId=robot.cid)
        motors._states = None            # the world was changed behind the motors' back
        np.testing.assert_allclose(motors.normalised_internal(), np.full(6, want),
                                   atol=1e-12)


def test_the_python_float_formulas_are_numpys_bit_for_bit(files, monkeypatch):
    """The motor loop computes in Python floats for speed; each formula is the numpy one
    element by element: targets from normalised commands (specials included), and every
    servo command of a walk from the joint states it read."""
    from cnnum.robot import world
    from cnnum.robot.world import Motors

    f = files["cpg_v2"]
    sim = dataclasses.replace(f.simulation, seconds=1.0)
    motors = Motors(build(sim), sim)
    rng = np.random.default_rng(0)
    special = np.array([np.nan, -0.0, 0.0, 1.0, -1.0, np.inf, -np.inf, 1.0000000000000002,
                        -1.0000000000000002, 5e-324, -5e-324, 0.5])
    for k in range(2000):
        n = rng.uniform(-1.5, 1.5, 12) if k else special
        ref = motors.lo + (np.clip(n, -1.0, 1.0) + 1.0) * 0.5 * motors.span
        got = motors.to_angles(n)
        assert np.array_equal(ref, got, equal_nan=True)
        assert np.array_equal(np.signbit(ref), np.signbit(got))
    reads, commands = [], []
    real_read, real_drive = world.p.getJointStates, world.p.setJointMotorControlArray
    monkeypatch.setattr(world.p, "getJointStates",
                        lambda *a, **k: reads.append(real_read(*a, **k)) or reads[-1])
    monkeypatch.setattr(world.p, "setJointMotorControlArray",
                        lambda *a, **k: commands.append((k["targetVelocities"], motors.targets))
                        or real_drive(*a, **k))
    lo, hi = motors.robot.internal_range
    for _ in range(40):
        sensors = motors.normalised_internal()
        q = np.array([s[0] for s in reads[-1][:6]])
        assert np.array_equal(sensors, 2.0 * (q - lo) / (hi - lo) - 1.0)
        motors.command(motors.to_angles(rng.uniform(-1.2, 1.2, 12)))
        motors.step(4)
    assert len(commands) == len(reads) == 160
    for (v, targets), states in zip(commands, reads, strict=True):
        q = np.fromiter((s[0] for s in states), float, 12)
        ref = np.clip(sim.servo_gain * (targets - q), -sim.motor_max_velocity,
                      sim.motor_max_velocity)
        assert np.array_equal(np.array(v), ref)
