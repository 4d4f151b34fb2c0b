"""The driver-response part of results.json: what simulated real drivers get from the indicator."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from ..uncertainty.outcome import Interval


class _Out(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Distribution(_Out):
    """A quantity over the simulated drivers."""

    mean: float = Field(description="Mean over the drivers.")
    sd: float = Field(description="Standard deviation over the drivers.")
    p5: float = Field(description="5th percentile.")
    p50: float = Field(description="Median.")
    p95: float = Field(description="95th percentile.")
    mean_se: float = Field(description="Monte Carlo standard error of the mean (sd / √drivers).")


class CompliancePoint(_Out):
    """The real-world saving at one compliance (a point of the compliance curve)."""

    compliance: float = Field(description="Compliance of the driver model [-] (0…1).")
    saving_pct: Distribution = Field(description="Saving against the fallback over the cycle [%].")
    co2_saving_g_km: float = Field(description="Mean CO2 saving [g/km].")


class DriverCycleResult(_Out):
    """Simulated drivers on one cycle."""

    advice: str = Field(description="Schedule the indicator advises (the verdict's GSI schedule).")
    fallback: str = Field(description="What the drivers do without the indicator (a schedule of the cycle, or the "
                                      "typical driver).")
    advice_segments: int = Field(description="Runs of intervals where advice and fallback differ.")
    advice_events: int = Field(description="Advice shown (segment starts and changes of the advised gear).")
    upshift_events: int = Field(description="Of those, advice to shift up.")
    advised_time_s: float = Field(description="Time in which advice and fallback differ [s].")
    deterministic_saving_pct: float = Field(description="Saving against the fallback with every advice followed "
                                                        "at once [%] (with the baseline as fallback: the "
                                                        "schedule's modelled saving).")
    deterministic_co2_saving_g_km: float = Field(description="The same in CO2 [g/km].")
    saving_pct: dict[str, Distribution] = Field(description="Real-world saving against the fallback per phase and "
                                                            "'total' [%], over the simulated drivers.")
    co2_saving_g_km: Distribution = Field(description="Real-world CO2 saving over the cycle [g/km].")
    followed_time_pct: float = Field(description="Share of the advised time the drivers spend in the advised gear, "
                                                 "averaged over drivers [%].")
    mean_saving_interval_pct: Interval | None = Field(None, description="The mean real-world saving's interval "
                                                                        "from the model's uncertainty (the same "
                                                                        "calibration replicates as every modelled "
                                                                        "saving) [%]; None without intervals.")
    mean_co2_saving_interval_g_km: Interval | None = Field(None, description="The same for the CO2 saving "
                                                                             "[g/km].")
    compliance_curve: list[CompliancePoint] = Field(description="Saving as a function of compliance, 0 to 100 %.")


class DriverResponseResult(_Out):
    """What real drivers get: the indicator's saving when drivers respond as the driver model assumes."""

    status: Literal["computed", "not_available", "off"] = Field(description="'computed'; 'not_available' when there "
                                                                            "is no GSI schedule (see reason); "
                                                                            "'off' when the dossier switched it "
                                                                            "off.")
    reason: str = Field("", description="Why there is no result.")
    model: str | None = Field(None, description="Driver model (a registered plugin name).")
    assumptions: dict = Field(default_factory=dict, description="The driver model's parameters: assumptions about "
                                                                "drivers.")
    compliance: float | None = Field(None, description="The assessed drivers' compliance [-] (the model's "
                                                       "parameter that the compliance curve varies).")
    stated: list[str] = Field(default_factory=list, description="Parameters the dossier states; the others are "
                                                                "defaults.")
    basis: dict[str, str] = Field(default_factory=dict, description="The basis of each parameter's value.")
    fallback: str | None = Field(None, description="The fallback behaviour as given in the dossier.")
    drivers: int | None = Field(None, description="Simulated drivers per cycle.")
    curve_drivers: int | None = Field(None, description="Simulated drivers per point of the compliance curve.")
    seed: int | None = Field(None, description="Seed of the simulated drivers.")
    cycles: dict[str, DriverCycleResult] = Field(default_factory=dict, description="Per cycle.")
    not_simulated: dict[str, str] = Field(default_factory=dict, description="Cycles without a result, with the "
                                                                            "reason.")
