"""One name grammar (cnnum.isa.names), shared by the assembler and the image loader."""

import dataclasses
import struct
import zlib

import pytest

from cnnum.errors import AssemblyError, ImageError
from cnnum.isa import assemble, load_image
from cnnum.isa.names import MAX_NAME, name_problem


def one_error(src):
    with pytest.raises(AssemblyError) as info:
        assemble(src, "t.cnnasm")
    (d,) = info.value.diagnostics
    return d


@pytest.mark.parametrize("src, line, col", [
    (".template .X\n A: 1\n.end\nHALT\n", 1, 11),
    (".network .n\n a: T\n.end\nHALT\n", 1, 10),
    (".port .p out picture\nHALT\n", 1, 7),
    (".equ .k 3\nHALT\n", 1, 6),
    (".template T\n A: 1\n.end\n.network n\n .a: T\n.end\nHALT\n", 5, 2),
])
def test_a_name_may_not_begin_with_a_dot(src, line, col):
    d = one_error(src)
    assert (d.line, d.col) == (line, col), d.render()
    assert "may not begin with '.'" in d.message


@pytest.mark.parametrize("name", ["port1", "PORT0", "lam3", "llm0", "s2", "r10", "auto"])
def test_names_that_read_as_operands_are_reserved(name):
    d = one_error(f".port {name} out picture\nHALT\n")
    assert (d.line, d.col) == (1, 7) and "reserved" in d.message and name in d.message
    d = one_error(f".template {name}\n A: 1\n.end\nHALT\n")
    assert "reserved" in d.message


def test_port_named_like_an_index_no_longer_redirects_output():
    # was: 'OUT port1' with a port *named* port1 declared first wrote to port0
    with pytest.raises(AssemblyError) as info:
        assemble(".array 2 2\n.port port1 out picture\n.port port0 out picture\n"
                 "MOVL lam0, 0\nOUT port1, lam0\nHALT\n")
    d = info.value.diagnostics[0]
    assert d.line == 2 and "reserved" in d.message
    program = assemble(".array 2 2\n.port a out picture\n.port b out picture\n"
                       "MOVL lam0, 0\nOUT port1, lam0\nHALT\n")
    assert program.code[-2] >> 48 & 0xFF == 1     # portN still means the N-th port


def test_names_longer_than_the_limit_are_refused():
    name = "N" * (MAX_NAME + 1)
    d = one_error(f".template {name}\n A: 1\n.end\nHALT\n")
    assert f"longer than {MAX_NAME}" in d.message


@pytest.mark.parametrize("name", [".X", "port1", "lam0", "a b", "9x"])
def test_loader_refuses_what_the_assembler_refuses(name):
    placeholder = "Q" * len(name)
    program = assemble(f".template {placeholder}\n A: 1\n.end\n.array 2 2\n"
                       f"LOADT s0, {placeholder}\nHALT\n")
    body = program.to_bytes(symbols=False)[:-4].replace(placeholder.encode(), name.encode())
    with pytest.raises(ImageError, match="template 0") as info:
        load_image(body + struct.pack("<I", zlib.crc32(body)))
    assert name_problem(name) in str(info.value)


def test_a_program_with_a_bad_name_cannot_be_written():
    program = assemble(".template T\n A: 1\n.end\n.array 2 2\nLOADT s0, T\nHALT\n")
    renamed = dataclasses.replace(program, templates=[program.templates[0].replace(name=".T")])
    with pytest.raises(ImageError, match="template 0.*may not begin with"):
        renamed.to_bytes()


def test_the_grammar_accepts_what_the_language_documents():
    for name in ("x", "_a", "EDGE", "cnn1", "a.b-c_d", "L5", "portx", "lamp", "s", "r2d2"):
        assert name_problem(name) is None, name
