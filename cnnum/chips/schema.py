"""The chip-profile schema: every key a profile may hold, its type, range and default.

One table, used by the loader, by ``--set`` overrides and by ``cnnum chips --schema``.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, replace

BACKENDS = ("ideal", "fixed", "analog")
BOUNDARY_KINDS = ("fixed", "zero-flux", "periodic")


@dataclass(frozen=True)
class Field:
    kind: str                 # int, float, bool, text, choice, shape, range, kinds
    default: object = None
    lo: float | None = None
    hi: float | None = None
    choices: tuple = ()
    doc: str = ""
    required: bool = False
    nullable: bool = False    # None allowed (means 'unlimited' / 'off')
    lo_open: bool = False     # lo itself is excluded
    # what an exported program image records of it: "image" (every format), "manifest"
    # (only the JSON manifest, which describes the datapath), "" (how a chip runs a
    # program, not part of it); set below, with RECORDED
    recorded: str = ""


def _f(default, lo=None, hi=None, doc="", **kw):
    return Field("float", default, lo, hi, doc=doc, **kw)


def _i(default, lo=None, hi=None, doc="", **kw):
    return Field("int", default, lo, hi, doc=doc, **kw)


TOP_LEVEL = {
    "profile": Field("text", None, doc="the chip's name", required=True),
    "version": _i(None, 1, None, "profile version (a changed model is a new version)",
                  required=True),
    "backend": Field("choice", None, choices=BACKENDS, doc="backend kind", required=True),
    "description": Field("text", None, doc="one line about the chip", required=True),
    "notes": Field("text", None, doc="free text", nullable=True),
}

SCHEMA = {
    "resources": {
        "array": Field("shape", None, doc="[rows, cols] of the cell array; null: any size",
                       nullable=True),
        "lams": _i(64, 0, 4096, "local analog memories per cell"),
        "llms": _i(64, 0, 4096, "local logic memories per cell"),
        "template_slots": _i(64, 1, 65536, "templates held on chip at once"),
        "radius": _i(2, 1, 2, "largest neighbourhood radius"),
        "boundaries": Field("kinds", list(BOUNDARY_KINDS), choices=BOUNDARY_KINDS,
                            doc="supported boundary conditions"),
        "coef_range": Field("range", None, doc="[low, high] of template coefficients; "
                            "null: unlimited", nullable=True),
        "call_stack_depth": _i(64, 1, 65536, "CALL nesting the sequencer holds (return "
                               "addresses)"),
    },
    "timing": {
        "tau_s": _f(0.0, 0, None, "seconds per tau of analog transient"),
        "cell_step_s": _f(0.0, 0, None, "seconds per cell per iteration (emulated digital)"),
        "cell_step_bits": _i(None, 1, 64, "the state width cell_step_s holds at: a cell step "
                             "then costs cell_step_s x fixed.state_bits / cell_step_bits "
                             "(the datapath trades precision for speed); null: fixed",
                             nullable=True),
        "template_load_s": _f(0.0, 0, None, "seconds to load one template"),
        "logic_op_s": _f(0.0, 0, None, "seconds per logic operation over the array"),
        "logic_op_cell_s": _f(0.0, 0, None, "seconds per logic operation per cell of the "
                              "picture (added to logic_op_s)"),
        "io_bytes_per_s": _f(None, 0, None, "picture transfer rate; null: instantaneous",
                             nullable=True, lo_open=True),
        "io_bits": _i(8, 1, 32, "bits per transferred cell value"),
    },
    "ideal": {
        "dtype": Field("choice", "float64", choices=("float64", "float32"),
                       doc="float precision"),
        "network_method": Field("choice", "euler", choices=("euler", "rk4"),
                                doc="integrator of network runs (LOADN/NRUN): euler (v1) "
                                "or rk4 (v2: the continuous-time reference)"),
    },
    "fixed": {
        "state_bits": _i(12, 3, 16, "bits of a state (sign, one integer bit, fraction)"),
        "template_bits": _i(12, 2, 24, "bits of a folded template coefficient"),
        "template_frac": _i(9, 1, 23, "fraction bits of a folded coefficient"),
        "acc_bits": _i(32, 8, 62, "bits of the multiply-accumulate register (at the "
                       "state's plus the template's fraction bits; saturating, counted); "
                       "null: state_bits + template_bits, a product's width",
                       nullable=True),
        "rounding": Field("choice", "nearest", choices=("nearest", "truncate"),
                          doc="how the accumulator is shifted back to a state (and a "
                          "stored g to its width)"),
        "g_int_bits": _i(None, 0, 40, "integer bits (beside a sign and g_frac fraction "
                         "bits) of the stored constant term g = hB*u + hz, computed once per "
                         "run and streamed beside the state (saturating, counted); null: "
                         "kept whole (v1-v2)", nullable=True),
        "g_frac": _i(None, 0, 40, "fraction bits of the stored g; null: the state's "
                     "(state_bits - 2)", nullable=True),
        "h": _f(0.125, 0, 1, "Euler step in tau folded into the templates", lo_open=True),
        "strict": Field("bool", False, doc="any saturation is an error"),
        "on_coef_overflow": Field("choice", "error", choices=("error", "clamp"),
                                  doc="a coefficient outside the template range"),
    },
    "analog": {
        "substep": _f(0.05, 0, 0.5, "integration sub-step in tau", lo_open=True),
        "network_substep": _f(None, 0, 0.5, "continuous time: the sub-step of network runs "
                              "(closed-loop controllers) in tau; null: substep",
                              lo_open=True, nullable=True),
        "time": Field("choice", "program-step", choices=("program-step", "continuous"),
                      doc="program-step (v1): network runs step at the program's dt; "
                      "continuous: every transient and network run is integrated at "
                      "substep whatever dt the program writes (the dt is only a hint)"),
        "precision": Field("choice", "float32", choices=("float32", "float64"),
                           doc="arithmetic of the emulation"),
        "integrator": Field("choice", "folded", choices=("folded", "unfolded"),
                            doc="folded (v1-v2): dt/tau folded into the coefficients once "
                            "per run; unfolded: x + dt/tau*f, so an exact zero derivative "
                            "stays exact in float32 (the model's rounding is not the chip's)"),
        "coef_bits": _i(0, 0, 16, "bits of the programmable coefficient grid over "
                        "resources.coef_range; 0: continuous"),
        "on_coef_overflow": Field("choice", "error", choices=("error", "clamp"),
                                  doc="a coefficient outside resources.coef_range"),
        "weight_mismatch": _f(0.0, 0, 0.5, "relative sigma of each A, B coefficient per cell"),
        "bias_offset": _f(0.0, 0, 1, "absolute sigma of the bias per cell"),
        "tau_spread": _f(0.0, 0, 0.5, "relative sigma of the time constant per cell"),
        "gain_gradient": _f(0.0, -0.5, 0.5, "relative gain change from the top-left to the "
                            "bottom-right corner"),
        "noise": _f(0.0, 0, 1, "state noise per sqrt(tau)"),
        "dac_bits": _i(0, 0, 16, "bits of the input DAC; 0: exact"),
        "adc_bits": _i(0, 0, 16, "bits of the output ADC; 0: exact"),
        "lam_write_error": _f(0.0, 0, 1, "absolute sigma added when a LAM is written"),
        "lam_write_noise": Field("choice", "generator", choices=("generator", "counter"),
                                 doc="where a write's error comes from: generator (v1-v3): "
                                 "numpy's generator seeded per write; counter: the "
                                 "counter-based noise of (chip instance, write, cell), "
                                 "the same statistics, 12x cheaper for six cells "
                                 "(benchmarks/bench_lam_write.py)"),
        "noise_generator": Field("choice", "splitmix64", choices=("splitmix64", "hash32"),
                                 doc="the generator of a picture transient's state noise, "
                                 "counter-based per (run, step, cell): splitmix64 (every "
                                 "profile): four 16-bit fields of a 64-bit hash summed; "
                                 "hash32: four 8-bit fields of a 32-bit hash, the same "
                                 "variance, cheaper to vectorise (benchmarks/bench_targets.py); "
                                 "networks in continuous time keep their own"),
        "lam_decay_per_s": _f(0.0, 0, None, "relative decay rate of a stored LAM value"),
        "lam_droop_to": _f(0.0, -1, 1, "the level a stored LAM value leaks towards (0: v1-v3; "
                           "a rail, -1 or 1, where the storage node leaks to a supply)"),
        "multiplier_offset": _f(0.0, 0, 0.5, "absolute sigma of an additive offset of every "
                                "A and B multiplier of every cell, programmed zeros included"),
        "coef_error_chip": _f(0.0, 0, 0.5, "relative sigma of one error per template "
                              "coefficient (A tap, B tap, z) shared by all cells, frozen per "
                              "chip (shared DACs and bias lines)"),
        "coef_error_load": _f(0.0, 0, 0.5, "as coef_error_chip, drawn afresh for each "
                              "template application (run k: stream (seed, 3, k))"),
        "field_mismatch": _f(0.0, 0, 0.5, "relative sigma of a smooth random gain field "
                             "(spatially correlated mismatch) over the array"),
        "field_length": _f(8.0, 0, None, "correlation length of field_mismatch in cells (the "
                           "sigma of its Gaussian smoothing)", lo_open=True),
        "comparator_offset": _f(0.0, 0, 1, "absolute sigma per cell of the comparator "
                                "offset of binary read-out (the machine's THRESH, binary "
                                "error rates)"),
        "sat_spread": _f(0.0, 0, 0.5, "relative sigma of each cell's saturation level "
                         "(nominal 1; clipped to [0.5, 1.5])"),
        "sat_slope": _f(0.0, 0, 0.9, "soft saturation: beyond its saturation level a state "
                        "moves outwards at this fraction of its free rate (0: a hard clamp)"),
        "tau_loading": _f(0.0, 0, 1, "relative increase of a cell's time constant per unit "
                          "of the loaded template's sum |A| (the multipliers on the state "
                          "node)"),
    },
}

# What an image records: the chip's resources (checked when a program is assembled), the
# coefficient grids its templates are quantised to and the step; the JSON manifest also
# describes the fixed-point datapath. Everything else (noise, mismatch, timing, ...) is how
# a chip runs an image, so an export cannot honour a --set of it.
RECORDED = {**{("resources", k): "image" for k in SCHEMA["resources"]},
            ("ideal", "dtype"): "image",
            **{("fixed", k): "image" for k in ("template_bits", "template_frac", "h",
                                              "strict", "on_coef_overflow")},
            **{("fixed", k): "manifest" for k in ("state_bits", "acc_bits", "rounding",
                                                 "g_int_bits", "g_frac")},
            ("analog", "coef_bits"): "image", ("analog", "on_coef_overflow"): "image"}
for (_section, _key), _how in RECORDED.items():
    SCHEMA[_section][_key] = replace(SCHEMA[_section][_key], recorded=_how)

SECTIONS = tuple(SCHEMA)


def allowed(spec: Field) -> str:
    """What a field accepts, in words, for error messages and ``cnnum chips --schema``."""
    null = " or null" if spec.nullable else ""
    if spec.kind in ("int", "float"):
        word = "an integer" if spec.kind == "int" else "a number"
        lo = "" if spec.lo is None else f"{'>' if spec.lo_open else '>='} {spec.lo:g}"
        hi = "" if spec.hi is None else f"<= {spec.hi:g}"
        return f"{word}{' ' if lo or hi else ''}{' and '.join(x for x in (lo, hi) if x)}{null}"
    if spec.kind == "choice":
        return "one of " + ", ".join(spec.choices) + null
    if spec.kind == "kinds":
        return "a list drawn from " + ", ".join(spec.choices)
    return {"bool": "true or false", "text": "text", "shape": "[rows, cols] of positive "
            "integers", "range": "[low, high] of numbers"}[spec.kind] + null


def check_value(spec: Field, value):
    """The value, normalised, or ValueError saying what is allowed."""
    if value is None and (spec.nullable or spec.default is None and not spec.required):
        return None
    ok, norm = _KIND_CHECKS[spec.kind](spec, value)
    if not ok:
        hint = ""
        if spec.kind in ("int", "float") and isinstance(value, str) and _finite_text(value):
            hint = " (YAML reads 1e8 as text: write 1.0e+8)"
        raise ValueError(f"must be {allowed(spec)}, got {value!r}{hint}")
    return norm


def _finite_text(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def _number(spec, v):
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
        return False, None
    if spec.kind == "int" and not float(v).is_integer():
        return False, None
    if spec.lo is not None and (v < spec.lo or (spec.lo_open and v == spec.lo)):
        return False, None
    if spec.hi is not None and v > spec.hi:
        return False, None
    return True, int(v) if spec.kind == "int" else float(v)


def _shape(spec, v):
    if (isinstance(v, (list, tuple)) and len(v) == 2
            and all(isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in v)):
        return True, [int(v[0]), int(v[1])]
    return False, None


def _range(spec, v):
    if (isinstance(v, (list, tuple)) and len(v) == 2 and all(
            isinstance(n, numbers.Real) and not isinstance(n, bool) and not math.isnan(n)
            for n in v)):
        return True, [float(v[0]), float(v[1])]
    return False, None


def _kinds(spec, v):
    if isinstance(v, (list, tuple)) and v and all(k in spec.choices for k in v):
        return True, list(dict.fromkeys(v))
    return False, None


_KIND_CHECKS = {
    "int": _number,
    "float": _number,
    "bool": lambda spec, v: (isinstance(v, bool), v),
    "text": lambda spec, v: (isinstance(v, str) and bool(v.strip()), v.strip()
                             if isinstance(v, str) else v),
    "choice": lambda spec, v: (v in spec.choices, v),
    "shape": _shape,
    "range": _range,
    "kinds": _kinds,
}
