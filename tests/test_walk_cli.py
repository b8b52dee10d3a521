"""cnnum walk: the JSON report, exit 1 for an invalid walk, exit 2 with one line for bad
input, walking a controller on a chip, and the controllers bundled per chip."""

import json

import pytest
import yaml

from cnnum import data
from cnnum.cli.main import main
from cnnum.compile.walk import BUNDLED, bundled_controller, walk_controller_file
from cnnum.errors import InputError

CPG = str(data.path("sim", "cpg_v1.yaml"))
EVOLVED = str(data.path("sim", "evolved_v1.yaml"))
JSON_KEYS = ("distance_m", "valid", "reason", "chip", "seed", "dt_tau", "seconds",
             "joint_speed_p99", "joint_speed_max", "joint_speed_limit")


def run_json(capsys, *argv):
    rc = main(["walk", *argv, "--json"])
    cap = capsys.readouterr()
    lines = cap.out.strip().splitlines()
    assert len(lines) == 1, cap.out
    return rc, json.loads(lines[0]), cap.err


def flipping_copy(tmp_path):
    """cpg_v1.yaml with flip_up_z 0.999: the first tilt counts as flipped."""
    d = yaml.safe_load(open(CPG, encoding="utf-8"))
    d["simulation"]["flip_up_z"] = 0.999
    p = tmp_path / "flips.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False), encoding="utf-8")
    return p


def need_bundled(chip):
    path = bundled_controller(chip)
    if not path.is_file():
        pytest.skip(f"the controller bundled for {chip} ({path.name}) is not in sim/ yet "
                    "(being produced by its evolution run)")
    return path


# ---- valid and invalid walks ---------------------------------------------------------

def test_json_is_one_object_with_the_walk_and_exit_0(capsys):
    rc, r, err = run_json(capsys, CPG, "--seconds", "1")
    assert rc == 0 and err == ""
    for k in JSON_KEYS:
        assert k in r, k
    assert r["valid"] is True and r["reason"] == ""
    assert isinstance(r["distance_m"], float)
    assert r["chip"] == "ideal" and r["seed"] == 0 and r["seconds"] == 1.0
    assert r["dt_tau"] > 0 and r["controller"] == "cpg_v1"
    assert r["joint_speed_limit"] == 6.0
    assert 0 <= r["joint_speed_p99"] <= r["joint_speed_max"]


def test_json_matches_walk_controller_file_and_seed_picks_the_episode(capsys):
    rc, r, _ = run_json(capsys, CPG, "--seconds", "1", "--seed", "3")
    ref = walk_controller_file(CPG, seconds=1.0, episode_seed=3)
    assert rc == 0 and r["seed"] == 3
    assert r["distance_m"] == ref["distance_m"] == ref["distance"]


def test_an_invalid_walk_exits_1_with_the_reason_on_stderr_and_the_json(tmp_path, capsys):
    rc, r, err = run_json(capsys, str(flipping_copy(tmp_path)), "--seconds", "1")
    assert rc == 1
    assert r["valid"] is False and r["distance_m"] is None and "flipped" in r["reason"]
    assert err.strip() == f"cnnum walk: invalid walk: {r['reason']}"


def test_an_invalid_walk_without_json_says_so(tmp_path, capsys):
    rc = main(["walk", str(flipping_copy(tmp_path)), "--seconds", "1"])
    out = capsys.readouterr().out
    assert rc == 1 and out.startswith("invalid walk: flipped over")


def test_a_controller_walks_on_castle12(capsys):
    rc, r, _ = run_json(capsys, EVOLVED, "--chip", "castle12", "--seconds", "1")
    assert rc == 0 and r["valid"] and r["chip"] == "castle12"
    assert r["chip_time_s"] > 0 and r["seed"] == 1          # the file's episode seed
    rc, ideal, _ = run_json(capsys, EVOLVED, "--seconds", "1")
    assert ideal["chip"] == "ideal" and ideal["distance_m"] != r["distance_m"]


def test_castle12_without_json_prints_a_line(capsys):
    rc = main(["walk", EVOLVED, "--chip", "castle12", "--seconds", "1"])
    out = capsys.readouterr().out
    assert rc == 0 and out.startswith("walked ") and "on chip castle12" in out


# ---- bad input: exit 2, one line, no traceback ----------------------------------------

@pytest.mark.parametrize("args, words", [
    (["--seconds", "inf"], ["--seconds", "finite", "inf"]),
    (["--seconds", "0"], ["--seconds", "> 0"]),
    (["--seconds", "-1"], ["--seconds"]),
    (["--fps", "0"], ["--fps", "> 0"]),
    (["--fps", "nan"], ["--fps", "nan"]),
    (["--seed", "-1"], ["--seed", ">= 0"]),
    (["--chip-seed", "-2"], ["--chip-seed", ">= 0"]),
    (["--dt", "0"], ["--dt", "> 0"]),
    (["--dt", "5"], ["--dt", "at most 1"]),
    (["--chip", "castel12"], ["castel12", "did you mean 'castle12'"]),
])
def test_bad_options_are_one_line_exit_2(capsys, args, words, cli_refuses):
    err = cli_refuses("walk", CPG, *args)
    for w in words:
        assert w in err, err


