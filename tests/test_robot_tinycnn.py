"""The tiny-network fast path gives the numbers of cnnum.network (its reference twin)."""

import naive
import numpy as np
import pytest

from cnnum.kernels.padding import neighbour_table
from cnnum.robot import cnn_controller, cpg_controller
from cnnum.tinynet import TinySimulator
from tests.robot_helpers import random_genomes


def _reference(ctrl, dt, x0, inputs, steps):
    sim = ctrl.network.simulator(ctrl.arrangement.shape)
    sim._checked_dt[(dt, "euler")] = True   # evolved genomes are defined at their dt
    for name in ctrl.network.names:
        sim.set_state(name, x0[ctrl.network.index[name]].reshape(ctrl.arrangement.shape))
    out = []
    for u in inputs:
        if ctrl.sensor_layer:
            sim.set_input(ctrl.sensor_layer, u.reshape(ctrl.arrangement.shape))
        sim.advance(steps=steps, dt=dt)
        out.append(np.stack([sim.output(n).ravel() for n in ctrl.network.names]))
    return np.array(out)


def _fast(ctrl, dt, x0, inputs, steps):
    sim = TinySimulator(ctrl.network, ctrl.arrangement.shape)
    sim.set_states(x0)
    out = []
    for u in inputs:
        if ctrl.sensor_layer:
            sim.set_input(ctrl.sensor_layer, u)
        sim.advance(steps, dt)
        out.append(sim.outputs().copy())
    return np.array(out)


def _case(arrangement, model):
    g = random_genomes(2, seed=3) * 1.5
    ctrl = cnn_controller(g[0], g[1], arrangement=arrangement, model=model)
    rng = np.random.default_rng(0)
    return ctrl, rng.uniform(-1.5, 1.5, (2, 6)), rng.uniform(-1, 1, (30, 6))


@pytest.mark.parametrize("arrangement", ["torus-2x3", "torus-3x2", "ring-1x6"])
@pytest.mark.parametrize("model", ["cy", "fsr"])
def test_cnn_controller_matches_numpy_twin(arrangement, model):
    ctrl, x0, inputs = _case(arrangement, model)
    ref = naive.periodic_network_outputs(ctrl.network, ctrl.arrangement.shape, x0, inputs, 4, 0.2)
    np.testing.assert_allclose(_fast(ctrl, 0.2, x0, inputs, 4), ref, rtol=0, atol=1e-12)


# cnnum.network's own kernels: ~20 s to compile on a cold numba cache (shared with the
# network tests), well under a second after.
@pytest.mark.parametrize("arrangement", ["torus-2x3", "ring-1x6"])
@pytest.mark.parametrize("model", ["cy", "fsr"])
def test_cnn_controller_matches_network(arrangement, model):
    ctrl, x0, inputs = _case(arrangement, model)
    ref = _reference(ctrl, 0.2, x0, inputs, 4)
    fast = _fast(ctrl, 0.2, x0, inputs, 4)
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-12)


def test_cpg_matches_network():
    ctrl = cpg_controller()
    x0 = np.random.default_rng(1).uniform(-0.1, 0.1, (2, 6))
    inputs = [None] * 200
    np.testing.assert_allclose(_fast(ctrl, 0.1, x0, inputs, 2),
                               _reference(ctrl, 0.1, x0, inputs, 2), rtol=0, atol=1e-12)


