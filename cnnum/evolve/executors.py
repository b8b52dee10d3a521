"""Evolution's executors are the toolkit's own (:mod:`cnnum.parallel`); these names stay
importable from here for existing code."""

from ..parallel import DaskExecutor, PoolExecutor, make_executor
from ..parallel import InlineExecutor as SerialExecutor

__all__ = ["DaskExecutor", "PoolExecutor", "SerialExecutor", "make_executor"]
