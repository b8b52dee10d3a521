"""The CASTLE-style fixed-point backend against its bit-exact contract (issue 3).

Strict mode is on unless a test is about counting saturations.
"""

from __future__ import annotations

import warnings

import naive
import numpy as np
import pytest
from pictures import binary_pictures, values
from test_library_templates import CASES

import cnnum
from cnnum import backends
from cnnum.errors import InputError, SaturationError, StabilityError, TemplateError
from cnnum.fixedpoint import SaturationWarning
from cnnum.kernels.fixed import fixed_run


def castle(strict=True, radius=1, **params):
    overrides = {f"fixed.{k}": v for k, v in params.items()}
    overrides.update({"fixed.strict": strict, "resources.radius": radius})
    return backends.get("castle12", overrides=overrides)


def random_case(rng, r=1):
    k = 2 * r + 1
    A = np.round(rng.uniform(-2, 2, (k, k)), 3)
    B = np.round(rng.uniform(-2, 2, (k, k)), 3)
    z = np.round(rng.uniform(-1, 1), 3) if rng.random() < 0.7 else rng.uniform(-1, 1, (9, 11))
    boundary = rng.choice(["fixed", "zero-flux", "periodic"])
    value = float(np.round(rng.uniform(-1, 1), 2))
    u = rng.uniform(-1, 1, (9, 11))
    x0 = rng.uniform(-1, 1, (9, 11))
    return A, B, z, str(boundary), value, u, x0


