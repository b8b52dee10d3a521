"""Closed loop: the compiled program drives the robot through the machine on a chip."""

import warnings

import numpy as np
import pytest

from cnnum import data
from cnnum.cli.main import main
from cnnum.compile import CompileWarning, compile_controller
from cnnum.compile.brain import ProgramController, load_program
from cnnum.compile.harness import from_controller_file
from cnnum.compile.walk import walk_program
from cnnum.robot import load_controller_file, run_episode
from cnnum.robot.episode import Trace


@pytest.fixture(scope="module")
def evolved():
    return load_controller_file(data.path("sim", "evolved_v1.yaml"))


def program_for(cfile, chip, chip_seed=0, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CompileWarning)
        c = compile_controller(cfile, chip, **options)
    return ProgramController(c.program, from_controller_file(cfile), chip, chip_seed)


def walk(ctrl, cfile, seconds):
    trace = Trace([], [], [], [])
    r = run_episode(ctrl, cfile.simulation, cfile.seed, seconds=seconds, trace=trace)
    return r, np.array(trace.targets)


def test_ideal_program_walks_the_direct_distance(evolved):
    """A v1 (discrete-time) controller is its Euler map: ideal@1 runs it exactly."""
    direct, t1 = walk(evolved.controller, evolved, 2.5)
    program, t2 = walk(program_for(evolved, "ideal@1"), evolved, 2.5)
    assert direct["valid"] and direct["distance"] > 0.5
    assert program["distance"] == direct["distance"]
    np.testing.assert_array_equal(t1, t2)


@pytest.mark.slow
def test_ideal_program_walks_the_direct_distance_20s(evolved):
    direct, _ = walk(evolved.controller, evolved, 20.0)
    program, _ = walk(program_for(evolved, "ideal@1"), evolved, 20.0)
    assert program["distance"] == direct["distance"] == pytest.approx(14.6568, abs=1e-3)


def test_ideal_v2_runs_a_continuous_controllers_program_as_the_direct_rk4_path(evolved):
    import dataclasses

    from cnnum.robot.files import ControllerFile

    f = ControllerFile(dataclasses.replace(evolved.controller, time="continuous"),
                       dataclasses.replace(evolved.simulation, motors="v2"), evolved.seed)
    direct, t1 = walk(f.controller, f, 2.5)
    program, t2 = walk(program_for(f, "ideal"), f, 2.5)
    assert program["distance"] == direct["distance"]
    np.testing.assert_array_equal(t1, t2)


def test_castle12_walks_are_bit_reproducible(evolved):
    a, ta = walk(program_for(evolved, "castle12"), evolved, 2.0)
    b, tb = walk(program_for(evolved, "castle12"), evolved, 2.0)
    assert a["valid"] and a["distance"] == b["distance"]
    np.testing.assert_array_equal(ta, tb)
    direct, td = walk(evolved.controller, evolved, 2.0)
    assert not np.array_equal(ta, td)     # the chip's precision shows


def test_ace16k_same_seed_same_walk_other_seed_other_chip(evolved):
    a, ta = walk(program_for(evolved, "ace16k", 3, boundary="zero-flux"), evolved, 1.0)
    b, tb = walk(program_for(evolved, "ace16k", 3, boundary="zero-flux"), evolved, 1.0)
    c, tc = walk(program_for(evolved, "ace16k", 4, boundary="zero-flux"), evolved, 1.0)
    assert a["distance"] == b["distance"]
    np.testing.assert_array_equal(ta, tb)
    assert not np.array_equal(ta, tc)


def test_actuators_pass_the_chip_output_quantisation(evolved):
    pc = program_for(evolved, "ace16k", 0, boundary="zero-flux")
    brain = pc.make_brain(evolved.simulation.control_hz, 1)
    out = brain.tick(np.linspace(-0.9, 0.9, 6))
    levels = (out + 1.0) * 255 / 2          # 8-bit ADC: 256 levels over [-1, 1]
    np.testing.assert_allclose(levels, np.round(levels), atol=1e-9)


def test_walk_cli_on_a_program_and_an_image(tmp_path, capsys):
    prog, image = tmp_path / "hexapod.cnnasm", tmp_path / "hexapod.cnnb"
    src = str(data.path("sim", "evolved_v1.yaml"))
    assert main(["compile", src, "--chip", "castle12", "-o", str(prog), "--quiet"]) == 0
    assert main(["compile", src, "--chip", "castle12", "-o", str(image), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["walk", str(prog), "--chip", "castle12", "--seconds", "1"]) == 0
    first = capsys.readouterr().out
    assert "walked" in first and "castle12" in first and "us per tick" in first
    assert main(["walk", str(image), "--chip", "castle12", "--seconds", "1",
                 "--harness", str(prog)]) == 0
    assert capsys.readouterr().out.split(" m ")[0] == first.split(" m ")[0]
    assert main(["walk", str(image), "--chip", "castle12", "--seconds", "1"]) == 2
    assert "--harness" in capsys.readouterr().err
    assert main(["walk", str(image), "--chip", "ideal", "--seconds", "1",
                 "--harness", str(prog)]) == 2
    assert "assembled for chip castle12" in capsys.readouterr().err


def test_walk_program_reports_chip_time(evolved, tmp_path):
    prog = tmp_path / "h.cnnasm"
    prog.write_text(compile_controller(evolved, "castle12").source)
    r = walk_program(load_program(prog, "castle12"), seconds=0.5)
    assert r["chip_time_per_tick_s"] == pytest.approx(compile_controller(
        evolved, "castle12").chip_time_per_tick, rel=0.02)


def test_walk_on_chip_is_a_pure_function(evolved):
    import pickle

    from cnnum.compile.walk import walk_on_chip

    a = walk_on_chip(evolved, "castle12", seconds=0.5, overrides={"fixed.state_bits": 8})
    b = pickle.loads(pickle.dumps(walk_on_chip))(str(data.path("sim", "evolved_v1.yaml")),
                                                 "castle12", seconds=0.5,
                                                 overrides={"fixed.state_bits": 8})
    assert a["distance"] == b["distance"] and a["changes"] == [] and a["chip"] == "castle12"
    c = walk_on_chip(evolved, "ace16k", seconds=0.5, boundary="zero-flux", chip_seed=1)
    assert len(c["changes"]) == 2 and c["chip_seed"] == 1
