"""The integrators against scipy.integrate.solve_ivp, and the stop rule."""

from __future__ import annotations

import naive
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import cnnum
from cnnum.network import Layer, Network


def random_template(rng, boundary="fixed 0", scale=0.6):
    return cnnum.Template(A=rng.uniform(-scale, scale, (3, 3)),
                          B=rng.uniform(-scale, scale, (3, 3)), z=rng.uniform(-0.3, 0.3),
                          boundary=boundary)


def reference(t, u, x0, t_end):
    def f(_, x):
        x = x.reshape(x0.shape)
        return (-x + naive.correlate_boundary(np.clip(x, -1, 1), t.A, t.boundary)
                + naive.correlate_boundary(u, t.B, t.boundary) + t.z).ravel()
    sol = solve_ivp(f, (0, t_end), x0.ravel(), method="DOP853", rtol=1e-11, atol=1e-12)
    return sol.y[:, -1].reshape(x0.shape)


@pytest.mark.parametrize("boundary", ["fixed 0", "fixed -1", "zero-flux", "periodic"])
def test_euler_and_rk4_converge_to_solve_ivp(boundary):
    rng = np.random.default_rng(7)
    t = random_template(rng, boundary)
    u = rng.uniform(-1, 1, (5, 6))
    x0 = rng.uniform(-1.5, 1.5, (5, 6))
    exact = reference(t, u, x0, 2.0)
    errors = {}
    for method, dts in (("euler", (0.02, 0.01)), ("rk4", (0.1, 0.05))):
        for dt in dts:
            r = cnnum.run(t, u, x0, t_end=2.0, dt=dt, method=method)
            assert r.steps == round(2.0 / dt)
            errors[method, dt] = np.abs(r.state - exact).max()
    assert errors["euler", 0.01] < 0.02
    assert errors["euler", 0.01] < 0.7 * errors["euler", 0.02]  # first order
    assert errors["rk4", 0.05] < 1e-4
    assert errors["rk4", 0.05] < errors["euler", 0.01] / 50


def test_float32_close_to_float64():
    rng = np.random.default_rng(3)
    t = random_template(rng)
    u = rng.uniform(-1, 1, (20, 20))
    y64 = cnnum.run(t, u, 0.0, t_end=3, chip="ideal").state
    y32 = cnnum.run(t, u, 0.0, t_end=3, chip="ideal32").state
    assert np.abs(y64 - y32).max() < 1e-4


def test_stop_rule_reports_settling_time():
    hole = cnnum.library.get("HOLE")
    P = np.full((12, 12), -1.0)
    P[3:9, 3] = P[3:9, 8] = P[3, 3:9] = P[8, 3:9] = 1  # a square ring with a hole inside
    r = cnnum.run(hole, P, tol=1e-3, t_end=200)
    assert r.settled and r.settle_time == pytest.approx(r.time)
    assert 2 < r.settle_time < 60
    assert r.max_rate < 1e-3
    filled = np.zeros((12, 12), bool)
    filled[3:9, 3:9] = True
    assert np.array_equal(r.output > 0, filled)
    short = cnnum.run(hole, P, tol=1e-9, t_end=1.0)
    assert short.settled is False and short.settle_time is None and short.time == 1.0


def test_fsr_state_stays_in_range_and_binary_results_match_cy():
    rng = np.random.default_rng(5)
    for name in ("EDGE", "HOLE", "LOGNOT", "DILATION"):
        t = cnnum.library.get(name)
        P = np.where(rng.random((15, 17)) < 0.5, 1.0, -1.0)
        cy = cnnum.run(t, P)
        fsr = cnnum.run(t.replace(model="fsr"), P)
        assert np.all(np.abs(fsr.state) <= 1)
        assert np.array_equal(cy.output > 0, fsr.output > 0), name


def two_layer(rng):
    t1 = random_template(rng, "periodic")
    t2 = random_template(rng, "periodic")
    return Network([Layer("a", t1), Layer("b", t2, input="a")]), t1, t2


