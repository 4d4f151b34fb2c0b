"""The dossier's ``driver_response`` section: which driver model, its assumptions, how many drivers."""

from __future__ import annotations

from pydantic import ConfigDict, Field, field_validator

from .. import limits as _limits
from ..params import ParamsModel


class DriverResponseSection(ParamsModel):
    """Simulated drivers who follow the indicator's advice or not (on by default, with the model's defaults)."""

    # The fields not declared here belong to the driver model, which validates them (strictly) itself.
    model_config = ConfigDict(extra="allow")
    enabled: bool = Field(True, description="Simulate drivers (needs a GSI schedule).")
    model: str = Field("advice_follower", description="Driver model (a registered plugin name); the other fields of "
                                                      "this section not listed here belong to the model.")
    fallback: str = Field("baseline", description="What drivers do without advice: 'baseline' (each cycle's "
                                                  "baseline), 'typical_driver' (the typical driver's upshift "
                                                  "speeds) or the name of a schedule.")
    drivers: int = Field(2000, description="Simulated drivers per cycle [-].")
    curve_points: int = Field(11, description="Points of the compliance curve, evenly from 0 to 100 % [-].")
    curve_drivers: int = Field(500, description="Simulated drivers per point of the compliance curve [-].")
    seed: int = Field(1, ge=0, description="Seed of the simulated drivers (same seed, same drivers).")

    @field_validator("drivers", "curve_drivers")
    @classmethod
    def _drivers(cls, value: int, info) -> int:
        if value < 1:
            raise ValueError(f"{info.field_name} must be at least 1; to simulate no drivers write `enabled: false`")
        message = _limits.check("drivers", value, f"the number of {info.field_name.replace('_', ' ')}")
        if message:
            raise ValueError(message)
        return value

    @field_validator("curve_points")
    @classmethod
    def _points(cls, value: int) -> int:
        if not 2 <= value <= 101:
            raise ValueError("the compliance curve needs 2 to 101 points (0 % and 100 % at least)")
        return value

    def model_fields_given(self) -> dict:
        """The fields of this section that belong to the driver model (the ones the dossier states)."""
        own = set(type(self).model_fields)
        return {k: v for k, v in self.model_dump().items() if k not in own}