@pytest.mark.parametrize("case", range(14))
def test_exactly_equal_to_the_integer_twin(case):
    rng = np.random.default_rng(100 + case)
    A, B, z, kind, value, u, x0 = random_case(rng, r=2 if case % 7 == 6 else 1)
    params = dict(state_bits=int(rng.choice([6, 8, 12, 16])),
                  template_bits=int(rng.choice([8, 12, 16])), rounding=["nearest",
                                                                        "truncate"][case % 2],
                  acc_bits=int(rng.choice([14, 20, 32])), h=float(rng.choice([0.125, 0.25, 0.5])),
                  template_frac=6, on_coef_overflow="clamp")
    # the stored g: kept whole (v1-v2), or a word narrow enough to saturate sometimes, at
    # the state's fraction or finer
    Fs = params["state_bits"] - 2
    params["g_int_bits"] = [None, 2, 5][case % 3]
    params["g_frac"] = [None, Fs + 3][(case // 3) % 2] if params["g_int_bits"] else None
    chip = castle(strict=False, radius=2, **params)
    boundary = f"fixed {value}" if kind == "fixed" else kind
    t = cnnum.Template(A=A, B=B, z=z, boundary=boundary, model="fsr")
    steps = 9
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SaturationWarning)
        result = chip.run(t, u, x0, t_end=steps * params["h"], dt=params["h"])
        chip.arithmetic = "int"  # the int64 kernel must agree with the float-register one
        result_int = chip.run(t, u, x0, t_end=steps * params["h"], dt=params["h"])
    assert np.array_equal(result.output, result_int.output)
    expected, acc_sat, coef_sat, g_sat = naive.fixed_contract(
        A, B, z, u, x0, steps=steps, boundary=kind, boundary_value=value,
        **{k: v for k, v in params.items() if k != "on_coef_overflow"})
    assert result.steps == steps
    assert np.array_equal(result.output * 2**Fs, np.array(expected, dtype=float))
    assert result.counters["accumulator_saturations"] == acc_sat
    assert result.counters["coefficient_saturations"] == coef_sat
    assert result.counters["constant_saturations"] == g_sat


@pytest.mark.parametrize("kind", ["fixed", "zero-flux", "periodic"])
@pytest.mark.parametrize("arithmetic, r", [("int", 1), ("float", 1), ("float", 2)])
def test_banding_does_not_change_the_result(kind, arithmetic, r):
    # Bands with halos (several steps per parallel launch) against one whole band, which
    # the integer twin checks above on small pictures.
    rng = np.random.default_rng(8)
    shape = (61, 37)
    x0 = rng.integers(-1024, 1025, shape)
    g = rng.integers(-2**18, 2**18, shape)
    Aq = rng.integers(-600, 600, (2 * r + 1, 2 * r + 1)) // r**2
    dtype = np.int64 if arithmetic == "int" else np.float32
    code = cnnum.Boundary(kind).code

    def run(layout):
        x = x0.astype(dtype)
        fixed_run(x, g, Aq, r, 9, 256, 1024, -2**20, 2**20 - 1, code, -512, 23, 0.0,
                  arithmetic, layout)
        return x

    whole = run((np.array([0, 61]), 23, True))
    assert np.array_equal(run((np.array([0, 9, 30, 44, 61]), 4, False)), whole)


def test_huge_bias_takes_the_int64_kernel_and_stays_exact():
    rng = np.random.default_rng(3)
    u, x0 = rng.uniform(-1, 1, (6, 7)), rng.uniform(-1, 1, (6, 7))
    A, B = [[.5, -1, .5], [1, 1.5, -1], [.25, 1, 0]], [[0, 1, 0], [1, -2, 1], [0, 1, 0]]
    z = -2e12 * rng.random((6, 7)) + 1e12                # |g| beyond 2^53 (kept whole)
    chip = castle(strict=False, acc_bits=62, g_int_bits=None)
    result = chip.run(cnnum.Template(A=A, B=B, z=z, model="fsr"), u, x0, t_end=1.0)
    assert chip.last_arithmetic == "int"
    expected, acc_sat, *_ = naive.fixed_contract(A, B, z, u, x0, steps=8, acc_bits=62,
                                                 g_int_bits=None)
    assert np.array_equal(result.output * 2**10, np.array(expected, float))
    assert result.counters["accumulator_saturations"] == acc_sat


def test_outputs_are_exact_multiples_of_the_lsb():
    rng = np.random.default_rng(1)
    t = cnnum.Template(A=[[0, .3, 0], [.3, 1.2, .3], [0, .3, 0]], B=0.7, z=0.1)
    out = castle().run(t, rng.uniform(-1, 1, (20, 20)), 0.0, t_end=3).output
    scaled = out * 2**10
    assert np.array_equal(scaled, np.round(scaled)) and np.abs(out).max() <= 1


def test_steps_follow_h_and_dt_overrides_it():
    t = cnnum.library.get("LOGNOT")
    P = values(np.eye(12, dtype=bool))
    assert castle().run(t, P, t_end=1.0).steps == 8               # h = 0.125
    r = castle().run(t, P, t_end=1.0, dt=0.25)
    assert (r.steps, r.dt) == (4, 0.25)
    assert castle().run(t, P, t_end=0.01).steps == 1              # at least one step
    with pytest.raises(StabilityError, match="0 < h <= 1"):
        castle().run(t, P, t_end=1.0, dt=1.5)


def test_accumulator_saturation_is_counted_and_strict_mode_raises():
    t = cnnum.Template(A=[[1, 1, 1], [1, 2, 1], [1, 1, 1]], B=[[1, 1, 1], [1, 3, 1], [1, 1, 1]],
                       z=2)
    P = np.ones((10, 10))
    r = castle(strict=False, acc_bits=16).run(t, P, 1.0, t_end=1)
    assert r.counters["accumulator_saturations"] > 0
    with pytest.raises(SaturationError, match="accumulator"):
        castle(acc_bits=16).run(t, P, 1.0, t_end=1)


def test_coefficients_out_of_range_error_or_clamp_with_a_warning_naming_them():
    t = cnnum.Template(A=1, B=[[0, 0, 0], [0, 40, 0], [0, 0, 0]], z=0, name="BIG")
    P = np.ones((8, 8))
    with pytest.raises(TemplateError, match=r"BIG.*B\[1\]\[1\]=40"):
        castle().run(t, P, t_end=1)
    with pytest.warns(SaturationWarning, match=r"B\[1\]\[1\]=40"):
        r = castle(strict=False, on_coef_overflow="clamp").run(t, P, t_end=1)
    assert r.counters["coefficient_saturations"] == 1
    with pytest.raises(SaturationError, match="coefficient"), warnings.catch_warnings():
        warnings.simplefilter("ignore", SaturationWarning)
        castle(on_coef_overflow="clamp").run(t, P, t_end=1)


def test_a_remembered_folding_is_the_folding_and_still_reports_each_application():
    """The backend folds a template once per step size (FixedBackend._folded); every
    application still reports its clamped coefficients and counts them, a template that
    differs in any coefficient, the bias or h gets its own folding, and the shared arrays
    cannot be changed by a caller."""
    be = castle(strict=False, on_coef_overflow="clamp")
    t = cnnum.Template(A=1, B=[[0, 0, 0], [0, 40, 0], [0, 0, 0]], z=0.25, name="BIG")
    P = np.ones((8, 8))
    for _ in range(3):
        with pytest.warns(SaturationWarning, match=r"B\[1\]\[1\]=40"):
            r = be.run(t, P, t_end=1)
        assert r.counters["coefficient_saturations"] == 1
    f = be._folded(t, be.h)
    assert be._folded(t, be.h) is f
    with pytest.raises(ValueError, match="read-only"):
        f.Aq[0, 0] = 7
    fresh = cnnum.fixedpoint.fold_template(t.A, t.B, t.z, be.h, be.format)
    assert all(np.array_equal(a, b) for a, b in zip((f.Aq, f.Bq, f.gz),
                                                    (fresh.Aq, fresh.Bq, fresh.gz)))
    assert f.clamped == fresh.clamped
    others = [t.replace(z=0.5), t.replace(A=np.eye(3) * 0.5),
              t.replace(B=[[0, 0, 0], [0, 39, 0], [0, 0, 0]])]
    for o in others:
        g = be._folded(o, be.h)
        want = cnnum.fixedpoint.fold_template(o.A, o.B, o.z, be.h, be.format)
        assert g is not f and np.array_equal(g.Aq, want.Aq) and np.array_equal(g.Bq, want.Bq)
        assert np.array_equal(g.gz, want.gz)
    assert be._folded(t, be.h / 2) is not f
    assert not np.array_equal(be._folded(t, be.h / 2).Bq, f.Bq)     # (A = 1 folds to 1)


def test_bad_input_is_refused_clearly():
    t = cnnum.library.get("LOGNOT")
    with pytest.raises(InputError, match="does not fit chip castle12's 240x320"):
        castle().run(t, np.ones((241, 10)))
    with pytest.raises(InputError, match="method='rk4'"):
        castle().run(t, np.ones((8, 8)), method="rk4")


def test_chip_time_from_the_iteration_cost():
    r = castle().run(cnnum.library.get("LOGNOT"), np.ones((240, 320)), t_end=1.0)
    assert r.chip_time == pytest.approx(8 * 240 * 320 * 1e-9)  # 1 ns per cell-iteration


def test_memories_and_io_quantise_to_the_state_grid():
    chip = castle(state_bits=6)                        # LSB = 1/16
    v = np.array([[0.03, -0.5, 0.97, 2.0]])
    stored = chip.store(v, now=0.0)
    assert np.array_equal(chip.recall(stored, now=1e3), [[0.0, -0.5, 1.0, 1.0]])
    assert np.array_equal(chip.io_in(v), chip.io_out(v))


def test_settling_stops_when_the_state_stops_changing():
    r = castle().run(cnnum.library.get("EDGE"), values(np.eye(16, dtype=bool)), 0.0,
                     t_end=50, tol=1e-6)
    assert r.settled and r.steps < 400 and r.max_rate == 0.0


BINARY = [n for n in CASES if cnnum.library.get(n).binary]


@pytest.mark.parametrize("name", BINARY)
def test_library_binary_templates_agree_with_the_ideal_model(name):
    # The ideal model under the chip's own dynamics (FSR, dt = h): what differs is only
    # the 12-bit arithmetic. (Under CY a wave can lag the recommended time: FIGREC on one
    # 23x31 picture here, which is the template library's concern, not the chip's.)
    template = cnnum.library.get(name)
    rng = np.random.default_rng(7)
    for P in binary_pictures(seed=3, count=2):
        args, _, *undecided = CASES[name](rng, P)  # undecided: cells a template ties on
        decided = ~undecided[0] if undecided else np.ones(P.shape, bool)
        ideal = cnnum.apply(template.replace(model="fsr"), **args, dt=0.125)
        fixed = castle().run(template, **args).output
        assert np.array_equal((fixed > 0)[decided], (ideal > 0)[decided]), name


def test_mean_error_against_ideal_fsr_shrinks_with_state_bits():
    # Coefficients exact on the 9-fraction-bit grid at h = 0.125, so only state bits matter.
    A = [[.0625, .125, .0625], [.125, .25, .125], [.0625, .125, .0625]]
    t = cnnum.Template(A=A, B=[[0, .25, 0], [.25, .5, .25], [0, .25, 0]], z=0.0625,
                       boundary="zero-flux", model="fsr")
    rng = np.random.default_rng(5)
    u, x0 = rng.uniform(-.9, .9, (32, 32)), rng.uniform(-.9, .9, (32, 32))
    ideal = cnnum.run(t, u, x0, t_end=2.0, dt=0.125).output
    errors = [np.abs(castle(state_bits=b, g_int_bits=None).run(t, u, x0, t_end=2.0).output
                     - ideal).mean() for b in range(6, 17, 2)]
    assert all(a > b for a, b in zip(errors, errors[1:], strict=False)), errors
    assert errors[-1] < 1e-4 < errors[0]


@pytest.mark.parametrize("seed", [7, 8])
def test_a_stored_g_costs_about_two_state_bits_at_h_one_eighth(seed):
    """castle12 v3 stores g on the state's grid (g_frac null): each step adds up to half
    a state LSB of rounding, which the (1-h) feedback sums over ~1/h steps. Measured
    (2026-12-21, seeds 5, 7, 8): the mean error against the ideal FSR run is 3.6-3.9x the
    whole g's at 12-16 state bits, 2.7-2.8x at 8, and 3 more fraction bits of g
    (log2(1/h)) bring it within 1.3x of the whole g's."""
    A = [[.0625, .125, .0625], [.125, .25, .125], [.0625, .125, .0625]]
    t = cnnum.Template(A=A, B=[[0, .25, 0], [.25, .5, .25], [0, .25, 0]], z=0.0625,
                       boundary="zero-flux", model="fsr")
    rng = np.random.default_rng(seed)
    u, x0 = rng.uniform(-.9, .9, (32, 32)), rng.uniform(-.9, .9, (32, 32))
    ideal = cnnum.run(t, u, x0, t_end=2.0, dt=0.125).output

    def error(bits, **g):
        return np.abs(castle(state_bits=bits, **g).run(t, u, x0, t_end=2.0).output
                      - ideal).mean()

    for bits in (8, 12, 16):
        whole = error(bits, g_int_bits=None)
        stored = error(bits)                                   # the profile's: state grid
        finer = error(bits, g_frac=bits - 2 + 3)
        assert 2.2 * whole < stored < 4.5 * whole, (bits, whole, stored)
        assert whole <= finer < 1.3 * whole, (bits, whole, finer)


def _ties(rng, shape, Fs):
    """Values exactly half an LSB between two state levels, (k + 1/2) / 2^Fs, both signs."""
    k = rng.integers(-2**Fs, 2**Fs, shape)
    return (k + 0.5) / 2.0**Fs


def _half_up(v, Fs):
    """Half-up rounding, the likeliest wrong rule: it differs from half-to-even on ties."""
    return np.floor(np.asarray(v) * 2**Fs + 0.5)


@pytest.mark.parametrize("state_bits, h", [(12, 0.125), (8, 0.25)])
def test_exact_half_lsb_ties_round_half_to_even(state_bits, h):
    """Inputs, initial states, boundary value, coefficients and bias all on exact ties of
    their grids: the chip rounds each half to even, as its twin (Python's round) does;
    half-up rounding of the same inputs would give other levels (checked, so these inputs
    can tell the two apart)."""
    rng = np.random.default_rng(state_bits)
    Fs, Ft = state_bits - 2, 9
    shape = (7, 9)
    u, x0 = _ties(rng, shape, Fs), _ties(rng, shape, Fs)
    assert np.any(np.rint(u * 2**Fs) != _half_up(u, Fs))
    # coefficients with h*A*2^Ft and h*z*2^(Fs+Ft) an exact half
    A = (rng.integers(-200, 200, (3, 3)) + 0.5) / (h * 2**Ft)
    A[1, 1] = (rng.integers(-200, 200) + 0.5) / (h * 2**Ft) - (1 - h) / h
    B = (rng.integers(-200, 200, (3, 3)) + 0.5) / (h * 2**Ft)
    z = (rng.integers(-2000, 2000) + 0.5) / (h * 2**(Fs + Ft))
    value = float((rng.integers(-2**Fs, 2**Fs) + 0.5) / 2**Fs)
    chip = castle(strict=False, state_bits=state_bits, h=h, template_frac=Ft,
                  on_coef_overflow="clamp")
    t = cnnum.Template(A=A, B=B, z=z, boundary=f"fixed {value!r}", model="fsr")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SaturationWarning)
        result = chip.run(t, u, x0, t_end=5 * h, dt=h)
    expected, *_ = naive.fixed_contract(A, B, z, u, x0, steps=5, h=h, state_bits=state_bits,
                                   template_frac=Ft, boundary="fixed", boundary_value=value)
    assert np.array_equal(result.output * 2**Fs, np.array(expected, dtype=float))