def test_gif_in_a_missing_folder_or_onto_a_folder_is_refused(tmp_path, capsys, cli_refuses):
    err = cli_refuses("walk", CPG, "--seconds", "1", "--gif", str(tmp_path / "nodir" / "w.gif"))
    assert "--gif" in err and "does not exist" in err
    err = cli_refuses("walk", CPG, "--seconds", "1", "--gif", str(tmp_path))
    assert "--gif" in err and "is a folder" in err
    assert list(tmp_path.iterdir()) == []


def test_an_unknown_controller_file_is_one_line(tmp_path, capsys, cli_refuses):
    missing = tmp_path / "nofile.yaml"
    err = cli_refuses("walk", str(missing), "--seconds", "1")
    assert str(missing) in err and "cannot read" in err


def test_no_controller_bundled_for_a_misspelt_chip(capsys, cli_refuses):
    err = cli_refuses("walk", "--chip", "castel12")
    assert "no controller is bundled" in err and "did you mean 'castle12'" in err
    with pytest.raises(InputError, match="bundled for: ideal, castle12, ace16k"):
        bundled_controller("nochip")


# ---- the bundled controllers ----------------------------------------------------------

def test_bundled_controller_names_a_sim_file_per_chip():
    for chip, stem in BUNDLED.items():
        p = bundled_controller(chip)
        assert p.name == f"{stem}.yaml" and p.parent == data.path("sim")
    assert bundled_controller("castle12@1") == bundled_controller("castle12")


def test_no_controller_walks_the_one_bundled_for_ideal(capsys):
    path = need_bundled("ideal")
    rc, r, _ = run_json(capsys, "--seconds", "1")
    assert rc == 0 and r["valid"] and r["chip"] == "ideal" and r["controller"] == path.stem


@pytest.mark.parametrize("chip", ["castle12", "ace16k"])
def test_the_controller_bundled_for_a_chip_walks_on_it(capsys, chip):
    path = need_bundled(chip)
    rc, r, _ = run_json(capsys, "--chip", chip, "--seconds", "1")
    assert rc == 0 and r["valid"] and r["chip"] == chip and r["controller"] == path.stem
    assert r["evolved_for"] == chip
    # Given as a file it walks by default on the chip it was evolved for.
    rc, again, _ = run_json(capsys, str(path), "--seconds", "1")
    assert again["chip"] == chip and again["distance_m"] == r["distance_m"]


@pytest.mark.parametrize("chip", ["castle12", "ace16k"])
def test_with_no_controller_the_file_bundled_for_the_chip_is_walked_on_it(
        tmp_path, capsys, monkeypatch, chip):
    """The dispatch of the bundled case, on a stand-in (evolved_v1 marked as evolved for
    the chip), whether or not the real sim/evolved_*_v2.yaml exist yet."""
    import cnnum.compile.walk as walk_mod

    d = yaml.safe_load(open(EVOLVED, encoding="utf-8"))
    d["chip"] = {"name": chip}
    stand_in = tmp_path / f"evolved_{chip}_standin.yaml"
    stand_in.write_text(yaml.safe_dump(d, sort_keys=False), encoding="utf-8")
    asked = []
    monkeypatch.setattr(walk_mod, "bundled_controller",
                        lambda c: asked.append(c) or stand_in)
    rc, r, _ = run_json(capsys, "--chip", chip, "--seconds", "1")
    assert asked == [chip]
    assert rc == 0 and r["chip"] == chip and r["evolved_for"] == chip
    assert r["controller"] == stand_in.stem
    rc, again, _ = run_json(capsys, str(stand_in), "--seconds", "1")   # its own chip
    assert again["chip"] == chip and again["distance_m"] == r["distance_m"]
    rc, ideal, _ = run_json(capsys, str(stand_in), "--chip", "ideal", "--seconds", "1")
    assert ideal["chip"] == "ideal" and ideal["evolved_for"] == chip


def test_a_compiled_program_walks_with_json_too(tmp_path, capsys):
    prog = tmp_path / "hexapod.cnnasm"
    assert main(["compile", str(data.path("sim", "cpg_v2.yaml")), "--chip", "castle12",
                 "-o", str(prog)]) == 0
    capsys.readouterr()
    rc, r, _ = run_json(capsys, str(prog), "--chip", "castle12", "--seconds", "1")
    assert rc == 0 and r["valid"] and r["chip"] == "castle12"
    assert r["controller"] == "hexapod" and r["joint_speed_p99"] <= 1.05 * 6.0
