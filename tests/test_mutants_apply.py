"""The planted bugs of benchmarks/mutations.py still fit the code: each mutant's line occurs
exactly once in its file and the tests named to catch it exist. (The script itself plants
them and runs those tests, minutes each, outside CI; a mutant whose line was rewritten
would otherwise show up only there, as "not applied".)"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("cnnum_benchmark_mutations",
                                               ROOT / "benchmarks" / "mutations.py")
mutations = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = mutations          # (its dataclass looks its module up there)
_spec.loader.exec_module(mutations)


@pytest.mark.parametrize("mutant", mutations.MUTANTS, ids=lambda m: m.name)
def test_each_mutant_applies_once_and_names_existing_tests(mutant):
    text = (ROOT / mutant.file).read_text()
    assert text.count(mutant.old) == 1, f"{mutant.name}: update its line in {mutant.file}"
    assert mutant.new != mutant.old
    for arg in mutant.tests:
        assert (ROOT / arg.split("::")[0]).exists(), arg


def test_mutant_names_are_unique():
    names = [m.name for m in mutations.MUTANTS]
    assert len(names) == len(set(names))
