"""Time semantics per chip: ideal and analog chips integrate continuous time (the step is a
numerical choice that must not change the answer), castle12 computes at its h."""

from __future__ import annotations

import dataclasses
import warnings

import naive
import numpy as np
import pytest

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
    g0_twin = np.array([naive.fold_input(u[q], B[q], z[q], shape, kinds[q]) for q in range(n)])
    np.testing.assert_allclose(g0, g0_twin, rtol=0, atol=1e-12)
    want = naive.small_fsr_run(x0, g0_twin, A, B, z, inv_tau, shape, kinds, src, amp, 0.02,
                               40, 99, 0)
    assert nxt == 40
    np.testing.assert_allclose(x, want, rtol=0, atol=1e-12)


def _fsr_in_order(x, g0, A, B, z, inv_tau, tables, fills, src, amp, dt, nsteps, key, step0):
    """small_fsr_run as plain Python loops, each cell's terms added in the kernel's stated
    order: -x, the drive (g0, or z then B's taps), A's taps, zero weights skipped."""
    x = x.copy()
    n_layers, cells = x.shape
    for step in range(step0, step0 + nsteps):
        old = x.copy()
        noise = naive.small_noise(key, step, n_layers * cells).reshape(n_layers, cells)
        for q in range(n_layers):
            s = src[q]
            for c in range(cells):
                f = -old[q, c] + (g0[q, c] if s < 0 else z[q, c])
                for K, layer in ((B, s), (A, q)) if s >= 0 else ((A, q),):
                    for t in range(K.shape[1]):
                        if K[q, t, c] != 0.0:
                            i = tables[q][c, t]
                            f += K[q, t, c] * (fills[q] if i < 0 else old[layer, i])
                v = old[q, c] + dt * inv_tau[q, c] * f
                if amp[q] > 0.0:
                    v += amp[q] * noise[q, c]
                x[q, c] = min(1.0, max(-1.0, v))
    return x


@pytest.mark.parametrize("case", range(12))
def test_small_network_kernel_adds_each_cells_terms_in_its_stated_order(case):
    """Bit for bit (the recorded ace16k walks depend on it, and the kernel steps cells
    side by side): 1-18 cells a layer, so some groups of cells are partly padding; weights
    zero here and there (a skipped tap keeps a -0.0 sum's sign); states at 0."""
    rng = np.random.default_rng([7, case])
    shape = [(1, 1), (1, 6), (2, 3), (5, 1), (3, 6), (1, 2)][case % 6]
    n, cells = 1 + case % 3, shape[0] * shape[1]
    A, B = rng.uniform(-1, 1, (2, n, 9, cells))
    A[rng.random(A.shape) < 0.2] = 0.0
    B[rng.random(B.shape) < 0.2] = 0.0
    kinds = rng.integers(0, 3, n)
    tables = np.stack([neighbour_table(shape, 1, int(k)) for k in kinds])
    fills = np.where(kinds == 0, rng.uniform(-1, 1, n), 0.0)   # kind 0: fixed
    src = rng.integers(-1, n, n)
    x0 = rng.uniform(-1, 1, (n, cells))
    x0[rng.random(x0.shape) < 0.3] = 0.0
    g0, z = rng.uniform(-1, 1, (2, n, cells))
    inv_tau = rng.uniform(0.8, 1.2, (n, cells))
    amp = rng.uniform(0, 0.05, n) * (rng.random(n) < 0.7)
    dt, steps, step0 = 0.03, int(rng.integers(1, 30)), int(rng.integers(0, 500))
    x = x0.copy()
    assert small_fsr_run(x, g0, A, B, z, inv_tau, tables, fills, src, amp, dt, steps,
                         np.uint64(41 + case), step0) == step0 + steps
    want = _fsr_in_order(x0, g0, A, B, z, inv_tau, tables, fills, src, amp, dt, steps,
                         41 + case, step0)
    assert x.tobytes() == want.tobytes()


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