@pytest.mark.parametrize("method,dt,tol", [("euler", 0.005, 0.02), ("rk4", 0.05, 1e-5)])
def test_two_layer_network_against_solve_ivp(method, dt, tol):
    rng = np.random.default_rng(11)
    net, t1, t2 = two_layer(rng)
    u = rng.uniform(-1, 1, (2, 3))
    x0 = [rng.uniform(-1, 1, (2, 3)), rng.uniform(-1, 1, (2, 3))]
    layers = [(t1, None), (t2, 0)]

    def f(_, flat):
        x = [flat[:6].reshape(2, 3), flat[6:].reshape(2, 3)]
        return np.concatenate([d.ravel() for d in naive.network_derivative(layers, x, [u, None])])

    exact = solve_ivp(f, (0, 3.0), np.concatenate([a.ravel() for a in x0]), method="DOP853",
                      rtol=1e-11, atol=1e-12).y[:, -1]
    sim = net.run({"a": u}, {"a": x0[0], "b": x0[1]}, t_end=3.0, dt=dt, method=method)
    got = np.concatenate([sim.state("a").ravel(), sim.state("b").ravel()])
    assert np.abs(got - exact).max() < tol


def test_single_layer_network_equals_template_run():
    rng = np.random.default_rng(2)
    t = random_template(rng, "zero-flux")
    u = rng.uniform(-1, 1, (9, 8))
    sim = Network([Layer("only", t)]).run({"only": u}, {"only": 0.0}, t_end=2.0, dt=0.1)
    assert np.allclose(sim.state("only"), cnnum.run(t, u, 0.0, t_end=2.0).state, atol=1e-12)


def test_reaction_diffusion_cpg_cell_oscillates_with_known_period():
    # Arena/Fortuna CPG cell (REFERENCE.md section 5): mu = 0.5, s = 1, i1 = -0.3, i2 = 0.3
    # is a stable limit cycle of period ~13.16 tau. Two 1x1 layers coupled both ways.
    mu, s = 0.5, 1.0
    l1 = cnnum.Template(A=1 + mu, z=-0.3, boundary="periodic")
    l2 = cnnum.Template(A=1 + mu, z=0.3, boundary="periodic")
    from cnnum.network import Coupling
    net = Network([Layer("x1", l1), Layer("x2", l2)],
                  [Coupling("x1", "x2", -s), Coupling("x2", "x1", s)])
    sim = net.simulator((1, 1))
    sim.set_state("x1", 0.1)
    dt = 0.01
    trace = []
    for _ in range(8000):
        sim.advance(steps=1, dt=dt, method="rk4")
        trace.append(sim.state("x1")[0, 0])
    trace = np.array(trace[2000:])  # past the transient
    up = np.flatnonzero((trace[:-1] < 0) & (trace[1:] >= 0))
    period = np.diff(up).mean() * dt
    assert period == pytest.approx(13.16, abs=0.1)
    assert trace.max() - trace.min() > 2


@pytest.mark.parametrize("chip", ["ideal", "ideal32"])
def test_exact_equilibria_stay_exact(chip):
    # FIGREC's unmarked objects sit at x = -1 with exactly zero drive (-x + A*y + B*u + z
    # = 0 with dyadic coefficients). The ideal model must
    # compute the drive before scaling by dt, so such cells never move: folding dt into
    # the coefficients would round them off the equilibrium and let them flip.
    mask = np.full((9, 12), -1.0)
    mask[1:8, 1:6] = 1          # an object with a one-pixel hole, marked
    mask[4, 3] = -1
    mask[2:5, 8:11] = 1         # an unmarked object
    marker = np.full_like(mask, -1.0)
    marker[1, 1] = 1
    r = cnnum.run("FIGREC", mask, marker, chip=chip, t_end=300)
    expected = np.where(mask > 0, 1.0, -1.0)
    expected[2:5, 8:11] = -1
    assert np.array_equal(np.sign(r.output), expected)
    assert np.all(r.state[2:5, 8:11] == -1.0)  # never moved off the equilibrium
    # The hole is driven below -1 while its neighbours are still white and returns to
    # -1 from below: it ends a few ulps under -1, on the stable side.
    assert -1.0 - 1e-5 < r.state[4, 3] <= -1.0
