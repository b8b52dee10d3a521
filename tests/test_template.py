"""Templates, boundaries and the checks on what enters a run."""

from __future__ import annotations

import numpy as np
import pytest

import cnnum
from cnnum.boundary import Boundary
from cnnum.errors import InputError, StabilityError, TemplateError
from cnnum.template import TimeRule


def test_scalar_means_centre_only_and_radius_two_is_supported():
    t = cnnum.Template(A=2, B=np.ones((5, 5)), z=0.5)
    assert t.radius == 2 and t.A.shape == (5, 5) and t.A[2, 2] == 2 and t.A.sum() == 2
    assert cnnum.Template(A=1).B.shape == (3, 3)


@pytest.mark.parametrize("bad", [np.ones((2, 2)), np.ones((3, 5)), np.ones((7, 7)),
                                 np.ones((3, 3, 3)), [[1, np.nan, 0]] * 3, [[np.inf] * 3] * 3,
                                 "abc", True])
def test_malformed_kernels_are_clear_errors(bad):
    with pytest.raises(TemplateError) as exc:
        cnnum.Template(A=bad)
    assert "A" in str(exc.value)


def test_bias_map_and_bad_bias():
    z = np.zeros((4, 5))
    assert cnnum.Template(A=1, z=z).z.shape == (4, 5)
    for bad in (np.nan, np.zeros(3), [[np.inf]]):
        with pytest.raises(TemplateError):
            cnnum.Template(A=1, z=bad)


def test_bias_map_is_applied_per_cell():
    z = np.array([[0.5, -0.5]])
    y = cnnum.apply(cnnum.Template(A=2, z=z), x0=0.0, t_end=10)
    assert np.array_equal(y, [[1.0, -1.0]])
    with pytest.raises(InputError, match="sizes do not match"):
        cnnum.apply(cnnum.Template(A=2, z=z), x0=np.zeros((3, 3)))


@pytest.mark.parametrize("spec,kind,value", [
    ("fixed -1", "fixed", -1.0), ("zero-flux", "zero-flux", 0.0), ("periodic", "periodic", 0.0),
    (0.5, "fixed", 0.5), ({"kind": "fixed", "value": 1}, "fixed", 1.0),
    ("Zero_Flux", "zero-flux", 0.0)])
def test_boundary_specs(spec, kind, value):
    b = Boundary.parse(spec)
    assert (b.kind, b.value) == (kind, value)


@pytest.mark.parametrize("spec", ["mirror", "fixed x", "fixed 2", "periodic 1", {"kind": "x"},
                                  {"value": "a"}, True, 3.0])
def test_bad_boundaries(spec):
    with pytest.raises(TemplateError):
        Boundary.parse(spec)


def test_unknown_model_and_time_rule():
    with pytest.raises(TemplateError, match="model"):
        cnnum.Template(A=1, model="xyz")
    assert TimeRule(5, 1.5, "w").for_shape((10, 20)) == 35
    with pytest.raises(TemplateError):
        TimeRule(5, 1, "diagonal")


def test_inputs_are_checked():
    edge = cnnum.library.get("EDGE")
    with pytest.raises(InputError, match="NaN"):
        cnnum.apply(edge, np.array([[np.nan, 1.0]]))
    with pytest.raises(InputError, match="sizes do not match"):
        cnnum.apply(edge, np.ones((4, 4)), np.zeros((4, 5)))
    with pytest.raises(InputError, match=r"\[-1, 1\]"):
        cnnum.apply(edge, np.full((3, 3), 2.0))
    with pytest.raises(InputError, match="reads an input"):
        cnnum.apply(edge, None, np.zeros((3, 3)))
    with pytest.raises(InputError, match="initial state"):
        cnnum.apply("FIGREC", np.ones((3, 3)))
    with pytest.raises(InputError, match="2-D"):
        cnnum.apply(edge, np.ones(5))
    with pytest.raises(InputError, match="run time"):
        cnnum.apply(edge, np.ones((3, 3)), t_end=-1)
    with pytest.raises(InputError, match="method"):
        cnnum.apply(edge, np.ones((3, 3)), method="leapfrog")


def test_unstable_dt_is_refused_with_the_limit():
    with pytest.raises(StabilityError, match="use dt <= 1"):
        cnnum.apply("HOLE", -np.ones((5, 5)), dt=1.5)
    with pytest.raises(StabilityError):
        cnnum.apply("EDGE", np.ones((5, 5)), dt=2.5)
    cnnum.apply("EDGE", np.ones((5, 5)), dt=1.0)  # fine
    with pytest.raises(StabilityError):
        cnnum.apply("DIFFUS", x0=np.zeros((5, 5)), dt=1.6)


def test_the_stability_check_remembers_its_verdicts_per_template_step_and_method():
    # check_dt remembers its verdict per (template, dt, method): an unstable step is
    # refused every time, a template differing in one coefficient is checked afresh.
    from cnnum.stability import check_dt

    A = np.array([[0.0, 1.0, 0.0], [1.0, 2.0, 1.0], [0.0, 1.0, 0.0]])
    check_dt(A, 0.5, "euler")
    check_dt(A, 0.5, "euler")
    for _ in range(2):
        with pytest.raises(StabilityError, match="use dt <= 0.667"):
            check_dt(A, 1.5, "euler")
    worse = A.copy()
    worse[1, 1] = -8.0
    with pytest.raises(StabilityError):
        check_dt(worse, 0.5, "euler")
    check_dt(A, 0.5, "euler")


def test_x0_forms():
    t = cnnum.Template(A=2, B=0, z=0, u="none")
    assert np.array_equal(cnnum.apply(t, x0=np.array([[0.2, -0.1]])), [[1, -1]])
    pe = cnnum.library.get("PEELHOR")
    P = np.array([[1.0, 1, -1, 1, 1]])
    assert np.array_equal(cnnum.apply(pe, P) > 0, [[True, True, False, False, True]])
    assert np.array_equal(cnnum.apply(pe, P, "input"), cnnum.apply(pe, P))


def test_unknown_chip_suggests():
    with pytest.raises(cnnum.CnnumError, match="did you mean 'ideal'"):
        cnnum.apply("EDGE", np.ones((3, 3)), chip="idael")
