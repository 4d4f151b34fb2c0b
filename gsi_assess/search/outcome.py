"""Typed results of the searches (part of results.json)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class Out(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class FoundSchedule(Out):
    upshift_kmh: list[float] = Field(description="Upshift speeds into gears 2…G [km/h].")
    fuel_g: dict[str, float] = Field(description="Fuel per phase and 'total' [g].")
    mean_reserve_Nm: float | None = Field(description="Mean torque reserve under traction [N·m] (the "
                                                      "drivability objective).")
    min_reserve_Nm: float | None = Field(None, description="Lowest torque reserve under traction [N·m].")
    min_post_upshift_rpm: float | None = Field(description="Lowest engine speed right after an upshift [rpm].")


class FineGridResult(Out):
    step_kmh: float = Field(description="Spacing of the fine grid of upshift speeds [km/h].")
    candidates_per_gear: list[int] = Field(description="Fine-grid upshift speeds per gear switch.")
    combinations: float = Field(description="Schedules the fine grid spans (product of the above).")
    best: FoundSchedule | None = Field(description="Exact optimum over the fine grid (dynamic programming "
                                                   "over the gear chain), or None if nothing is viable.")
    verified_fuel_g: float | None = Field(description="Total fuel of that optimum from a full per-sample "
                                                      "simulation [g] (must equal best.fuel_g.total).")
    gain_over_coarse_g: float | None = Field(description="Coarse-grid optimum fuel minus fine-grid optimum fuel [g].")
    ignores: list[str] = Field(description="Constraints the fine-grid optimisation cannot impose exactly and "
                                           "only checks afterwards.")


class GridSearchResult(Out):
    strategy: Literal["grid"] = "grid"
    cycle: str
    center_kmh: list[float] = Field(description="Baseline upshift speeds the grid is centred on [km/h].")
    center_source: str = Field(description="Where the centre came from.")
    step_rpm: float
    above_rpm: float
    below_rpm: float
    candidates_per_gear: list[list[float]] = Field(description="Candidate upshift speeds per gear [km/h].")
    candidates: int = Field(description="Schedules enumerated.")
    viable: int = Field(description="Schedules meeting every constraint.")
    rejected: dict[str, int] = Field(description="Schedules failing each constraint (a schedule may fail several).")
    drivability_metric: str = Field(description="Definition of the drivability objective.")
    best: FoundSchedule | None
    pareto: list[FoundSchedule] = Field(description="Non-dominated viable schedules, lowest fuel first "
                                                    "(fuel down, mean torque reserve up).")
    fine: FineGridResult | None


class GeneticSearchResult(Out):
    strategy: Literal["genetic"] = "genetic"
    cycle: str
    algorithm: str
    seed: int
    population: int
    generations: int
    evaluations: int = Field(description="Schedules evaluated.")
    bounds_kmh: list[list[float]] = Field(description="Search range per gear [km/h].")
    best: FoundSchedule | None
    pareto: list[FoundSchedule]


class DpBoundResult(Out):
    strategy: Literal["dp"] = "dp"
    cycle: str
    min_dwell_s: float = Field(description="Minimum time between gear changes [s].")
    fuel_g: dict[str, float] = Field(description="Lowest fuel any gear sequence can reach [g].")
    verified_fuel_g: float = Field(description="Total fuel of the DP sequence re-simulated [g].")
    gear_time_s: dict[str, float]
    shifts: int
    min_post_upshift_rpm: float | None
    min_reserve_Nm: float | None
    limits: list[str] = Field(description="Limits the DP respected.")
    infeasible_samples: int = Field(0, description="Intervals no gear could drive within the limits (0 when the "
                                                   "cycle is drivable).")
