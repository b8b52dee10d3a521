"""Fixtures shared by the test modules."""

from __future__ import annotations

import pytest


@pytest.fixture
def restore_library():
    """Template files loaded by a test must not leak into the library other tests see
    (nor into the sweep workloads' record of loaded files)."""
    from cnnum import library
    from cnnum.sweep import workloads

    library.names()
    saved = dict(library._templates), dict(library._origin), set(workloads._LOADED)
    yield
    library._templates.clear()
    library._templates.update(saved[0])
    library._origin.clear()
    library._origin.update(saved[1])
    workloads._LOADED.clear()
    workloads._LOADED.update(saved[2])


@pytest.fixture
def cli_refuses(capsys):
    """``cli_refuses("walk", *argv)``: the command exits 2 with one line on stderr, no
    traceback and nothing on stdout; returns that line."""
    from cnnum.cli.main import main

    def refuse(command, *argv) -> str:
        try:
            rc = main([command, *argv])
        except SystemExit as exc:      # refused while parsing the command line
            rc = exc.code
        cap = capsys.readouterr()
        err = cap.err.strip()
        assert rc == 2, (rc, cap.out, cap.err)
        assert err.count("\n") == 0 and "Traceback" not in err, err
        assert err.startswith(f"cnnum {command}: error: "), err
        assert cap.out == ""
        return err
    return refuse
