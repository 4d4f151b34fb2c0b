"""The built-in driver models: who follows the indicator's advice, and how fast.

Each is a :class:`~gsi_assess.contract.DriverModel` (registered by
:mod:`gsi_assess.builtins.driver_models` like any plugin's).

Both are assumptions about people, not measurements; every parameter is stated in the dossier's
``driver_response`` section (or its documented default) and printed in the report with its basis.

``advice_follower``
    Every advice event is followed with a probability — ``compliance`` for upshift advice,
    ``downshift_compliance`` (default: the same) for advice to stay in or return to a lower
    gear — independently of the others, after a reaction delay drawn for that event; until then,
    or if not followed, the driver keeps the fallback. Once following, the driver keeps to the
    advice to the end of the segment (until advice and fallback agree again). Optional
    ``concentration`` makes drivers differ: each driver's own compliance is drawn from a Beta
    distribution with mean ``compliance`` (smaller concentration, more different drivers).

``follower_share``
    A share of the drivers follows every advice (after its reaction delay); the others never
    look at the indicator. The same mean saving as ``advice_follower`` at the same compliance
    and no delay, but a very different spread: this is the population of "believers and
    ignorers".
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import Field, field_validator, model_validator

from ..params import ParamsModel
from .situation import AdviceSituation

NEVER = np.iinfo(np.int64).max // 4
"""Switch interval meaning 'not followed' (past the end of any cycle)."""


# ---------------------------------------------------------------------- reaction delays
class _Delay(ParamsModel):
    pass


class NoDelay(_Delay):
    """Advice followed at once."""

    distribution: Literal["none"] = "none"

    def sample(self, rng, shape) -> np.ndarray:
        return np.zeros(shape)


class FixedDelay(_Delay):
    """The same reaction delay for every advice."""

    distribution: Literal["fixed"] = "fixed"
    seconds: float = Field(description="Reaction delay [s].")

    @field_validator("seconds")
    @classmethod
    def _positive(cls, v):
        return _not_negative(v)

    def sample(self, rng, shape) -> np.ndarray:
        return np.full(shape, self.seconds)


class UniformDelay(_Delay):
    """Reaction delay uniform between two values."""

    distribution: Literal["uniform"] = "uniform"
    low_s: float = Field(description="Shortest delay [s].")
    high_s: float = Field(description="Longest delay [s].")

    @field_validator("low_s", "high_s")
    @classmethod
    def _positive(cls, v):
        return _not_negative(v)

    @model_validator(mode="after")
    def _ordered(self):
        if self.high_s < self.low_s:
            raise ValueError(f"high_s ({self.high_s:g}) must not be below low_s ({self.low_s:g})")
        return self

    def sample(self, rng, shape) -> np.ndarray:
        return rng.uniform(self.low_s, self.high_s, shape)


class LognormalDelay(_Delay):
    """Reaction delay log-normally distributed: positive, skewed towards long delays."""

    distribution: Literal["lognormal"] = "lognormal"
    median_s: float = Field(1.5, description="Median delay [s].")
    gsd: float = Field(2.0, gt=1.0, description="Geometric standard deviation [-] (2: a third of the delays "
                                                "below median/2 or above median·2).")

    @field_validator("median_s")
    @classmethod
    def _positive(cls, v):
        return _not_negative(v)

    def sample(self, rng, shape) -> np.ndarray:
        return self.median_s * np.exp(np.log(self.gsd) * rng.standard_normal(shape))


class ExponentialDelay(_Delay):
    """Reaction delay exponentially distributed (memoryless: most advice followed soon, some late)."""

    distribution: Literal["exponential"] = "exponential"
    mean_s: float = Field(description="Mean delay [s].")

    @field_validator("mean_s")
    @classmethod
    def _positive(cls, v):
        return _not_negative(v)

    def sample(self, rng, shape) -> np.ndarray:
        return rng.exponential(self.mean_s, shape) if self.mean_s > 0 else np.zeros(shape)


Delay = Annotated[Union[NoDelay, FixedDelay, UniformDelay, LognormalDelay, ExponentialDelay],
                  Field(discriminator="distribution")]

DELAY_BASIS = ("assumption: the time a driver takes to notice an expected, non-urgent cue on the instrument panel "
               "and make the gear change, of the order of one to a few seconds; no measurement of reactions to "
               "this vehicle's indicator is part of the dossier")
COMPLIANCE_BASIS = ("assumption: no field measurement of how often drivers follow this indicator is part of the "
                    "dossier; the compliance curve gives the saving at every compliance from 0 to 100 %")


def _not_negative(value: float) -> float:
    if value < 0:
        raise ValueError(f"a reaction delay cannot be negative (got {value:g} s); 0 means advice followed at once")
    return value


def _probability(value: float, what: str) -> float:
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{what} is a probability between 0 and 1 (e.g. 0.6 for 60 %), got {value:g}")
    return value


def _switches(situation: AdviceSituation, rng: np.random.Generator, complied: np.ndarray,
              delay: _Delay) -> np.ndarray:
    """Switch interval of each driver in each segment: the earliest followed event plus its reaction delay."""
    drivers = complied.shape[0]
    if situation.segments == 0:
        return np.zeros((drivers, 0), dtype=np.int64)
    delays = situation.delay_intervals(delay.sample(rng, complied.shape))
    candidate = np.where(complied, situation.event_index[None, :] + delays, NEVER)
    first = np.flatnonzero(np.r_[True, situation.event_segment[1:] != situation.event_segment[:-1]])
    return np.minimum.reduceat(candidate, first, axis=1)


# ---------------------------------------------------------------------- advice_follower
class AdviceFollowerParams(ParamsModel):
    """Each advice followed with a probability, after a reaction delay; otherwise the fallback is kept."""

    model: Literal["advice_follower"] = Field("advice_follower", description="The driver model (this one).")
    compliance: float = Field(0.5, description="Probability that an upshift advice is followed [-] (0…1). "
                                               "Default 0.5: " + COMPLIANCE_BASIS + ".")
    downshift_compliance: float | None = Field(None, description="Probability that advice to stay in or return to "
                                                                 "a lower gear is followed [-] (default: "
                                                                 "compliance).")
    concentration: float | None = Field(None, gt=0, description="Drivers differ: each driver's compliance is drawn "
                                                                "from a Beta distribution with mean compliance and "
                                                                "this concentration (a + b) [-]; default: all "
                                                                "drivers alike.")
    delay: Delay = Field(default_factory=LognormalDelay, description="Reaction delay from advice to gear change. "
                                                                     "Default lognormal, median 1.5 s, geometric "
                                                                     "SD 2: " + DELAY_BASIS + ".")

    @field_validator("compliance", "downshift_compliance")
    @classmethod
    def _p(cls, v, info):
        return v if v is None else _probability(v, info.field_name)


@dataclass(frozen=True)
class AdviceFollower:
    params: AdviceFollowerParams

    def _probabilities(self, rng, drivers: int) -> tuple[np.ndarray, np.ndarray]:
        p = self.params.compliance
        down = p if self.params.downshift_compliance is None else self.params.downshift_compliance
        if self.params.concentration is None or p in (0.0, 1.0):
            return np.full(drivers, p), np.full(drivers, down)
        k = self.params.concentration
        own = rng.beta(p * k, (1.0 - p) * k, drivers)
        return own, np.clip(own * (down / p), 0.0, 1.0)

    def switches(self, situation: AdviceSituation, rng: np.random.Generator, drivers: int) -> np.ndarray:
        up, down = self._probabilities(rng, drivers)
        prob = np.where(situation.event_upshift[None, :], up[:, None], down[:, None])
        complied = rng.random((drivers, situation.events)) < prob
        return _switches(situation, rng, complied, self.params.delay)

    def follow(self, situation: AdviceSituation, rng: np.random.Generator, drivers: int) -> np.ndarray:
        return situation.follows_from_switch(self.switches(situation, rng, drivers))

    def at_compliance(self, compliance: float) -> "AdviceFollower":
        return replace(self, params=self.params.model_copy(update={"compliance": compliance}))

    @property
    def compliance(self) -> float:
        return self.params.compliance

    def describe(self) -> dict:
        return self.params.model_dump(mode="json")


# ---------------------------------------------------------------------- follower_share
class FollowerShareParams(ParamsModel):
    """A share of the drivers follows every advice after a reaction delay; the others never do."""

    model: Literal["follower_share"] = Field("follower_share", description="The driver model (this one).")
    share: float = Field(0.5, description="Share of drivers who follow the indicator [-] (0…1). Default 0.5: "
                                          + COMPLIANCE_BASIS + ".")
    delay: Delay = Field(default_factory=LognormalDelay, description="Reaction delay from advice to gear change. "
                                                                     "Default lognormal, median 1.5 s, geometric "
                                                                     "SD 2: " + DELAY_BASIS + ".")

    @field_validator("share")
    @classmethod
    def _p(cls, v):
        return _probability(v, "share")


@dataclass(frozen=True)
class FollowerShare:
    params: FollowerShareParams

    def switches(self, situation: AdviceSituation, rng: np.random.Generator, drivers: int) -> np.ndarray:
        follower = rng.random(drivers) < self.params.share
        complied = np.repeat(follower[:, None], situation.events, axis=1)
        return _switches(situation, rng, complied, self.params.delay)

    def follow(self, situation: AdviceSituation, rng: np.random.Generator, drivers: int) -> np.ndarray:
        return situation.follows_from_switch(self.switches(situation, rng, drivers))

    def at_compliance(self, compliance: float) -> "FollowerShare":
        return replace(self, params=self.params.model_copy(update={"share": compliance}))

    @property
    def compliance(self) -> float:
        return self.params.share

    def describe(self) -> dict:
        return self.params.model_dump(mode="json")


def build_advice_follower(params: AdviceFollowerParams, context) -> AdviceFollower:
    return AdviceFollower(params)


def build_follower_share(params: FollowerShareParams, context) -> FollowerShare:
    return FollowerShare(params)
