"""The CNN-UM instruction set and its toolchain.

The instruction set is data (``isa/instructions.yaml``), loaded and validated by
:mod:`cnnum.isa.table`; what its operand kinds and costs mean is defined once, in
:mod:`.operands` and :mod:`.costs`. The assembler is a lexer (:mod:`.lexer`), a parser
(:mod:`.parser`) and an encoder (:mod:`.encoder`); :mod:`.image` reads and writes binary
program images, :mod:`.disasm` turns an image back into source.

    >>> from cnnum import isa
    >>> program = isa.assemble(source_text, file="prog.cnnasm", chip="ideal")
    >>> blob = program.to_bytes()
    >>> isa.load_image(blob) == program
    >>> print(isa.disassemble(program))
"""

from .assembler import assemble, assemble_file
from .disasm import disassemble
from .image import Program, load_image, read_image
from .table import instruction_set

__all__ = ["Program", "assemble", "assemble_file", "disassemble", "instruction_set",
           "load_image", "read_image"]
