"""Robust, chip-in-the-loop fitness (cnnum/evolve/evaluation.py) and the experiment keys
``chip:`` and ``evaluation:``: located errors, seeded conditions, aggregation, the invalid
rule, v1 compatibility and the chip really in the loop."""

import dataclasses

import numpy as np
import pytest
import yaml

from cnnum import data
from cnnum.compile.walk import walk_on_chip
from cnnum.errors import SettingsError
from cnnum.evolve import ga
from cnnum.evolve.evaluation import (
    RANGES,
    Conditions,
    evaluate,
    parse_conditions,
    summarise,
    walk_conditions,
)
from cnnum.evolve.experiment import load_experiment, loads_experiment
from cnnum.robot import ControllerFile, Simulation, run_episode, with_genes
from cnnum.robot.files import dump_yaml
from cnnum.yamlio import loads

EXPERIMENTS = data.path("sim", "experiments")


# ---- helpers --------------------------------------------------------------------------

def base_text() -> str:
    """paper_v2.yaml without its chip and evaluation sections (a valid experiment)."""
    d = yaml.safe_load((EXPERIMENTS / "paper_v2.yaml").read_text())
    d.pop("evaluation", None)
    d.pop("chip", None)
    return yaml.safe_dump(d, sort_keys=False)


def line_of(text: str, needle: str) -> int:
    """The 1-based line of the last line holding ``needle``."""
    hits = [i for i, line in enumerate(text.splitlines(), 1) if needle in line]
    assert hits, needle
    return hits[-1]


def refused(extra: str, needle: str, field: str, *words: str):
    """``extra`` appended to a valid experiment is refused at the line holding ``needle``,
    naming ``field`` and each of ``words``."""
    text = base_text() + extra
    with pytest.raises(SettingsError) as exc:
        loads_experiment(text, "exp.yaml")
    msg = str(exc.value)
    assert f"exp.yaml:{line_of(text, needle)}: {field}: " in msg, msg
    for w in words:
        assert w in msg, msg
    return msg


@pytest.fixture(scope="module")
def paper_v2():
    return load_experiment(EXPERIMENTS / "paper_v2.yaml")


def settings_for(exp, seconds=1.0, evolve=None, chip=None, **evaluation):
    """Experiment.eval_settings with a short walk, a chip and evaluation fields."""
    s = exp.eval_settings(exp.controller, evolve)
    s["simulation"]["seconds"] = seconds
    s["chip"] = chip
    s["evaluation"] = Conditions(**evaluation).to_dict()
    return s


def walk(distance, valid=True, reason="", p99=1.0, peak=2.0):
    return {"distance": distance if valid else None, "valid": valid, "reason": reason,
            "joint_speed_p99": p99, "joint_speed_max": peak}


# ---- the experiment keys: real files ----------------------------------------------------

def test_the_v2_experiments_parse_their_chip_and_evaluation_sections():
    paper = load_experiment(EXPERIMENTS / "paper_v2.yaml")
    assert paper.chip is None and paper.chip_name == "ideal"
    assert paper.evaluation == Conditions(count=3, aggregate="mean", episode_seeds=True,
                                          friction=(0.8, 1.2), mass=(0.9, 1.1),
                                          yaw_deg=(-10.0, 10.0), chip_instances=True)
    castle = load_experiment(EXPERIMENTS / "castle12_v2.yaml")
    assert castle.chip == {"name": "castle12"} and castle.chip_name == "castle12"
    ace = load_experiment(EXPERIMENTS / "ace16k_v2.yaml")
    assert ace.chip == {"name": "ace16k", "compile": {"boundary": "zero-flux"}}
    assert ace.evaluation == paper.evaluation
    for exp in (paper, castle, ace):
        s = exp.eval_settings(exp.controller, "cnn2")
        assert s["chip"] == exp.chip and s["evolve"] == "cnn2"
        assert Conditions(**{k: tuple(v) if isinstance(v, list) else v
                             for k, v in s["evaluation"].items()}) == exp.evaluation


