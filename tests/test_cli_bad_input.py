"""Bad input on every command, as a user types it: each case runs ``cnnum`` in a process of
its own and must exit 2 with one line on stderr naming the option, file or field, no
traceback, and leave the folder it ran in exactly as it was."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from PIL import Image

from cnnum import data
from tests.cli_refusals import check_refusal, cnnum, refuse_all, snapshot
from tests.robot_helpers import tiny_experiment_text

PROGRAM = str(data.path("programs", "outline.cnnasm"))
CONTROLLER = str(data.path("sim", "evolved_castle12_v2.yaml"))


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """A folder with what the cases read: a picture, a wrong-size and a broken one, a file
    and a folder in the way, experiments, a run and a sweep to (not) resume, an image."""
    from cnnum.isa import assemble_file

    d = tmp_path_factory.mktemp("work")
    shutil.copy(data.path("programs", "pictures", "demo.png"), d / "p.png")
    Image.fromarray(np.full((200, 300), 255, np.uint8)).save(d / "big.png")
    (d / "bad.png").write_text("not a picture")
    (d / "FILE").write_text("keep me")
    (d / "adir").mkdir()
    exp = tiny_experiment_text()
    (d / "e.yaml").write_text(exp)
    sizes = "population: 6, elite: 2, children: 2, random: 2"
    assert sizes in exp
    (d / "p0.yaml").write_text(exp.replace(sizes, "population: 0, elite: 0, children: 0, "
                                                  "random: 0"))
    (d / "cp.yaml").write_text(exp.replace("crossover_points: 3", "crossover_points: -1"))
    (d / "run").mkdir()
    (d / "run" / "checkpoint.json").write_text("{}")
    (d / "swept").mkdir()
    (d / "swept" / "sweep.yaml").write_text("sweep: x\n")
    assemble_file(PROGRAM, chip="castle12").save(d / "castle.cnnb")
    return d


NUMBERS = [
    (["apply", "EDGE", "p.png", "-o", "o.png", "--chip", "ace16k", "--seed", "-1"],
     ["--seed", ">= 0"]),
    (["exec", PROGRAM, "--chip", "ace16k", "--seed", "-1", "--in", "camera=p.png"],
     ["--seed"]),
    (["walk", "--seed", "-1"], ["--seed"]),
    (["tune", "EDGE", "--picture-seed", "-1", "-o", "t.yaml"], ["--picture-seed"]),
    (["walk", "--seconds", "inf"], ["--seconds", "finite"]),
    (["walk", "--fps", "0"], ["--fps", "> 0"]),
    (["walk", "--fps", "nan"], ["--fps", "nan"]),
    (["walk", "--fps", "-5"], ["--fps"]),
    (["export", CONTROLLER, "--chip", "castle12", "--format", "verilog", "--seconds", "nan",
      "-o", "v"], ["--seconds"]),
    (["export", CONTROLLER, "--chip", "castle12", "--format", "verilog", "--random-ticks",
      "-3", "-o", "v"], ["--random-ticks"]),
    (["demo", "--seconds", "inf", "-o", "d"], ["--seconds"]),
    (["demo", "--seconds", "0", "-o", "d"], ["--seconds", "> 0"]),
    (["exec", PROGRAM, "--max-instructions", "-5", "--in", "camera=p.png"],
     ["--max-instructions"]),
    (["exec", PROGRAM, "--max-instructions", "0", "--in", "camera=p.png"],
     ["--max-instructions", "!budget"]),
    (["exec", PROGRAM, "--max-chip-time", "nan", "--in", "camera=p.png"], ["--max-chip-time"]),
    (["exec", PROGRAM, "--ticks", "-1", "--in", "camera=p.png"], ["--ticks"]),
    (["tune", "EDGE", "--sigma", "nan", "-o", "t.yaml"], ["--sigma"]),
    (["tune", "EDGE", "--shape", "2x2", "-o", "t.yaml"], ["--shape"]),
    (["apply", "EDGE", "p.png", "-o", "o.png", "--time", "0"], ["--time", "!t_end"]),
    (["transfer", "-o", "t", "--episodes", "0"], ["--episodes"]),
    (["evolve", "e.yaml", "-o", "r", "--workers", "0"], ["--workers"]),
    (["sweep", "castle-bits", "-o", "s", "--workers", "0"], ["--workers"]),
    (["evolve", "e.yaml", "-o", "r", "--scheduler", "notanaddress"], ["--scheduler"]),
    (["apply", "EDGE", "p.png", "-o", "o.png", "--chip", "ace16k", "--set",
      "analog.noise=nan"], ["analog.noise", "!YAML"]),
]

PATHS = [
    (["walk", "--gif", "nodir/w.gif"], ["--gif", "nodir"]),
    (["walk", "--gif", "adir"], ["--gif", "is a folder"]),
    (["compile", CONTROLLER, "--chip", "castle12", "-o", "nodir/o.cnnasm"],
     ["--output", "does not exist"]),
    (["tune", "EDGE", "-o", "adir"], ["--output", "is a folder"]),
    (["tune", "EDGE", "-o", "nodir/t.yaml"], ["--output", "does not exist"]),
    (["evolve", "e.yaml", "-o", "FILE"], ["--output", "is a file"]),
    (["sweep", "castle-bits", "-o", "FILE"], ["--output", "is a file"]),
    (["demo", "-o", "FILE"], ["--output", "is a file"]),
    (["transfer", "-o", "nodir/t"], ["--output", "does not exist"]),
    (["apply", "EDGE", "p.png", "-o", "nodir/o.png"], ["--output", "does not exist"]),
    (["asm", PROGRAM, "-o", "nodir/x.cnnb"], ["--output", "does not exist"]),
    (["export", PROGRAM, "--chip", "castle12", "-o", "adir"], ["--output", "is a folder"]),
    (["export", PROGRAM, "--chip", "castle12", "-f", "memh", "-o", "nodir/mem"],
     ["--output", "does not exist"]),
    (["exec", PROGRAM, "--in", "camera=p.png", "--out", "outline=nodir/o.png"],
     ["--out", "does not exist"]),
]

RESUME_AND_FILES = [
    (["evolve", "e.yaml", "-o", "fresh", "--resume"], ["--resume", "nothing to resume"]),
    (["sweep", "castle-bits", "-o", "adir", "--resume"], ["--resume", "nothing to resume"]),
    (["evolve", "e.yaml", "-o", "run"], ["--resume", "already holds a run"]),
    (["sweep", "castle-bits", "-o", "swept"], ["--resume", "already holds a run"]),
    (["evolve", "p0.yaml", "-o", "r"], ["p0.yaml:", "evolution.ga.population"]),
    (["evolve", "cp.yaml", "-o", "r"], ["cp.yaml:", "evolution.ga.crossover_points"]),
    (["demo", "--picture", "bad.png", "-o", "d"], ["bad.png"]),
    (["demo", "--picture", "big.png", "-o", "d"], ["big.png", "--picture", "ace16k"]),
    (["export", CONTROLLER, "--chip", "castle12", "--format", "verilog", "--random-ticks",
      "3", "--dsp", "-o", "v"], ["--dsp", "--yosys"]),
    (["export", PROGRAM, "--chip", "castle12", "--seconds", "3"], ["--seconds"]),
    (["walk", "--fps", "5"], ["--fps", "--gif"]),
    (["exec", "castle.cnnb", "--chip", "ideal", "--in", "camera=p.png"],
     ["--any-target", "!check_target"]),
]


def test_bad_numbers_are_refused_by_name(work):
    refuse_all(NUMBERS, work)


def test_bad_output_paths_follow_one_rule(work):
    refuse_all(PATHS, work)


def test_resume_rules_experiment_fields_pictures_and_option_clashes(work):
    refuse_all(RESUME_AND_FILES, work)


@pytest.mark.parametrize("args, needles", [NUMBERS[0], PATHS[5], RESUME_AND_FILES[4]])
def test_refusals_through_python_m_cnnum(work, args, needles):
    before = snapshot(work)
    proc = cnnum(args, work)
    assert not check_refusal(proc.returncode, proc.stderr, args[0], needles)
    assert proc.stdout == "" and snapshot(work) == before
