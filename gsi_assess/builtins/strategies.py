"""Built-in shift strategies: ``r83`` (the standard schedule) and ``speed_thresholds``."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from gsi_assess import hookimpl
from gsi_assess.shifting import (
    R83_SPEEDS_HYSTERESIS_KMH,
    GearSequence,
    NotApplicable,
    check_thresholds,
    default_declutch,
    speeds_reading_sequence,
    standard_sequence,
    threshold_gears,
    to_m_s,
)
from gsi_assess.specs import ShiftStrategySpec
from gsi_assess.units import kmh_to_m_s


class R83Params(BaseModel):
    """The gear changes UN/ECE R83 prescribes for the manual NEDC, applied to the cycle driven."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str
    strategy: Literal["r83"] = "r83"
    reading: Literal["times", "speeds"] = Field(
        "times", description="How R83's manual prescription is carried onto the trace driven: 'times' shifts "
                             "at R83's gear-change times (the study's STD), 'speeds' upshifts at the road speeds "
                             "at which R83 changes gear (15, 35, 50, 70 km/h), downshifts 0.5 km/h lower, with the "
                             "same de-clutch points (the study's Table 3 reading). The verdict shows the other "
                             "reading for comparison.")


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


R83_READINGS = {
    "times": "UN/ECE R83 Annex 4a gear-change times; each 2-s gear change is an instantaneous shift at its middle",
    "speeds": "UN/ECE R83 Annex 4a gear-change speeds: each gear engaged at the road speed at which R83 engages it, "
              f"downshift {R83_SPEEDS_HYSTERESIS_KMH} km/h lower, de-clutch points those of the R83 times",
}
"""Definition of each reading of the standard schedule (results.json ``parameters.rule``)."""

R83_READING_LABELS = {
    "times": "R83's gear-change times applied to the trace driven",
    "speeds": "R83's gear-change speeds as upshift thresholds",
}
"""Each reading in a phrase, for sentences."""


@dataclass(frozen=True)
class R83Schedule:
    name: str
    reading: str = "times"
    _speeds_kmh: list = field(default_factory=list, compare=False, repr=False)
    """Speeds reading: the upshift speeds [km/h] read from R83's prescription (filled by ``gears``)."""

    def gears(self, cycle, context) -> GearSequence:
        reference = None
        if cycle.gear is None:
            if cycle.shift_reference is None:
                raise NotApplicable(f"cycle {cycle.name} prescribes no gear-change times")
            reference = context.load_cycle(cycle.shift_reference)
        if self.reading == "speeds":
            sequence, speeds = speeds_reading_sequence(cycle, reference, context.fields.speed_m_s)
            self._speeds_kmh[:] = speeds
            return sequence
        return standard_sequence(cycle, reference)

    def describe(self) -> dict:
        out = {"strategy": "r83", "rule": R83_READINGS[self.reading]}
        if self.reading != "times":
            out["reading"] = self.reading
            if self._speeds_kmh:
                out["upshift_kmh"] = list(self._speeds_kmh)
                out["hysteresis_kmh"] = R83_SPEEDS_HYSTERESIS_KMH
        return out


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
    return R83Schedule(params.name, params.reading)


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
