"""cnnum compile CONTROLLER.yaml --chip C -o hexapod.cnnasm [--boundary B] [--clamp]"""

from __future__ import annotations

import warnings


def register(sub) -> None:
    from .chipargs import add_chip_arguments

    p = sub.add_parser("compile", help="compile a hexapod controller to a CNN-UM program",
                       description="Turn a controller file into an ordinary .cnnasm program "
                       "for a chip, checking the chip's constraints, and print what changed "
                       "and the quantisation error of every coefficient.")
    p.add_argument("controller", help="controller YAML (e.g. sim/evolved_v1.yaml)")
    add_chip_arguments(p)
    p.add_argument("-o", "--output", required=True, metavar="PROG.cnnasm",
                   help="program source to write (.cnnasm; .cnnb writes the image)")
    add_compile_options(p)
    p.add_argument("--quiet", action="store_true", help="print only the summary")
    p.set_defaults(func=run)


def add_compile_options(p) -> None:
    """The options of compiling a controller (also taken by 'cnnum export CONTROLLER')."""
    p.add_argument("--boundary", default=None, metavar="B",
                   help="replace a boundary the chip lacks (zero-flux or 'fixed V'); "
                   "changes the dynamics, with a warning (default: none, refuse)")
    p.add_argument("--clamp", action="store_true",
                   help="clamp coefficients outside the chip's range or template bits "
                   "(with a warning) instead of stopping")


def compile_file(path, chip, args):
    """Compile the controller file ``path`` for ``chip`` with the options of ``args``; the
    warnings are printed, the Compiled returned (its report not yet printed)."""
    from pathlib import Path

    from ..compile import CompileWarning, compile_controller
    from ..robot import load_controller_file

    cfile = load_controller_file(path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", CompileWarning)
        c = compile_controller(cfile, chip, boundary=args.boundary, clamp=args.clamp,
                               source_name=Path(path).name)
    for w in caught:
        print(f"warning: {w.message}")
    return c


def run(args) -> int:

    from .. import backends
    from ..fileio import check_output_file, write_atomic

    out = check_output_file(args.output, "--output")
    chip = backends.get(args.chip, overrides=args.chip_set or None)
    c = compile_file(args.controller, chip, args)
    write_atomic(out, c.program.to_bytes() if out.suffix == ".cnnb" else c.source)
    report = c.report()
    print(report.splitlines()[0] if args.quiet else report)
    print(f"wrote {out}")
    return 0
