"""The cells' analog arithmetic (SCALE, ADDL) saturates at the signal range [-1, 1] on
every chip, so one program gives one answer everywhere (isa/REFERENCE.md, "Value ranges")."""

import numpy as np
import pytest

from cnnum import backends
from cnnum.isa import assemble
from cnnum.machine import Machine

EXACT = {"ideal": "ideal", "castle12": "castle12",
         # no write error or decay: the chip's arithmetic alone
         "ace16k": ("ace16k", ["analog.lam_write_error=0", "analog.lam_decay_per_s=0"])}
VALUES = np.array([[-1.0, -0.5, 0.0], [0.25, 0.75, 1.0]])

SRC = """.array 2 3
.port v in picture
    IN    lam0, v
    ADDL  lam1, 1, 1
    ADDL  lam2, lam0, lam0
    SCALE lam3, lam0, 3, 0.5
    SCALE lam4, lam0, -4, -2
    ADDL  lam5, lam0, -0.5
    HALT
"""


def chip(name):
    spec = EXACT[name]
    if isinstance(spec, tuple):
        return backends.get(spec[0], overrides=spec[1])
    return backends.get(spec)


@pytest.mark.parametrize("name", sorted(EXACT))
def test_analog_arithmetic_saturates_on_every_chip(name):
    backend = chip(name)
    m = Machine(assemble(SRC), backend)
    m.bind("v", VALUES)
    m.run()
    u = backend.io_out(backend.io_in(VALUES))     # the picture as the chip holds it
    expected = {1: np.ones((2, 3)), 2: np.clip(u + u, -1, 1), 3: np.clip(3 * u + 0.5, -1, 1),
                4: np.clip(-4 * u - 2, -1, 1), 5: np.clip(u - 0.5, -1, 1)}
    for lam, want in expected.items():
        got = m.lam(lam)
        assert got.min() >= -1 and got.max() <= 1, (name, lam)
        held = backend.recall(backend.store(want, 0.0), 0.0)   # castle12: its state grid
        np.testing.assert_allclose(got, held, atol=1e-12, err_msg=f"{name} lam{lam}")


def test_one_plus_one_is_one_everywhere():
    results = set()
    for name in EXACT:
        m = Machine(assemble(".array 1 1\nADDL lam0, 1, 1\nHALT\n"), chip(name))
        m.run()
        results.add(float(m.lam(0)[0, 0]))
    assert results == {1.0}
