"""YAML files are read with a bound on what aliases expand to: an alias bomb or a
recursive alias is refused at once with the file and line, never hangs or overflows."""

import time

import pytest

from cnnum import yamlio
from cnnum.errors import AssemblyError, CnnumError
from cnnum.isa import assemble


def bomb(levels=9) -> str:
    lines = ["a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


def test_an_alias_bomb_is_refused_quickly():
    start = time.perf_counter()
    with pytest.raises(CnnumError, match="aliases expand to more than") as info:
        yamlio.loads(bomb(), "bomb.yaml")
    assert time.perf_counter() - start < 2.0
    assert info.value.file == "bomb.yaml" and info.value.line is not None


def test_a_recursive_alias_is_refused():
    with pytest.raises(CnnumError, match="refers to itself") as info:
        yamlio.loads("x: &x [1, *x]\n", "rec.yaml")
    assert info.value.line == 1


def test_ordinary_aliases_still_work():
    doc = yamlio.loads("base: &b {A: 1, B: 2}\ncopy: *b\n", "ok.yaml")
    assert doc.data["copy"] == {"A": 1, "B": 2}


def test_a_library_alias_bomb_is_an_assembly_error_at_the_directive(tmp_path):
    (tmp_path / "bomb.yaml").write_text(bomb())
    src = tmp_path / "p.cnnasm"
    start = time.perf_counter()
    with pytest.raises(AssemblyError) as info:
        assemble('.library "bomb.yaml"\nHALT\n', str(src))
    assert time.perf_counter() - start < 2.0
    (d,) = info.value.diagnostics
    assert (d.line, d.col) == (1, 10) and "aliases expand" in d.message
