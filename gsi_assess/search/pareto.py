"""Non-dominated sets."""

from __future__ import annotations

import numpy as np


def pareto_indices(cost: np.ndarray, benefit: np.ndarray) -> np.ndarray:
    """Indices of the points no other point beats on both (lower cost, higher benefit), by rising cost.

    Ties in cost keep the highest benefit; exact duplicates keep the first.
    """
    cost = np.asarray(cost, dtype=float)
    benefit = np.asarray(benefit, dtype=float)
    order = np.lexsort((-benefit, cost))
    keep = []
    best = -np.inf
    for i in order:
        if benefit[i] > best:
            keep.append(i)
            best = benefit[i]
    return np.asarray(keep, dtype=np.int64)
