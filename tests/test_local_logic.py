"""LOGIC (any 2-input truth table), MINL, MAXL and ABSL on every chip, against numpy
definitions written out independently of the machine."""

import numpy as np
import pytest

from cnnum import backends, data
from cnnum.isa import assemble, assemble_file
from cnnum.machine import Machine

RNG = np.random.default_rng(11)
P, Q = RNG.random((5, 7)) > 0.5, RNG.random((5, 7)) > 0.5
# Every 2-input function by its name, and its truth table (bit 2p + q = f(p, q)).
FUNCTIONS = {
    0: lambda p, q: np.zeros_like(p), 1: lambda p, q: ~(p | q),            # false, NOR
    2: lambda p, q: ~p & q, 3: lambda p, q: ~p, 4: lambda p, q: p & ~q,    # ANDN is 4
    5: lambda p, q: ~q, 6: np.logical_xor, 7: lambda p, q: ~(p & q),        # XOR, NAND
    8: np.logical_and, 9: lambda p, q: p == q, 10: lambda p, q: q,           # AND, XNOR
    11: lambda p, q: ~p | q, 12: lambda p, q: p, 13: lambda p, q: p | ~q,
    14: np.logical_or, 15: lambda p, q: np.ones_like(p)}
EXACT = {"ideal": {}, "castle12": {},
         "ace16k": {"analog.lam_write_error": 0, "analog.lam_decay_per_s": 0,
                    "analog.dac_bits": 0, "analog.adc_bits": 0}}


def chip(name):
    return backends.get(name, overrides=EXACT[name] or None)


def logic_machine(name, table):
    src = (".array 5 7\n.port p in picture\n.port q in picture\n IN lam0, p\n IN lam1, q\n"
           f" THRESH llm0, lam0, 0\n THRESH llm1, lam1, 0\n LOGIC llm0, llm0, llm1, {table}\n"
           " HALT\n")
    m = Machine(assemble(src), chip(name))
    m.bind("p", np.where(P, 1.0, -1.0))
    m.bind("q", np.where(Q, 1.0, -1.0))
    m.run()
    return m


@pytest.mark.parametrize("name", sorted(EXACT))
@pytest.mark.parametrize("table", range(16))
def test_every_truth_table_on_every_chip(name, table):
    want = FUNCTIONS[table](P, Q).astype(bool)
    assert np.array_equal(logic_machine(name, table).llm(0), want)   # ace16k has 2 LLMs


def test_the_named_tables_agree_with_the_fixed_instructions():
    for table, mnemonic in ((8, "AND"), (14, "OR"), (6, "XOR"), (4, "ANDN")):
        src = (".array 5 7\n.port p in picture\n.port q in picture\n IN lam0, p\n IN lam1, q\n"
               " THRESH llm0, lam0, 0\n THRESH llm1, lam1, 0\n"
               f" {mnemonic} llm3, llm0, llm1\n HALT\n")
        m = Machine(assemble(src), "ideal")
        m.bind("p", np.where(P, 1.0, -1.0))
        m.bind("q", np.where(Q, 1.0, -1.0))
        m.run()
        assert np.array_equal(m.llm(3), logic_machine("ideal", table).llm(0)), mnemonic


A = RNG.uniform(-1, 1, (5, 7)).round(3)
B = RNG.uniform(-1, 1, (5, 7)).round(3)


@pytest.mark.parametrize("name", sorted(EXACT))
def test_min_max_abs_on_every_chip(name):
    backend = chip(name)
    src = (".array 5 7\n.port a in picture\n.port b in picture\n IN lam0, a\n IN lam1, b\n"
           " MINL lam2, lam0, lam1\n MAXL lam3, lam0, 0.25\n ABSL lam4, lam1\n"
           " ABSL lam5, -0.5\n HALT\n")
    m = Machine(assemble(src), backend)
    m.bind("a", A)
    m.bind("b", B)
    m.run()
    a, b = m.lam(0), m.lam(1)          # the pictures as the chip holds them

    def held(v):
        return backend.recall(backend.store(v, 0.0), 0.0)

    expected = {2: [[min(x, y) for x, y in zip(r, s)] for r, s in zip(a, b)],
                3: [[x if x > 0.25 else 0.25 for x in r] for r in a],
                4: [[-x if x < 0 else x for x in r] for r in b],
                5: np.full((5, 7), 0.5)}
    for lam, want in expected.items():
        np.testing.assert_allclose(m.lam(lam), held(np.array(want, dtype=float)),
                                   atol=1e-12, err_msg=f"{name} lam{lam}")


def test_abs_saturates_an_ideal_input_outside_the_cell_range():
    m = Machine(assemble(".array 1 2\n.port v in vector\n IN lam0, v\n ABSL lam1, lam0\n"
                         " MINL lam2, lam0, 1\n HALT\n"), "ideal")
    m.bind("v", [-1.5, 0.5])
    m.run()
    assert m.lam(0).tolist() == [[-1.5, 0.5]]            # the ideal chip's I/O is exact
    assert m.lam(1).tolist() == [[1.0, 0.5]] and m.lam(2).tolist() == [[-1.0, 0.5]]


@pytest.mark.parametrize("name", ["ideal", "castle12"])
def test_the_example_program(name):
    from cnnum import images

    pictures = data.folder("programs") / "pictures"
    a = images.read(pictures / "objects.png")
    b = images.read(pictures / "objects_marker.png")
    m = Machine(assemble_file(data.path("programs", "local_logic.cnnasm"), chip=name), name)
    m.bind("a", a)
    m.bind("b", b)
    m.run()
    pa, pb = a > 0, b > 0
    assert np.array_equal(m.output("same") > 0, pa == pb)
    assert np.array_equal(m.output("nand") > 0, ~(pa & pb))
    assert np.array_equal(m.output("union") > 0, pa | pb)
    assert np.array_equal(m.output("common") > 0, pa & pb)
    assert np.array_equal(m.output("differ") > 0, pa ^ pb)
    assert (pa ^ pb).any() and (pa & pb).any()