def _sensor_walk(n=1200, seed=0):
    """A smooth random stand-in for 20 s of joint-angle sensors (the same for every step)."""
    rng = np.random.default_rng(seed)
    return np.clip(np.cumsum(rng.normal(0, 0.2, (n, 6)), 0) * 0.1, -1, 1)


def _controllers(n_random=3):
    from cnnum.evolve.experiment import load_experiment
    from cnnum.robot.controller import with_genes

    rng = np.random.default_rng(0)
    base = load_experiment(data.path("sim", "experiments", "paper_v2.yaml")).controller
    out = {"cpg": load_controller_file(data.path("sim", "cpg_v2.yaml")).controller}
    for i in range(n_random):
        c = with_genes(base, "cnn1", rng.uniform(-1, 1, 19))
        out[f"random{i}"] = with_genes(c, "cnn2", rng.uniform(-1, 1, 19))
    return out


def test_the_ideal_default_step_is_converged():
    """Fed the same sensors, RK4 at IDEAL_DT is within 1e-4 of a 16x finer step."""
    from cnnum.robot.episode import DirectBrain

    sensors = _sensor_walk()
    for name, c in _controllers().items():
        def run(dt, c=c):
            b = DirectBrain(c, 60.0, 1, dt)
            return np.array([b.tick(s) for s in sensors])
        fine = run(IDEAL_DT / 16)
        err = np.abs(run(IDEAL_DT) - fine).max()
        assert err < 1e-4, (name, err)
        if name == "cpg":          # chips/README.md: 9e-5 at the default, 7e-3 at 0.05 tau
            assert 8e-5 < err and 5e-3 < np.abs(run(0.05) - fine).max() < 1e-2


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_the_analog_network_substep_is_converged_below_the_chips_noise():
    from cnnum.chips import profiles
    from cnnum.compile import compile_controller
    from cnnum.compile.brain import ProgramController
    from cnnum.compile.harness import from_controller_file

    sensors = _sensor_walk()
    lsb = 2 / 255
    noises = []
    for name, c in _controllers().items():
        if name == "cpg":
            continue               # an oscillator: its phase has no converged trajectory
        cf = ControllerFile(c, load_controller_file(data.path("sim", "cpg_v2.yaml")).simulation)

        def run(sub, noise, cf=cf):
            p = profiles.load("ace16k", {"analog.network_substep": sub, "analog.noise": noise})
            prog = compile_controller(cf, p, boundary="zero-flux").program
            b = ProgramController(prog, from_controller_file(cf), p, 3).make_brain(60.0, 1)
            return np.array([b.tick(s) for s in sensors])
        default = backends.get("ace16k").controller_step
        fine = run(default / 8, 0.0)
        err = np.abs(run(default, 0.0) - fine).max()
        assert np.abs(run(2 * default, 0.0) - fine).max() <= 2 * lsb + 1e-9   # at 0.01
        noise = np.abs(run(default, 0.005) - run(default, 0.0)).max()
        assert err <= lsb + 1e-9 and noise >= err, (name, err, noise)
        noises.append(noise)
    assert max(noises) >= 4 * lsb - 1e-9


@pytest.mark.slow
def test_walks_are_chaotic_so_convergence_is_judged_on_means():
    """The README's figures: RK4 at 0.025 and 0.0125 tau (joint targets within 1e-7) move
    single CPG walks by up to 13 %, their mean over 5 episode seeds by about 4 %."""
    from cnnum.robot import run_episode

    f = load_controller_file(data.path("sim", "cpg_v2.yaml"))
    a, b = ([run_episode(f.controller, f.simulation, s, dt=dt)["distance"] for s in range(5)]
            for dt in (0.025, 0.0125))
    single = np.max(np.abs(np.subtract(a, b)) / np.abs(b))
    mean = abs(np.mean(a) - np.mean(b)) / abs(np.mean(b))
    assert 0.10 < single < 0.16 and 0.02 < mean < 0.06
