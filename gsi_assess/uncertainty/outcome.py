"""The uncertainty part of results.json: intervals, budgets, and what they cover."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class _Out(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Interval(_Out):
    """A modelled value's interval: the value ± coverage factor × combined standard uncertainty."""

    low: float = Field(description="Lower end, in the unit of the value.")
    high: float = Field(description="Upper end, in the unit of the value.")
    u: float = Field(description="Combined standard uncertainty, in the unit of the value.")


class BudgetItem(_Out):
    """One source's share of the uncertainty of a schedule's total fuel and saving."""

    source: str = Field(description="What the term is, e.g. 'ramp-data scatter' or 'model form, gear 2 (mapped)'.")
    component: Literal["scatter", "model_form"] = Field(description="'scatter': the calibration replicates; "
                                                                    "'model_form': a cross-validation term.")
    gear: int | None = Field(None, description="The gear of a model-form term.")
    u_fuel_g: float = Field(description="Standard uncertainty of the total fuel from this source [g].")
    u_saving_pct: float = Field(description="Standard uncertainty of the total saving from this source "
                                            "[percentage points] (0 for the baseline).")
    share_of_fuel_pct: float = Field(description="Share of the total fuel's variance [%].")
    share_of_saving_pct: float | None = Field(description="Share of the total saving's variance [%] (None for the "
                                                          "baseline).")


class ScheduleUncertainty(_Out):
    """Intervals on one schedule's modelled results on one cycle, per phase and 'total'."""

    fuel_g: dict[str, Interval] = Field(description="Fuel [g].")
    fuel_l_per_100km: dict[str, Interval] = Field(description="Fuel consumption [l/100 km].")
    co2_g_km: dict[str, Interval] = Field(description="CO2 [g/km].")
    saving_pct: dict[str, Interval] = Field(description="Saving against the baseline [%]: baseline and schedule "
                                                        "evaluated with the same calibration replicate (paired).")
    co2_saving_g_km: dict[str, Interval] = Field(description="CO2 saving against the baseline [g/km] (paired).")
    saving_by_kind_pct: dict[str, Interval] = Field(default_factory=dict, description="Saving over the phases of "
                                                                                      "each road type [%].")
    budget: list[BudgetItem] = Field(description="Where the uncertainty of the total comes from.")


class GearModelForm(_Out):
    """How the model-form term of one gear was obtained."""

    gear: int
    kind: Literal["mapped", "extrapolated"]
    method: str = Field(description="How the error was measured.")
    measured: bool = Field(description="False where it could not be measured (see reason): the interval then "
                                       "lacks this gear's model-form term.")
    reason: str = Field("", description="What part of the error could not be measured, and why.")
    source_gear: int | None = Field(None, description="Extrapolated gears: the mapped gear left out to measure it.")
    steps: int = Field(1, description="Extrapolated gears: gear steps from the mapped edge (the error is "
                                      "multiplied by it).")
    rms_error_pct: float | None = Field(None, description="RMS of the error field's relative errors over the ramp "
                                                          "points [%].")


class UncertaintySummary(_Out):
    """What the intervals on modelled results cover, and how they were computed."""

    status: Literal["computed", "not_available", "off"] = Field(description="'computed'; 'not_available' when the "
                                                                            "model has no data to propagate (see "
                                                                            "reason); 'off' when the dossier "
                                                                            "switched it off.")
    reason: str = Field("", description="Why there are no intervals, or what limits them.")
    method: str = Field("", description="How the intervals are computed.")
    covers: list[str] = Field(default_factory=list, description="Sources of uncertainty the intervals include.")
    not_covered: list[str] = Field(default_factory=list, description="Sources they do not include.")
    confidence: float | None = Field(None, description="Confidence level of the intervals [-].")
    coverage_factor: float | None = Field(None, description="k: interval = value ± k·u [-].")
    replicates: int | None = Field(None, description="Calibration replicates.")
    seed: int | None = Field(None, description="Seed of the replicates.")
    tests_resampled: int | None = Field(None, description="Ramp tests the bootstrap reweights.")
    idle: str = Field("", description="How the idle fuelling's uncertainty is treated.")
    model_form: list[GearModelForm] = Field(default_factory=list, description="The model-form term of each gear.")
