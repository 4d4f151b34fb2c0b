"""Search-strategy plugin: ``random_thresholds``, a seeded random search over upshift speeds.

It draws ``samples`` speed-threshold schedules (an upshift speed into each of gears 2…G), simulates
them all on the searched cycle, keeps those within the dossier's drivability limits (no infeasible
interval, ``constraints.min_post_upshift_rpm`` after every upshift, ``constraints.min_torque_reserve_nm``
under traction) and proposes the one using the least fuel. The pipeline then simulates that
proposal on **every** cycle of the dossier, like a schedule the dossier lists, and reports it.

Upshift speeds into gear k+1 are drawn uniformly, gear by gear, between the road speed at which
gear k+1 turns at the post-upshift limit (or the engine's minimum drive speed, without that limit)
and the road speed at which gear k turns at ``max_upshift_rpm``, each above the previous one by
more than the hysteresis.

The contract (:class:`gsi_assess.SearchStrategySpec`): ``params_model`` (a subclass of
:class:`gsi_assess.SearchParams`) validates ``search[i]``; ``run(setting, params, context)`` returns
a :class:`gsi_assess.SearchOutcome` with the strategy's own result block (an instance of
``result_model``, carried in results.json under ``search[i]``) and the schedules it proposes.
Random draws come from a generator seeded by the dossier (``seed``): the same dossier gives the
same results.json, byte for byte. numpy and the simulation kernel are imported when the search
runs, not with the hook.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

from pydantic import BaseModel, ConfigDict, Field

from gsi_assess import ProposedSchedule, SearchOutcome, SearchParams, SearchStrategySpec, WorkItem, hookimpl
from gsi_assess.params import Name

if TYPE_CHECKING:
    import numpy as np

    from gsi_assess import SearchSetting

KMH_PER_M_S = 3.6
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
G_PER_KG = 1000.0
RISE_MARGIN_KMH = 0.1
"""How much more than the hysteresis each upshift speed must rise over the one before [km/h]."""
BLOCK = 256
"""Schedules simulated at once (memory: BLOCK × intervals gears)."""


class RandomSearchParams(SearchParams):
    """Seeded random search over the upshift speeds of a speed-threshold schedule."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"strategy": "random_thresholds", "seed": 7}]})

    strategy: Literal["random_thresholds"] = Field("random_thresholds", description="The search strategy (this one).")
    seed: int = Field(description="Seed of the random generator: the same seed draws the same schedules.")
    samples: int = Field(200, ge=1, le=100_000, description="Schedules drawn and simulated.")
    max_upshift_rpm: float = Field(3000.0, gt=0, description="Highest engine speed an upshift is drawn at, in "
                                                             "the gear shifted out of [rpm].")
    hysteresis_kmh: float = Field(0.5, ge=0, description="Downshift below the upshift speed minus this [km/h].")
    chosen_name: Name = Field("RND", description="Name of the proposed schedule in the results.")

    def proposed_names(self) -> list[str]:
        return [self.chosen_name]

    def estimated_work(self, setting) -> list[WorkItem]:
        """Schedules simulated, each over every interval of the searched cycle."""
        return [WorkItem("search_evaluations", float(self.samples), f"{self.samples} samples",
                         field=f"{setting.field}.samples"),
                WorkItem("evaluation_samples", float(self.samples) * setting.intervals,
                         f"{self.samples} samples × {setting.intervals} intervals", field=f"{setting.field}.samples")]


class Candidate(BaseModel):
    """One drawn schedule and what it gave on the searched cycle."""

    upshift_kmh: list[float] = Field(description="Upshift speeds into gears 2…G [km/h].")
    fuel_g: dict[str, float] = Field(description="Fuel per phase and 'total' [g].")
    min_post_upshift_rpm: float | None = Field(description="Lowest engine speed right after an upshift [rpm]; "
                                                           "None without upshifts.")
    min_reserve_Nm: float | None = Field(description="Lowest torque reserve under traction [N·m].")


class RandomSearchResult(BaseModel):
    """Result block of the ``random_thresholds`` search."""

    seed: int = Field(description="Seed used (from the dossier).")
    samples: int = Field(description="Schedules drawn and simulated.")
    ranges_kmh: list[list[float]] = Field(description="Range each upshift speed was drawn from, gears 2…G [km/h].")
    viable: int = Field(description="Drawn schedules within the drivability limits.")
    best: Candidate | None = Field(description="The viable schedule using the least fuel (proposed under "
                                               "chosen_name); None if no drawn schedule was viable.")


