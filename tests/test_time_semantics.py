"""Time semantics per chip: ideal and analog chips integrate continuous time (the step is a
numerical choice that must not change the answer), castle12 computes at its h."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
from naive import small_fsr_run as small_fsr_run_naive

from cnnum import backends, data
from cnnum.backends.analog_network import ContinuousAnalogNetwork
from cnnum.kernels.padding import neighbour_table
from cnnum.kernels.smallnet import fold_input, small_fsr_run
from cnnum.network import Layer, Network
from cnnum.robot import load_controller_file
from cnnum.robot.controller import IDEAL_DT, integration
from cnnum.robot.files import ControllerFile
from cnnum.template import Template


def continuous(cfile):
    return ControllerFile(dataclasses.replace(cfile.controller, time="continuous"),
                          dataclasses.replace(cfile.simulation, motors="v2"), cfile.seed)


@pytest.fixture(scope="module")
def evolved_v1():
    return load_controller_file(data.path("sim", "evolved_v1.yaml"))


def test_the_step_follows_each_chips_semantics(evolved_v1):
    ctrl, hz = evolved_v1.controller, 60.0
    tick = ctrl.tick_tau(hz)
    # a v1 (discrete-time) controller keeps the Euler map that defines it, on every chip
    assert integration(ctrl, hz) == (ctrl.dt(hz), 4)
    assert integration(ctrl, hz, backends.get("castle12").controller_step) == (ctrl.dt(hz), 4)
    c = dataclasses.replace(ctrl, time="continuous")
    dt, n = integration(c, hz)                                   # ideal: IDEAL_DT or finer
    assert dt <= IDEAL_DT and dt * n == pytest.approx(tick) and n == int(np.ceil(tick / IDEAL_DT))
    h = backends.get("castle12").controller_step                 # castle12: its h or finer
    dt, n = integration(c, hz, h)
    assert h == 0.125 and dt <= h and dt * n == pytest.approx(tick) and n == 3
    sub = backends.get("ace16k").controller_step                 # analog: its sub-step
    assert sub == 0.005 and integration(c, hz, sub)[0] <= sub
    assert integration(c, hz, h, dt=0.05)[0] <= 0.05             # --dt wins
    assert integration(dataclasses.replace(c, dt_tau=0.002), hz)[0] <= 0.002


def _random_net(rng, n_layers, boundaries):
    layers = []
    for q in range(n_layers):
        kind = boundaries[q % len(boundaries)]
        t = Template(A=rng.uniform(-1, 1, (3, 3)), B=rng.uniform(-1, 1, (3, 3)),
                     z=float(rng.uniform(-0.5, 0.5)), boundary=kind, model="fsr")
        layers.append(Layer(f"l{q}", t, None if q == 0 else f"l{q - 1}"))
    return Network(layers)


@pytest.mark.parametrize("shape", [(2, 3), (1, 6), (3, 4)])
def test_small_network_kernel_matches_its_twin(shape):
    rng = np.random.default_rng(sum(shape))
    kinds = [(2, 0.0), (1, 0.0), (0, -0.5)]        # periodic, zero-flux, fixed -0.5
    n, cells = 3, shape[0] * shape[1]
    A = rng.uniform(-1, 1, (n, 9, cells))
    B = rng.uniform(-1, 1, (n, 9, cells))
    A[:, rng.random(9) < 0.3] = 0.0                # some taps off, as in real templates
    z = rng.uniform(-0.3, 0.3, (n, cells))
    inv_tau = rng.uniform(0.8, 1.2, (n, cells))
    src = np.array([-1, 0, 1])
    u = rng.uniform(-1, 1, (n, cells))
    x0 = rng.uniform(-1, 1, (n, cells))
    tables = np.stack([neighbour_table(shape, 1, k) for k, _ in kinds])
    fills = np.array([v for _, v in kinds])
    g0 = np.zeros((n, cells))
    for q in range(n):
        fold_input(u[q], B[q], z[q], tables[q], fills[q], g0[q])
    noise = np.array([0.05, 0.0, 0.02])
    amp = noise * np.sqrt(0.02)
    x = x0.copy()
    nxt = small_fsr_run(x, g0, A, B, z, inv_tau, tables, fills, src, amp, 0.02, 40,
                        np.uint64(99), 0)
    want = small_fsr_run_naive(x0, u, A, B, z, inv_tau, shape, kinds, src, noise, 0.02, 40,
                               99)
    assert nxt == 40
    np.testing.assert_allclose(x, want, rtol=0, atol=1e-12)


def _ticks(chip, cfile, dt, ticks=40, seed=3):
    from cnnum.compile import CompileWarning, compile_controller
    from cnnum.compile.brain import ProgramController
    from cnnum.compile.harness import from_controller_file

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CompileWarning)
        c = compile_controller(cfile, chip, boundary="zero-flux", dt=dt)
    brain = ProgramController(c.program, from_controller_file(cfile), chip, 5).make_brain(
        60.0, 1)
    rng = np.random.default_rng(seed)
    return np.array([brain.tick(rng.uniform(-1, 1, 6)) for _ in range(ticks)])


def test_an_analog_programs_dt_is_only_a_hint(evolved_v1):
    """ace16k (v2) integrates at its own sub-step: programs written with different steps
    compute the same thing, noise included. The v1 model stepped at the program's dt."""
    c = continuous(evolved_v1)
    a, b = _ticks("ace16k", c, 0.0833), _ticks("ace16k", c, 0.01)
    np.testing.assert_array_equal(a, b)
    v1a, v1b = _ticks("ace16k@1", c, 0.0833), _ticks("ace16k@1", c, 0.01)
    assert np.abs(v1a - v1b).max() > 1e-3


@pytest.mark.parametrize("substep", [0.01, 0.0025])
def test_analog_noise_keeps_its_intensity_per_sqrt_tau(substep):
    """A cell with no template is an Ornstein-Uhlenbeck process dx = -x dt + s dW: its
    stationary variance s^2 / 2 does not depend on the sub-step."""
    s = 0.2
    be = backends.get("ace16k", seed=2, overrides={
        "analog.noise": s, "analog.weight_mismatch": 0.0, "analog.bias_offset": 0.0,
        "analog.tau_spread": 0.0, "analog.network_substep": substep})
    net = Network([Layer("a", Template(A=np.zeros((3, 3)), z=0.0, boundary="zero-flux"))])
    slot = ContinuousAnalogNetwork(be, net, (2, 3), 0.1)
    slot.advance(1, 5.0)                                 # forget the initial state
    samples = []
    for _ in range(3000):
        slot.advance(1, 0.5)
        samples.append(slot.output(0).ravel())
    var = np.var(np.array(samples))
    assert var == pytest.approx(s * s / 2, rel=0.1)
