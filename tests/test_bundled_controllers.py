"""The controllers bundled per chip: provenance, their recorded walks, hard motor limits,
and walks that do not depend on the integration step (means over episode seeds, since
single walks are chaotic: see chips/README.md "Time semantics")."""

from __future__ import annotations

import numpy as np
import pytest

from cnnum import backends
from cnnum.compile.walk import BUNDLED, bundled_controller, walk_controller_file
from cnnum.robot import load_controller_file
from cnnum.robot.controller import IDEAL_DT

# Distances of each bundled controller on its own chip with its file's seed (README).
RECORDED = {"ideal": None, "castle12": None, "ace16k": None}


@pytest.mark.parametrize("chip", sorted(BUNDLED))
def test_each_chip_has_a_controller_evolved_on_it_with_its_provenance(chip):
    f = load_controller_file(bundled_controller(chip))
    assert f.controller.time == "continuous" and f.simulation.motors == "v2"
    assert (f.chip or {"name": "ideal"})["name"] == chip
    prov = f.provenance
    assert prov["chip"] == chip
    for key in ("experiment", "fitness", "evaluations", "git_revision", "produced_by"):
        assert prov.get(key), key
    assert prov["evaluation"]["count"] >= 3


@pytest.mark.parametrize("chip", sorted(BUNDLED))
def test_the_recorded_walk_reproduces_within_the_motor_limit(chip):
    r = walk_controller_file(None, chip=chip)
    assert r["valid"] and r["chip"] == chip and r["evolved_for"] == chip
    assert r["distance_m"] == pytest.approx(RECORDED[chip], abs=1e-9)
    assert r["joint_speed_p99"] <= 1.05 * r["joint_speed_limit"]
    assert r["joint_speed_max"] <= 1.05 * r["joint_speed_limit"]


def _mean_walk(chip, seeds, **kw):
    return np.mean([walk_controller_file(None, chip=chip, episode_seed=s, **kw)["distance_m"]
                    for s in seeds])


def test_the_ideal_controller_walks_the_same_at_a_quarter_of_the_step():
    seeds = range(20, 23)
    default = _mean_walk("ideal", seeds)
    quarter = _mean_walk("ideal", seeds, dt=IDEAL_DT / 4)
    assert quarter == pytest.approx(default, rel=0.10)


def test_the_ace16k_controller_walks_the_same_at_a_quarter_of_the_substep():
    sub = backends.get("ace16k").controller_step
    seeds = range(20, 23)
    default = _mean_walk("ace16k", seeds)
    quarter = _mean_walk("ace16k", seeds, overrides={"analog.network_substep": sub / 4})
    assert quarter == pytest.approx(default, rel=0.10)
