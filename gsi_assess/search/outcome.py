"""Result blocks of the built-in searches (results.json ``search[i]``, beside the fields the pipeline adds)."""

from __future__ import annotations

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
    """Result block of the ``grid`` search: the study's exhaustive grid, and the exact fine-grid optimum."""

    center_kmh: list[float] = Field(description="Baseline upshift speeds the grid is centred on [km/h].")
    center_source: str = Field(description="Where the centre came from.")
    step_rpm: float = Field(description="Step of the upshift points in post-upshift engine speed [rpm].")
    above_rpm: float = Field(description="Range above the centre [rpm].")
    below_rpm: float = Field(description="Range below the centre [rpm].")
    candidates_per_gear: list[list[float]] = Field(description="Candidate upshift speeds per gear [km/h].")
    candidates: int = Field(description="Schedules enumerated.")
    viable: int = Field(description="Schedules meeting every constraint.")
    rejected: dict[str, int] = Field(description="Schedules failing each constraint (a schedule may fail several).")
    drivability_metric: str = Field(description="Definition of the drivability objective.")
    best: FoundSchedule | None = Field(description="Lowest-fuel viable schedule of the grid; proposed under "
                                                   "chosen_name (None if nothing is viable).")
    pareto: list[FoundSchedule] = Field(description="Non-dominated viable schedules, lowest fuel first "
                                                    "(fuel down, mean torque reserve up).")
    fine: FineGridResult | None = Field(description="The fine grid's exact optimum (reported, not proposed); "
                                                    "None when fine_step_kmh is null.")


class GeneticSearchResult(Out):
    """Result block of the ``genetic`` search (NSGA-II)."""

    algorithm: str = Field(description="Algorithm and library.")
    seed: int = Field(description="Random seed used (from the dossier).")
    population: int = Field(description="Population size.")
    generations: int = Field(description="Generations run.")
    evaluations: int = Field(description="Schedules evaluated.")
    bounds_kmh: list[list[float]] = Field(description="Search range per gear [km/h].")
    best: FoundSchedule | None = Field(description="Lowest-fuel viable schedule found; proposed under chosen_name.")
    pareto: list[FoundSchedule] = Field(description="Non-dominated viable schedules found, lowest fuel first.")


class DpBoundResult(Out):
    """Result block of the ``dp`` search: the lowest fuel any gear sequence can reach."""

    min_dwell_s: float = Field(description="Minimum time between gear changes [s].")
    fuel_g: dict[str, float] = Field(description="Lowest fuel any gear sequence can reach [g].")
    verified_fuel_g: float = Field(description="Total fuel of the DP sequence re-simulated [g].")
    gear_time_s: dict[str, float] = Field(description="Time in each gear of the DP sequence [s]; '0' = none.")
    shifts: int = Field(description="Gear changes of the DP sequence.")
    min_post_upshift_rpm: float | None = Field(description="Lowest engine speed right after an upshift [rpm].")
    min_reserve_Nm: float | None = Field(description="Lowest torque reserve under traction [N·m].")
    limits: list[str] = Field(description="Limits the DP respected.")
    infeasible_samples: int = Field(0, description="Intervals no gear could drive within the limits (0 when the "
                                                   "cycle is drivable).")
