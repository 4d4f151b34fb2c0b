"""Shift-strategy plugin: ``rpm_band``, a shift rule on engine speed, the way many indicators advise.

In every interval the driver keeps the gear of the interval before and then

* shifts up while the engine turns at ``upshift_rpm`` or faster and the next gear would keep it at
  ``downshift_rpm`` or above;
* shifts down while the engine turns below ``downshift_rpm``, or while the gear cannot deliver the
  torque the trace needs (above full load).

After a standstill the vehicle moves off in 1st. The clutch is open (no gear) where the baseline
schedule has it open, or — for a schedule that is itself the baseline — at standstill and when
decelerating below the speed at which 1st gear would idle.

The contract (:class:`gsi_assess.ShiftStrategySpec`): ``params_model`` validates the dossier's
``schedules[i]`` entry (always ``name`` and ``strategy``), ``build(params, context)`` returns a
:class:`gsi_assess.Schedule` whose ``gears(cycle, context)`` gives a :class:`gsi_assess.GearSequence`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from pydantic import ConfigDict, Field

from gsi_assess import ParamsModel, ShiftStrategySpec, hookimpl
from gsi_assess.params import Name

if TYPE_CHECKING:
    from gsi_assess import GearSequence

RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)


class RpmBandParams(ParamsModel):
    """Upshift at an engine speed, downshift below another (or when the gear runs out of torque)."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"name": "RPM", "strategy": "rpm_band",
                                                               "upshift_rpm": 1600, "downshift_rpm": 1100}]})

    name: Name = Field(description="Schedule name used in results, e.g. RPM.")
    strategy: Literal["rpm_band"] = Field("rpm_band", description="The shift strategy (this one).")
    upshift_rpm: float = Field(gt=0, description="Engine speed at or above which the next gear is engaged [rpm].")
    downshift_rpm: float = Field(gt=0, description="Engine speed below which the gear below is engaged [rpm]; "
                                                   "also the lowest speed an upshift may land at.")


@dataclass(frozen=True)
class RpmBandSchedule:
    name: str
    upshift_rpm: float
    downshift_rpm: float

    def gears(self, cycle, context) -> "GearSequence":
        """The gear of every interval of ``cycle`` (``context.fields`` holds every gear's engine speed)."""
        import numpy as np

        from gsi_assess import GearSequence, declutch_points

        fields = context.fields
        declutched = declutch_points(fields, context.vehicle, context.baseline_sequence)
        rpm = fields.geared_speed_rad_s * RPM_PER_RAD_S      # (gears + 1, intervals); row 0: no gear
        overloaded = fields.above_full_load
        top = fields.gear_count
        gear = np.zeros(fields.intervals, dtype=np.int8)
        current = 1
        for i in range(fields.intervals):
            if fields.standstill[i]:
                current = 1
            if declutched[i]:
                continue
            while current < top and rpm[current, i] >= self.upshift_rpm and rpm[current + 1, i] >= self.downshift_rpm:
                current += 1
            while current > 1 and (rpm[current, i] < self.downshift_rpm or overloaded[current, i]):
                current -= 1
            gear[i] = current
        return GearSequence(gear=gear, declutched=np.asarray(declutched, dtype=bool))

    def describe(self) -> dict:
        return {"strategy": "rpm_band", "upshift_rpm": self.upshift_rpm, "downshift_rpm": self.downshift_rpm}


def build_rpm_band(params: RpmBandParams, context) -> RpmBandSchedule:
    """The schedule; a band the engine cannot run in is refused, naming the dossier field."""
    engine = context.vehicle_section.engine
    if params.downshift_rpm >= params.upshift_rpm:
        raise context.error(f"downshift_rpm ({params.downshift_rpm:g}) must be below upshift_rpm "
                            f"({params.upshift_rpm:g})", field=f"{context.field}.downshift_rpm",
                            hint="e.g. upshift_rpm: 2000 and downshift_rpm: 1200")
    if params.upshift_rpm > engine.max_rpm:
        raise context.error(f"upshift_rpm {params.upshift_rpm:g} is above the engine's maximum speed "
                            f"{engine.max_rpm:g} rpm", field=f"{context.field}.upshift_rpm")
    return RpmBandSchedule(params.name, params.upshift_rpm, params.downshift_rpm)


@hookimpl
def gsi_assess_shift_strategies():
    return [ShiftStrategySpec("rpm_band", RpmBandParams, build_rpm_band,
                              "upshift at an engine speed, downshift below another or when out of torque")]
