"""Built-in shift strategies: ``r83`` (the standard schedule) and ``speed_thresholds``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from gsi_assess import hookimpl
from gsi_assess.shifting import (
    GearSequence,
    NotApplicable,
    check_thresholds,
    default_declutch,
    standard_sequence,
    threshold_gears,
    to_m_s,
)
from gsi_assess.specs import ShiftStrategySpec
from gsi_assess.units import kmh_to_m_s


class R83Params(BaseModel):
    """The gear-change times UN/ECE R83 prescribes for the manual NEDC, applied to the cycle driven."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str
    strategy: Literal["r83"] = "r83"


class ThresholdParams(BaseModel):
    """Upshift at a road speed per gear; downshift below it minus the hysteresis."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str
    strategy: Literal["speed_thresholds"] = "speed_thresholds"
    upshift_kmh: list[float] = Field(min_length=1, description="Road speed at which each of gears 2…G is "
                                                               "engaged [km/h], in gear order.")
    hysteresis_kmh: float = Field(0.5, ge=0, description="Downshift happens this far below the upshift "
                                                         "speed [km/h] (study: 0.5).")
    declutch: Literal["baseline", "default"] = Field(
        "baseline", description="De-clutch points: 'baseline' keeps the baseline schedule's (the study), "
                                "'default' opens the clutch at standstill and when decelerating below the "
                                "speed at which 1st gear would idle.")


@dataclass(frozen=True)
class R83Schedule:
    name: str

    def gears(self, cycle, context) -> GearSequence:
        reference = None
        if cycle.gear is None:
            if cycle.shift_reference is None:
                raise NotApplicable(f"cycle {cycle.name} prescribes no gear-change times")
            reference = context.load_cycle(cycle.shift_reference)
        return standard_sequence(cycle, reference)

    def describe(self) -> dict:
        return {"strategy": "r83", "rule": "UN/ECE R83 Annex 4a gear-change times; each 2-s gear change is an "
                                           "instantaneous shift at its middle"}


@dataclass(frozen=True)
class ThresholdSchedule:
    name: str
    upshift_kmh: tuple[float, ...]
    hysteresis_kmh: float
    declutch: str

    def gears(self, cycle, context) -> GearSequence:
        fields = context.fields
        baseline = context.baseline_sequence
        if self.declutch == "baseline" and baseline is not None:
            declutched = baseline.declutched
        else:
            v = context.vehicle
            declutched = default_declutch(fields.speed_m_s, fields.force_n, v.engine_speed_per_road_speed(1),
                                          v.idle_speed_rad_s)
        gear = threshold_gears(fields.speed_m_s, to_m_s(self.upshift_kmh), kmh_to_m_s(self.hysteresis_kmh),
                               declutched)[0]
        return GearSequence(gear=gear, declutched=declutched)

    def describe(self) -> dict:
        return {"strategy": "speed_thresholds", "upshift_kmh": list(self.upshift_kmh),
                "hysteresis_kmh": self.hysteresis_kmh, "declutch": self.declutch}


def build_r83(params: R83Params, context) -> R83Schedule:
    return R83Schedule(params.name)


def build_thresholds(params: ThresholdParams, context) -> ThresholdSchedule:
    problem = check_thresholds(params.upshift_kmh, params.hysteresis_kmh, context.vehicle.gear_count)
    if problem is not None:
        index, message = problem
        field = f"{context.field}.upshift_kmh" + (f"[{index}]" if index >= 0 else "")
        raise context.error(message, field=field, hint="list rising upshift speeds into gears 2, 3, … in km/h")
    return ThresholdSchedule(params.name, tuple(params.upshift_kmh), params.hysteresis_kmh, params.declutch)


@hookimpl
def gsi_assess_shift_strategies():
    return [
        ShiftStrategySpec("r83", R83Params, build_r83,
                          "standard schedule: R83 manual-NEDC gear-change times applied to the trace driven"),
        ShiftStrategySpec("speed_thresholds", ThresholdParams, build_thresholds,
                          "upshift speed per gear, downshift 0.5 km/h lower, de-clutch points kept"),
    ]