def test_v1_experiments_have_no_chip_and_the_nominal_single_walk():
    exp = load_experiment(EXPERIMENTS / "paper_v1.yaml")
    assert exp.chip is None and exp.evaluation == Conditions()
    assert "chip" not in exp.to_data() and "evaluation" not in exp.to_data()


@pytest.mark.parametrize("name", ["paper_v2", "castle12_v2", "ace16k_v2"])
def test_to_data_round_trips_chip_and_evaluation(name):
    exp = load_experiment(EXPERIMENTS / f"{name}.yaml")
    again = loads_experiment(dump_yaml(exp.to_data()))
    assert again.chip == exp.chip and again.evaluation == exp.evaluation
    assert again.to_data() == exp.to_data()


def test_a_chip_name_alone_and_the_long_form_are_the_same():
    short = loads_experiment(base_text() + "chip: castle12\n")
    long = loads_experiment(base_text() + "chip:\n  name: castle12\n")
    assert short.chip == long.chip == {"name": "castle12"}
    ov = loads_experiment(base_text() + "chip:\n  name: castle12\n  overrides: "
                          "{fixed.state_bits: 8}\n  compile: {boundary: zero-flux, clamp: true}\n")
    assert ov.chip == {"name": "castle12", "overrides": {"fixed.state_bits": 8},
                       "compile": {"boundary": "zero-flux", "clamp": True}}


# ---- located errors -------------------------------------------------------------------

@pytest.mark.parametrize("extra, needle, field, words", [
    ("evaluation:\n  count: 0\n", "count: 0", "evaluation.count", [">= 1", "0"]),
    ("evaluation:\n  count: 1.5\n", "count: 1.5", "evaluation.count", ["integer", "1.5"]),
    ("evaluation:\n  count: true\n", "count: true", "evaluation.count", ["integer"]),
    ("evaluation:\n  count: 3\n  friction: [1.2, 0.8]\n", "friction:", "evaluation.friction",
     ["inverted", "1.2", "0.8"]),
    ("evaluation:\n  mass: [-0.1, 1]\n", "mass:", "evaluation.mass",
     ["[0.1, 10]", "-0.1"]),
    ("evaluation:\n  yaw_deg: [-200, 0]\n", "yaw_deg:", "evaluation.yaw_deg", ["[-180, 180]"]),
    ("evaluation:\n  friction: [0.8]\n", "friction:", "evaluation.friction", ["[low, high]"]),
    ("evaluation:\n  friction: fast\n", "friction:", "evaluation.friction", ["[low, high]"]),
    ("evaluation:\n  aggregate: quantile\n  quantile: 2\n", "quantile: 2",
     "evaluation.quantile", ["[0, 1]", "2"]),
    ("evaluation:\n  aggregate: meen\n", "aggregate: meen", "evaluation.aggregate",
     ["mean, min, quantile", "did you mean 'mean'"]),
    ("evaluation:\n  count: 2\n  frction: [0.8, 1.2]\n", "frction", "evaluation.frction",
     ["unknown key", "did you mean 'friction'"]),
    ("evaluation:\n  episode_seeds: 1\n", "episode_seeds", "evaluation.episode_seeds",
     ["true or false"]),
    ("evaluation: 3\n", "evaluation: 3", "evaluation", ["mapping"]),
    ("chip: castel12\n", "chip: castel12", "chip.name", ["castel12", "did you mean 'castle12'"]),
    ("chip:\n  name: castel12\n", "name: castel12", "chip.name", ["did you mean 'castle12'"]),
    ("chip:\n  nme: castle12\n", "chip:", "chip", ["a chip is a name"]),
    ("chip:\n  name: castle12\n  colour: red\n", "colour", "chip.colour", ["unknown key"]),
    ("chip:\n  name: castle12\n  overrides: {fixed.state_bits: -3}\n", "overrides",
     "chip.overrides", ["-3"]),
    ("chip:\n  name: castle12\n  overrides: {fixed.nonsense: 1}\n", "overrides",
     "chip.overrides", ["nonsense"]),
    ("chip:\n  name: castle12\n  overrides: [1, 2]\n", "overrides", "chip.overrides",
     ["mapping"]),
    ("chip:\n  name: castle12\n  compile: {boundry: zero-flux}\n", "compile", "chip.compile",
     ["boundary", "clamp"]),
    ("chip:\n  name: castle12\n  compile: {boundary: bogus}\n", "compile",
     "chip.compile.boundary", ["bogus"]),
    ("chip:\n  name: castle12\n  compile: {clamp: 'yes'}\n", "compile", "chip.compile.clamp",
     ["true or false"]),
    ("chip:\n  name: ace16k\n  compile: {boundary: periodic}\n", "compile",
     "chip.compile.boundary", ["ace16k", "periodic", "zero-flux"]),
])
def test_bad_chip_and_evaluation_sections_are_located_errors(extra, needle, field, words):
    refused(extra, needle, field, *words)


