"""Walks: deterministic, settings recorded, invalid results marked, the CPG walks."""

import math
import pickle

import numpy as np
import pytest

from cnnum import data
from cnnum.robot import cnn_controller, cpg_controller, evaluate, load_controller_file, run_episode
from cnnum.robot import episode as episode_mod
from cnnum.robot.files import controller_to_data
from tests.robot_helpers import SHORT, random_genomes


def test_evaluation_is_deterministic_and_records_physics():
    g = random_genomes(2, seed=7)
    ctrl = cnn_controller(g[0], g[1])
    a = run_episode(ctrl, SHORT, seed=3)
    b = run_episode(ctrl, SHORT, seed=3)
    assert a["valid"] and a["distance"] == b["distance"] and a["end"] == b["end"]
    phys = a["physics"]
    for key in ("physics_hz", "solver_iterations", "gravity", "motor_force",
                "motor_max_velocity", "timestep", "deterministic_overlapping_pairs"):
        assert key in phys
    assert phys["gravity"] < 0 and phys["timestep"] == pytest.approx(1 / 240)


def test_evaluate_is_pure_and_picklable():
    g = random_genomes(2, seed=7)
    settings = {"simulation": SHORT.to_dict(),
                "controller": controller_to_data(cnn_controller(g[0], g[1])), "evolve": "cnn2"}
    fn, args = pickle.loads(pickle.dumps((evaluate, (g[1], settings, 3))))
    r1 = fn(*args)
    r2 = run_episode(cnn_controller(g[0], g[1]), SHORT, 3)
    assert r1["fitness"] == r2["fitness"]
    other = evaluate(g[0], settings, 3)          # a different CNN2 walks differently
    assert other["fitness"] != r1["fitness"]


def test_flipped_robot_is_an_invalid_result_not_a_crash():
    sim = SHORT.__class__(**{**SHORT.to_dict(), "flip_up_z": 1.01, "invalid_fitness": -1.0})
    r = run_episode(cpg_controller(), sim, 0)
    assert not r["valid"] and "flipped" in r["reason"] and r["fitness"] == -1.0
    assert r["distance"] is None


def test_nan_is_an_invalid_result(monkeypatch):
    real = episode_mod.pose
    calls = {"n": 0}

    def broken(robot):
        calls["n"] += 1
        pos, up = real(robot)
        return ((math.nan, pos[1], pos[2]), up) if calls["n"] > 3 else (pos, up)

    monkeypatch.setattr(episode_mod, "pose", broken)
    r = run_episode(cpg_controller(), SHORT, 0)
    assert not r["valid"] and "NaN" in r["reason"]


def test_bundled_cpg_walks_forward():
    f = load_controller_file(data.path("sim", "cpg_v1.yaml"))
    r = run_episode(f.controller, f.simulation, f.seed, seconds=3.0)
    assert r["valid"] and r["distance"] > 0.3


def test_motor_commands_pass_force_and_max_velocity(monkeypatch):
    seen = []
    real = episode_mod.Motors.command.__globals__["p"].setJointMotorControl2

    def spy(*a, **kw):
        seen.append(kw)
        return real(*a, **kw)

    monkeypatch.setattr(episode_mod.Motors.command.__globals__["p"], "setJointMotorControl2", spy)
    run_episode(cpg_controller(), SHORT.__class__(seconds=0.1, settle_s=0.0), 0)
    assert seen and all(kw["force"] == SHORT.motor_force and kw["maxVelocity"] ==
                        SHORT.motor_max_velocity for kw in seen)


def test_brain_targets_map_onto_joint_ranges():
    ctrl = cnn_controller(np.zeros(19), np.zeros(19), initial_state_noise=0.0)
    brain = episode_mod.DirectBrain(ctrl, 60.0, 0)
    out = brain.tick(np.zeros(6))
    assert out.shape == (12,) and np.all(out == 0)


def test_open_loop_anchor_gait():
    from cnnum.robot.openloop import control_signal

    s = control_signal(1.0, 0.0, 0.5)
    assert s.shape == (100,) and s[25] == pytest.approx(1.0) and s[75] == pytest.approx(-1.0)
    np.testing.assert_allclose(control_signal(1.0, 0.25, 0.5), np.roll(s, -25))
    f = load_controller_file(data.path("sim", "anchor_v1.yaml"))
    r = run_episode(f.controller, f.simulation, f.seed, seconds=3.0)
    assert r["valid"] and r["distance"] > 0.3
