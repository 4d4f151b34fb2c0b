"""The grid search with its blocks evaluated on a Dask client: results identical to ``run_grid``.

:func:`gsi_assess.search.grid.run_grid` enumerates the grid in blocks of flat (C-order) indices
and screens each block against the constraints. The screening of one block (:func:`screen_block`)
depends only on the per-threshold tables, never on another block, so blocks can be evaluated
anywhere and in any order; concatenating the kept schedules *in block order* gives exactly the
arrays the single-process loop builds, hence the same counts, the same best schedule (ties broken
by flat index) and the same Pareto front (a stable sort over the same order). :func:`reduce_block`
goes one step further and keeps, per block, only the schedules that can be the best or on the
front, so a block's answer is small whatever the grid's size.

A *block mapper* is the callable that does the evaluating::

    map_blocks(func, shared, spans) -> Iterable
        # yields func(*shared, np.arange(start, stop)) for each (start, stop) in spans, in that order

:func:`serial_map_blocks` is the in-process one; :class:`DaskBlockMapper` scatters ``shared`` (the
problem and its small tables) to every worker once and submits one task per span.
:func:`run_grid_distributed` is ``run_grid`` with a block mapper.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterator, Sequence

from ..search.common import SearchSetting
from ..search.grid import (
    ENUMERATION_BLOCK,
    GridParams,
    MapBlocks,
    _apply,
    block_spans,
    reduce_block,
    run_grid,
    screen_block,
    serial_map_blocks,
)
from ..search.outcome import GridSearchResult

__all__ = ["DaskBlockMapper", "MapBlocks", "block_spans", "default_block_size", "reduce_block",
           "run_grid_distributed", "screen_block", "serial_map_blocks"]

MIN_BLOCK = 1 << 14
"""Smallest block (task) the automatic block size makes: below it the per-task overhead dominates."""
BLOCKS_PER_WORKER = 4
"""Blocks per worker the automatic block size aims at (load balance against per-task overhead)."""


def default_block_size(total: int, workers: int) -> int:
    """About :data:`BLOCKS_PER_WORKER` blocks per worker, within [MIN_BLOCK, ENUMERATION_BLOCK]."""
    want = math.ceil(total / max(1, workers * BLOCKS_PER_WORKER))
    return int(min(ENUMERATION_BLOCK, max(MIN_BLOCK, want)))


class DaskBlockMapper:
    """A block mapper that runs the blocks on a Dask client.

    ``shared`` is scattered once to every worker (``broadcast=True``); each span is one task that
    refers to it. At most ``max_in_flight`` blocks are outstanding (default: two per worker plus
    two), so the client holds only a few blocks' results at a time; results are yielded in span
    order.
    """

    def __init__(self, client, *, max_in_flight: int | None = None) -> None:
        self.client = client
        self.max_in_flight = max_in_flight
        self.scatters = 0
        """How many times shared data was scattered (one per call)."""

    def workers(self) -> int:
        from .cluster import worker_count

        return max(1, worker_count(self.client))

    def block_size(self, total: int) -> int:
        """Schedules per block for a grid of ``total``: :func:`default_block_size` for the client's workers."""
        return default_block_size(total, self.workers())

    def __call__(self, func, shared: tuple, spans: Sequence[tuple[int, int]]) -> Iterator:
        spans = list(spans)
        if not spans:
            return
        [shared_future] = self.client.scatter([shared], broadcast=True, hash=False)
        self.scatters += 1
        window = self.max_in_flight or 2 * self.workers() + 2
        pending: deque = deque()
        todo = iter(spans)
        try:
            for start, stop in todo:
                pending.append(self.client.submit(_apply, func, shared_future, start, stop, pure=False))
                if len(pending) >= window:
                    break
            while pending:
                future = pending.popleft()
                result = future.result()
                future.release()
                for start, stop in todo:
                    pending.append(self.client.submit(_apply, func, shared_future, start, stop, pure=False))
                    break
                yield result
        finally:
            if pending:
                self.client.cancel(list(pending))
            shared_future.release()


def run_grid_distributed(setting: SearchSetting, params: GridParams, client=None, *, field: str = "search",
                         block_size: int | None = None, map_blocks: MapBlocks | None = None) -> GridSearchResult:
    """``run_grid`` with its blocks evaluated by ``map_blocks`` (default: a :class:`DaskBlockMapper`
    on ``client``; in process if neither is given). Same result as ``run_grid``, field for field."""
    if map_blocks is None:
        map_blocks = DaskBlockMapper(client) if client is not None else serial_map_blocks
    return run_grid(setting, params, field, map_blocks=map_blocks, block_size=block_size)
