"""The ``grid`` strategy: the study's exhaustive search, and the exact optimum of a fine grid.

Candidate upshift points per gear are the baseline's, moved in ``step_rpm``
steps of engine speed from ``below_rpm`` under to ``above_rpm`` over it (the
study: 50 rpm, 500 below, 200 above). The steps are in the engine speed of
the gear shifted *into*, i.e. of the post-upshift engine speed the study's
drivability constraint is written in: that is what reproduces the study's
OPT (Table 8: 68.5 → 48.1 km/h into 5th is 490 rpm of 5th-gear engine speed
for the Berlingo, 610 rpm of 4th).
Every combination is evaluated from per-threshold tables
(:class:`~gsi_assess.search.problem.ThresholdProblem`): the constraints are
counted from tallies of the tables' combinations (:func:`screen_block`) and
only the schedules that meet them are summed, a lookup and an addition each. The fine grid (``fine_step_kmh``) is far too large to
enumerate; because fuel is a sum of per-threshold terms and the only
coupling is between neighbouring thresholds (rising speeds), its optimum is
found exactly by dynamic programming along the gear chain.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, model_validator

from ..contract import SearchParams
from ..errors import UserError
from ..params import Name
from ..workload import WorkItem, count
from ..units import KMH_PER_M_S
from .common import RISING_TOLERANCE_M_S, SearchSetting, found, simulate_thresholds
from .outcome import FineGridResult, GridSearchResult
from .pareto import pareto_indices

ENUMERATION_BLOCK = 1 << 20
"""Schedules evaluated per block; bounds memory for grids of any size."""

INFEASIBLE_PENALTY_KG = 1.0e3
"""Cost of one infeasible interval in the fine-grid optimisation: far above any fuel difference."""

DRIVABILITY_METRIC = ("mean torque reserve [N·m] over the intervals under positive traction (higher is more "
                      "drivable); it decomposes per threshold like fuel, so it is exact on every schedule")


class GridParams(SearchParams):
    """Exhaustive search over discretised upshift points."""

    strategy: Literal["grid"] = "grid"
    cycle: str | None = Field(None, description="Cycle to search on (default: the dossier's first).")
    center_kmh: list[Annotated[float, Field(gt=0)]] | None = Field(None, description="Upshift speeds into gears 2…G the grid is centred "
                                                             "on [km/h]; default: the baseline's first observed "
                                                             "upshift speeds.")
    step_rpm: float = Field(50.0, gt=0, description="Step of the upshift points in post-upshift engine speed "
                                                   "[rpm] (study: 50).")
    above_rpm: float = Field(200.0, ge=0, description="Range above the centre [rpm] (study: 200).")
    below_rpm: float = Field(500.0, ge=0, description="Range below the centre [rpm] (study: 500).")
    hysteresis_kmh: float = Field(0.5, ge=0, description="Downshift below upshift speed minus this [km/h].")
    fine_step_kmh: float | None = Field(0.1, gt=0, description="Step of the fine grid whose exact optimum is "
                                                               "also found [km/h]; null to skip.")
    chosen_name: Name = Field("OPT", description="Name under which the chosen schedule is "
                                                              "simulated and reported beside the others.")

    @model_validator(mode="after")
    def _range(self):
        if self.above_rpm + self.below_rpm == 0:
            raise ValueError("the search range is empty: above_rpm and below_rpm are both 0")
        if self.above_rpm + self.below_rpm < self.step_rpm:
            raise ValueError(f"the range (above_rpm + below_rpm = {self.above_rpm + self.below_rpm:g} rpm) is "
                             f"smaller than one step_rpm ({self.step_rpm:g} rpm)")
        return self

    def estimated_work(self, setting) -> list[WorkItem]:
        """Coarse-grid schedules (candidates per gear to the power of the switches), candidate speeds of
        the coarse and fine grids (one pass over the cycle each) and the neighbouring-pair reserve tables."""
        switches = setting.gear_count - 1
        per_gear = float(np.floor((self.below_rpm + self.above_rpm) / self.step_rpm + 1e-9) + 1)
        schedules = per_gear ** switches if per_gear < 1e300 ** (1 / max(switches, 1)) else float("inf")
        fine = 0.0
        if self.fine_step_kmh:
            span_rpm = self.below_rpm + self.above_rpm
            fine = sum(span_rpm / setting.rpm_per_kmh[k + 1] / self.fine_step_kmh + 2 for k in range(switches))
        where = setting.field
        return [
            WorkItem("grid_schedules", schedules,
                     f"{count(per_gear)} candidates per gear ^ {switches} gear switches", field=f"{where}.step_rpm"),
            WorkItem("grid_thresholds", per_gear * switches + fine,
                     f"{count(per_gear * switches)} coarse + {count(fine)} fine-grid candidate speeds",
                     field=f"{where}.fine_step_kmh" if fine > per_gear * switches else f"{where}.step_rpm"),
            WorkItem("evaluation_samples", min(per_gear, 1e100) ** 2 * max(switches - 1, 0) * setting.intervals,
                     f"{count(per_gear)}² candidate pairs × {max(switches - 1, 0)} gears × "
                     f"{count(setting.intervals)} intervals", field=f"{where}.step_rpm"),
        ]

    def proposed_names(self) -> list[str]:
        return [self.chosen_name]


def grid_candidates(setting: SearchSetting, params: GridParams, center_kmh: list[float]) -> list[np.ndarray]:
    """Candidate upshift speeds [m/s] per gear switch."""
    offsets = np.arange(-params.below_rpm, params.above_rpm + 1e-9, params.step_rpm)
    out = []
    for k, center in enumerate(center_kmh):
        speeds = center / KMH_PER_M_S + offsets / setting.rpm_per_m_s(k + 2)
        out.append(speeds[speeds > 0])
    return out


def _center(setting: SearchSetting, params: GridParams, field: str) -> tuple[list[float], str]:
    gears = setting.vehicle.gear_count
    if params.center_kmh is not None:
        if len(params.center_kmh) != gears - 1:
            raise UserError(f"center_kmh needs {gears - 1} upshift speeds (gears 2…{gears}), got "
                            f"{len(params.center_kmh)}", field=f"{field}.center_kmh")
        return list(params.center_kmh), "given in the dossier (center_kmh)"
    base = setting.baseline_upshift_kmh
    if base is None or len(base) != gears - 1 or any(v is None for v in base):
        raise UserError("the baseline does not upshift into every gear on this cycle, so the grid has no centre",
                        field=f"{field}.center_kmh", hint="give center_kmh: upshift speeds into gears 2…G")
    return list(base), "the baseline's first observed upshift speed into each gear"


def reserve_pair_tables(problem, candidates: list[np.ndarray]) -> list[np.ndarray]:
    """Minimum torque reserve of each gear for every pair of neighbouring candidate thresholds."""
    k_count = len(candidates)
    pair = []
    for gear in range(1, k_count + 2):
        lower = candidates[gear - 2] if gear >= 2 else None
        upper = candidates[gear - 1] if gear <= k_count else None
        pair.append(problem.gear_mask_pairs(gear, lower, upper))
    return pair


def evaluate_block(problem, tables, pair, candidates: list[np.ndarray], flat: np.ndarray) -> dict[str, np.ndarray]:
    """Metrics of the grid schedules with flat indices ``flat`` (C-order over the candidate lists)."""
    k_count = len(candidates)
    shape = tuple(len(c) for c in candidates)
    idx = np.unravel_index(flat, shape)
    u = np.stack([candidates[k][idx[k]] for k in range(k_count)], axis=1)
    fuel = problem.constant_fuel_kg_by_phase[None, :] + sum(tables[k].fuel_kg_by_phase[idx[k]] for k in range(k_count))
    infeasible = problem.constant_infeasible + sum(tables[k].infeasible[idx[k]] for k in range(k_count))
    reserve = (problem.constant_reserve_sum + sum(tables[k].reserve_sum_nm_intervals[idx[k]]
                                                  for k in range(k_count))) / max(problem.traction_intervals, 1)
    post = np.min(np.stack([tables[k].post_upshift_rad_s[idx[k]] for k in range(k_count)]), axis=0)
    min_reserve = pair[0][0, idx[0]]
    for gear in range(2, k_count + 1):
        min_reserve = np.minimum(min_reserve, pair[gear - 1][idx[gear - 2], idx[gear - 1]])
    min_reserve = np.minimum(min_reserve, pair[k_count][idx[k_count - 1], 0])
    return {"upshift_m_s": u, "fuel": fuel, "infeasible": infeasible, "mean_reserve": reserve, "post": post,
            "min_reserve": min_reserve}


REJECTION_KEYS = ("not_rising", "post_upshift_speed", "infeasible_samples", "torque_reserve")
KEPT_KEYS = ("index", "fuel", "reserve", "post", "minres")
TAIL_LIMIT = 1 << 18
"""Most schedules one tail table covers (it holds about a dozen arrays of this length)."""
MIN_TAIL = 1 << 12
"""Fewest schedules a tail covers where the grid allows: below, numpy's cost per call dominates."""