def test_parse_conditions_without_a_section_is_the_default():
    doc = loads("{}", "x.yaml", SettingsError)
    assert parse_conditions(None, doc) == Conditions()
    assert Conditions().count == 1 and Conditions().aggregate == "mean"


def test_a_single_number_is_a_degenerate_range():
    exp = loads_experiment(base_text() + "evaluation:\n  friction: 0.7\n  mass: 2\n")
    assert exp.evaluation.friction == (0.7, 0.7) and exp.evaluation.mass == (2.0, 2.0)
    assert {c["friction"] for c in exp.evaluation.draw(5)} == {0.7}


# ---- draw -----------------------------------------------------------------------------

RANGED = Conditions(count=5, episode_seeds=True, friction=(0.8, 1.2), mass=(0.9, 1.1),
                    yaw_deg=(-10.0, 10.0), chip_instances=True)


def test_draw_is_deterministic_per_seed_and_differs_between_seeds():
    a, b, c = RANGED.draw(7), RANGED.draw(7), RANGED.draw(8)
    assert a == b
    assert a != c
    assert len(a) == len(c) == 5
    assert len({w["episode_seed"] for w in a}) == 5       # fresh seeds per walk
    assert len({w["chip_seed"] for w in a}) == 5


def test_draw_stays_in_its_ranges():
    for seed in range(20):
        for w in RANGED.draw(seed):
            for key in RANGES:
                lo, hi = getattr(RANGED, key)
                assert lo <= w[key] <= hi
            assert 0 <= w["episode_seed"] < 2**31 and 0 <= w["chip_seed"] < 2**31
            assert isinstance(w["episode_seed"], int) and isinstance(w["chip_seed"], int)


def test_switched_off_options_keep_the_run_seed_chip_zero_and_the_sims_values():
    c = Conditions(count=4, episode_seeds=False, chip_instances=False)
    walks = c.draw(42)
    assert len(walks) == 4
    for w in walks:
        assert w["episode_seed"] == 42 and w["chip_seed"] == 0
        assert w["friction"] is None and w["mass"] is None and w["yaw_deg"] is None


def test_changing_one_option_leaves_the_other_draws_alone():
    only_mass = Conditions(count=3, mass=(0.9, 1.1), episode_seeds=True).draw(3)
    both = Conditions(count=3, mass=(0.9, 1.1), friction=(0.5, 2.0),
                      episode_seeds=True).draw(3)
    assert [w["mass"] for w in only_mass] == [w["mass"] for w in both]
    assert [w["episode_seed"] for w in only_mass] == [w["episode_seed"] for w in both]
    assert [w["chip_seed"] for w in only_mass] == [w["chip_seed"] for w in both]
    assert all(w["friction"] is None for w in only_mass)


# ---- combine --------------------------------------------------------------------------

