"""Boundary frames and neighbour tables (cnnum.kernels.padding) against their numpy twins."""

from __future__ import annotations

import naive
import numpy as np
import pytest

from cnnum.kernels import padding
from cnnum.kernels.config import FIXED, PERIODIC, ZERO_FLUX

KINDS = [FIXED, ZERO_FLUX, PERIODIC]
# Shapes smaller than the frame too: a periodic frame then wraps more than once.
CASES = [((1, 1), 1), ((2, 3), 1), ((5, 4), 2), ((3, 7), 3), ((6, 6), 0)]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_fill_frame_matches_twin(kind, dtype):
    rng = np.random.default_rng([kind, np.dtype(dtype).itemsize])
    for (h, w), r in CASES:
        p = rng.uniform(-2, 2, (h + 2 * r, w + 2 * r)).astype(dtype)  # frame: garbage
        value = float(rng.uniform(-1, 1))
        want = naive.fill_frame(p, r, kind, value)
        padding.fill_frame(p, r, kind, value)
        assert np.array_equal(p, want), ((h, w), r)


@pytest.mark.parametrize("saturate", [False, True])
def test_set_interior_matches_twin(saturate):
    rng = np.random.default_rng(int(saturate))
    for (h, w), r in CASES:
        p = rng.uniform(-2, 2, (h + 2 * r, w + 2 * r))
        values = rng.uniform(-2, 2, (h, w))
        want = naive.set_interior(p, values, r, saturate)
        padding.set_interior(p, values, r, saturate)
        assert np.array_equal(p, want), ((h, w), r)


@pytest.mark.parametrize("kind", KINDS)
def test_neighbour_table_matches_twin(kind):
    for shape, r in CASES + [((1, 6), 1), ((4, 1), 2)]:
        table = padding.neighbour_table(shape, r, kind)
        assert table.dtype == np.int64
        assert np.array_equal(table, naive.neighbour_table(shape, r, kind)), (shape, r)
