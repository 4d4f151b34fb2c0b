"""Built-in shift strategies that shift at road speeds: ``speed_thresholds`` (the study's candidate
schedules) and ``typical_driver`` (the speeds of EU GSI type approval)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import Field

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.contract import ShiftStrategySpec
from gsi_assess.params import Name, ParamsModel
from gsi_assess.shifting import (
    GearSequence,
    check_thresholds,
    declutch_points,
    default_declutch,
    threshold_gears,
    to_m_s,
)
from gsi_assess.units import KMH_PER_M_S, kmh_to_m_s

_DESCRIBED = described(__name__, "shift_strategy")


# --------------------------------------------------------- speed thresholds
class ThresholdParams(ParamsModel):
    """Upshift at a road speed per gear; downshift below it minus the hysteresis."""

    name: Name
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


def build_thresholds(params: ThresholdParams, context) -> ThresholdSchedule:
    problem = check_thresholds(params.upshift_kmh, params.hysteresis_kmh, context.vehicle.gear_count)
    if problem is not None:
        index, message = problem
        field = f"{context.field}.upshift_kmh" + (f"[{index}]" if index >= 0 else "")
        raise context.error(message, field=field, hint="list rising upshift speeds into gears 2, 3, … in km/h")
    return ThresholdSchedule(params.name, tuple(params.upshift_kmh), params.hysteresis_kmh, params.declutch)


# ----------------------------------------------------------- typical driver
TYPICAL_DRIVER_KMH = (15.0, 35.0, 50.0, 70.0, 90.0, 110.0, 130.0)
"""Upshift speeds into gears 2, 3, … of the "typical driver" used in EU GSI type approval (15, 35, 50,
70, 90, 110, 130 km/h, as the project's brief quotes them); each is raised, where needed, to the lowest
speed at which the gear shifted into can be driven."""


class TypicalParams(ParamsModel):
    """The typical driver's upshift speeds, limited by the lowest speed each gear can be driven at."""

    name: Name
    strategy: Literal["typical_driver"] = "typical_driver"
    hysteresis_kmh: float = Field(0.5, ge=0, description="Downshift below upshift speed minus this [km/h].")


def typical_upshift_kmh(vehicle, hysteresis_kmh: float) -> list[float]:
    """The typical-driver upshift speeds for ``vehicle`` [km/h]."""
    speeds = []
    for k in range(vehicle.gear_count - 1):
        nominal = TYPICAL_DRIVER_KMH[min(k, len(TYPICAL_DRIVER_KMH) - 1)]
        lowest = vehicle.min_drive_speed_rad_s / vehicle.engine_speed_per_road_speed(k + 2) * KMH_PER_M_S
        u = max(nominal, np.ceil(lowest * 10) / 10)
        if speeds and u <= speeds[-1] + hysteresis_kmh:
            u = speeds[-1] + hysteresis_kmh + 0.1
        speeds.append(float(round(u, 1)))
    return speeds


@dataclass(frozen=True)
class TypicalSchedule:
    name: str
    upshift_kmh: tuple[float, ...]
    hysteresis_kmh: float

    def gears(self, cycle, context) -> GearSequence:
        declutched = declutch_points(context.fields, context.vehicle, context.baseline_sequence)
        gear = threshold_gears(context.fields.speed_m_s, to_m_s(self.upshift_kmh), kmh_to_m_s(self.hysteresis_kmh),
                               declutched)[0]
        return GearSequence(gear=gear, declutched=declutched)

    def describe(self) -> dict:
        return {"strategy": "typical_driver", "upshift_kmh": list(self.upshift_kmh),
                "hysteresis_kmh": self.hysteresis_kmh,
                "rule": "15, 35, 50, 70, 90, 110, 130 km/h, each at least the lowest speed the gear can be driven at"}


def build_typical(params: TypicalParams, context) -> TypicalSchedule:
    return TypicalSchedule(params.name, tuple(typical_upshift_kmh(context.vehicle, params.hysteresis_kmh)),
                           params.hysteresis_kmh)


@hookimpl
def gsi_assess_shift_strategies():
    return [
        ShiftStrategySpec("speed_thresholds", ThresholdParams, build_thresholds, _DESCRIBED["speed_thresholds"]),
        ShiftStrategySpec("typical_driver", TypicalParams, build_typical, _DESCRIBED["typical_driver"]),
    ]