def test_exact_ties_on_the_network_slot_too():
    """The fixed-point network slot quantises its inputs and states with the same rule:
    a one-layer network on tie inputs equals the integer twin."""
    from cnnum.backends.fixed_network import FixedNetwork
    from cnnum.network import Layer, Network

    rng = np.random.default_rng(3)
    Fs, h = 10, 0.125
    shape = (2, 3)
    A = np.round(rng.uniform(-1, 1, (3, 3)), 3)
    B = np.round(rng.uniform(-1, 1, (3, 3)), 3)
    t = cnnum.Template(A=A, B=B, z=0.25, boundary="zero-flux", model="fsr")
    chip = castle(strict=False)
    u, x0 = _ties(rng, shape, Fs), _ties(rng, shape, Fs)
    slot = FixedNetwork(chip, Network([Layer("a", t)]), shape, h)
    slot.set_input(0, u)
    slot.set_state(0, x0)
    slot.advance(4, h)
    expected, *_ = naive.fixed_contract(A, B, 0.25, u, x0, steps=4, h=h, boundary="zero-flux")
    assert np.array_equal(slot.states()[0].reshape(shape), np.array(expected))


@pytest.mark.parametrize("kind", ["fixed", "zero-flux", "periodic"])
@pytest.mark.parametrize("arithmetic, r, dtype", [("int", 1, np.int64), ("float", 1, np.float32),
                                                  ("float", 2, np.float64)])
