"""The fixed-point network slot is bit-identical to stepping each layer through run()."""

import numpy as np
import pytest

from cnnum import backends
from cnnum.backends.fixed_network import FixedNetwork
from cnnum.errors import SaturationError, TemplateError
from cnnum.machine.networks import SteppedSlot
from cnnum.network import Layer, Network
from cnnum.template import Template

KINDS = ["periodic", "zero-flux", "fixed -0.5", "fixed 0"]
BOUNDARIES = [*KINDS, "mixed"]      # mixed: each layer its own (the boundary rule)


def random_network(rng, boundary, n_layers, kinds=KINDS):
    layers = []
    for q in range(n_layers):
        own = str(rng.choice(kinds)) if boundary == "mixed" else boundary
        t = Template(A=rng.uniform(-1.5, 1.5, (3, 3)), B=rng.uniform(-1.5, 1.5, (3, 3)),
                     z=float(rng.uniform(-1, 1)), boundary=own,
                     model=rng.choice(["cy", "fsr"]), name=f"T{q}")
        src = None if q == 0 or rng.random() < 0.3 else f"l{int(rng.integers(q))}"
        layers.append(Layer(f"l{q}", t, src))
    return Network(layers)


def compare(backend, net, shape, dt, ticks, steps, rng):
    a = SteppedSlot(backend, net, shape, dt)
    b = FixedNetwork(backend, net, shape, dt)
    n = len(net.layers)
    for q in range(n):
        x0 = rng.uniform(-1, 1, shape)
        a.set_state(q, x0)
        b.set_state(q, x0)
    for q in range(n):
        np.testing.assert_array_equal(a.output(q), b.output(q))
    for _ in range(ticks):
        for q, lay in enumerate(net.layers):
            if lay.input is None and rng.random() < 0.8:
                u = rng.uniform(-1, 1, shape)
                a.set_input(q, u)
                b.set_input(q, u)
        a.advance(steps, dt)
        b.advance(steps, dt)
        for q in range(n):
            np.testing.assert_array_equal(a.output(q), b.output(q))


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_bit_identical_to_stepped_slot_on_castle12(boundary):
    backend = backends.get("castle12")
    backend.auto_io = False
    rng = np.random.default_rng(hash(boundary) % 2**32)
    for trial in range(4):
        shape = [(2, 3), (3, 2), (1, 6), (4, 5)][trial]
        net = random_network(rng, boundary, int(rng.integers(1, 4)))
        dt = float(rng.choice([0.125, 0.25, 1 / 12, 0.5]))
        compare(backend, net, shape, dt, ticks=40, steps=int(rng.integers(1, 5)), rng=rng)


@pytest.mark.parametrize("overrides", [{"fixed.rounding": "truncate"},
                                       {"fixed.acc_bits": 14, "fixed.state_bits": 8},
                                       {"fixed.state_bits": 6, "fixed.template_frac": 5,
                                        "fixed.template_bits": 10}])
def test_bit_identical_with_other_formats(overrides):
    backend = backends.get("castle12", overrides=overrides)
    backend.auto_io = False
    rng = np.random.default_rng(5)
    for boundary in BOUNDARIES:
        net = random_network(rng, boundary, 2)
        compare(backend, net, (2, 3), 0.25, ticks=30, steps=4, rng=rng)


def test_accumulator_saturations_counted_and_strict():
    backend = backends.get("castle12", overrides={"fixed.acc_bits": 12})
    t = Template(A=np.full((3, 3), 2.0), B=np.full((3, 3), 2.0), z=1.0, boundary="periodic")
    net = Network([Layer("a", t)])
    slot = FixedNetwork(backend, net, (2, 3), 0.25)
    slot.set_state(0, np.ones((2, 3)))
    slot.set_input(0, np.ones((2, 3)))
    slot.advance(2, 0.25)
    assert slot.saturations > 0
    strict = backends.get("castle12", overrides={"fixed.acc_bits": 12, "fixed.strict": True})
    slot = FixedNetwork(strict, net, (2, 3), 0.25)
    slot.set_state(0, np.ones((2, 3)))
    slot.set_input(0, np.ones((2, 3)))
    with pytest.raises(SaturationError):
        slot.advance(1, 0.25)


def test_coefficients_that_do_not_fit_are_an_error_at_load():
    backend = backends.get("castle12")
    t = Template(A=np.full((3, 3), 40.0), boundary="periodic")
    with pytest.raises(TemplateError, match="do not fit"):
        FixedNetwork(backend, Network([Layer("a", t)]), (2, 3), 0.25)


