"""Built-in shift strategy ``gsi_logic``: a rule-based gear shift indicator (:mod:`gsi_assess.gsi_logic`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from pydantic import Field

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.contract import ShiftStrategySpec
from gsi_assess.params import Name, ParamsModel
from gsi_assess.shifting import GearSequence, declutch_points

_DESCRIBED = described(__name__, "shift_strategy")


class GsiLogicParams(ParamsModel):
    """A gear shift indicator's rule: lowest estimated fuel among the gears that keep the limits."""

    name: Name
    strategy: Literal["gsi_logic"] = "gsi_logic"
    min_reserve_Nm: float = Field(20.0, ge=0, description="Torque reserve the recommended gear must leave [N·m].")
    min_upshift_rpm: float = Field(1100.0, gt=0, description="Lowest engine speed after a recommended upshift [rpm].")
    dwell_s: float = Field(2.0, ge=0, description="Minimum time between two recommendations [s].")


@dataclass(frozen=True)
class GsiLogicSchedule:
    name: str
    min_reserve_nm: float
    min_upshift_rpm: float
    dwell_s: float

    def gears(self, cycle, context) -> GearSequence:
        from gsi_assess.gsi_logic import gsi_gears

        declutched = declutch_points(context.fields, context.vehicle, context.baseline_sequence)
        gear = gsi_gears(context.fields, declutched, min_reserve_nm=self.min_reserve_nm,
                         min_upshift_rpm=self.min_upshift_rpm, dwell_s=self.dwell_s)
        return GearSequence(gear=gear, declutched=declutched)

    def describe(self) -> dict:
        return {"strategy": "gsi_logic", "min_reserve_Nm": self.min_reserve_nm,
                "min_upshift_rpm": self.min_upshift_rpm, "dwell_s": self.dwell_s}


def build_gsi_logic(params: GsiLogicParams, context) -> GsiLogicSchedule:
    return GsiLogicSchedule(params.name, params.min_reserve_Nm, params.min_upshift_rpm, params.dwell_s)


@hookimpl
def gsi_assess_shift_strategies():
    return [ShiftStrategySpec("gsi_logic", GsiLogicParams, build_gsi_logic, _DESCRIBED["gsi_logic"])]
