"""The core's checks run against every backend, with declared, explained exceptions.

Backends: the ideal model (float64 and float32), the CASTLE-style fixed-point chip, the
analog chips with their profile's nonidealities, and ace16k with every nonideality off.

Declared exceptions:
- ``method='rk4'`` exists only on the ideal model: chips integrate with their own update.
- The analog chips with their default mismatch and noise misjudge marginal cells (EDGE,
  CONNECTI, THRESHOLD miss up to ~2% of cells on these pictures), so they
  are held to an error-rate bound, not to exact agreement. With every nonideality off
  (``ace16k-quiet``) they agree exactly.
- Chips have arrays of fixed size (castle12 240x320, ace16k 128x128, ace4k 64x64) and the
  analog ones no periodic boundary; the ideal model has neither limit.
"""

from __future__ import annotations

import re
import zlib
from pathlib import Path

import numpy as np
import pytest
from pictures import binary_pictures, values
from test_library_templates import CASES

import cnnum
from cnnum import backends
from cnnum.backends.analog import NONIDEALITIES
from cnnum.backends.ideal import IdealBackend
from cnnum.errors import InputError, TemplateError
from cnnum.network import Layer, Network
from cnnum.result import RunResult

QUIET = {f"analog.{k}": 0 for k in NONIDEALITIES}
CHIPS = {"ideal": ("ideal", None), "ideal32": ("ideal32", None),
         "castle12": ("castle12", {"fixed.strict": True}),
         "ace16k-quiet": ("ace16k", QUIET), "ace16k": ("ace16k", None),
         "ace4k": ("ace4k", None)}
# Largest share of a template's cells an analog chip with its default nonidealities may
# get wrong on these pictures (see the module docstring).
ANALOG_ERROR_BOUND = {"ace16k": 0.03, "ace4k": 0.03}
FAST = ["EDGE", "HOLE", "LOGAND", "THRESHOLD", "CCD", "FIGREC"]


def chip(label, seed=0):
    name, overrides = CHIPS[label]
    return backends.get(name, seed=seed, overrides=overrides)


def wrong_share(label, name, count=1):
    template = cnnum.library.get(name)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    backend = chip(label)
    wrong = total = 0
    for P in binary_pictures(seed=len(name), count=count):
        args, expected, *undecided = CASES[name](rng, P)
        decided = ~undecided[0] if undecided else np.ones(P.shape, bool)
        y = backend.run(template, **args).output
        wrong += int(np.count_nonzero(((y > 0) != expected)[decided]))
        total += int(decided.sum())
    return wrong / total


def check_template(label, name):
    share = wrong_share(label, name)
    assert share <= ANALOG_ERROR_BOUND.get(label, 0.0), f"{name} on {label}: {share:.2%} wrong"


@pytest.mark.parametrize("label", CHIPS)
@pytest.mark.parametrize("name", FAST)
def test_library_templates_on_every_backend(label, name):
    check_template(label, name)


@pytest.mark.slow
@pytest.mark.parametrize("label", CHIPS)
@pytest.mark.parametrize("name", sorted(set(CASES) - set(FAST)))
def test_the_rest_of_the_library_on_every_backend(label, name):
    check_template(label, name)


@pytest.mark.parametrize("label", CHIPS)
def test_one_interface(label):
    b = chip(label, seed=2)
    P = values(np.eye(16, dtype=bool))
    r = b.run(cnnum.library.get("LOGNOT"), P, t_end=5)
    assert isinstance(r, RunResult) and r.output.shape == P.shape
    assert np.all(np.abs(r.output) <= 1) and r.steps >= 1 and isinstance(r.counters, dict)
    assert r.chip_time is not None and r.chip_time == pytest.approx(b.chip_time(r))
    assert np.array_equal(r.output > 0, P < 0)
    for hook in (b.io_in, b.io_out):
        assert hook(P).shape == P.shape
    assert np.allclose(b.recall(b.store(P * 0.5, now=0.0), now=0.0), P * 0.5, atol=0.05)
    assert b.resources.lams >= 1 and b.timing.io_bits >= 1 and b.default_dt > 0
    if b.kind != "analog" or b.params["noise"] == 0:       # noise never lets |dx/dt| settle
        settle = b.run(cnnum.library.get("EDGE"), P, 0.0, t_end=40, tol=1e-3)
        assert settle.settled and settle.settle_time < 40


@pytest.mark.parametrize("label", CHIPS)
def test_declared_limits(label):
    b = chip(label)
    t = cnnum.library.get("LOGNOT")
    if b.kind == "ideal":  # no array limit (its rk4 is the core's tests' business)
        assert b.run(t, np.ones((300, 330)), t_end=0.1).output.shape == (300, 330)
        return
    with pytest.raises(InputError, match="method='rk4'"):
        b.run(t, np.ones((8, 8)), method="rk4")
    rows, cols = b.resources.array_shape
    with pytest.raises(InputError, match="does not fit"):
        b.run(t, np.ones((rows + 1, cols)))
    if "periodic" not in b.resources.boundaries:
        with pytest.raises(TemplateError, match="periodic"):
            b.run(t.replace(boundary="periodic"), np.ones((8, 8)))


@pytest.mark.parametrize("name", ["castle12", "ace16k", "ace4k", "ideal32"])
def test_chip_argument_of_the_python_api(name):
    P = values(np.eye(12, dtype=bool))
    direct = backends.get(name, seed=4).run(cnnum.library.get("LOGNOT"), P).output
    assert np.array_equal(cnnum.apply("LOGNOT", P, chip=name, seed=4), direct)


def test_a_bare_model_has_every_declared_feature():
    """What other packages read from a backend is declared on Backend, with defaults."""
    b = IdealBackend()
    net = Network([Layer("x", cnnum.library.get("LOGNOT"))])
    assert (b.profile, b.auto_io, b.dtype, b.coefficient_format) == (None, True, np.float64,
                                                                     ("f64", 0))
    # the base default: None, the machine's stepped composition; the ideal model has its own
    assert backends.Backend.network_simulator(b, net, (2, 3), 0.1) is None
    assert type(b.network_simulator(net, (2, 3), 0.1)).__name__ == "TinySlot"
    assert b.run(cnnum.library.get("LOGNOT"), np.ones((4, 4)), t_end=1).chip_time == 0.0
    # no fused control-tick chain by default: the machine runs the instructions one by one
    assert b.controller_chain(b.network_simulator(net, (2, 3), 0.1), (2, 3), 0, [0]) is None
    assert backends.get("castle12").coefficient_format == ("q32", 9)
    assert chip("ace16k").profile.label == "ace16k@4"


# hasattr(backend, ...) / getattr(chip, ...): a probe for a feature the interface lacks.
PROBE = re.compile(r"\b(?:hasattr|getattr)\(\s*(?:[\w.]*\.)?(?:\w*backend\w*|chip)\s*,")


def test_no_package_probes_a_backend():
    package = Path(cnnum.__file__).resolve().parent
    found = [f"{path.relative_to(package.parent)}:{n}: {line.strip()}"
             for path in sorted(package.rglob("*.py")) if "backends" not in path.parts
             for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
             if PROBE.search(line)]
    assert not found, ("declare the feature on cnnum.backends.base.Backend instead:\n"
                       + "\n".join(found))
