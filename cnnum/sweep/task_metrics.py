"""Task-level metrics: what a binary result means as objects, not only as cells.

A cell error rate hides what matters to a task: one flipped cell can start a wave that
recalls a whole object (FIGREC), or split one object in two. These compare a result with
its reference (the ideal model's output) as a picture of objects. Black (> 0) is the
foreground; objects are 8-connected black components, holes 4-connected white components
that do not touch the border (the complementary connectivity, so the two counts agree
with the picture's topology).

- ``components_error``: |objects(result) - objects(reference)|
- ``holes_error``: |holes(result) - holes(reference)|
- ``hausdorff``: the symmetric Hausdorff distance between the black sets, in cells
  (0 when both are empty, NaN when only one is)
- ``object_recall``: the fraction of reference objects that some result object matches
  (intersection over union >= 0.5; NaN without reference objects)
- ``false_objects``: the fraction of result objects that match no reference object (NaN
  without result objects)
"""

from __future__ import annotations

import math

import numpy as np

NAMES = ("components_error", "holes_error", "hausdorff", "object_recall", "false_objects")
MATCH_IOU = 0.5
_EIGHT = np.ones((3, 3), bool)


def objects(black: np.ndarray) -> tuple[np.ndarray, int]:
    """Labels (0 background, 1..n) and count of the 8-connected black components."""
    from scipy import ndimage

    return ndimage.label(black, structure=_EIGHT)


def holes(black: np.ndarray) -> int:
    """White 4-connected components that do not touch the border."""
    from scipy import ndimage

    labels, n = ndimage.label(~black)
    border = set(np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0],
                                           labels[:, -1]]))) - {0}
    return n - len(border)


def hausdorff(a: np.ndarray, b: np.ndarray) -> float:
    pa, pb = np.argwhere(a), np.argwhere(b)
    if len(pa) == 0 and len(pb) == 0:
        return 0.0
    if len(pa) == 0 or len(pb) == 0:
        return math.nan
    from scipy.spatial.distance import directed_hausdorff

    return float(max(directed_hausdorff(pa, pb)[0], directed_hausdorff(pb, pa)[0]))


def _matches(la, na, lb, nb) -> np.ndarray:
    """matched[i, j]: object i of a and object j of b overlap with IoU >= MATCH_IOU."""
    both = np.zeros((na + 1, nb + 1), np.int64)
    np.add.at(both, (la.ravel(), lb.ravel()), 1)
    size_a, size_b = both.sum(axis=1), both.sum(axis=0)
    inter = both[1:, 1:]
    union = size_a[1:, None] + size_b[None, 1:] - inter
    return inter >= MATCH_IOU * np.maximum(union, 1)


def task_metrics(result: np.ndarray, reference: np.ndarray) -> dict:
    """The metrics of the module doc for a result against its reference."""
    a, b = np.asarray(result) > 0, np.asarray(reference) > 0
    la, na = objects(a)
    lb, nb = objects(b)
    matched = _matches(la, na, lb, nb)
    return {"components_error": float(abs(na - nb)),
            "holes_error": float(abs(holes(a) - holes(b))),
            "hausdorff": hausdorff(a, b),
            "object_recall": float(matched.any(axis=0).mean()) if nb else math.nan,
            "false_objects": float((~matched.any(axis=1)).mean()) if na else math.nan}