def test_cpg_matches_twin_and_locks_into_tripod():
    ctrl = cpg_controller()
    x0 = np.random.default_rng(1).uniform(-0.1, 0.1, (2, 6))
    dt = 0.1
    np.testing.assert_allclose(_fast(ctrl, dt, x0, [None] * 100, 2),
                               naive.periodic_network_outputs(ctrl.network, (1, 6), x0,
                                                              [None] * 100, 2, dt),
                               rtol=0, atol=1e-12)
    y = _fast(ctrl, dt, x0, [None] * 4000, 1)[-800:, 0, :]     # after 320 tau
    ups = [np.flatnonzero(np.diff(np.sign(y[:, c] - y[:, c].mean())) > 0) for c in range(6)]
    period = np.mean(np.diff(ups[0]))
    assert 12.5 < period * dt < 14.0           # ~13.16 tau (REFERENCE.md section 5)
    for c in range(6):                         # ring neighbours half a period apart: tripod
        lag = ((ups[(c + 1) % 6][0] - ups[c][0]) % period) / period
        assert abs(lag - 0.5) < 0.05, (c, lag)


def test_neighbour_table_periodic_2x3():
    t = neighbour_table((2, 3), 1, 2)
    # cell (0,0): north and south neighbours are both row 1 (the torus of figure 14)
    assert list(t[0]) == [5, 3, 4, 2, 0, 1, 5, 3, 4]


def test_fused_tick_equals_set_input_advance_output():
    from cnnum.robot.episode import DirectBrain as Brain

    g = random_genomes(2, seed=11)
    ctrl = cnn_controller(g[0], g[1], arrangement="torus-3x2")
    brain = Brain(ctrl, 60.0, seed=4)
    sim = TinySimulator(ctrl.network, ctrl.arrangement.shape)
    sim.set_states(brain.sim.x)
    cells = ctrl.arrangement.index
    rng = np.random.default_rng(2)
    for _ in range(20):
        sensors = rng.uniform(-1, 1, 6)
        u = np.zeros(6)
        u[cells] = sensors
        sim.set_input("cnn1", u)
        sim.advance(ctrl.euler_steps, brain.dt)
        y = sim.outputs()
        np.testing.assert_array_equal(brain.tick(sensors), np.concatenate([y[0, cells],
                                                                           y[1, cells]]))


def _run_both(net, shape, x0, inputs, steps, dt, method):
    ref = net.simulator(shape)
    ref._checked_dt[(dt, method)] = True
    fast = TinySimulator(net, shape)
    for q, name in enumerate(net.names):
        ref.set_state(name, x0[q].reshape(shape))
    fast.set_states(x0)
    for u in inputs:
        ref.set_input(net.names[0], u.reshape(shape))
        fast.set_input(net.names[0], u)
        ref.advance(steps=steps, dt=dt, method=method)
        fast.advance(steps, dt, method)
        np.testing.assert_allclose(
            fast.outputs(), np.stack([ref.output(n).ravel() for n in net.names]),
            rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["euler", "rk4"])
def test_rk4_and_euler_match_the_network_simulator(method):
    ctrl, x0, inputs = _case("torus-2x3", "cy")
    _run_both(ctrl.network, (2, 3), x0, inputs, 4, 0.05, method)


@pytest.mark.parametrize("method", ["euler", "rk4"])
def test_a_coupled_layer_is_read_through_the_readers_boundary(method):
    """One rule everywhere (cnnum.network, the machine's slots, the tiny path): layer 2
    reads layer 1's outputs through layer 2's own boundary, whatever layer 1's is."""
    from cnnum.network import Layer, Network
    from cnnum.template import Template

    rng = np.random.default_rng(5)
    kinds = [("fixed -0.5", "periodic"), ("zero-flux", "fixed 0.3"), ("periodic", "zero-flux")]
    for first, second in kinds:
        t1 = Template(A=rng.uniform(-1, 1, (3, 3)), B=rng.uniform(-1, 1, (3, 3)), z=0.1,
                      boundary=first)
        t2 = Template(A=rng.uniform(-1, 1, (3, 3)), B=rng.uniform(-1, 1, (3, 3)), z=-0.2,
                      boundary=second)
        net = Network([Layer("a", t1), Layer("b", t2, input="a")])
        x0 = rng.uniform(-1, 1, (2, 6))
        _run_both(net, (2, 3), x0, rng.uniform(-1, 1, (10, 6)), 3, 0.05, method)
