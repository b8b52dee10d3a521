"""The bounded memo the chips and kernels share (cnnum.remembered.Remembered)."""

from __future__ import annotations

from cnnum.remembered import Remembered


def test_the_oldest_go_first_when_entries_are_full():
    kept = Remembered(entries=3)
    for k in "abcd":
        assert kept.put(k, k.upper()) == k.upper()
    assert len(kept) == 3 and kept.get("a") is None
    assert [kept.get(k) for k in "bcd"] == ["B", "C", "D"]
    kept.put("b", "B2")                       # a key put again counts as new
    kept.put("e", "E")
    assert kept.get("c") is None and kept.get("b") == "B2" and kept.get("e") == "E"


def test_bytes_bound_what_is_kept_and_an_oversized_result_is_not():
    kept = Remembered(nbytes=100)
    kept.put("a", 1, 40)
    kept.put("b", 2, 40)
    kept.put("c", 3, 30)                      # 110 > 100: "a" goes
    assert kept.get("a") is None and kept.get("b") == 2 and kept.size == 70
    assert kept.put("huge", 4, 101) == 4 and kept.get("huge") is None and len(kept) == 2
    empty = Remembered(nbytes=0)
    assert empty.put("x", 1, 1) == 1 and len(empty) == 0 and empty.get("x") is None
    none = Remembered(entries=0)
    none.put("x", 1)
    assert len(none) == 0 and none.get("x") is None
