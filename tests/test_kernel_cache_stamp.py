"""Stale compiled kernels: numba checks a cached function against its own file only, so
cnnum.kernels.config.clear_stale_caches drops the cache when any kernel source changes."""

from __future__ import annotations

from pathlib import Path

from cnnum.kernels.config import clear_stale_caches


def _tree(tmp_path):
    src, cache = tmp_path / "kernels", tmp_path / "kernels" / "__pycache__"
    cache.mkdir(parents=True)
    (src / "a.py").write_text("def f(): return 1\n")
    (src / "b.py").write_text("def g(): return 2\n")
    return src, cache


def _cached(cache, *names):
    for name in names:
        (cache / name).write_bytes(b"machine code")


def test_a_changed_callee_drops_every_cached_kernel(tmp_path):
    src, cache = _tree(tmp_path)
    _cached(cache, "a.f-1.py311.nbi", "a.f-1.py311.1.nbc", "b.cpython-311.pyc")
    assert clear_stale_caches(src, cache)              # no stamp yet: cleared, stamped
    assert sorted(p.name for p in cache.iterdir()) == ["b.cpython-311.pyc",
                                                       "cnnum-sources.lock",
                                                       "cnnum-sources.sha256"]
    _cached(cache, "a.f-1.py311.nbi", "a.f-1.py311.1.nbc")
    assert not clear_stale_caches(src, cache)          # same sources: kept
    assert (cache / "a.f-1.py311.nbi").exists()
    (src / "b.py").write_text("def g(): return 3\n")   # only the callee's file changed
    assert clear_stale_caches(src, cache)
    assert not (cache / "a.f-1.py311.nbi").exists() and not (cache / "a.f-1.py311.1.nbc").exists()
    assert (cache / "b.cpython-311.pyc").exists()      # Python's own files stay
    assert not clear_stale_caches(src, cache)


def test_a_new_cache_is_stamped_and_nothing_to_clear(tmp_path):
    src, _ = _tree(tmp_path)
    fresh = tmp_path / "elsewhere" / "cache"
    assert not clear_stale_caches(src, fresh)          # nothing there: nothing cleared
    assert (fresh / "cnnum-sources.sha256").exists()
    _cached(fresh, "a.f-1.py311.nbi")                  # what this process then saves
    assert not clear_stale_caches(src, fresh)          # a second process keeps it
    assert (fresh / "a.f-1.py311.nbi").exists()


def test_a_renamed_source_counts_as_a_change(tmp_path):
    src, cache = _tree(tmp_path)
    clear_stale_caches(src, cache)
    _cached(cache, "a.f-1.py311.nbi")
    (src / "b.py").rename(src / "c.py")
    assert clear_stale_caches(src, cache)
    assert not (cache / "a.f-1.py311.nbi").exists()


def test_a_cache_it_cannot_write_is_left_alone(tmp_path):
    src, _ = _tree(tmp_path)
    blocked = tmp_path / "not-a-folder"
    blocked.write_text("a file where the cache folder would be")
    assert not clear_stale_caches(src, blocked)
    assert blocked.read_text().startswith("a file")


def test_the_cache_is_found_where_numba_keeps_it(tmp_path, monkeypatch):
    """Beside the sources by default; under NUMBA_CACHE_DIR (numba's own sub-path) where
    the user set one: the folder numba's locator for a kernel file names."""
    from numba.core import caching
    from numba.core import config as numba_config

    from cnnum.kernels import config, padding

    here = Path(config.__file__).parent
    assert config.kernel_cache_dir(here) == here / "__pycache__"
    monkeypatch.setattr(numba_config, "CACHE_DIR", str(tmp_path))
    locator = caching.UserProvidedCacheLocator.from_function(padding.copy2d.py_func,
                                                             padding.__file__)
    assert config.kernel_cache_dir(here) == Path(locator.get_cache_path())
