"""Non-dominated sets."""

from __future__ import annotations

import numpy as np


def pareto_indices(cost: np.ndarray, benefit: np.ndarray) -> np.ndarray:
    """Indices of the points no other point beats on both (lower cost, higher benefit), by rising cost.

    Ties in cost keep the highest benefit; exact duplicates keep the first. One sort and a running
    maximum: a point is on the front when its benefit beats every cheaper point's.
    """
    cost = np.asarray(cost, dtype=float)
    benefit = np.asarray(benefit, dtype=float)
    if len(cost) == 0:
        return np.zeros(0, dtype=np.int64)
    order = np.argsort(cost, kind="stable")
    if np.any(cost[order][1:] == cost[order][:-1]):  # equal costs: highest benefit first, then the lower index
        order = np.lexsort((-benefit, cost))
    ranked = benefit[order]
    best_before = np.fmax.accumulate(np.r_[-np.inf, ranked[:-1]])
    return order[ranked > best_before].astype(np.int64)
