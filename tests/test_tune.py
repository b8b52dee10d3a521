"""Robust template tuning: it improves its objective, it is deterministic, its file loads."""

from __future__ import annotations

import numpy as np
import pytest

from cnnum import library
from cnnum.cli.main import main
from cnnum.tune import Objective, TuneError, params, tune, write_library


@pytest.fixture(autouse=True)
def _isolated_library(restore_library):
    yield


def tiny(**kw):
    """EDGE at 10% weight mismatch: about 5% of cells wrong, fast to evaluate."""
    return Objective("EDGE", chip="ace16k", overrides={"analog.weight_mismatch": 0.1},
                     instances=2, pictures=1, shape=(12, 12), **kw)


def test_groups_keep_the_template_structure():
    t = library.get("EDGE")
    gs = params.groups(t)
    assert [g.label for g in gs] == ["A[11]", "B[00,01,02,10,12,20,21,22]", "B[11]", "z"]
    t2 = params.apply(t, gs, [2.0, -0.5, 7.0, -1.5])
    assert t2.A[1, 1] == 2 and (t2.B[0] == -0.5).all() and t2.B[1, 1] == 7 and t2.z == -1.5
    assert (t2.A[0] == 0).all()                       # zeros stay zero
    assert params.apply(t, gs, [99, 0, 0, 0], (-8, 8)).A[1, 1] == 8   # the chip's range


def test_tuning_improves_the_objective_on_a_tiny_budget():
    r = tune(tiny(), budget=17, seed=0)
    assert r.evaluations <= 17
    assert r.start["error_rate"] > 0
    assert r.best["objective"] < r.start["objective"]
    assert tiny().score(r.x) == r.best                 # the best is what a rescore gives


def test_same_seed_same_result_other_seed_other_path():
    a, b = tune(tiny(), budget=17, seed=3), tune(tiny(), budget=17, seed=3)
    assert np.array_equal(a.x, b.x) and a.history == b.history
    c = tune(tiny(), budget=17, seed=4)
    assert c.history != a.history


def test_tuned_file_loads_as_a_library_and_runs(tmp_path):
    r = tune(tiny(), budget=9, seed=0)
    path = write_library(r, tmp_path / "tuned.yaml", "EDGE_TINY", "test")
    text = path.read_text()
    assert text.startswith("# EDGE_TINY") and "seeds 1000..1001" in text
    assert library.add_file(path) == ["EDGE_TINY"]
    t = library.get("EDGE_TINY")
    assert np.allclose(t.B, r.template.B) and t.binary and "CMA-ES" in t.notes


def test_budget_too_small_is_a_user_error():
    with pytest.raises(TuneError, match="budget"):
        tune(tiny(), budget=1)


def test_cli_tune_writes_the_file(tmp_path, capsys):
    out = tmp_path / "t.yaml"
    assert main(["tune", "EDGE", "--chip", "ace16k", "--set", "analog.weight_mismatch=0.1",
                 "--instances", "2", "--pictures", "1", "--shape", "12x12", "--budget", "9",
                 "--validate", "1", "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "EDGE_ACE16K written" in printed and "held-out" in printed
    assert "EDGE_ACE16K:" in out.read_text()
    assert main(["tune", "NOPE", "-o", str(out)]) == 2


def test_bundled_tuned_template_is_not_in_the_default_library_but_loads():
    import subprocess
    import sys

    from cnnum import data

    fresh = subprocess.run([sys.executable, "-c", "from cnnum import library; "
                            "print('EDGE_ACE16K' in library.names())"],
                           capture_output=True, text=True, check=True).stdout
    assert fresh.strip() == "False"                  # tuned/ is not loaded by default
    path = data.path("programs", "templates", "tuned", "edge_ace16k.yaml")
    assert library.add_file(path) == ["EDGE_ACE16K"]
    assert "held-out" in path.read_text()


def test_the_bundled_tuned_templates_held_out_claim_reproduces():
    """The file's header claims 'held-out seeds 0..3: error rate 0.068142 -> 0.027127' on
    the chip it was tuned for (ace16k as it was then: profile version 1): recomputed from
    the parameters the header records, on the held-out instances."""
    import re

    from cnnum import data
    from cnnum.tune.objective import score

    text = data.path("programs", "templates", "tuned", "edge_ace16k.yaml").read_text()
    before, after = map(float, re.search(r"held-out seeds 0\.\.3: error rate (\S+) -> (\S+)",
                                         text).groups())
    x = [float(v) for v in re.search(r"#   tuned:\s+\[([^\]]+)\]", text).group(1).split(",")]
    held = Objective("EDGE", chip="ace16k@1", overrides={"analog.weight_mismatch": 0.1},
                     instances=4, pictures=2, shape=(24, 24), seed_base=0)
    assert f"{score(held, held.start())['error_rate']:.5g}" == f"{before:.5g}"
    assert f"{score(held, x)['error_rate']:.5g}" == f"{after:.5g}"
    assert after < 0.5 * before                 # the README's "halves the error" at 10 %
