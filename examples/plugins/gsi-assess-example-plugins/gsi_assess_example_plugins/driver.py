"""Driver-model plugin: ``glance``, drivers who see the indicator only when they glance at it.

Each simulated driver looks at the instrument panel every ``glance_interval_s`` seconds, from a
moment of their own drawn uniformly within the first interval; an advice shown between two glances
is seen at the next one and then followed with probability ``compliance``. A driver who follows
keeps to the advice until advice and baseline agree again (the end of the advice segment); a
driver who does not keeps the fallback gear. With ``compliance`` 1 and ``glance_interval_s`` 0 the
drivers drive the advice itself; with ``compliance`` 0, the fallback: the two limits every driver
model must reach.

Both parameters are ASSUMPTIONS about drivers, not measurements; the defaults say so.

The contract (:class:`gsi_assess.DriverModelSpec`): ``params_model`` validates the dossier's
``driver_response`` fields besides the pipeline's own (``enabled``, ``fallback``, ``drivers``,
``curve_points``, ``curve_drivers``, ``seed``); ``build(params, context)`` returns a
:class:`gsi_assess.DriverModel`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Literal

from pydantic import Field

from gsi_assess import DriverModelSpec, ParamsModel, hookimpl

if TYPE_CHECKING:
    import numpy as np

    from gsi_assess import AdviceSituation

NOT_FOLLOWED = 2 ** 60
"""Switch interval of an advice not followed: past the end of any cycle (numpy is imported only when drivers
are simulated)."""


class GlanceParams(ParamsModel):
    """Advice seen at the driver's next glance at the panel, then followed with a probability."""

    model: Literal["glance"] = Field("glance", description="The driver model (this one).")
    compliance: float = Field(0.5, ge=0, le=1, description="Probability that an advice, once seen, is followed "
                                                           "[-]. Default 0.5: an assumption; no measurement of "
                                                           "how drivers follow this indicator is part of the "
                                                           "dossier.")
    glance_interval_s: float = Field(4.0, ge=0, le=60, description="Time between two glances at the instrument "
                                                                   "panel [s]. Default 4 s: an assumption of a "
                                                                   "driver who checks the panel every few seconds.")


@dataclass(frozen=True)
class GlanceModel:
    params: GlanceParams

    def switches(self, situation: "AdviceSituation", rng: "np.random.Generator", drivers: int) -> "np.ndarray":
        """Interval from which each driver follows each advice segment (drivers, segments)."""
        import numpy as np

        if situation.segments == 0:
            return np.zeros((drivers, 0), dtype=np.int64)
        interval = self.params.glance_interval_s
        shown_s = situation.time_s[situation.event_index]                                # (events,)
        if interval > 0:
            first_glance_s = rng.uniform(0.0, interval, drivers)[:, None]                # (drivers, 1)
            seen_s = first_glance_s + np.ceil((shown_s[None, :] - first_glance_s) / interval - 1e-12) * interval
        else:
            seen_s = np.broadcast_to(shown_s, (drivers, len(shown_s)))
        followed = rng.random((drivers, situation.events)) < self.params.compliance
        switch = situation.event_index[None, :] + situation.delay_intervals(seen_s - shown_s[None, :])
        candidate = np.where(followed, switch, NOT_FOLLOWED)
        segment_starts = np.flatnonzero(np.r_[True, situation.event_segment[1:] != situation.event_segment[:-1]])
        return np.minimum.reduceat(candidate, segment_starts, axis=1)

    def follow(self, situation: "AdviceSituation", rng: "np.random.Generator", drivers: int) -> "np.ndarray":
        """True where a driver is in the advised gear, False where they keep the fallback (drivers, intervals)."""
        return situation.follows_from_switch(self.switches(situation, rng, drivers))

    def at_compliance(self, compliance: float) -> "GlanceModel":
        return replace(self, params=self.params.model_copy(update={"compliance": compliance}))

    @property
    def compliance(self) -> float:
        return self.params.compliance

    def describe(self) -> dict:
        return self.params.model_dump(mode="json")


def build_glance(params: GlanceParams, context) -> GlanceModel:
    return GlanceModel(params)


@hookimpl
def gsi_assess_driver_models():
    return [DriverModelSpec("glance", GlanceParams, build_glance,
                            "advice seen at the driver's next glance at the panel, then followed with a probability")]