@pytest.mark.parametrize("n", [1, 3, 8])
def test_combine_matches_numpy(n):
    d = np.random.default_rng(n).normal(2.0, 3.0, n)
    assert Conditions(count=n).combine(d) == pytest.approx(float(np.mean(d)), abs=0)
    assert Conditions(count=n, aggregate="min").combine(d) == float(np.min(d))
    for q in (0.0, 0.25, 0.5, 1.0):
        assert Conditions(count=n, aggregate="quantile", quantile=q).combine(list(d)) \
            == float(np.quantile(d, q))
    assert Conditions(aggregate="quantile", quantile=1.0).combine(d) == float(np.max(d))


# ---- summarise and the invalid rule -----------------------------------------------------

SIM100 = Simulation(invalid_fitness=-100.0)


def test_all_valid_walks_give_the_aggregate():
    walks = [walk(1.0, p99=3.0, peak=5.0), walk(4.0, p99=1.0, peak=7.0), walk(-2.0)]
    for agg, want in (("mean", 1.0), ("min", -2.0)):
        r = summarise(walks, Conditions(count=3, aggregate=agg), SIM100)
        assert r["valid"] and r["fitness"] == r["distance"] == want and r["reason"] == ""
    r = summarise(walks, Conditions(count=3), SIM100)
    assert r["joint_speed_p99"] == 3.0 and r["joint_speed_max"] == 7.0
    assert r["joint_speed_limit"] == SIM100.motor_max_velocity and r["walks"] == walks


def test_invalid_walks_give_invalid_fitness_minus_one_per_further_failure():
    flip = walk(None, valid=False, reason="flipped over at t=1.000 s")
    c3 = Conditions(count=3)
    one = summarise([walk(5.0), flip, walk(6.0)], c3, SIM100)
    assert not one["valid"] and one["distance"] is None
    assert one["fitness"] == -100.0
    assert one["reason"] == "1 of 3 walks invalid: flipped over at t=1.000 s"
    two = summarise([flip, walk(5.0), flip], c3, SIM100)
    assert two["fitness"] == -101.0 and two["reason"].startswith("2 of 3 walks invalid")
    three = summarise([flip, flip, flip], c3, SIM100)
    assert three["fitness"] == -102.0
    # K = 1: exactly the v1 rule
    assert summarise([flip], Conditions(), SIM100)["fitness"] == -100.0


def test_every_invalid_genome_ranks_below_every_valid_one_even_backwards():
    flip = walk(None, valid=False, reason="flipped")
    c3 = Conditions(count=3)
    genomes = {"three_invalid": [flip, flip, flip], "forward": [walk(3.0)] * 3,
               "one_invalid": [walk(9.0), flip, walk(9.0)], "backwards": [walk(-5.0)] * 3,
               "two_invalid": [flip, flip, walk(9.0)]}
    names = list(genomes)
    fit = np.array([summarise(genomes[n], c3, SIM100)["fitness"] for n in names])
    order = [names[i] for i in ga.rank(fit)]
    assert order == ["forward", "backwards", "one_invalid", "two_invalid", "three_invalid"]
    # What -100 fixes: with v1's invalid_fitness 0 a flipped walker outranks a backwards one.
    v1 = Simulation(invalid_fitness=0.0)
    fit0 = np.array([summarise(genomes[n], c3, v1)["fitness"] for n in names])
    assert [names[i] for i in ga.rank(fit0)].index("one_invalid") \
        < [names[i] for i in ga.rank(fit0)].index("backwards")


# ---- evaluate: walks ------------------------------------------------------------------

def test_evaluate_k1_default_is_exactly_run_episode(paper_v2):
    """The v1 compatibility promise: one nominal walk, the run's seed, the float path."""
    s = settings_for(paper_v2)
    r = evaluate(None, s, 3)
    ref = run_episode(paper_v2.controller, Simulation(**s["simulation"]), 3)
    assert r["valid"] and ref["valid"]
    assert r["distance"] == r["fitness"] == ref["distance"]
    assert len(r["walks"]) == 1 and r["walks"][0]["episode_seed"] == 3
    assert r["joint_speed_p99"] == ref["joint_speed_p99"]


