"""Output paths and all-or-nothing writes."""

from __future__ import annotations

import pytest

from cnnum.errors import InputError
from cnnum.fileio import check_resume, replacing, write_atomic


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "out.yaml"
    write_atomic(path, "old\n")
    with pytest.raises(RuntimeError):
        with replacing(path) as tmp:
            tmp.write_text("half")
            raise RuntimeError("stopped mid-write")
    assert path.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == ["out.yaml"]
    write_atomic(path, b"new")
    assert path.read_bytes() == b"new" and len(list(tmp_path.iterdir())) == 1


def test_the_temporary_keeps_the_suffix_for_writers_that_read_it(tmp_path):
    with replacing(tmp_path / "plot.png") as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path
        tmp.write_bytes(b"x")
    assert (tmp_path / "plot.png").read_bytes() == b"x"


def test_resume_needs_a_run_and_a_run_needs_resume(tmp_path):
    with pytest.raises(InputError, match="nothing to resume"):
        check_resume(tmp_path / "missing", "checkpoint.json", resume=True)
    assert not (tmp_path / "missing").exists()
    with pytest.raises(InputError, match="nothing to resume"):
        check_resume(tmp_path, "checkpoint.json", resume=True)
    (tmp_path / "checkpoint.json").write_text("{}")
    with pytest.raises(InputError, match="--resume"):
        check_resume(tmp_path, "checkpoint.json", resume=False)
    assert check_resume(tmp_path, "checkpoint.json", resume=True) == tmp_path
    assert check_resume(tmp_path / "new", "checkpoint.json", resume=False) == tmp_path / "new"
