"""The dossier's ``uncertainty`` section: how the intervals on modelled results are computed."""

from __future__ import annotations

from pydantic import Field, field_validator

from .. import limits as _limits
from ..params import ParamsModel


class UncertaintySection(ParamsModel):
    """Intervals on every modelled fuel figure and saving: calibration replicates and model-form terms."""
    enabled: bool = Field(True, description="Compute the intervals (they need a model calibrated from recordings; "
                                            "other models are reported without one, with the reason).")
    replicates: int = Field(200, description="Bayesian-bootstrap replicates of the calibration (the ramp tests "
                                             "reweighted, every surface refitted) [-].")
    seed: int = Field(1, ge=0, description="Seed of the replicates' random weights (same seed, same intervals).")
    confidence: float = Field(0.95, description="Confidence level of the intervals [-] (coverage factor from the "
                                                "normal distribution: 1.96 for 0.95).")
    model_form: bool = Field(True, description="Include the error of the model's form, measured by "
                                               "cross-validation (leave a speed set-point out in each mapped gear; "
                                               "leave a mapped gear out for the extrapolated gears).")
    demonstration_threshold_pct: float = Field(0.0, description="A modelled saving counts as demonstrated by the "
                                                               "model only if its whole interval lies above this "
                                                               "[%] (0: the interval excludes zero; an authority "
                                                               "may ask for more, e.g. the 1 % repeatability of a "
                                                               "Type 1 test).")
    idle_block_s: float = Field(5.0, gt=0, description="Length of the blocks the idle recordings are resampled in "
                                                       "[s] (longer than the signal's correlation time).")

    @field_validator("replicates")
    @classmethod
    def _replicates(cls, value: int) -> int:
        if value < 1:
            raise ValueError(f"at least 1 replicate is needed (default 200); to report no intervals write "
                             f"`enabled: false` instead")
        message = _limits.check("replicates", value, "the number of replicates")
        if message:
            raise ValueError(message)
        return value

    @field_validator("confidence")
    @classmethod
    def _confidence(cls, value: float) -> float:
        if not 0.5 < value < 1.0:
            raise ValueError("the confidence level is a fraction between 0.5 and 1 (e.g. 0.95), not a percentage")
        return value
