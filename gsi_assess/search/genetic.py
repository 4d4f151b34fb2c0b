"""The ``genetic`` strategy: multi-objective NSGA-II (pymoo) over continuous upshift speeds.

Objectives: total fuel (down) and the mean torque reserve under traction
(up); constraints: rising upshift speeds with the hysteresis between them,
the minimum post-upshift engine speed, no infeasible samples. Each
population is evaluated in one vectorised call from its own switch states.
Seeded from the dossier, so a rerun gives the same result.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from ..params import Name
from ..workload import WorkItem, count

from ..contract import SearchParams
from ..errors import UserError
from ..units import KMH_PER_M_S
from .common import SearchSetting, found
from .grid import GridParams, _center, grid_candidates
from .outcome import GeneticSearchResult
from .pareto import pareto_indices


class GeneticParams(SearchParams):
    """NSGA-II over continuous upshift speeds, within the grid's ranges."""

    strategy: Literal["genetic"] = "genetic"
    cycle: str | None = Field(None, description="Cycle to search on (default: the dossier's first).")
    seed: int = Field(1, ge=0, description="Random seed (results are reproducible for a given seed).")
    population: int = Field(60, ge=8, le=5000, description="Population size.")
    generations: int = Field(80, ge=1, le=10000, description="Number of generations.")
    center_kmh: list[Annotated[float, Field(gt=0)]] | None = Field(None, description="Centre of the search ranges [km/h] (default: the "
                                                             "baseline's first observed upshift speeds).")
    above_rpm: float = Field(200.0, ge=0, description="Range above the centre [rpm].")
    below_rpm: float = Field(500.0, ge=0, description="Range below the centre [rpm].")
    hysteresis_kmh: float = Field(0.5, ge=0, description="Downshift below upshift speed minus this [km/h].")
    chosen_name: Name = Field("OPT-GA", description="Name of the chosen schedule in the results.")

    def estimated_work(self, setting) -> list[WorkItem]:
        """Schedules evaluated (population × generations), each over the cycle's intervals, a population
        at a time."""
        evaluations = float(self.population) * self.generations
        where = setting.field
        return [
            WorkItem("search_evaluations", evaluations,
                     f"population × generations = {count(self.population)} × {count(self.generations)}",
                     field=f"{where}.generations"),
            WorkItem("evaluation_samples", evaluations * setting.intervals,
                     f"{count(evaluations)} evaluations × {count(setting.intervals)} intervals",
                     field=f"{where}.generations"),
            WorkItem("schedule_samples", float(self.population) * setting.intervals,
                     f"population {count(self.population)} × {count(setting.intervals)} intervals held at once",
                     field=f"{where}.population"),
        ]

    def proposed_names(self) -> list[str]:
        return [self.chosen_name]


def _evaluate_rows(problem, x, bands, rows):
    """One batch of a population (picklable, for block mappers)."""
    return problem.evaluate_direct(x[rows], bands)


def _evaluate_population(problem, x, bands, map_blocks, batch: int) -> dict:
    if map_blocks is None:
        return problem.evaluate_direct(x, bands)
    spans = [(start, min(len(x), start + batch)) for start in range(0, len(x), batch)]
    parts = list(map_blocks(_evaluate_rows, (problem, x, bands), spans))
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}


def run_genetic(setting: SearchSetting, params: GeneticParams, field: str = "search", *,
                map_blocks=None, batch: int = 16) -> GeneticSearchResult:
    """NSGA-II over continuous upshift speeds.

    :param map_blocks: a block mapper (:data:`gsi_assess.search.grid.MapBlocks`) to spread each
        population's evaluation, ``batch`` schedules per task (e.g. on Dask); the result is the same
        as in one process, since every schedule is evaluated independently and in order.
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    problem = setting.problem(params.hysteresis_kmh)
    if params.above_rpm + params.below_rpm == 0:
        raise UserError("the search range is empty: above_rpm and below_rpm are both 0", field=field)
    grid_like = GridParams(center_kmh=params.center_kmh, above_rpm=params.above_rpm, below_rpm=params.below_rpm,
                           step_rpm=params.above_rpm + params.below_rpm, fine_step_kmh=None)
    center, _ = _center(setting, grid_like, field)
    ends = grid_candidates(setting, grid_like, center)
    lower = np.array([e.min() for e in ends])
    upper = np.array([e.max() for e in ends])
    h = problem.hysteresis_m_s
    bands = list(zip(lower, upper))  # fixed evaluation bands: results independent of batching
    limit = setting.min_post_upshift_rad_s
    seen: list[tuple[np.ndarray, dict]] = []

    class _Shifts(Problem):
        def __init__(self):
            super().__init__(n_var=len(lower), n_obj=2, n_ieq_constr=len(lower) + 1, xl=lower, xu=upper)

        def _evaluate(self, x, out, *args, **kwargs):
            r = _evaluate_population(problem, x, bands, map_blocks, batch)
            fuel_g = r["fuel_kg_by_phase"].sum(axis=1) * 1000.0
            gaps = [x[:, k - 1] + h - x[:, k] + 1e-6 for k in range(1, x.shape[1])]
            post = np.where(np.isfinite(r["min_post_upshift_rad_s"]), r["min_post_upshift_rad_s"], 1e9)
            post_gap = (limit - post) if np.isfinite(limit) else np.full(len(x), -1.0)
            constraints = np.column_stack(gaps + [post_gap, r["infeasible"].astype(float)])
            out["F"] = np.column_stack([fuel_g, -r["mean_reserve_nm"]])
            out["G"] = constraints
            seen.append((x.copy(), r))

    with setting.progress.step("NSGA-II", total=params.generations, unit="generations") as task:
        result = minimize(_Shifts(), NSGA2(pop_size=params.population), ("n_gen", params.generations),
                          seed=params.seed, verbose=False, callback=lambda algorithm: task.advance())
    del result
    xs = np.concatenate([s[0] for s in seen])
    fuel = np.concatenate([s[1]["fuel_kg_by_phase"] for s in seen])
    infeasible = np.concatenate([s[1]["infeasible"] for s in seen])
    reserve = np.concatenate([s[1]["mean_reserve_nm"] for s in seen])
    post = np.concatenate([s[1]["min_post_upshift_rad_s"] for s in seen])
    ok = (infeasible == 0) & (post >= limit - 1e-9)
    if xs.shape[1] > 1:
        ok &= np.all(xs[:, 1:] - h > xs[:, :-1], axis=1)
    evaluations = len(xs)
    if not ok.any():
        raise UserError(f"the genetic search found no schedule meeting the constraints in {evaluations} "
                        f"evaluations", field=field,
                        hint="widen the range, add generations, or relax constraints.min_post_upshift_rpm")
    idx = np.flatnonzero(ok)
    total = fuel[idx].sum(axis=1)
    best_i = idx[int(np.argmin(total))]
    best = found(setting, xs[best_i], fuel[best_i], reserve[best_i], post[best_i])
    front_i = idx[pareto_indices(total, reserve[idx])]
    front = [found(setting, xs[i], fuel[i], reserve[i], post[i]) for i in front_i]
    return GeneticSearchResult(
        algorithm="NSGA-II (pymoo)", seed=params.seed, population=params.population,
        generations=params.generations, evaluations=evaluations,
        bounds_kmh=[[float(lo * KMH_PER_M_S), float(hi * KMH_PER_M_S)] for lo, hi in zip(lower, upper)],
        best=best, pareto=front,
    )