def test_the_machine_uses_it_on_castle12():
    from cnnum.isa import assemble
    from cnnum.machine import Machine

    src = """
.array 2 3
.dt 0.25
.port sensors in vector
.port motors out vector
.template T
  A: [0 0.3 0, -0.2 1.2 0.4, 0 0.1 0]
  B: [0.1 0.2 0, 0.2 1 0.2, 0 -0.3 0.1]
  z: 0.1
  boundary: periodic
.end
.network ctl
  a: T
.end
    LOADN s0, ctl
tick:
    IN lam0, sensors
    NIN s0, a, lam0
    NRUN s0, 1.0
    NOUT lam1, s0, a
    OUT motors, lam1
    YIELD
    JMP tick
"""
    m = Machine(assemble(src, "t.cnnasm"), "castle12")
    m.bind("sensors", np.linspace(-1, 1, 6))
    m.run()
    assert isinstance(m.slots[0].inner, FixedNetwork)


@pytest.mark.parametrize("boundary", ["zero-flux", "fixed -0.5", "mixed"])
def test_analog_slot_identical_to_stepped_slot(boundary):
    """The v1 analog model (program-step time): its fast slot equals stepping each layer."""
    from cnnum.backends.analog_network import AnalogNetwork

    rng = np.random.default_rng(11)
    for chip in ("ace16k@1", "ace4k@1"):
        for trial in range(2):
            net = random_network(rng, boundary, 2, ["zero-flux", "fixed -0.5", "fixed 0.3"])
            net = Network([Layer(lay.name, lay.template.replace(
                A=np.clip(lay.template.A, -1, 1) * 0.5 + np.diag([0, 1, 0]),
                B=np.clip(lay.template.B, -1, 1)), lay.input) for lay in net.layers])
            a_be, b_be = backends.get(chip, seed=trial), backends.get(chip, seed=trial)
            a_be.auto_io = b_be.auto_io = False
            a = SteppedSlot(a_be, net, (2, 3), 0.1)
            b = AnalogNetwork(b_be, net, (2, 3), 0.1)
            for q in range(2):
                x0 = rng.uniform(-1, 1, (2, 3))
                a.set_state(q, x0)
                b.set_state(q, x0)
            for _ in range(15):
                u = rng.uniform(-1, 1, (2, 3))
                a.set_input(0, u)
                b.set_input(0, u)
                a.advance(3, 0.1)
                b.advance(3, 0.1)
                for q in range(2):
                    np.testing.assert_array_equal(a.output(q), b.output(q))
            assert a_be.runs == b_be.runs


def test_compiled_controller_on_the_machine_matches_the_stepped_slot():
    """The whole tick program (IN, NIN, NRUN, NOUT, OUT) on castle12, fast slot vs the
    generic one, over many ticks of random sensors: bit-identical actuator codes."""
    from cnnum import data
    from cnnum.compile import compile_controller
    from cnnum.machine import Machine
    from cnnum.machine.networks import CheckedSlot
    from cnnum.robot import load_controller_file

    f = load_controller_file(data.path("sim", "evolved_v1.yaml"))
    prog = compile_controller(f, "castle12").program
    fast, slow = Machine(prog, "castle12"), Machine(prog, "castle12")
    rng = np.random.default_rng(2)
    for m in (fast, slow):
        m.bind("x0_cnn1", np.full(6, 0.1))
        m.bind("x0_cnn2", np.full(6, -0.1))
        m.bind("sensors", np.zeros(6))
        m.run()
    net = slow.slots[0]
    shape, dt = (2, 3), prog.dt
    stepped = SteppedSlot(slow.backend, direct_network(prog), shape, dt)
    for q in range(2):
        stepped.set_state(q, net.output(q))
    slow.slots[0] = CheckedSlot(stepped, direct_network(prog), dt)
    for _ in range(200):
        s = rng.uniform(-1, 1, 6)
        for m in (fast, slow):
            m.bind("sensors", s)
            m.run()
        for port in ("internal", "external"):
            np.testing.assert_array_equal(fast.output(port), slow.output(port))


def direct_network(prog):
    return Network([Layer(name, prog.templates[t], None if src is None else
                          prog.networks[0].layers[src][0])
                    for name, t, src in prog.networks[0].layers])