def tail_split(shape: tuple[int, ...], schedules: int) -> int:
    """First switch of the tail for a block of ``schedules``: the longest suffix of ``shape`` whose
    combinations stay within max(MIN_TAIL, schedules) and TAIL_LIMIT (at least the last switch)."""
    limit = min(TAIL_LIMIT, max(MIN_TAIL, schedules))
    split, size = len(shape) - 1, shape[-1]
    while split > 0 and size * shape[split - 1] <= limit:
        split -= 1
        size *= shape[split]
    return split


def rising_pair(candidates: list[np.ndarray], k: int, hysteresis_m_s: float) -> np.ndarray:
    """``[i, j]``: candidate i of switch k and candidate j of switch k+1 rise by more than the hysteresis
    (the comparison of :func:`~gsi_assess.search.common.rising`)."""
    return candidates[k + 1][None, :] - hysteresis_m_s > candidates[k][:, None] + RISING_TOLERANCE_M_S


class TailTable:
    """The switches ``split``…K−1 for every combination of their candidates (C order): their candidate
    indices, and what :func:`screen_block` tests and tallies. Row = candidate of switch ``split``.

    Only small integers and flags are kept per combination; the terms of the schedules that pass are
    looked up in the per-switch tables when they are summed (``*_at``), which keeps a large grid's
    memory to a few bytes per tail combination.
    """

    def __init__(self, tables, pair, candidates, hysteresis_m_s: float, split: int, limit_post_rad_s: float,
                 limit_reserve_nm: float | None) -> None:
        k_count = len(candidates)
        dims = tuple(len(c) for c in candidates[split:])
        index_type = np.int16 if max(dims) < 1 << 15 else np.int32
        self.grids = np.indices(dims, dtype=index_type).reshape(len(dims), -1)
        """Candidate index of each tail switch, per combination."""
        self.tables, self.pair, self.split, self.k_count = tables, pair, split, k_count
        self.size, self.rows, self.row = self.grids.shape[1], dims[0], self.grids[0]
        infeasible = np.zeros(self.size, np.int32)
        post = np.full(self.size, np.inf)
        rising = np.ones(self.size, bool)
        for k in range(split, k_count):
            i = self.grids[k - split]
            infeasible += tables[k].infeasible[i].astype(np.int32)
            np.minimum(post, tables[k].post_upshift_rad_s[i], out=post)
            if k > split:
                rising &= rising_pair(candidates, k - 1, hysteresis_m_s)[self.grids[k - split - 1], i]
        self.infeasible, self.rising = infeasible, rising
        self.post_ok = post >= limit_post_rad_s - 1e-9
        del post
        self.reserve_ok = np.ones(self.size, bool) if limit_reserve_nm is None else \
            self.minres_at(slice(None)) >= limit_reserve_nm
        self.rising_per_row = np.bincount(self.row, weights=rising, minlength=self.rows).astype(np.int64)
        self.reserve_per_row = np.bincount(self.row, weights=self.reserve_ok, minlength=self.rows).astype(np.int64)
        self.post_count = int(np.count_nonzero(self.post_ok))
        values, counts = np.unique(infeasible, return_counts=True)
        self.infeasible_count = dict(zip(values.tolist(), counts.tolist()))
        # Positions passing every test the tail alone decides, by infeasible count (in rising order).
        passing = np.flatnonzero(rising & self.post_ok & self.reserve_ok).astype(np.int32)
        by_count = passing[np.argsort(infeasible[passing], kind="stable")]
        keys, starts = np.unique(infeasible[by_count], return_index=True)
        ends = np.r_[starts[1:], len(by_count)]
        self.buckets = {int(v): by_count[a:b] for v, a, b in zip(keys.tolist(), starts.tolist(), ends.tolist())}

    def _index(self, k: int, at):
        return self.grids[k - self.split][at]

    def fuel_at(self, at) -> list[np.ndarray]:
        """Fuel per phase [kg] of each tail switch at positions ``at``, in switch order (summed in that order)."""
        return [self.tables[k].fuel_kg_by_phase[self._index(k, at)] for k in range(self.split, self.k_count)]

    def reserve_at(self, at) -> list[np.ndarray]:
        return [self.tables[k].reserve_sum_nm_intervals[self._index(k, at)] for k in range(self.split, self.k_count)]

    def post_at(self, at) -> np.ndarray:
        post = np.full(len(self._index(self.split, at)), np.inf)
        for k in range(self.split, self.k_count):
            np.minimum(post, self.tables[k].post_upshift_rad_s[self._index(k, at)], out=post)
        return post

    def minres_at(self, at) -> np.ndarray:
        """Lowest torque reserve [N·m] of the gears the tail alone decides, at positions ``at``."""
        first = self._index(self.split, at)
        minres = self.pair[0][0, first] if self.split == 0 else np.full(len(first), np.inf)
        for k in range(self.split + 1, self.k_count):
            minres = np.minimum(minres, self.pair[k][self._index(k - 1, at), self._index(k, at)])
        return np.minimum(minres, self.pair[self.k_count][self._index(self.k_count - 1, at), 0])  # top gear


