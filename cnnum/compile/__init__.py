"""Compile hexapod controllers to CNN-UM programs.

    from cnnum.compile import compile_controller
    from cnnum.robot import load_controller_file
    c = compile_controller(load_controller_file("sim/evolved_v1.yaml"), "castle12")
    print(c.report()); open("hexapod.cnnasm", "w").write(c.source)

The program runs on :class:`cnnum.machine.Machine`; :mod:`cnnum.compile.brain` drives the
robot with it (``cnnum walk hexapod.cnnasm --chip C``).
"""

from .compiler import Compiled, CompileError, CompileWarning, compile_controller
from .harness import Harness

__all__ = ["CompileError", "CompileWarning", "Compiled", "Harness", "compile_controller"]
