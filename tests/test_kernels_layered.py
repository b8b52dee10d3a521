"""The multi-layer kernel against its numpy twin, step for step."""

from __future__ import annotations

import naive
import numpy as np
import pytest

import cnnum
from cnnum.kernels import layered
from cnnum.kernels.config import FIXED, PERIODIC, ZERO_FLUX
from cnnum.network import Coupling, Layer, Network


def twin_derivative(layers, couplings, x, u):
    d = naive.network_derivative(layers, x, u)
    for dst, src, K, signal in couplings:
        s = np.clip(x[src], -1, 1) if signal == "output" else u[src]
        d[dst] = d[dst] + naive.correlate_boundary(s, K, layers[dst][0].boundary)
    return d


def euler_twin(layers, couplings, x, u, dt, steps, fsr):
    x = [a.copy() for a in x]
    for _ in range(steps):
        d = twin_derivative(layers, couplings, x, u)
        x = [xq + dt * dq for xq, dq in zip(x, d)]
        x = [np.clip(xq, -1, 1) if f else xq for xq, f in zip(x, fsr)]
    return x


def rk4_twin(layers, couplings, x, u, dt, steps):
    """Classical RK4 (no FSR layers)."""
    def f(s):
        return twin_derivative(layers, couplings, s, u)

    def plus(a, b, c):
        return [ai + c * bi for ai, bi in zip(a, b)]

    for _ in range(steps):
        k1 = f(x)
        k2 = f(plus(x, k1, dt / 2))
        k3 = f(plus(x, k2, dt / 2))
        k4 = f(plus(x, k3, dt))
        x = [xq + dt / 6 * (a + 2 * b + 2 * c + e) for xq, a, b, c, e in zip(x, k1, k2, k3, k4)]
    return x


def simulate(net, u, x0, *, steps, dt, method="euler"):
    """Layer "a" fed ``u``, both layers started at ``x0``, advanced ``steps`` steps."""
    sim = net.simulator(u.shape)
    sim.set_input("a", u)
    sim.set_state("a", x0[0])
    sim.set_state("b", x0[1])
    sim.advance(steps=steps, dt=dt, method=method)
    return sim


@pytest.mark.parametrize("boundary", ["fixed 0.3", "zero-flux", "periodic"])
@pytest.mark.parametrize("radius", [1, 2])
@pytest.mark.parametrize("model", ["cy", "fsr"])
@pytest.mark.parametrize("shape", [(2, 3), (7, 5), (1, 6)])
def test_layered_euler_matches_twin(boundary, radius, model, shape):
    rng = np.random.default_rng(hash((boundary, radius, model, shape)) % 2**32)
    k = 2 * radius + 1

    def template():
        return cnnum.Template(A=rng.uniform(-0.3, 0.3, (k, k)), B=rng.uniform(-0.5, 0.5, (k, k)),
                              z=rng.uniform(-0.2, 0.2), boundary=boundary, model=model)

    t1, t2 = template(), template()
    coupling_kernel = rng.uniform(-0.3, 0.3, (3, 3))
    net = Network([Layer("a", t1), Layer("b", t2, input="a")],
                  [Coupling("a", "b", coupling_kernel)])
    u = rng.uniform(-1, 1, shape)
    x0 = [rng.uniform(-1, 1, shape), rng.uniform(-1, 1, shape)]
    sim = simulate(net, u, x0, steps=7, dt=0.1)
    grown = np.zeros((k, k))
    grown[radius - 1:radius + 2, radius - 1:radius + 2] = coupling_kernel
    want = euler_twin([(t1, None), (t2, 0)], [(0, 1, grown, "output")], x0, [u, None], 0.1, 7,
                      [model == "fsr"] * 2)
    assert np.allclose(sim.state("a"), want[0], atol=1e-12)
    assert np.allclose(sim.state("b"), want[1], atol=1e-12)


@pytest.mark.parametrize("first,second", [("fixed 0.3", "periodic"), ("zero-flux", "fixed -0.4"),
                                           ("periodic", "zero-flux"), ("fixed 0.3", "fixed -0.4")])
