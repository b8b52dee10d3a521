"""A run killed with SIGKILL leaves nothing running: its pool's workers, the forkserver that
made them and the resource tracker all end with it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.cli_refusals import ENV
from tests.robot_helpers import tiny_experiment_text

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")


def session(sid: int) -> dict[int, str]:
    """Live (not zombie) processes of session ``sid``: pid -> command line."""
    found = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            cmd = (stat.parent / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue                              # ended while we looked
        if fields[0] != "Z" and int(fields[3]) == sid:
            found[int(stat.parent.name)] = cmd
    return found


def test_a_killed_evolution_leaves_no_process_of_it(tmp_path):
    exp = tmp_path / "e.yaml"
    exp.write_text(tiny_experiment_text(seconds=2.0, generations=(40, 40)))
    proc = subprocess.Popen([sys.executable, "-m", "cnnum", "evolve", str(exp), "-o",
                             str(tmp_path / "run"), "--workers", "2", "--no-progress"],
                            env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)       # its own session: sid = its pid
    try:
        deadline = time.time() + 120
        while len(session(proc.pid)) < 5 and time.time() < deadline:   # main, tracker,
            assert proc.poll() is None, "the run ended before it could be killed"
            time.sleep(0.2)                        # forkserver and two workers
        assert len(session(proc.pid)) >= 5, session(proc.pid)
        time.sleep(1.0)                            # the workers are evaluating
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        deadline = time.time() + 20
        while session(proc.pid) and time.time() < deadline:
            time.sleep(0.2)
        assert not session(proc.pid), session(proc.pid)
    finally:
        for pid in session(proc.pid):              # never leave them behind for other tests
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
