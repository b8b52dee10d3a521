"""The analog-VLSI backend: each nonideality on its own, frozen chips, statistics (issue 3)."""

from __future__ import annotations

import warnings

import naive
import numpy as np
import pytest
from pictures import blobs, noise, values
from scipy import ndimage

import cnnum
from cnnum import backends
from cnnum.backends.analog import NONIDEALITIES
from cnnum.errors import InputError, ProfileError, TemplateError
from cnnum.fixedpoint import SaturationWarning
from cnnum.kernels.analog import IRWIN_HALL_SD, analog_run
from cnnum.remembered import Remembered

NONIDEAL = NONIDEALITIES


def ace(seed=0, **params):
    """ace16k with every nonideality off except those given."""
    overrides = {f"analog.{k}": 0 for k in NONIDEAL}
    overrides.update({f"analog.{k}": v for k, v in params.items()})
    return backends.get("ace16k", seed=seed, overrides=overrides)


def hole(centre):
    return cnnum.Template(A=[[0, 1, 0], [1, centre, 1], [0, 1, 0]], B=4, z=-1,
                          boundary="fixed -1", x0=1.0, time=cnnum.TimeRule(10, 1.6, "h+w"),
                          name=f"HOLE{centre}")


def _kernel_case(shape, seed=4):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-1, 1, shape), rng.uniform(-1, 1, shape),
            rng.uniform(-.5, .5, (9, *shape)), rng.uniform(.8, 1.2, shape))


AMP = 0.2 * np.sqrt(0.05) / IRWIN_HALL_SD     # noise 0.2 at dt 0.05


def _kernel(x0, g, coef, inv_tau, kind, steps, layout=None, live=tuple(range(9)), tol=0.0,
            folded=True):
    x = x0.copy()
    taps = np.array([divmod(t, 3) for t in live], dtype=np.int64)
    done, last = analog_run(x, g, coef[list(live)], taps, inv_tau, 0.05, AMP, 99, 1,
                            cnnum.Boundary(kind).code, 0.3, steps, tol, layout, folded=folded)
    return x, done, last


def _twin(x0, g, coef, inv_tau, kind, steps, live=tuple(range(9)), tol=0.0):
    taps = np.array([divmod(t, 3) for t in live], dtype=np.int64)
    return naive.analog_run(x0, g, coef[list(live)], taps, inv_tau, 0.05, AMP, 99, 1,
                            cnnum.Boundary(kind).code, 0.3, steps, tol)