_TAILS: list = []
"""The last tail table built in this process, with what it was built from (blocks of one grid share it)."""


def _head_runs(flat: np.ndarray, tail_size: int):
    """(head, start, stop) of each run of ``flat`` (rising) sharing one head: arithmetic where ``flat`` is
    a contiguous span, as the block mappers give it."""
    if len(flat) == 0:
        return
    first, last = int(flat[0]), int(flat[-1])
    if last - first + 1 == len(flat):
        for head in range(first // tail_size, last // tail_size + 1):
            yield head, max(head * tail_size, first) - first, min((head + 1) * tail_size, last + 1) - first
        return
    heads = flat // tail_size
    bounds = np.flatnonzero(np.r_[True, heads[1:] != heads[:-1], True]).tolist()
    for a, b in zip(bounds[:-1], bounds[1:]):
        yield int(heads[a]), a, b


def _tail_table(problem, tables, pair, candidates, hysteresis_m_s, split, limit_post_rad_s, limit_reserve_nm):
    key = (split, hysteresis_m_s, limit_post_rad_s, limit_reserve_nm)
    for owner, built_key, tail in _TAILS:
        if owner[0] is tables and owner[1] is pair and owner[2] is candidates and built_key == key:
            return tail
    tail = TailTable(tables, pair, candidates, hysteresis_m_s, split, limit_post_rad_s, limit_reserve_nm)
    _TAILS[:] = [((tables, pair, candidates), key, tail)]
    return tail


@dataclass(frozen=True)
class _Head:
    """Terms of the head switches of one schedule prefix (summed in switch order)."""

    fuel: np.ndarray | None
    reserve: float | None
    infeasible: int
    post: float
    rising: bool
    minres: float
    last: int
    """Candidate of the last head switch."""


def _head_terms(problem, tables, pair, candidates, hysteresis_m_s, head_shape, head: int) -> _Head:
    idx = np.unravel_index(head, head_shape) if head_shape else ()
    fuel = reserve = None
    infeasible = problem.constant_infeasible
    post, rising_ok = np.inf, True
    minres = pair[0][0, idx[0]] if head_shape else np.inf
    for k, i in enumerate(idx):
        fuel = tables[k].fuel_kg_by_phase[i] if fuel is None else fuel + tables[k].fuel_kg_by_phase[i]
        r = tables[k].reserve_sum_nm_intervals[i]
        reserve = r if reserve is None else reserve + r
        infeasible += int(tables[k].infeasible[i])
        post = min(post, tables[k].post_upshift_rad_s[i])
        if k:
            rising_ok = rising_ok and bool(rising_pair(candidates, k - 1, hysteresis_m_s)[idx[k - 1], i])
            minres = min(minres, pair[k][idx[k - 1], i])
    return _Head(fuel, reserve, infeasible, post, rising_ok, minres, int(idx[-1]) if head_shape else 0)

MapBlocks = Callable[[Callable[..., Any], tuple, Sequence[tuple[int, int]]], Iterable[Any]]
"""``map_blocks(func, shared, spans)``: yields ``func(*shared, np.arange(start, stop))`` for each
``(start, stop)`` of ``spans``, *in span order* — in this process (:func:`serial_map_blocks`) or,
e.g., on a Dask cluster (:class:`gsi_assess.fleet.grid.DaskBlockMapper`)."""


def screen_block(problem, tables, pair, candidates, hysteresis_m_s: float, limit_post_rad_s: float,
                 limit_reserve_nm: float | None, flat: np.ndarray) -> dict[str, Any]:
    """Evaluate the grid schedules ``flat`` (rising flat indices) and keep those that meet every constraint.

    Returns the rejection counts per constraint, the number viable, and the flat index, fuel per
    phase [kg], mean and minimum torque reserve [N·m] and post-upshift speed [rad/s] of the viable
    ones (in the order of ``flat``): the body of ``run_grid``'s loop.

    The schedules are split into a head (the first switches) and a tail (the others, :class:`TailTable`):
    every tail term is a table over the tail's combinations, built once per grid and process. Each
    head then adds its own terms to the whole tail at once: the counts come from the tail's tallies,
    the viable schedules from the tail positions that pass every tail-only test, bucketed by their
    infeasible count. Only the viable schedules' fuel is summed, in the same order as
    :func:`evaluate_block` (the plain per-schedule evaluation the tests compare with), so every number
    is bit for bit the same.
    """
    counts = dict.fromkeys(REJECTION_KEYS, 0)
    kept: dict[str, list] = {key: [] for key in KEPT_KEYS}
    for delta, chunk in _screen_runs(problem, tables, pair, candidates, hysteresis_m_s, limit_post_rad_s,
                                     limit_reserve_nm, flat):
        for key in REJECTION_KEYS:
            counts[key] += delta[key]
        if chunk is not None:
            for key in KEPT_KEYS:
                kept[key].append(chunk[key])
    out = {key: np.concatenate(v) if v else _empty(problem)[key] for key, v in kept.items()}
    return {"rejected": counts, "viable": len(out["index"]), **out}


def _empty(problem) -> dict[str, np.ndarray]:
    return {"index": np.zeros(0, np.int64), "fuel": np.zeros((0, problem.phase_count)), "reserve": np.zeros(0),
            "post": np.zeros(0), "minres": np.zeros(0)}


def _screen_runs(problem, tables, pair, candidates, hysteresis_m_s, limit_post_rad_s, limit_reserve_nm, flat):
    """The body of :func:`screen_block`, one head run at a time: (rejection counts, viable schedules or None)."""
    shape = tuple(len(c) for c in candidates)
    flat = np.asarray(flat, dtype=np.int64)
    split = tail_split(shape, len(flat))
    tail = _tail_table(problem, tables, pair, candidates, hysteresis_m_s, split, limit_post_rad_s, limit_reserve_nm)
    traction = max(problem.traction_intervals, 1)
    link = rising_pair(candidates, split - 1, hysteresis_m_s) if split else None
    for head, a, b in _head_runs(flat, tail.size):
        counts = dict.fromkeys(REJECTION_KEYS, 0)
        h = _head_terms(problem, tables, pair, candidates, hysteresis_m_s, shape[:split], head)
        if split:
            row_rising = link[h.last] & h.rising
            row_minres = np.minimum(pair[split][h.last], h.minres)
        else:
            row_rising = np.ones(tail.rows, bool)
            row_minres = np.full(tail.rows, np.inf)
        row_reserve = np.ones(tail.rows, bool) if limit_reserve_nm is None else row_minres >= limit_reserve_nm
        head_post_ok = h.post >= limit_post_rad_s - 1e-9
        n = b - a
        if n == tail.size:  # a whole tail: counts from its tallies, the viable from its buckets
            counts["not_rising"] += n - int(tail.rising_per_row[row_rising].sum())
            counts["post_upshift_speed"] += n - (tail.post_count if head_post_ok else 0)
            counts["infeasible_samples"] += n - tail.infeasible_count.get(-h.infeasible, 0)
            if limit_reserve_nm is not None:
                counts["torque_reserve"] += n - int(tail.reserve_per_row[row_reserve].sum())
            bucket = tail.buckets.get(-h.infeasible) if head_post_ok else None
            if bucket is None:
                yield counts, None
                continue
            at = bucket[(row_rising & row_reserve)[tail.row[bucket]]]
        else:  # part of a tail (at a block's ends): every schedule tested
            r = flat[a:b] - head * tail.size
            ok_rising = tail.rising[r] & row_rising[tail.row[r]]
            ok_post = tail.post_ok[r] & head_post_ok
            ok_feasible = tail.infeasible[r] == -h.infeasible
            ok_reserve = tail.reserve_ok[r] & row_reserve[tail.row[r]]
            counts["not_rising"] += n - int(np.count_nonzero(ok_rising))
            counts["post_upshift_speed"] += n - int(np.count_nonzero(ok_post))
            counts["infeasible_samples"] += n - int(np.count_nonzero(ok_feasible))
            if limit_reserve_nm is not None:
                counts["torque_reserve"] += n - int(np.count_nonzero(ok_reserve))
            at = r[ok_rising & ok_post & ok_feasible & ok_reserve]
        if len(at) == 0:
            yield counts, None
            continue
        fuel, reserve = h.fuel, h.reserve
        for part_fuel, part_reserve in zip(tail.fuel_at(at), tail.reserve_at(at)):
            fuel = part_fuel if fuel is None else fuel + part_fuel
            reserve = part_reserve if reserve is None else reserve + part_reserve
        yield counts, {
            "index": at.astype(np.int64) + head * tail.size,
            "fuel": problem.constant_fuel_kg_by_phase[None, :] + fuel,
            "reserve": (problem.constant_reserve_sum + reserve) / traction,
            "post": np.minimum(tail.post_at(at), h.post),
            "minres": np.minimum(tail.minres_at(at), row_minres[tail.row[at]]),
        }


def reduce_block(problem, tables, pair, candidates, hysteresis_m_s: float, limit_post_rad_s: float,
                 limit_reserve_nm: float | None, flat: np.ndarray) -> dict[str, Any]:
    """:func:`screen_block`, keeping of the viable schedules only those that can end up in the result:
    the block's Pareto front and its best (lowest fuel, then lowest flat index), in flat-index order.

    The grid's best is the best of the blocks' bests, and a schedule dominated inside its block is
    dominated in the grid, so the front and best over the blocks' survivors — taken in block order —
    are exactly those over all viable schedules (ties included: survivors keep their order). What
    crosses the network is a few hundred schedules per block instead of every viable one.

    The reduction runs as the block is screened, one head run at a time: the front of the schedules so far
    together with the next run's is the front of both (what a run dominates stays dominated), so a
    block never holds more than one run's viable schedules at once.
    """
    counts = dict.fromkeys(REJECTION_KEYS, 0)
    viable = 0
    survivors = None
    for delta, chunk in _screen_runs(problem, tables, pair, candidates, hysteresis_m_s, limit_post_rad_s,
                                     limit_reserve_nm, flat):
        for key in REJECTION_KEYS:
            counts[key] += delta[key]
        if chunk is None:
            continue
        viable += len(chunk["index"])
        merged = chunk if survivors is None else {key: np.concatenate([survivors[key], chunk[key]])
                                                  for key in KEPT_KEYS}
        fuel_total = merged["fuel"].sum(axis=1)
        keep = np.zeros(len(fuel_total), bool)
        keep[pareto_indices(fuel_total, merged["reserve"])] = True
        keep[int(np.argmin(fuel_total))] = True  # the first of equal fuels: indices rise within a block
        survivors = {key: merged[key][keep] for key in KEPT_KEYS}
    return {"rejected": counts, "viable": viable, **(survivors or _empty(problem))}


def block_spans(total: int, block_size: int) -> list[tuple[int, int]]:
    """``[(start, stop), …]`` covering ``range(total)`` in blocks of ``block_size``."""
    if block_size < 1:
        raise ValueError(f"block_size must be at least 1, got {block_size}")
    return [(start, min(total, start + block_size)) for start in range(0, total, block_size)]


def _apply(func, shared, start: int, stop: int):
    return func(*shared, np.arange(start, stop))


def serial_map_blocks(func, shared: tuple, spans: Sequence[tuple[int, int]]) -> Iterator:
    """The in-process block mapper: the blocks one after another."""
    for start, stop in spans:
        yield _apply(func, shared, start, stop)


def run_grid(setting: SearchSetting, params: GridParams, field: str = "search", *,
             map_blocks: MapBlocks | None = None, block_size: int | None = None) -> GridSearchResult:
    """Run the grid search.

    :param map_blocks: evaluates the blocks (default: this process, in order); blocks are pure
        functions of the shared tables, so any mapper that keeps span order gives the same result.
    :param block_size: schedules per block (default: the mapper's ``block_size(total)`` if it has
        one, else :data:`ENUMERATION_BLOCK`).
    """
    problem = setting.problem(params.hysteresis_kmh)
    center, center_source = _center(setting, params, field)
    candidates = grid_candidates(setting, params, center)
    if any(len(c) == 0 for c in candidates):
        raise UserError("a gear has no candidate upshift speed above 0 km/h", field=field,
                        hint="reduce below_rpm or raise center_kmh")
    h = problem.hysteresis_m_s
    tables = [problem.tables(k, c) for k, c in enumerate(candidates)]
    shape = tuple(len(c) for c in candidates)
    total = int(np.prod(shape))
    k_count = len(shape)

    pair = reserve_pair_tables(problem, candidates)

    if block_size is None:
        sizer = getattr(map_blocks, "block_size", None)
        block_size = sizer(total) if callable(sizer) else ENUMERATION_BLOCK
    spans = block_spans(total, block_size)
    shared = (problem, tables, pair, candidates, h, setting.min_post_upshift_rad_s, setting.min_torque_reserve_nm)
    kept: dict[str, list] = {key: [] for key in KEPT_KEYS}
    rejected = dict.fromkeys(REJECTION_KEYS, 0)
    viable = 0
    with setting.progress.step("grid", total=total, unit="schedules") as task:
        blocks = (map_blocks or serial_map_blocks)(reduce_block, shared, spans)
        for (start, stop), block in zip(spans, blocks, strict=True):
            for key in REJECTION_KEYS:
                rejected[key] += block["rejected"][key]
            viable += block["viable"]
            for key in KEPT_KEYS:
                kept[key].append(block[key])
            task.advance(stop - start)

    if viable == 0:
        raise UserError(
            f"no schedule of the grid meets the constraints ({total} candidates: "
            + ", ".join(f"{v} fail {k.replace('_', ' ')}" for k, v in rejected.items() if v) + ")",
            field=field, hint="widen the range, relax constraints.min_post_upshift_rpm, or check center_kmh")

    index = np.concatenate(kept["index"])
    fuel = np.concatenate(kept["fuel"])
    reserve = np.concatenate(kept["reserve"])
    post = np.concatenate(kept["post"])
    minres = np.concatenate(kept["minres"])
    fuel_total = fuel.sum(axis=1)

    def describe(i):
        idx = np.unravel_index(index[i], shape)
        u = np.array([candidates[k][idx[k]] for k in range(k_count)])
        return found(setting, u, fuel[i], reserve[i], post[i], minres[i])

    best_i = int(np.argmin(fuel_total))  # the first of equal fuels: the kept indices rise
    front = pareto_indices(fuel_total, reserve)
    fine = run_fine_grid(setting, problem, params, candidates, float(fuel_total[best_i])) \
        if params.fine_step_kmh else None

    return GridSearchResult(
        center_kmh=[float(c) for c in center],
        center_source=center_source,
        step_rpm=params.step_rpm, above_rpm=params.above_rpm, below_rpm=params.below_rpm,
        candidates_per_gear=[[float(round(v * KMH_PER_M_S, 6)) for v in c] for c in candidates],
        candidates=total, viable=viable, rejected=rejected,
        drivability_metric=DRIVABILITY_METRIC,
        best=describe(best_i),
        pareto=[describe(int(i)) for i in front],
        fine=fine,
    )


def run_fine_grid(setting: SearchSetting, problem, params: GridParams, coarse: list[np.ndarray],
                  coarse_best_kg: float) -> FineGridResult:
    """Exact optimum over a fine grid of upshift speeds by dynamic programming along the gear chain."""
    step_kmh = params.fine_step_kmh
    h = problem.hysteresis_m_s
    grids_kmh = []
    for c in coarse:
        lo = np.floor(c.min() * KMH_PER_M_S / step_kmh)
        hi = np.ceil(c.max() * KMH_PER_M_S / step_kmh)
        grids_kmh.append(np.round(np.arange(lo, hi + 0.5) * step_kmh, 9))
    grids = [g / KMH_PER_M_S for g in grids_kmh]
    costs = []
    tables = []
    for k, g in enumerate(grids):
        t = problem.tables(k, g)
        cost = t.fuel_kg_by_phase.sum(axis=1) + INFEASIBLE_PENALTY_KG * t.infeasible
        cost = np.where(t.post_upshift_rad_s >= setting.min_post_upshift_rad_s - 1e-9, cost, np.inf)
        costs.append(cost)
        tables.append(t)

    value = costs[0].copy()
    back = []
    for k in range(1, len(grids)):
        prefix_min = np.minimum.accumulate(value)
        prefix_arg = np.zeros(len(value), dtype=np.int64)
        best = 0
        for i in range(len(value)):  # running argmin, first index on ties
            if value[i] < value[best]:
                best = i
            prefix_arg[i] = best
        allowed = np.searchsorted(grids[k - 1], grids[k] - h - 1e-9, side="left")  # previous speeds < u_k − h
        prev_value = np.where(allowed > 0, prefix_min[np.maximum(allowed - 1, 0)], np.inf)
        back.append(np.where(allowed > 0, prefix_arg[np.maximum(allowed - 1, 0)], -1))
        value = costs[k] + prev_value
    combos = float(np.prod([float(len(g)) for g in grids]))
    ignores = ["constraints.min_torque_reserve_Nm (checked afterwards)"] if setting.min_torque_reserve_nm else []
    if not np.isfinite(value).any():
        return FineGridResult(step_kmh=params.fine_step_kmh, candidates_per_gear=[len(g) for g in grids],
                              combinations=combos, best=None, verified_fuel_g=None, gain_over_coarse_g=None,
                              ignores=ignores)
    j = int(np.argmin(value))
    chosen = [j]
    for k in range(len(grids) - 1, 0, -1):
        j = int(back[k - 1][j])
        chosen.append(j)
    chosen.reverse()
    u = np.array([grids[k][i] for k, i in enumerate(chosen)])
    fuel = problem.constant_fuel_kg_by_phase + sum(tables[k].fuel_kg_by_phase[i] for k, i in enumerate(chosen))
    infeasible = problem.constant_infeasible + sum(int(tables[k].infeasible[i]) for k, i in enumerate(chosen))
    if infeasible:
        return FineGridResult(step_kmh=params.fine_step_kmh, candidates_per_gear=[len(g) for g in grids],
                              combinations=combos, best=None, verified_fuel_g=None, gain_over_coarse_g=None,
                              ignores=ignores)
    reserve = (problem.constant_reserve_sum + sum(tables[k].reserve_sum_nm_intervals[i]
                                                  for k, i in enumerate(chosen))) / max(problem.traction_intervals, 1)
    post = min(tables[k].post_upshift_rad_s[i] for k, i in enumerate(chosen))
    best = found(setting, u, fuel, reserve, post)
    best.upshift_kmh = [float(grids_kmh[k][i]) for k, i in enumerate(chosen)]
    verified = simulate_thresholds(setting, problem, u)
    return FineGridResult(
        step_kmh=params.fine_step_kmh, candidates_per_gear=[len(g) for g in grids], combinations=combos,
        best=best, verified_fuel_g=verified, gain_over_coarse_g=coarse_best_kg * 1000.0 - best.fuel_g["total"],
        ignores=ignores,
    )
