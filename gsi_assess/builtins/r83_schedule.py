"""Built-in shift strategy ``r83``: the standard schedule (STD) of the study, in either reading of R83."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from pydantic import Field

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.contract import ShiftStrategySpec
from gsi_assess.params import Name, ParamsModel
from gsi_assess.shifting import (
    R83_SPEEDS_HYSTERESIS_KMH,
    GearSequence,
    NotApplicable,
    speeds_reading_sequence,
    standard_sequence,
)

_DESCRIBED = described(__name__, "shift_strategy")


class R83Params(ParamsModel):
    """The gear changes UN/ECE R83 prescribes for the manual NEDC, applied to the cycle driven."""

    name: Name
    strategy: Literal["r83"] = "r83"
    reading: Literal["times", "speeds"] = Field(
        "times", description="How R83's manual prescription is carried onto the trace driven: 'times' shifts "
                             "at R83's gear-change times (the study's STD), 'speeds' upshifts at the road speeds "
                             "at which R83 changes gear (15, 35, 50, 70 km/h), downshifts 0.5 km/h lower, with the "
                             "same de-clutch points (the study's Table 3 reading). The verdict shows the other "
                             "reading for comparison.")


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


def build_r83(params: R83Params, context) -> R83Schedule:
    return R83Schedule(params.name, params.reading)


@hookimpl
def gsi_assess_shift_strategies():
    return [ShiftStrategySpec("r83", R83Params, build_r83, _DESCRIBED["r83"])]