@pytest.mark.parametrize("method", ["euler", "rk4"])
def test_mixed_boundaries_every_term_read_through_the_readers_boundary(first, second, method):
    """Layers with different boundaries, coupled both ways (an output and an input): the
    reframed planes give the twin's rule, Euler and RK4."""
    rng = np.random.default_rng(11)
    shape = (4, 5)

    def template(boundary):
        return cnnum.Template(A=rng.uniform(-0.3, 0.3, (3, 3)), B=rng.uniform(-0.5, 0.5, (3, 3)),
                              z=rng.uniform(-0.2, 0.2), boundary=boundary)

    t1, t2 = template(first), template(second)
    k_out, k_in = rng.uniform(-0.3, 0.3, (3, 3)), rng.uniform(-0.3, 0.3, (3, 3))
    net = Network([Layer("a", t1), Layer("b", t2, input="a")],
                  [Coupling("a", "b", k_out), Coupling("b", "a", k_in, signal="input")])
    u = rng.uniform(-1, 1, shape)
    x0 = [rng.uniform(-1, 1, shape), rng.uniform(-1, 1, shape)]
    sim = simulate(net, u, x0, steps=6, dt=0.05, method=method)
    layers = [(t1, None), (t2, 0)]
    couplings = [(0, 1, k_out, "output"), (1, 0, k_in, "input")]
    inputs = [u, np.zeros(shape)]
    want = (euler_twin(layers, couplings, x0, inputs, 0.05, 6, [False, False])
            if method == "euler" else rk4_twin(layers, couplings, x0, inputs, 0.05, 6))
    assert np.allclose(sim.state("a"), want[0], atol=1e-12)
    assert np.allclose(sim.state("b"), want[1], atol=1e-12)


def test_parallel_and_serial_variants_agree():
    rng = np.random.default_rng(0)
    t = cnnum.Template(A=rng.uniform(-0.3, 0.3, (3, 3)), B=rng.uniform(-1, 1, (3, 3)), z=0.1,
                       boundary="periodic")
    net = Network([Layer("a", t), Layer("b", t, input="a")])
    u = rng.uniform(-1, 1, (70, 70))
    runs = []
    for parallel in (False, True):
        sim = net.simulator(u.shape, parallel=parallel)
        sim.set_input("a", u)
        sim.advance(steps=5, dt=0.1, method="rk4")
        runs.append(sim.state("b"))
    assert np.array_equal(runs[0], runs[1])


# The kernel itself on planes framed by different boundaries: three layers (periodic,
# zero-flux, fixed -0.4), each reading its own plane and a reframed copy of another
# layer's outputs framed by the reader's boundary (planes 3-5), as cnnum.network lays
# them out.
KINDS = np.array([PERIODIC, ZERO_FLUX, FIXED, ZERO_FLUX, PERIODIC, FIXED], np.int64)
VALUES = np.array([0.0, 0.0, -0.4, 0.0, 0.0, -0.4])
COPY_OF = np.array([0, 2, 0], np.int64)          # planes 3, 4, 5
DST = np.array([0, 1, 2, 1, 0, 2], np.int64)
SRC = np.array([0, 1, 2, 3, 4, 5], np.int64)     # planes: 0 -> 1, 2 -> 0, 0 -> 2 reframed
FSR = np.array([True, False, True])


def _layered_case(rng, shape, r):
    k = 2 * r + 1
    x = rng.uniform(-1.5, 1.5, (3, *shape))
    ypad = np.zeros((6, shape[0] + 2 * r, shape[1] + 2 * r))
    K = rng.uniform(-0.3, 0.3, (6, k, k))
    K[rng.random(K.shape) < 0.3] = 0.0
    return x, ypad, rng.uniform(-0.5, 0.5, (3, *shape)), K


@pytest.mark.parametrize("r", [1, 2])
def test_refresh_outputs_matches_twin(r):
    rng = np.random.default_rng(r)
    for shape in [(1, 1), (3, 4), (2, 7)]:
        x0, ypad, _, _ = _layered_case(rng, shape, r)
        want_x, want_y = naive.refresh_outputs(x0, ypad, r, FSR, KINDS, VALUES, COPY_OF)
        x = x0.copy()
        layered.refresh_outputs(x, ypad, r, FSR, KINDS, VALUES, COPY_OF)
        assert np.array_equal(x, want_x) and np.array_equal(ypad, want_y)


@pytest.mark.parametrize("method", [layered.EULER, layered.RK4], ids=["euler", "rk4"])
@pytest.mark.parametrize("parallel", [False, True], ids=["serial", "parallel"])
def test_layered_run_matches_twin(method, parallel):
    rng = np.random.default_rng([method, parallel])
    for shape, r in [((3, 4), 1), ((5, 3), 2)]:
        x0, ypad, g, K = _layered_case(rng, shape, r)
        args = (g, K, DST, SRC, r, FSR, KINDS, VALUES, COPY_OF, 0.05)
        for nsteps, tol in [(6, 0.0), (0, 0.0), (40, 1.2)]:
            x, y = x0.copy(), ypad.copy()
            layered.refresh_outputs(x, y, r, FSR, KINDS, VALUES, COPY_OF)   # its precondition
            done, last = layered.run(x, y, *args, nsteps, method, tol, parallel)
            want_x, want_y, want_done, want_last = naive.run(x0, ypad, *args, nsteps, method,
                                                             tol, parallel)
            assert done == want_done and last == pytest.approx(want_last, rel=1e-9)
            np.testing.assert_allclose(x, want_x, rtol=0, atol=1e-12)
            np.testing.assert_allclose(y, want_y, rtol=0, atol=1e-12)
        assert 1 < want_done < 40             # the stop rule stopped the last run early