def draw_ranges_kmh(setting: "SearchSetting", params: RandomSearchParams) -> "np.ndarray":
    """(low, high) road speed [km/h] of the upshift into each gear 2…G, shape (G−1, 2)."""
    import numpy as np

    vehicle = setting.vehicle
    lowest_rpm = (setting.min_post_upshift_rpm if setting.min_post_upshift_rpm is not None
                  else vehicle.min_drive_speed_rad_s * RPM_PER_RAD_S)
    ranges = []
    for gear in range(2, vehicle.gear_count + 1):
        low = lowest_rpm / setting.rpm_per_m_s(gear) * KMH_PER_M_S
        high = params.max_upshift_rpm / setting.rpm_per_m_s(gear - 1) * KMH_PER_M_S
        ranges.append((low, max(low, high)))
    return np.array(ranges)


def draw(rng: "np.random.Generator", ranges_kmh: "np.ndarray", samples: int, hysteresis_kmh: float) -> "np.ndarray":
    """Rising upshift speeds [km/h], (samples, G−1): gear by gear, uniform above the previous speed."""
    import numpy as np

    out = np.empty((samples, len(ranges_kmh)))
    previous = np.full(samples, -np.inf)
    for k, (low, high) in enumerate(ranges_kmh):
        floor = np.maximum(low, previous + hysteresis_kmh + RISE_MARGIN_KMH)
        out[:, k] = floor + rng.random(samples) * np.maximum(high - floor, 0.0)
        previous = out[:, k]
    return out


def run_random(setting: "SearchSetting", params: RandomSearchParams, context) -> SearchOutcome:
    import numpy as np

    from gsi_assess import evaluate, threshold_gears

    fields = setting.fields
    rng = np.random.default_rng(params.seed)
    ranges = draw_ranges_kmh(setting, params)
    upshift_kmh = draw(rng, ranges, params.samples, params.hysteresis_kmh)
    declutched = setting.baseline_sequence.declutched
    fuel, post, reserve, infeasible = [], [], [], []
    with setting.progress.step(f"random search on {setting.cycle.name}", total=params.samples, unit="schedules") as task:
        for start in range(0, params.samples, BLOCK):
            block = upshift_kmh[start:start + BLOCK]
            gears = threshold_gears(fields.speed_m_s, block / KMH_PER_M_S, params.hysteresis_kmh / KMH_PER_M_S,
                                    declutched)
            batch = evaluate(fields, gears)
            fuel.append(batch.fuel_kg_by_phase)
            post.append(batch.min_post_upshift_speed_rad_s * RPM_PER_RAD_S)
            reserve.append(batch.reserve_min_nm)
            infeasible.append(batch.infeasible)
            task.advance(len(block))
    fuel_kg, post_rpm, reserve_nm, infeasible = (np.concatenate(x) for x in (fuel, post, reserve, infeasible))

    viable = infeasible == 0
    if setting.min_post_upshift_rpm is not None:
        viable &= ~(post_rpm < setting.min_post_upshift_rpm)           # NaN (no upshift) passes
    if setting.min_torque_reserve_nm is not None:
        viable &= ~(reserve_nm < setting.min_torque_reserve_nm)
    best = None
    proposals: tuple[ProposedSchedule, ...] = ()
    if viable.any():
        totals = np.where(viable, fuel_kg.sum(axis=1), np.inf)
        i = int(np.argmin(totals))
        phase_fuel = {name: float(f * G_PER_KG) for name, f in zip(setting.phase_names, fuel_kg[i])}
        best = Candidate(upshift_kmh=[float(u) for u in upshift_kmh[i]],
                         fuel_g={**phase_fuel, "total": float(fuel_kg[i].sum() * G_PER_KG)},
                         min_post_upshift_rpm=None if np.isnan(post_rpm[i]) else float(post_rpm[i]),
                         min_reserve_Nm=None if np.isnan(reserve_nm[i]) else float(reserve_nm[i]))
        proposals = (ProposedSchedule(params.chosen_name, "speed_thresholds",
                                      {"upshift_kmh": best.upshift_kmh, "hysteresis_kmh": params.hysteresis_kmh,
                                       "declutch": "baseline"}),)
    result = RandomSearchResult(seed=params.seed, samples=params.samples,
                                ranges_kmh=[[float(lo), float(hi)] for lo, hi in ranges],
                                viable=int(viable.sum()), best=best)
    summary = (f"{result.viable} of {params.samples} random speed-threshold schedules (seed {params.seed}) met "
               f"the drivability limits on {setting.cycle.name}"
               + (f"; the one using the least fuel, {best.fuel_g['total']:.1f} g, is proposed as "
                  f"{params.chosen_name}." if best else "; none is proposed."))
    return SearchOutcome(result=result, proposals=proposals, summary=summary)


@hookimpl
def gsi_assess_search_strategies():
    return [SearchStrategySpec("random_thresholds", RandomSearchParams, RandomSearchResult, run_random,
                               "seeded random search over upshift speeds within the drivability limits")]
