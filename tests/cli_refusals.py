"""Running ``cnnum`` in processes of its own and checking refusals: exit 2, one line on
stderr that names what was wrong, no traceback, nothing written.

:func:`cnnum` starts ``python -m cnnum`` as a user does. :func:`refuse_all` checks many
cases at the cost of one start: a driver process (``python -m tests.cli_refusals``)
imports cnnum once and forks a fresh process per case, which runs the command line with
its own stdout, stderr and exit status, exactly as ``python -m cnnum`` would.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def cnnum(args, cwd, timeout=120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cnnum", *args], cwd=cwd, env=ENV,
                          capture_output=True, text=True, timeout=timeout)


def snapshot(folder: Path) -> dict:
    """Every path under ``folder`` with its bytes (None for a folder)."""
    return {str(p.relative_to(folder)): None if p.is_dir() else p.read_bytes()
            for p in sorted(folder.rglob("*"))}


def check_refusal(returncode: int, stderr: str, command: str, needles) -> str:
    """The problems with a refusal (empty when it is a clean one); ``needles``: what the
    line must say, or with a leading '!' must not."""
    err = stderr.strip()
    problems = []
    if returncode != 2:
        problems.append(f"exit {returncode}")
    if err.count("\n") or "Traceback" in err:
        problems.append("not one line")
    if not err.startswith(f"cnnum {command}: error: "):
        problems.append("not the command's error line")
    problems += [f"no {n!r}" for n in needles if not n.startswith("!") and n not in err]
    problems += [f"{n[1:]!r}" for n in needles if n.startswith("!") and n[1:] in err]
    return "; ".join(problems) + (f": {err[-400:]!r}" if problems else "")


def refuse_all(cases, cwd: Path, timeout: float = 300) -> None:
    """Every ``(args, needles)`` case, each in a process of its own run one after another
    in ``cwd``, must be a clean refusal that leaves ``cwd`` as it was."""
    before = snapshot(cwd)
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "cases.json"
        spec.write_text(json.dumps({"cwd": str(cwd), "out": tmp,
                                    "cases": [args for args, _ in cases]}))
        subprocess.run([sys.executable, "-m", "tests.cli_refusals", str(spec)], cwd=ROOT,
                       env=ENV, check=True, timeout=timeout)
        results = json.loads((Path(tmp) / "results.json").read_text())
    failures = []
    for (args, needles), (code, err) in zip(cases, results, strict=True):
        problem = check_refusal(code, err, args[0], needles)
        if problem:
            failures.append(f"{' '.join(args)}: {problem}")
    assert not failures, "\n".join(failures)
    assert snapshot(cwd) == before, "a refusal changed the folder"


def _run_forked(args, cwd: str, out: Path) -> tuple[int, str]:
    """``cnnum ARGS`` in a forked child with stdout and stderr on files: (status, stderr)."""
    err_path = out / "stderr"
    pid = os.fork()
    if pid == 0:                                   # the child: python -m cnnum ARGS
        code = 1
        try:
            os.chdir(cwd)
            o = os.open(out / "stdout", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            e = os.open(err_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(o, 1)
            os.dup2(e, 2)
            sys.argv = ["cnnum", *args]
            from cnnum.cli.main import main
            try:
                code = main(args)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 1
        except BaseException:                      # noqa: BLE001 - an uncaught error: as python
            traceback.print_exc()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), err_path.read_text()


def _drive(spec_file: str) -> None:
    spec = json.loads(Path(spec_file).read_text())
    from cnnum.cli.main import build_parser

    build_parser()             # every command's module imported once, before the forks

    out = Path(spec["out"])
    results = [_run_forked(args, spec["cwd"], out) for args in spec["cases"]]
    (out / "results.json").write_text(json.dumps(results))


if __name__ == "__main__":
    _drive(sys.argv[1])
