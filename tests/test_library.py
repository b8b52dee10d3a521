"""The template library: lookup, user files, and errors that name file, line and field."""

from __future__ import annotations

import textwrap

import pytest

import cnnum
from cnnum import library
from cnnum.errors import LibraryError


@pytest.fixture(autouse=True)
def _isolated_library(restore_library):
    yield


REQUIRED = {"EDGE", "CORNER", "HOLE", "SHADOW", "CCD", "FIGREC", "LOGAND", "LOGOR", "LOGNOT",
            "LOGDIF", "THRESHOLD", "EROSION", "DILATION", "FIGDEL", "FIGEXTR", "PEELHOR",
            "SHIFTE", "SHIFTN", "AVERAGE", "DIFFUS", "CONCCONT", "SMKILLER", "HLF3", "CONNECTI"}


def test_reference_templates_are_all_there_with_documentation():
    assert REQUIRED <= set(library.names())
    for name in library.names():
        t = library.get(name)
        assert t.description and t.source and t.u
        assert t.time.for_shape((10, 10)) > 0


def test_lookup_is_case_insensitive_with_suggestions():
    assert library.get("edge") is library.get("EDGE") is library.get(" Edge ")
    with pytest.raises(LibraryError, match="did you mean 'HOLE'"):
        library.get("HOLEE")
    with pytest.raises(LibraryError, match="unknown template 'qqqq'$"):
        library.get("qqqq")


def test_values_match_reference_table():
    hole = library.get("HOLE")
    assert hole.A.tolist() == [[0, 1, 0], [1, 3, 1], [0, 1, 0]] and hole.B[1, 1] == 4
    assert hole.z == -1 and str(hole.boundary) == "fixed -1" and hole.x0 == 1.0
    shifte = library.get("SHIFTE")
    assert shifte.B[1, 0] == 1 and shifte.B.sum() == 1
    assert library.get("SHIFTN").B[2, 1] == 1


def write(tmp_path, text, name="mine.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


GOOD = """\
    version: 1
    templates:
      MYBLUR:
        description: a user's own template
        A: [[0, 0.1, 0], [0.1, 0.5, 0.1], [0, 0.1, 0]]
        z: 0
        boundary: zero-flux
        model: cy
        u: none
        x0: "given: a gray picture"
        time: 2
        source: tests
    """


def test_user_library_file(tmp_path):
    names = library.add_file(write(tmp_path, GOOD))
    assert names == ["MYBLUR"]
    t = library.get("myblur")
    assert t.x0 is None and t.x0_expects == "a gray picture"
    assert library.origin("MYBLUR") == tmp_path / "mine.yaml"


@pytest.mark.parametrize("change,line,message", [
    (("A: [[0, 0.1, 0], [0.1, 0.5, 0.1], [0, 0.1, 0]]", "A: [[1, 2], [3, 4]]"), 5, "square matrix"),
    (("z: 0", "z: .nan"), 6, "NaN"),
    (("boundary: zero-flux", "boundary: mirror"), 7, "unknown boundary"),
    (("model: cy", "modle: cy"), 8, "unknown key 'modle'; did you mean 'model'"),
    (("time: 2", "time: -2"), 11, "positive"),
    (("version: 1", "version: 7"), 1, "version must be 1"),
    (("version: 1", "version: 1\n    foo: 2"), 2, "unknown key 'foo'"),
    (("source: tests", "source: [a"), None, "not valid YAML"),
])
def test_bad_library_files_name_file_line_and_field(tmp_path, change, line, message):
    path = write(tmp_path, GOOD.replace(*change), "bad.yaml")
    with pytest.raises(LibraryError) as exc:
        library.add_file(path)
    text = str(exc.value)
    assert message in text
    assert text.startswith(str(path))
    if line is not None:
        assert exc.value.line == line, text


def test_duplicate_keys_and_clashing_names_are_errors(tmp_path):
    dup = GOOD.replace("time: 2", "time: 2\n        time: 3")
    with pytest.raises(LibraryError, match="duplicate key 'time'"):
        library.add_file(write(tmp_path, dup, "dup.yaml"))
    clash = GOOD.replace("MYBLUR", "Edge")
    with pytest.raises(LibraryError, match="already defined"):
        library.add_file(write(tmp_path, clash, "clash.yaml"))


def test_template_passes_through_get():
    t = cnnum.Template(A=1)
    assert library.get(t) is t
