"""The first run a user sees: what a command loads, and what compiling kernels costs.

Commands import only what they need (``cnnum --help`` loads no numba, scipy, PyBullet or
matplotlib); a kernel's compile is said on stderr when it happens, and the demo's host
times leave compiling out."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from cnnum import boundary, images
from cnnum.kernels import config

HEAVY = ("numba", "scipy", "pybullet", "matplotlib")


def _loaded_after(code: str, tmp_path) -> list[str]:
    """The HEAVY modules (and their submodules) loaded by ``code`` in a fresh process."""
    script = textwrap.dedent(code) + textwrap.dedent(f"""
        import json, sys
        print(json.dumps(sorted(m for m in sys.modules
                                if m.split(".")[0] in {HEAVY!r})))
        """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         cwd=tmp_path, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_import_cnnum_loads_no_heavy_module(tmp_path):
    assert _loaded_after("import cnnum", tmp_path) == []


def test_help_loads_no_heavy_module(tmp_path):
    code = """
        import contextlib, io
        from cnnum.cli.main import main
        with contextlib.redirect_stdout(io.StringIO()) as help_text:
            try:
                main(["--help"])
            except SystemExit:
                pass
        assert "export" in help_text.getvalue()
        """
    assert _loaded_after(code, tmp_path) == []


def test_a_deferred_command_still_has_its_arguments(capsys):
    from cnnum.cli.main import main

    with pytest.raises(SystemExit):
        main(["export", "--help"])
    text = capsys.readouterr().out
    assert "--format" in text and "--random-ticks" in text and "Formats:" in text


def test_apply_loads_no_plotting_physics_or_scipy(tmp_path):
    rng = np.random.default_rng(0)
    images.write(tmp_path / "in.png", np.where(rng.random((256, 256)) < 0.3, 1.0, -1.0))
    code = """
        from cnnum.cli.main import main
        assert main(["apply", "EDGE", "in.png", "-o", "out.png"]) == 0
        """
    loaded = _loaded_after(code, tmp_path)
    assert "numba" in loaded              # the kernels run
    # numba itself loads scipy.linalg (for its BLAS bindings), nothing else of scipy.
    unneeded = ("scipy.ndimage", "scipy.signal", "scipy.integrate", "scipy.sparse",
                "scipy.optimize", "scipy.stats", "pybullet", "matplotlib")
    assert not [m for m in loaded if m.startswith(unneeded)], loaded
    assert (tmp_path / "out.png").is_file()


def test_boundary_codes_are_the_kernels_codes():
    assert boundary.KINDS == {"fixed": config.FIXED, "zero-flux": config.ZERO_FLUX,
                              "periodic": config.PERIODIC}


def test_a_compile_is_said_once_then_counted_per_kernel(tmp_path):
    code = """
        import sys, numba
        from cnnum import progress
        from cnnum.kernels import config
        progress.announce_compiles()
        before = config.compile_seconds()
        f = numba.njit(cache=False)(lambda a: a + 1)
        g = numba.njit(cache=False)(lambda a: a * 2)
        assert f(1) == 2 and g(2) == 4 and f(3) == 4     # f's second call: no compile
        print(config.compile_seconds() - before)
        """
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                         text=True, cwd=tmp_path, check=True)
    lines = out.stderr.splitlines()
    assert lines[0] == f"cnnum: {config.COMPILE_NOTICE} ..."
    assert [line.split(",")[0] for line in lines[1:]] == ["cnnum:   kernel 1 compiled",
                                                          "cnnum:   kernel 2 compiled"]
    assert float(out.stdout) > 0


def test_compiles_are_silent_unless_asked(tmp_path):
    code = """
        import numba
        from cnnum.kernels import config
        assert numba.njit(cache=False)(lambda a: a + 1)(1) == 2
        assert config.compile_seconds() > 0
        """
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                         text=True, cwd=tmp_path, check=True)
    assert out.stderr == ""


def test_host_times_leave_compiling_out(monkeypatch):
    from cnnum import demo

    with demo.host_timer() as host:
        monkeypatch.setattr(config._WATCH, "total", config._WATCH.total + 1000.0)
        assert -1000.0 < host() < -999.0
    with demo.host_timer() as host:
        assert 0.0 <= host() < 1.0


def test_the_demo_names_its_sections_for_the_help():
    from cnnum import demo
    from cnnum.cli import cmd_demo

    assert cmd_demo.SECTION_NAMES == tuple(name for name, _ in demo.SECTIONS)


def test_one_thread_restores_the_thread_count():
    import numba

    before = numba.get_num_threads()
    with config.one_thread():
        assert numba.get_num_threads() == 1
    assert numba.get_num_threads() == before


def test_runs_pass_no_read_only_array_to_a_compiled_kernel(tmp_path):
    """numba compiles a kernel again for a read-only array: the backends' remembered
    templates and coefficients (shared by runs) must reach the kernels writable, so a
    run on each backend, small and large pictures, dense and sparse templates, first and
    repeated (the remembered path), compiles nothing twice. Only the coefficient
    builders (kernels.analog.realise_taps, add_input_term) take the chip's read-only
    fields, always."""
    code = """
        import numba, numpy as np, pkgutil, importlib
        from numba.core import types
        from numba.core.dispatcher import Dispatcher
        import cnnum, cnnum.kernels
        from cnnum import backends

        rng = np.random.default_rng(0)
        dense = cnnum.Template(A=rng.uniform(-.2, .2, (3, 3)), B=0.5, z=0.1, name="D")
        for chip in ("ideal", "castle12@1", "ace16k@3", "ace16k@4"):
            be = backends.get(chip, seed=1)
            for n in (12, 96):
                u = rng.uniform(-1, 1, (n, n))
                for t in (dense, cnnum.library.get("HOLE"), cnnum.library.get("EDGE"),
                          dense):
                    be.run(t, u, u, t_end=1.0)

        def read_only(ty):
            if isinstance(ty, types.Array):
                return not ty.mutable
            if isinstance(ty, types.BaseTuple):
                return any(read_only(t) for t in ty.types)
            return False

        found = set()
        for info in pkgutil.iter_modules(cnnum.kernels.__path__):
            mod = importlib.import_module(f"cnnum.kernels.{info.name}")
            for name, obj in vars(mod).items():
                for d in (obj if isinstance(obj, tuple) else (obj,)):
                    if isinstance(d, Dispatcher) and name not in (
                            "realise_taps", "add_input_term"):
                        for sig in d.signatures:
                            if any(read_only(t) for t in sig):
                                found.add(f"{info.name}.{name}")
        print(sorted(found))
        """
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                         text=True, cwd=tmp_path, check=True)
    assert out.stdout.strip() == "[]", out.stdout
