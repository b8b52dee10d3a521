"""``cnnum export CONTROLLER.yaml --chip castle12 --format verilog -o DIR`` (the part of
``cnnum export`` that takes a controller file; docs/verilog.md)."""

from __future__ import annotations

from pathlib import Path

from ...errors import ExportError
from . import export_controller, tools


def is_controller(path) -> bool:
    return Path(path).suffix.lower() in (".yaml", ".yml")


def add_arguments(p) -> None:
    from ... import argtypes

    g = p.add_argument_group("verilog export of a controller (PROGRAM = CONTROLLER.yaml)")
    g.add_argument("--seconds", type=argtypes.positive, default=None,
                   help="length of the closed-loop walk that records the bench's vectors "
                   "(default: the file's simulation.seconds)")
    g.add_argument("--random-ticks", type=argtypes.non_negative, default=0, metavar="N",
                   help="record N ticks of random sensor codes instead of a walk (no "
                   "PyBullet; default: 0, a walk)")
    g.add_argument("--arch", choices=("parallel", "serial"), default="parallel",
                   help="parallel: one Euler step of every cell per clock; serial: one "
                   "multiply-accumulate per clock (18 per cell), far smaller")
    g.add_argument("--check", action="store_true", help="run the bench with Icarus Verilog "
                   "(iverilog, vvp) and fail unless every tick matches bit for bit")
    g.add_argument("--yosys", action="store_true", help="print Yosys's resource estimate "
                   "(generic cells; iCE40 LUTs, flip-flops, carries, DSPs)")
    g.add_argument("--dsp", action="store_true", help="with --yosys: map multipliers to "
                   "iCE40 SB_MAC16 DSPs (synth_ice40 -dsp, UltraPlus parts)")


# Options of a controller's Verilog export, and the value that means "not given".
_CONTROLLER_ONLY = {"seconds": None, "random_ticks": 0, "arch": "parallel", "check": False,
                    "yosys": False, "dsp": False}


def check_arguments(args) -> None:
    """Options that would be ignored are refused: they say the user meant something else."""
    if not is_controller(args.program):
        for dest, unset in _CONTROLLER_ONLY.items():
            if getattr(args, dest) != unset:
                raise ExportError("applies only to the verilog export of a controller "
                                  "(PROGRAM = CONTROLLER.yaml)",
                                  field="--" + dest.replace("_", "-"))
    if args.dsp and not args.yosys:
        raise ExportError("needs --yosys (it chooses how Yosys maps multipliers)",
                          field="--dsp")
    if args.random_ticks and args.seconds is not None:
        raise ExportError("--seconds sets a walk, --random-ticks replaces the walk: give one",
                          field="--seconds")


def main(args, backend) -> int:
    from .. import get

    if get(args.format).NAME != "verilog":
        raise ExportError(f"a controller file exports as --format verilog only, not "
                          f"{args.format!r}", field="format")
    name = args.name or "cnnum_ctrl"
    written, design, vectors = export_controller(
        args.program, backend, args.output, seconds=args.seconds,
        random_ticks=args.random_ticks, name=name, arch=args.arch)
    folder = written[0].parent
    how = (f"{len(vectors.sensors)} ticks of random sensor codes" if args.random_ticks > 0
           else f"{len(vectors.sensors)} ticks of a walk"
           + (f" ({vectors.distance:.3f} m)" if vectors.distance is not None
              else f" ({vectors.reason})"))
    print(f"{folder}: verilog ({args.arch}), {design.name} ({len(design.layers)} layers x "
          f"{design.n_cells} cells, {design.steps} steps per tick, chip {design.chip}), "
          f"bench vectors: {how}")
    if args.check:
        _need("iverilog")
        print(f"iverilog: {tools.simulate(folder, design.name)}")
    if args.yosys:
        _need("yosys")
        for line in tools.synthesize(folder, design.name, dsp=args.dsp).lines():
            print(f"yosys: {line}")
    return 0


def _need(tool: str) -> None:
    if not tools.available(tool):
        raise ExportError(f"{tool} is not installed (apt-get install "
                          f"{'iverilog' if tool == 'iverilog' else tool})")
