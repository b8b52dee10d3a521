"""A few recent results by key, the oldest dropped first: the one bounded memo that the
chips' remembered templates, coefficients and fields (and the kernels' template blocks)
share, instead of each writing its own eviction."""

from __future__ import annotations


class Remembered:
    """At most ``entries`` results and, where sizes are given, at most ``nbytes`` bytes of
    them; a result larger than ``nbytes`` alone is not kept. The oldest go first (by when
    they were put, not used: the memos hold a handful of templates a program cycles)."""

    def __init__(self, entries: int | None = None, nbytes: int | None = None):
        self.entries, self.nbytes = entries, nbytes
        self._kept: dict = {}          # key -> (result, size)

    def get(self, key):
        """The result kept for ``key``, or None."""
        hit = self._kept.get(key)
        return None if hit is None else hit[0]

    def put(self, key, result, size: int = 0):
        """Keep ``result`` for ``key`` (``size``: its bytes, counted against ``nbytes``),
        dropping the oldest results to make room; returns ``result``."""
        if (self.nbytes is not None and size > self.nbytes) or self.entries == 0:
            return result
        self._kept.pop(key, None)
        while self._kept and (
                (self.entries is not None and len(self._kept) >= self.entries)
                or (self.nbytes is not None and self.size + size > self.nbytes)):
            self._kept.pop(next(iter(self._kept)))
        self._kept[key] = (result, size)
        return result

    @property
    def size(self) -> int:
        return sum(size for _, size in self._kept.values())

    def __len__(self) -> int:
        return len(self._kept)
