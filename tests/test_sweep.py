"""Sweeps: spec checks, determinism across executors, resume, outputs."""

from __future__ import annotations

import csv
import textwrap

import pytest

from cnnum.cli.main import main
from cnnum.sweep import load_spec, run_sweep
from cnnum.sweep.spec import SweepError

SPEC = """\
    sweep: tiny
    version: 1
    workload:
      kind: templates
      templates: [EDGE, LOGNOT, HOLE]
      pictures: {count: 1, shape: [12, 12], seed: 3}
    chip: castle12
    grid:
      fixed.state_bits: [4, 8, 12]
    seeds: 2
    """


def write(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_sweep_rows_are_complete_and_deterministic(tmp_path):
    spec = load_spec(write(tmp_path, SPEC))
    rows = run_sweep(spec, tmp_path / "a", workers=1, progress=False)
    assert len(rows) == 3 * 2 * 3  # points x seeds x templates
    on_disk = read(tmp_path / "a" / "results.csv")
    assert len(on_disk) == len(rows)
    assert {"sweep", "chip", "seed", "fixed.state_bits", "case", "error_rate",
            "chip_time"} <= set(on_disk[0])
    errors = {(r["case"], int(r["fixed.state_bits"])): float(r["error_rate"]) for r in on_disk}
    assert errors["EDGE", 12] == 0 and errors["LOGNOT", 12] == 0
    run_sweep(spec, tmp_path / "b", workers=2, progress=False)
    first, second = (tmp_path / d / "results.csv" for d in "ab")
    assert first.read_text() == second.read_text()


def test_resume_finishes_a_stopped_sweep_with_the_same_result(tmp_path):
    spec = load_spec(write(tmp_path, SPEC))
    full = tmp_path / "full"
    run_sweep(spec, full, workers=1, progress=False)
    part = tmp_path / "part"
    run_sweep(spec, part, workers=1, progress=False)
    lines = (part / "results.csv").read_text().splitlines(keepends=True)
    (part / "results.csv").write_text("".join(lines[:8]))  # as if stopped after a few tasks
    with pytest.raises(SweepError, match="--resume"):
        run_sweep(spec, part, workers=1, progress=False)
    run_sweep(spec, part, workers=1, progress=False, resume=True)
    assert (part / "results.csv").read_text() == (full / "results.csv").read_text()
    other = load_spec(write(tmp_path, SPEC.replace("[4, 8, 12]", "[4, 8]"), "o.yaml"))
    with pytest.raises(SweepError, match="different sweep"):
        run_sweep(other, part, workers=1, progress=False, resume=True)


@pytest.mark.parametrize("change,line,message", [
    (("seeds: 2", "seedz: 2"), 10, "unknown key 'seedz'; did you mean 'seeds'"),
    (("[4, 8, 12]", "[4, 1, 12]"), 9, "state_bits"),
    (("kind: templates", "kind: templatez"), 4, "did you mean 'templates'"),
    (("[EDGE, LOGNOT, HOLE]", "[EDGE, NOPE]"), 5, "unknown template 'NOPE'"),
    (("seeds: 2", "seeds: 0"), 10, "at least 1"),
    (("[4, 8, 12]", "[]"), 9, "non-empty list"),
    (("chip: castle12", "chip: castel12"), 7, "did you mean"),
])
def test_bad_sweep_files_name_line_and_key(tmp_path, change, line, message):
    path = write(tmp_path, SPEC.replace(*change))
    with pytest.raises(SweepError) as exc:
        load_spec(path)
    assert message in str(exc.value) and str(exc.value).startswith(str(path))
    assert exc.value.line == line, str(exc.value)


def test_cli_writes_csv_plots_and_summary(tmp_path, capsys):
    path = write(tmp_path, SPEC)
    assert main(["sweep", str(path), "-o", str(tmp_path / "out"), "--workers", "1",
                 "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "error_rate" in out and "HOLE" in out
    assert (tmp_path / "out" / "plots" / "error_rate.png").is_file()
    assert (tmp_path / "out" / "sweep.yaml").is_file()
    assert main(["sweep", str(path), "-o", str(tmp_path / "out")]) == 2  # exists, no --resume


def test_bundled_sweeps_parse():
    from cnnum import data

    files = sorted(data.folder("programs").joinpath("sweeps").glob("*.yaml"))
    assert len(files) >= 3
    for f in files:
        assert load_spec(f).tasks()


def test_sweep_on_a_local_dask_cluster_gives_the_same_csv(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = load_spec(write(tmp_path, SPEC))
    run_sweep(spec, tmp_path / "inline", workers=1, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None,
                                  silence_logs=40) as cluster:
        run_sweep(spec, tmp_path / "dask", scheduler=cluster.scheduler_address,
                  progress=False)
    inline, dask = (tmp_path / d / "results.csv" for d in ("inline", "dask"))
    assert inline.read_text() == dask.read_text()


def test_error_rate_equals_a_direct_count_where_it_is_not_zero(tmp_path):
    """The recorded error_rate is the fraction of decided cells whose sign differs from the
    ideal model's, counted here directly on the same pictures, chip instances and bits;
    at 4 state bits castle12 gets cells wrong, so the count is above 0."""
    import numpy as np

    from cnnum import api, backends, library
    from cnnum.sweep.workloads import TemplatesWorkload, _inputs

    spec = load_spec(write(tmp_path, SPEC))
    run_sweep(spec, tmp_path / "a", workers=1, progress=False)
    rows = read(tmp_path / "a" / "results.csv")
    pictures = TemplatesWorkload({"kind": "templates", "templates": ["EDGE"],
                                 "pictures": {"count": 1, "shape": [12, 12], "seed": 3}}
                                ).pictures()
    above_zero = 0
    for row in rows:
        if int(row["fixed.state_bits"]) != 4:
            continue
        t = library.get(row["case"])
        chip = backends.get("castle12", seed=int(row["seed"]),
                            overrides={"fixed.state_bits": 4})
        wrong = []
        for p, q in pictures:
            u, x0 = _inputs(t, p, q)
            ref = api.run(t, u, x0).output
            out = chip.run(t, u, x0).output
            decided = ref != 0
            wrong.append(np.count_nonzero((out > 0)[decided] != (ref > 0)[decided])
                         / np.count_nonzero(decided))
        assert float(row["error_rate"]) == pytest.approx(np.mean(wrong), abs=1e-12)
        above_zero += np.mean(wrong) > 0
    assert above_zero >= 1