@pytest.mark.parametrize("kind", ["fixed", "zero-flux", "periodic"])
@pytest.mark.parametrize("live", [tuple(range(9)), (1, 3, 5, 7), (4,)])
@pytest.mark.parametrize("folded", [True, False])
def test_kernel_matches_the_numpy_twin(kind, live, folded):
    # All nine taps (the unrolled row), a cross without centre, the centre alone; both
    # arithmetics (dt/tau folded into the coefficients or not) are the same ODE step.
    x0, g, coef, inv_tau = _kernel_case((9, 11))
    coef[[t for t in range(9) if t not in live]] = 0
    x, done, last = _kernel(x0, g, coef, inv_tau, kind, 13, live=live, folded=folded)
    want, _, _ = _twin(x0, g, coef, inv_tau, kind, 13, live=live)
    assert done == 13 and np.isnan(last) and np.allclose(x, want, rtol=0, atol=1e-12)
    expected, _, _ = _twin(x0, g, coef, inv_tau, kind, 13)
    assert np.allclose(_kernel(x0, g, coef, inv_tau, kind, 13, folded=folded)[0], expected,
                       rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", ["fixed", "zero-flux", "periodic"])
@pytest.mark.parametrize("folded", [True, False])
def test_banding_does_not_change_the_result(kind, folded):
    # Bands with halos (several steps per parallel launch) against one whole band.
    x0, g, coef, inv_tau = _kernel_case((61, 37))
    whole = _kernel(x0, g, coef, inv_tau, kind, 23, (np.array([0, 61]), 23, True),
                    folded=folded)[0]
    bands = np.array([0, 9, 30, 44, 61])
    assert np.array_equal(_kernel(x0, g, coef, inv_tau, kind, 23, (bands, 4, False),
                                  folded=folded)[0], whole)
    expected, _, _ = _twin(x0, g, coef, inv_tau, kind, 23)
    assert np.allclose(whole, expected, rtol=0, atol=1e-12)


def _random_run(rng, flat, generator, kind, live, folded, shaped, dtype, layout, tol, amp):
    h, w = int(rng.integers(3, 60)), int(rng.integers(3, 50))
    sub = np.random.default_rng(int(rng.integers(1 << 30)))
    x = sub.uniform(-1, 1, (h, w)).astype(dtype)
    g = sub.uniform(-.5, .5, (h, w)).astype(dtype)
    coef = sub.uniform(-.5, .5, (len(live), h, w)).astype(dtype)
    inv_tau = sub.uniform(.8, 1.2, (h, w)).astype(dtype)
    taps = np.array([divmod(t, 3) for t in live], dtype=np.int64)
    rails = {"sat": sub.uniform(0.7, 1.0, (h, w)), "slope": 0.3} if shaped else {}
    if layout == "bands":
        layout = (np.array([0, 1, h // 2, h]), 3, False)
    done, last = analog_run(x, g, coef, taps, inv_tau, 0.05, amp, 99, 1,
                            cnnum.Boundary(kind).code, 0.3, 19, tol, layout, folded=folded,
                            generator=generator, flat=flat, **rails)
    return x, done, last


@pytest.mark.parametrize("generator", ["splitmix64", "hash32"])
def test_flat_loops_give_the_states_of_row_loops_bit_for_bit(generator):
    # Pictures from FLAT_CELLS cells on step a band in flat loops over its padded rows;
    # every case of the kernel (both arithmetics, dense / sparse taps, rails, noise, both
    # float widths, whole-array and banded plans, stop rule) against the row loops.
    rng = np.random.default_rng(5)
    cases = 0
    for trial in range(48):
        kind = ["fixed", "zero-flux", "periodic"][trial % 3]
        live = [tuple(range(9)), (1, 3, 5, 7), (4,), (0, 4, 8)][trial // 3 % 4]
        args = (kind, live, bool(trial % 2), trial % 5 == 0,
                (np.float32, np.float64)[trial // 12 % 2],
                (None, "bands")[trial // 24], (0.0, 0.5)[trial % 7 == 0],
                (0.0, 0.01)[trial // 2 % 2])
        state = rng.bit_generator.state
        x, done, last = _random_run(rng, False, generator, *args)
        rng.bit_generator.state = state
        x_flat, done_flat, last_flat = _random_run(rng, True, generator, *args)
        assert np.array_equal(x, x_flat) and done == done_flat, args
        assert last == last_flat or (np.isnan(last) and np.isnan(last_flat)), args
        cases += 1
    assert cases == 48


@pytest.mark.parametrize("kind", ["fixed", "periodic"])
@pytest.mark.parametrize("live", [tuple(range(9)), (1, 3, 5, 7)])
def test_hash32_noise_matches_the_numpy_twin(kind, live):
    x0, g, coef, inv_tau = _kernel_case((33, 40))
    taps = np.array([divmod(t, 3) for t in live], dtype=np.int64)
    for flat in (False, True):
        x = x0.copy()
        analog_run(x, g, coef[list(live)], taps, inv_tau, 0.05, AMP, 99, 1,
                   cnnum.Boundary(kind).code, 0.3, 9, 0.0, generator="hash32", flat=flat)
        want, _, _ = naive.analog_run(x0, g, coef[list(live)], taps, inv_tau, 0.05, AMP, 99, 1,
                                      cnnum.Boundary(kind).code, 0.3, 9, generator="hash32")
        assert np.allclose(x, want, rtol=0, atol=1e-12)
    other = naive.analog_noise(99, 3, (8, 8), "splitmix64")
    assert not np.allclose(naive.analog_noise(99, 3, (8, 8), "hash32"), other)


@pytest.mark.parametrize("generator", ["splitmix64", "hash32"])
def test_each_noise_generator_is_centred_unit_and_uncorrelated(generator):
    # 64 steps of a 96x96 picture (590k samples): Irwin-Hall with n = 4 has mean 0,
    # variance 1 after NOISE_SD, kurtosis 3 - 6/(5*4) = 2.7; neighbours in space and in
    # time are independent.
    from cnnum.kernels.analog import NOISE_SD

    n = np.stack([naive.analog_noise(7, s, (96, 96), generator) for s in range(64)])
    n = n / NOISE_SD[generator]
    se = 1 / np.sqrt(n.size)
    assert abs(n.mean()) < 4 * se and abs(n.var() - 1) < 0.01
    assert abs(np.mean(n**4) - 2.7) < 0.02
    for a, b in ((n[:, :, 1:], n[:, :, :-1]), (n[:, 1:], n[:, :-1]), (n[1:], n[:-1])):
        assert abs(np.corrcoef(a.ravel(), b.ravel())[0, 1]) < 4 * se


def test_the_noise_generator_is_a_profile_setting_with_its_variance_kept():
    # hash32 draws other noise at the same intensity per sqrt(tau) (the OU variance).
    s, t = 0.1, cnnum.Template(A=0, B=0, z=0, model="fsr")
    runs = [ace(noise=s, noise_generator=gen).run(t, None, np.zeros((128, 128)), t_end=6)
            .output for gen in ("splitmix64", "hash32")]
    for x in runs:
        assert np.var(x) == pytest.approx(s**2 / 2 * (1 - np.exp(-12)), rel=0.05)
    assert not np.array_equal(*runs)
    with pytest.raises(ProfileError, match="noise_generator: must be one of"):
        backends.get("ace16k", overrides={"analog.noise_generator": "xorshift"})


def test_without_nonidealities_it_is_the_ideal_fsr_model():
    rng = np.random.default_rng(0)
    gray = rng.uniform(-1, 1, (40, 40))
    t = cnnum.library.get("DIFFUS").replace(model="fsr")
    chip = ace(precision="float64")
    same_dt = chip.run(t, None, gray, t_end=3, dt=0.05).output
    assert np.allclose(same_dt, cnnum.run(t, None, gray, t_end=3, dt=0.05).output, atol=1e-12)
    fine = cnnum.run(t, None, gray, t_end=3, dt=0.005).output       # ~ the continuous model
    assert np.abs(ace().run(t, None, gray, t_end=3).output - fine).max() < 0.01


def test_same_seed_same_chip_same_result_and_runs_get_fresh_noise():
    P = values(noise(np.random.default_rng(1), (32, 32), 0.5))
    t = cnnum.library.get("EDGE")
    # v3: its 5 % per-cell mismatch moves EDGE's states between instances (v4's 0.25 %
    # leaves them on the rails)
    a, b, c = (backends.get("ace16k@3", seed=s) for s in (5, 5, 6))
    first = a.run(t, P).state
    assert np.array_equal(first, b.run(t, P).state)
    assert not np.array_equal(first, c.run(t, P).state)
    assert not np.array_equal(first, a.run(t, P).state)            # second run: new noise
    assert np.array_equal(a.chip_fields((8, 8))["a_gain"], b.chip_fields((8, 8))["a_gain"])


def test_mismatch_spread_matches_the_configured_sigma():
    sigma = 0.05
    chip = ace(seed=11, weight_mismatch=sigma)
    t = cnnum.Template(A=[[0, .5, 0], [.5, 1, .5], [0, .5, 0]], B=0.5, z=0, model="fsr")
    eff = chip.effective_coefficients(t, (128, 128))
    rel_a = eff["A"][[1, 3, 4, 5, 7]] / t.A.reshape(-1)[[1, 3, 4, 5, 7], None, None] - 1
    assert np.std(rel_a) == pytest.approx(sigma, rel=0.03)          # 82k samples
    # Through the dynamics: with A = 0 the state settles at B_eff * u.
    steady = chip.run(cnnum.Template(A=0, B=0.5, z=0, model="fsr"), np.ones((128, 128)), 0.0,
                      t_end=15).output
    rel_b = steady / 0.5 - 1
    assert abs(rel_b.mean()) < 0.002 and np.std(rel_b) == pytest.approx(sigma, rel=0.05)


def test_offsets_tau_spread_and_gradient():
    chip = ace(seed=2, bias_offset=0.02, tau_spread=0.1, gain_gradient=0.2)
    f = chip.chip_fields((128, 128))
    assert np.std(f["offset"]) == pytest.approx(0.02, rel=0.05)
    assert np.std(1 / f["inv_tau"]) == pytest.approx(0.1, rel=0.05)
    assert f["a_gain"][4, 0, 0] == pytest.approx(0.9) and f["a_gain"][4, -1, -1] == \
        pytest.approx(1.1)


def test_noise_amplitude_per_sqrt_tau():
    # dx = -x dt + s dW settles to variance s^2 / 2 (an Ornstein-Uhlenbeck process).
    s = 0.1
    x = ace(noise=s).run(cnnum.Template(A=0, B=0, z=0, model="fsr"), None, np.zeros((128, 128)),
                         t_end=6).output
    assert np.var(x) == pytest.approx(s**2 / 2 * (1 - np.exp(-12)), rel=0.05)


def _errors(chip, name, pictures):
    t = cnnum.library.get(name)
    ideal = cnnum.library.get(name).replace(model="fsr")
    return sum(int(np.count_nonzero((chip.run(t, P).output > 0)
                                    != (cnnum.apply(ideal, P) > 0))) for P in pictures)


def test_error_rate_grows_with_mismatch_and_noise():
    rng = np.random.default_rng(3)
    pictures = [values(noise(rng, (48, 48), 0.5)) for _ in range(2)]
    by_mismatch = [_errors(ace(seed=1, weight_mismatch=m), "CORNER", pictures)
                   for m in (0.0, 0.1, 0.3)]
    by_noise = [_errors(ace(seed=1, noise=s), "CORNER", pictures) for s in (0.0, 0.3, 1.0)]
    for errors in (by_mismatch, by_noise):
        assert errors[0] == 0 and errors[0] <= errors[1] < errors[2], errors


def test_marginal_hole_fails_under_noise_where_the_robust_one_does_not():
    rng = np.random.default_rng(1)
    pictures = [blobs(rng, (32, 32)) for _ in range(4)]
    chip = ace(seed=0, noise=0.01)

    def errors(centre):
        return sum(int(np.count_nonzero((chip.run(hole(centre), values(P)).output > 0)
                                        != ndimage.binary_fill_holes(P))) for P in pictures)

    assert errors(3) == 0
    assert errors(2) > 0
    quiet = ace(precision="float64")      # noise-free, HOLE with centre 2 still works
    assert sum(int(np.count_nonzero((quiet.run(hole(2), values(P)).output > 0)
                                    != ndimage.binary_fill_holes(P))) for P in pictures) == 0


def test_dac_and_adc_quantise_pictures_entering_and_leaving():
    chip = ace(dac_bits=8, adc_bits=4)
    p = np.arange(256.0).reshape(16, 16)
    picture = 1 - 2 * p / 255
    assert np.allclose(chip.io_in(picture + 0.001), picture)       # 8 bits: the PNG grid
    out = chip.run(cnnum.library.get("LOGNOT"), picture).output
    assert len(np.unique(out)) <= 16 and np.allclose(np.unique(out) * 7.5 % 1, 0.5, atol=1e-9)
    chip.auto_io = False                                            # the machine's mode
    assert len(np.unique(chip.run(cnnum.library.get("LOGNOT"), picture).output)) > 16


def test_lam_write_error_and_retention_decay():
    chip = ace(seed=3, lam_write_error=0.01, lam_decay_per_s=100.0, lam_droop_to=0.0)
    v = np.full((128, 128), 0.5)
    stored = chip.store(v, now=1.0)
    assert np.std(chip.recall(stored, now=1.0) - v) == pytest.approx(0.01, rel=0.05)
    assert chip.recall(stored, now=1.01).mean() == pytest.approx(0.5 * np.exp(-1), rel=0.01)
    again = ace(seed=3, lam_write_error=0.01).store(v, now=0.0)
    assert np.array_equal(again.values, stored.values)              # same chip, same writes


@pytest.mark.parametrize("source", ["generator", "counter"])
def test_lam_write_error_sources_have_the_same_statistics_and_freeze_per_instance(source):
    """Both write-error sources: sigma as asked, a fresh error per write, the same errors
    on the same chip instance, others on another; 'counter' is the counter-based noise of
    (instance key, write number, cell), exactly naive.written."""
    def chip(seed):
        return ace(seed=seed, lam_write_error=0.02, lam_write_noise=source)

    v = np.full((64, 64), 0.25)
    a = chip(5)
    first, second = a.store(v, 0.0).values, a.store(v, 0.0).values
    assert np.std(first - v) == pytest.approx(0.02, rel=0.05)
    assert abs(np.corrcoef((first - v).ravel(), (second - v).ravel())[0, 1]) < 0.05
    assert np.array_equal(chip(5).store(v, 0.0).values, first)
    assert not np.array_equal(chip(6).store(v, 0.0).values, first)
    if source == "counter":
        key = np.random.SeedSequence([5, 2]).generate_state(1, np.uint64)[0]
        assert second.tobytes() == naive.written(v.ravel(), 0.02, key, 1).reshape(v.shape) \
            .tobytes()


def test_the_v1_to_v3_write_errors_are_numpys_generator_per_write():
    """Profiles v1-v3 keep their recorded results: write k's error is numpy's normal
    generator seeded (seed, 2, k)."""
    a = backends.get("ace16k@3", seed=9, overrides={"analog.lam_write_error": 0.01})
    v = np.zeros((8, 8))
    a.store(v, 0.0)
    want = np.random.default_rng([9, 2, 1]).standard_normal(v.shape) * 0.01
    assert np.array_equal(a.store(v, 0.0).values, np.clip(want, -1, 1))


def test_coefficients_are_programmed_on_the_grid_and_range_is_enforced():
    chip = ace(coef_bits=8)                                         # range +-8: step 1/16
    t = chip.load(cnnum.library.get("DIFFUS"))
    assert t.A[0, 1] == 0.125 and t.A[0, 0] == 0.125                # 0.15 and 0.1
    big = cnnum.Template(A=1, B=[[0, 0, 0], [0, 9, 0], [0, 0, 0]], z=0, name="BIG")
    with pytest.raises(TemplateError, match=r"BIG.*B\[1\]\[1\]=9"):
        chip.run(big, np.ones((4, 4)))
    clamp = ace(on_coef_overflow="clamp")
    with pytest.warns(SaturationWarning, match=r"B\[1\]\[1\]=9"):
        assert clamp.load(big).B[1, 1] == 8


def test_chip_limits():
    chip = ace()
    with pytest.raises(InputError, match="128x128"):
        chip.run(cnnum.library.get("LOGNOT"), np.ones((129, 5)))
    with pytest.raises(TemplateError, match="periodic"), warnings.catch_warnings():
        chip.run(cnnum.library.get("LOGNOT").replace(boundary="periodic"), np.ones((5, 5)))
    r = chip.run(cnnum.library.get("LOGNOT"), np.ones((5, 5)), t_end=5)
    assert r.chip_time == pytest.approx(5 * 2e-8)


def test_lam_retention_is_numpys_exp_of_a_float_bit_for_bit():
    """The recorded walks were made with numpy's exp of a float; retention now calls the C
    library's exp (math.exp), which numpy's scalar exp calls on a numpy without AVX-512.
    Ages across a walk's range (0 to 30 s) at every profile's decay rates and others."""
    from cnnum.backends.analog import kept

    rng = np.random.default_rng(20261222)
    rates = [backends.get(f"ace16k@{v}").params["lam_decay_per_s"] for v in (1, 2, 3, 4)]
    for rate in rates + list(rng.uniform(0.0, 50.0, 20)):
        written = rng.uniform(0.0, 20.0, 5000)
        for w, now in zip(written, written + rng.uniform(-0.1, 10.0, 5000), strict=True):
            age = max(0.0, float(now) - float(w))          # the former formula's age
            assert kept(rate, float(w), float(now)) == float(np.exp(-rate * age))


@pytest.mark.parametrize("chip", ["ace16k@3", "ace16k@4"])
def test_remembered_template_coefficients_change_no_run(chip):
    """A template's per-cell coefficients are remembered where every application realises
    the same ones (no coef_error_load: v1-v3; AnalogBackend._template_part): a sequence of
    applications, templates repeated and interleaved, gives the states of a chip that
    remembers nothing, bit for bit, noise included; v4 (a fresh error per application)
    remembers nothing. What a run reads is left as it was (B and z are read-only; the
    kernel's arrays are not, so that it compiles once, and equal a fresh computation).
    """
    rng = np.random.default_rng(11)
    shape = (24, 20)
    u = rng.uniform(-1, 1, shape)
    edge, dense = cnnum.library.get("EDGE"), cnnum.Template(
        A=rng.uniform(-.3, .3, (3, 3)), B=rng.uniform(-.5, .5, (3, 3)), z=0.1, name="D")
    other_b = dense.replace(B=rng.uniform(-.5, .5, (3, 3)), name="D2")     # the same A
    other_z = dense.replace(z=-0.2, name="D3")
    order = [edge, dense, edge, dense, other_b, dense, other_z, edge, other_b]
    kept, forgetful = backends.get(chip, seed=3), backends.get(chip, seed=3)
    forgetful._parts_kept = Remembered(nbytes=0)      # keeps nothing
    for t in order:
        a = kept.run(t, u, u, t_end=1.0)
        b = forgetful.run(t, u, u, t_end=1.0)
        assert np.array_equal(a.state, b.state) and a.counters == b.counters
    assert not forgetful._parts_kept
    if chip == "ace16k@3":
        assert len(kept._parts_kept) == 4
        B, z, taps, coef, inv_tau, _ = kept._template_part(kept.load(dense), shape)
        assert not B.flags.writeable and not z.flags.writeable
        assert not np.shares_memory(B, dense.B)     # a copy, not the template's own B
        fresh = forgetful._template_part(forgetful.load(dense), shape)      # never written
        assert all(a.tobytes() == b.tobytes() for a, b in zip((B, z, taps, coef, inv_tau),
                                                              fresh[:5]))
    else:
        assert not kept._parts_kept


def test_remembered_tap_fields_are_the_fields_picked_and_multiplied():
    """The per-tap gains a run multiplies (AnalogBackend._tap_fields, remembered per shape
    and radius) are the chip's fields for those taps times the smooth field, and the
    offsets those taps' offsets, for both radii and a second shape."""
    chip = backends.get("ace16k@4", seed=5)
    for shape, r in (((16, 12), 1), ((16, 12), 0), ((7, 9), 1), ((16, 12), 1)):
        f = chip.chip_fields(shape)
        idx = chip._tap_index(r)
        got = chip._tap_fields(shape, r, f, idx)
        assert np.array_equal(got["a_gain"], f["a_gain"][idx] * f["field"])
        assert np.array_equal(got["b_gain"], f["b_gain"][idx] * f["field"])
        assert np.array_equal(got["a_offset"], f["a_offset"][idx])
        assert np.array_equal(got["b_offset"], f["b_offset"][idx])
        assert not got["a_gain"].flags.writeable


@pytest.mark.parametrize("chip", ["ace16k@3", "ace16k@4", "ace4k@4"])
def test_a_runs_coefficients_are_the_effective_coefficients_bit_for_bit(chip):
    """A run builds its per-cell A and its input term in one pass per tap
    (kernels.analog.realise_taps, add_input_term); they are the planes of
    effective_coefficients (numpy, an operation at a time) bit for bit, for dense and
    sparse templates, radius 0 and 1, a picture smaller than the array, a bias map, and
    the per-application errors of v4."""
    from cnnum.backends.chip import padded

    rng = np.random.default_rng(21)
    be = backends.get(chip, seed=4)
    full = be.resources.array_shape
    for trial in range(12):
        shape = full if trial % 3 == 0 else (int(rng.integers(3, full[0])),
                                             int(rng.integers(3, full[1])))
        A = rng.uniform(-1, 1, (3, 3)) * (rng.random((3, 3)) < 0.6)
        B = rng.uniform(-1, 1, (3, 3)) * (rng.random((3, 3)) < 0.5)
        if trial % 4 == 1:
            A, B = np.pad([[A[1, 1]]], 1), np.pad([[B[1, 1]]], 1)     # centre only
        z = rng.uniform(-.5, .5, shape) if trial % 5 == 2 else float(rng.uniform(-.5, .5))
        t = be.load(cnnum.Template(A=A, B=B, z=z, boundary="zero-flux", name="T"))
        u = rng.uniform(-1, 1, shape)
        eff = be.effective_coefficients(t, shape, application=be.runs)
        _, _, taps, coef, inv_tau, _ = be._template_part(t, shape)
        every, k = be.multiplier_offsets, 2 * t.radius + 1
        live = [i for i, v in enumerate(t.A.reshape(-1)) if v != 0 or every]
        assert [tuple(d) for d in taps] == [divmod(i, k) for i in live]
        assert coef.tobytes() == eff["A"][live].astype(be.dtype).tobytes()
        assert inv_tau.tobytes() == eff["inv_tau"].astype(be.dtype).tobytes()
        g = eff["z"].copy()
        upad = padded(u, t.radius, t.boundary, t.boundary.value)
        h, w = shape
        for i, (di, dj) in enumerate(np.ndindex(k, k)):
            if t.B[di, dj] != 0 or every:
                g += eff["B"][i] * upad[di:di + h, dj:dj + w]
        got = be._prepared(t, u, shape, 1.0, None, "euler")["g"]
        assert got.tobytes() == g.astype(be.dtype).tobytes()
        be.runs += 1                           # v4: the next application's errors


@pytest.mark.parametrize("with_offset", [False, True])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_coefficient_kernels_match_their_numpy_twins_bit_for_bit(with_offset, dtype):
    """kernels.analog.realise_taps and add_input_term against naive.realise_taps and
    naive.add_input_term on random fields (whole and cut-out views, as a picture smaller
    than the array reads them), taps and inputs."""
    from cnnum.kernels.analog import add_input_term, realise_taps

    rng = np.random.default_rng(8)
    for trial in range(20):
        h, w = (int(v) for v in rng.integers(2, 17, 2))
        k = 3 if trial % 3 else 1
        cut = trial % 2 == 1
        full = (k * k, h + 3 * cut, w + 2 * cut)
        gain = rng.normal(1, 0.1, full)[:, :h, :w]
        offset = rng.normal(0, 0.01, full)[:, :h, :w]
        values = rng.uniform(-2, 2, k * k)
        live = np.flatnonzero(rng.random(k * k) < 0.7).astype(np.int64)
        out = np.empty((live.size, h, w), dtype)
        realise_taps(out, values, gain, offset, live, with_offset)
        want = naive.realise_taps(values, gain, offset, live, with_offset, dtype)
        assert out.tobytes() == want.tobytes()
        upad = rng.uniform(-1, 1, (h + k - 1, w + k - 1))
        g0 = rng.uniform(-1, 1, (h, w))
        g = g0.copy()
        add_input_term(g, values, gain, offset, live, k, upad, with_offset)
        assert g.tobytes() == naive.add_input_term(g0, values, gain, offset, live, k, upad,
                                                   with_offset).tobytes()