def test_evaluate_puts_the_genome_into_the_evolved_cnn(paper_v2):
    genome = np.random.default_rng(0).uniform(-1, 1, 19)
    s = settings_for(paper_v2, evolve="cnn2")
    r = evaluate(genome, s, 2)
    ctrl = with_genes(paper_v2.controller, "cnn2", genome)
    ref = run_episode(ctrl, Simulation(**s["simulation"]), 2)
    assert r["fitness"] == (ref["distance"] if ref["valid"] else ref["fitness"])


def test_walk_conditions_apply_friction_mass_and_heading(paper_v2):
    cond = Conditions(count=2, episode_seeds=True, friction=(0.6, 1.4), mass=(0.8, 1.2),
                      yaw_deg=(-20.0, 20.0))
    sim = dataclasses.replace(paper_v2.simulation, seconds=1.0)
    r = walk_conditions(ControllerFile(paper_v2.controller, sim, 4), None, cond, 4)
    assert [{k: w[k] for k in ("episode_seed", "chip_seed", *RANGES)} for w in r["walks"]] \
        == cond.draw(4)
    for w in r["walks"]:
        s = dataclasses.replace(sim, ground_friction=w["friction"], foot_friction=w["friction"],
                                mass_factor=w["mass"], initial_yaw_deg=w["yaw_deg"])
        assert run_episode(paper_v2.controller, s, w["episode_seed"])["distance"] \
            == w["distance"]
    assert r["distance"] == cond.combine([w["distance"] for w in r["walks"]])


def test_the_chip_is_in_the_loop_bit_equal_to_walking_the_compiled_program(paper_v2):
    s = settings_for(paper_v2, chip={"name": "castle12"})
    r = evaluate(None, s, 3)
    w = r["walks"][0]
    cfile = ControllerFile(paper_v2.controller, Simulation(**s["simulation"]), 3)
    ref = walk_on_chip(cfile, "castle12", chip_seed=w["chip_seed"],
                       episode_seed=w["episode_seed"], seconds=1.0)
    assert r["valid"] and ref["valid"]
    assert r["distance"] == ref["distance"]
    ideal = evaluate(None, settings_for(paper_v2), 3)
    assert ideal["distance"] != r["distance"]        # castle12 really walked it


def test_chip_in_the_loop_under_drawn_conditions_matches_each_walk(paper_v2):
    cond = dict(count=2, episode_seeds=True, friction=(0.8, 1.2), mass=(0.9, 1.1),
                yaw_deg=(-10.0, 10.0))
    s = settings_for(paper_v2, chip={"name": "castle12"}, **cond)
    r = evaluate(None, s, 1)
    sim = Simulation(**s["simulation"])
    for w in r["walks"]:
        sw = dataclasses.replace(sim, ground_friction=w["friction"], foot_friction=w["friction"],
                                 mass_factor=w["mass"], initial_yaw_deg=w["yaw_deg"])
        ref = walk_on_chip(ControllerFile(paper_v2.controller, sw, 1), "castle12",
                           chip_seed=w["chip_seed"], episode_seed=w["episode_seed"],
                           seconds=1.0)
        assert ref["distance"] == w["distance"]


def test_analog_chip_instances_differ_unless_switched_off(paper_v2):
    chip = {"name": "ace16k", "compile": {"boundary": "zero-flux"}}
    fresh = evaluate(None, settings_for(paper_v2, chip=chip, count=2), 3)["walks"]
    assert fresh[0]["episode_seed"] == fresh[1]["episode_seed"] == 3
    assert fresh[0]["chip_seed"] != fresh[1]["chip_seed"]
    assert fresh[0]["distance"] != fresh[1]["distance"]
    same = evaluate(None, settings_for(paper_v2, chip=chip, count=2, chip_instances=False),
                    3)["walks"]
    assert same[0]["chip_seed"] == same[1]["chip_seed"] == 0
    assert same[0]["distance"] == same[1]["distance"]
