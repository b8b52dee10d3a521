"""The float types a model may compute in, by the names profiles use (``dtype: float32``)."""

from __future__ import annotations

import numpy as np

DTYPES = {"float64": np.float64, "float32": np.float32}
