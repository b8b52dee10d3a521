"""Running a sweep: tasks out to an executor, rows into a CSV that survives interruption.

The CSV is rewritten atomically (temporary file, then rename) after every finished task,
so a stopped sweep leaves only complete rows; ``resume=True`` skips the tasks whose rows
are there. Rows are kept in task order, so the file does not depend on which worker
finished first.
"""

from __future__ import annotations

import csv
import io
import math
from concurrent.futures import as_completed
from pathlib import Path

import yaml

from ..errors import SweepError
from ..fileio import check_resume, write_atomic
from ..parallel import make_executor
from .spec import SweepSpec
from .workloads import build

RESULTS = "results.csv"
SPEC_COPY = "sweep.yaml"


def evaluate_task(spec_dict: dict, point: dict, seed: int) -> list[dict]:
    """One (grid point, seed): a pure function of plain data, run in a worker."""
    workload = build(spec_dict["workload"])
    profile_axes = {k: v for k, v in point.items() if "." in k}
    overrides = {**(spec_dict.get("set") or {}), **profile_axes}
    return workload.evaluate(spec_dict["chip"], overrides, seed)


def task_key(point: dict, seed: int) -> str:
    return repr((sorted((k, repr(v)) for k, v in point.items()), seed))


def run_sweep(spec: SweepSpec, out_dir, *, workers=None, scheduler=None, resume=False,
              progress=True) -> list[dict]:
    """Run (or finish) a sweep; returns every row, in task order."""
    out = check_resume(out_dir, SPEC_COPY, resume=resume, error=SweepError)
    results = out / RESULTS
    if resume:
        _check_pinned(out / SPEC_COPY, spec)
    tasks = spec.tasks()
    done = _read_rows(results, spec) if resume and results.exists() else {}
    cases = len(build(spec.workload).cases())
    done = {k: rows for k, rows in done.items() if len(rows) == cases}  # complete tasks only
    pending = [(p, s) for p, s in tasks if task_key(p, s) not in done]
    spec_dict = spec.as_dict()
    with make_executor(workers, scheduler) as pool:   # refuses bad workers before any write
        out.mkdir(exist_ok=True)
        if not resume:
            write_atomic(out / SPEC_COPY, yaml.safe_dump(spec_dict, sort_keys=False))
        bar = _progress(len(tasks), len(tasks) - len(pending), spec.name, progress)
        futures = {pool.submit(evaluate_task, spec_dict, p, s): (p, s) for p, s in pending}
        for future in as_completed(futures):
            point, seed = futures[future]
            done[task_key(point, seed)] = [_row(spec, point, seed, r) for r in future.result()]
            _write_rows(results, spec, tasks, done)
            bar.update(1)
        bar.close()
    _write_rows(results, spec, tasks, done)
    return [row for p, s in tasks for row in done.get(task_key(p, s), [])]


def _row(spec: SweepSpec, point: dict, seed: int, metrics: dict) -> dict:
    row = {"sweep": spec.name, "chip": spec.chip, "seed": seed}
    row.update({f"set:{k}": v for k, v in spec.base.items()})
    row.update(point)
    row.update(metrics)
    return row


def columns(spec: SweepSpec, rows) -> list[str]:
    fixed = ["sweep", "chip", "seed"] + [f"set:{k}" for k in spec.base] + list(spec.grid)
    rest = []
    for row in rows:
        rest += [k for k in row if k not in fixed and k not in rest]
    return fixed + rest


def _write_rows(path: Path, spec, tasks, done) -> None:
    rows = [row for p, s in tasks for row in done.get(task_key(p, s), [])]
    buf = io.StringIO(newline="")
    writer = csv.DictWriter(buf, columns(spec, rows))
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _cell(v) for k, v in row.items()})
    write_atomic(path, buf.getvalue())


def _cell(v):
    if isinstance(v, float) and math.isnan(v):
        return ""
    return v


def _read_rows(path: Path, spec: SweepSpec) -> dict:
    """Finished tasks of an earlier run, keyed like :func:`task_key`."""
    done: dict = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            parsed = {k: _parse(v) for k, v in row.items()}
            point = {axis: parsed[axis] for axis in spec.grid}
            done.setdefault(task_key(point, int(parsed["seed"])), []).append(parsed)
    return done


def _parse(v: str):
    """A CSV cell back to the value written (numbers first: YAML reads '1e-05' as text)."""
    if v == "":
        return math.nan
    for kind in (int, float):
        try:
            return kind(v)
        except ValueError:
            pass
    try:
        return yaml.safe_load(v)
    except yaml.YAMLError:
        return v


def _check_pinned(path: Path, spec: SweepSpec) -> None:
    """A resumed sweep must be the sweep pinned beside its results."""
    if yaml.safe_load(path.read_text()) != spec.as_dict():
        raise SweepError(f"{path} holds a different sweep: resume with the same sweep "
                         "file, or choose another output folder")


def _progress(total, initial, name, enabled):
    from ..progress import progress

    return progress(total, initial=initial, desc=name, unit="tasks", enabled=enabled)