def test_kernel_matches_its_integer_twin(kind, arithmetic, r, dtype):
    """The kernel's integer step itself (already folded and quantised), saturations and
    the stop rule included, in both arithmetics."""
    rng = np.random.default_rng([len(kind), r, len(arithmetic)])
    x0 = rng.integers(-1024, 1025, (7, 9))
    g = rng.integers(-2**18, 2**18, (7, 9))
    Aq = rng.integers(-600, 600, (2 * r + 1, 2 * r + 1)) // r**2
    code = cnnum.Boundary(kind).code
    for half, stop_below in [(256, 0.0), (0, 40.0), (256, 2.0**30)]:
        x = x0.astype(dtype)
        got = fixed_run(x, g, Aq, r, 9, half, 1024, -2**20, 2**20 - 1, code, -512, 6, stop_below,
                        arithmetic)
        want, done, sat, last = naive.fixed_run(x0, g, Aq, r, 9, half, 1024, -2**20,
                                                2**20 - 1, code, -512, 6, stop_below, arithmetic)
        assert np.array_equal(x, want)
        assert got[:2] == (done, sat) and (got[2] == last or np.isnan(got[2]) and np.isnan(last))
        assert done == {0.0: 6, 2.0**30: 1}.get(stop_below, done)


def test_quantize_state_is_the_rounding_then_the_clamp_in_every_type():
    """fixedpoint.quantize_state (clamped before its conversion, in place) gives the
    integers of to_fixed then the clamp to +-one, for arrays, views and scalars, ties
    (rounded half to even) and values at and past +-1; a run's pictures
    (FixedBackend._codes, one compiled pass) the same integers in every register type,
    with no -0 (what converting the int64 codes gave)."""
    from cnnum import fixedpoint as fx

    be = castle()
    fmt = be.format
    rng = np.random.default_rng(5)
    s = float(1 << fmt.Fs)
    ties = (rng.integers(-2 * fmt.one, 2 * fmt.one, 500) + 0.5) / s
    v = np.concatenate([rng.uniform(-1.2, 1.2, 1990), -rng.uniform(0, 0.4 / s, 10), ties,
                        [-1.0, 1.0, 0.0, -0.0, 1.0 - 0.5 / s, -1.0 + 0.5 / s, 1.5, -1.5]])
    want = np.clip(fx.to_fixed(v, fmt.Fs), -fmt.one, fmt.one)
    assert fx.quantize_state(v, fmt).dtype == np.int64
    assert np.array_equal(fx.quantize_state(v, fmt), want)
    pic = v[:2500].reshape(50, 50)
    view = fx.quantize_state(pic.T, fmt)                         # a non-contiguous picture
    assert view.flags.c_contiguous and np.array_equal(view, want[:2500].reshape(50, 50).T)
    for dtype in (np.int64, np.float32, np.float64):
        for p in (pic, pic.T):
            got = be._codes(p, dtype)
            old = np.ascontiguousarray(fx.quantize_state(p, fmt), dtype=dtype)
            assert got.dtype == dtype and got.tobytes() == old.tobytes()
    for x in v[::97]:
        q = fx.quantize_state(float(x), fmt)
        assert type(q) is np.int64 and q == np.clip(fx.to_fixed(x, fmt.Fs), -fmt.one, fmt.one)
