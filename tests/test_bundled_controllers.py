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
RECORDED = {"ideal": 17.681841605171535, "castle12": 18.342815282818037,
            "ace16k": 8.59695765938253}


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


def test_the_recorded_matrix_reproduces_walk_for_walk():
    """Three walks of sim/transfer_v2/walks.csv, one per kind of chip, walked again."""
    import csv

    from cnnum import data, transfer

    rows = list(csv.DictReader(open(data.path("sim", "transfer_v2", "walks.csv"))))
    columns = {c.label: c for c in transfer.default_columns()}
    picks = [next(r for r in rows if r["controller"] == c and r["chip"] == chip)
             for c, chip in (("evolved_ace16k_v2", "ideal"), ("evolved_ideal_v2", "castle12"),
                             ("evolved_ace16k_v2", "ace16k 2x mismatch"))]
    for r in picks:
        again = transfer.walk_cell(str(transfer.controller_path(r["controller"])),
                                   columns[r["chip"]], int(r["chip_seed"]),
                                   int(r["episode_seed"]), None)
        assert again["distance"] == pytest.approx(float(r["distance"]), rel=1e-5)


def test_each_runs_log_ends_at_its_controllers_fitness():
    import csv

    from cnnum import data

    for chip in BUNDLED:
        f = load_controller_file(bundled_controller(chip))
        log = list(csv.DictReader(open(data.path("sim", f"evolved_{chip}_v2_log.csv"))))
        assert float(log[-1]["best_ever"]) == pytest.approx(f.provenance["fitness"])
        assert int(log[-1]["evaluations"]) == f.provenance["evaluations"]


@pytest.mark.slow
def test_the_readme_figures_reproduce():
    """sim/README.md, v2: own-chip means over episode seeds 10-19, the step checks, the
    ace16k scatter with the sub-step, the v1 controller and baselines on v2 motors."""
    import dataclasses

    from cnnum import data
    from cnnum.robot import run_episode

    def walks(chip, seeds, path=None, **kw):
        return np.array([walk_controller_file(
            path, chip=chip, episode_seed=s,
            chip_seed=s if chip.startswith("ace") and "overrides" not in kw else 0,
            **kw)["distance_m"] for s in seeds])

    own = {c: walks(c, range(10, 20)) for c in BUNDLED}
    assert own["ideal"].mean() == pytest.approx(17.48, abs=0.01)
    assert own["castle12"].mean() == pytest.approx(16.31, abs=0.01)
    assert own["ace16k"].mean() == pytest.approx(9.42, abs=0.01)
    a = walks("ideal", range(30, 36))
    b = walks("ideal", range(30, 36), dt=IDEAL_DT / 4)
    assert abs(a.mean() - b.mean()) / a.mean() < 0.002 and np.max(np.abs(a - b) / a) < 0.01
    means = [walks("ace16k", range(30, 36), overrides={"analog.noise": 0.0,
                                                        "analog.network_substep": sub}).mean()
             for sub in (0.005, 0.0025, 0.00125, 0.000625)]
    assert means == pytest.approx([8.50, 8.83, 7.21, 8.21], abs=0.01)
    for name, want in (("evolved_v1", 12.05), ("cpg_v1", 4.82), ("anchor_v1", 3.54)):
        f = load_controller_file(data.path("sim", f"{name}.yaml"))
        r = run_episode(f.controller, dataclasses.replace(f.simulation, motors="v2"), f.seed)
        assert r["distance"] == pytest.approx(want, abs=0.01)
