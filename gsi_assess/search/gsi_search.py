"""The ``gsi_logic`` search: calibrate the rule-based GSI (torque reserve, post-upshift speed, dwell time).

The GSI logic's gear depends on load and on its dwell time, so its parameters
are searched by evaluating each combination sample by sample (about 20 ms per
combination on the NEDC at 10 Hz) and then all of them in one batched fuel
evaluation. The chosen calibration is the lowest-fuel one that is feasible
and meets the dossier's constraints; it is added to every cycle under
``chosen_name``, so the tool outputs a GSI calibration, not only speed
thresholds.
"""

from __future__ import annotations

import itertools
from typing import Literal

import numpy as np
from pydantic import Field

from ..params import Name
from ..workload import WorkItem, count

from ..contract import SearchParams
from ..errors import UserError
from ..gsi_logic import gsi_gears
from ..simulate import evaluate
from ..units import RPM_PER_RAD_S
from .common import SearchSetting, fuel_dict
from .outcome import Out


class GsiSearchParams(SearchParams):
    """Grid over the GSI logic's parameters."""

    strategy: Literal["gsi_logic"] = "gsi_logic"
    cycle: str | None = Field(None, description="Cycle to calibrate on (default: the dossier's first).")
    min_reserve_Nm: list[float] = Field([0.0, 10.0, 20.0, 30.0, 40.0], min_length=1,
                                        description="Torque reserves to try [N·m].")
    min_upshift_rpm: list[float] = Field([1100.0, 1200.0, 1300.0, 1400.0], min_length=1,
                                         description="Minimum post-upshift engine speeds to try [rpm].")
    dwell_s: list[float] = Field([1.0, 2.0, 3.0], min_length=1, description="Dwell times to try [s].")
    chosen_name: Name = Field("GSI-OPT", description="Name of the chosen calibration in the results.")

    def estimated_work(self, setting) -> list[WorkItem]:
        """Every combination of the parameter lists is simulated in full over the cycle."""
        combos = float(len(self.min_reserve_Nm) * len(self.min_upshift_rpm) * len(self.dwell_s))
        what = (f"{len(self.min_reserve_Nm)} × {len(self.min_upshift_rpm)} × {len(self.dwell_s)} parameter "
                f"combinations")
        return [
            WorkItem("search_evaluations", combos, what, field=setting.field),
            WorkItem("schedule_samples", combos * setting.intervals,
                     f"{what} × {count(setting.intervals)} intervals", field=setting.field),
        ]

    def proposed_names(self) -> list[str]:
        return [self.chosen_name]


class GsiCalibration(Out):
    """One combination of the GSI logic's parameters and what it gave on the searched cycle."""

    min_reserve_Nm: float = Field(description="Torque reserve the recommended gear must leave [N·m].")
    min_upshift_rpm: float = Field(description="Lowest engine speed after a recommended upshift [rpm].")
    dwell_s: float = Field(description="Minimum time between two recommendations [s].")
    fuel_g: dict[str, float] = Field(description="Fuel per phase and 'total' [g].")
    feasible: bool = Field(description="True when no sample is infeasible.")
    min_post_upshift_rpm: float | None = Field(description="Lowest engine speed right after an upshift [rpm].")
    mean_reserve_Nm: float | None = Field(description="Mean torque reserve under traction [N·m].")


class GsiSearchResult(Out):
    """Result block of the ``gsi_logic`` search: a grid over the GSI logic's parameters."""

    candidates: int = Field(description="Combinations tried.")
    viable: int = Field(description="Combinations feasible within the constraints.")
    best: GsiCalibration | None = Field(description="Lowest-fuel viable combination; proposed under chosen_name.")
    evaluated: list[GsiCalibration] = Field(description="Every combination tried, in grid order.")


def run_gsi_search(setting: SearchSetting, params: GsiSearchParams, field: str = "search") -> GsiSearchResult:
    combos = list(itertools.product(params.min_reserve_Nm, params.min_upshift_rpm, params.dwell_s))
    declutched = setting.baseline_sequence.declutched
    rows = []
    with setting.progress.step("GSI logic", total=len(combos), unit="calibrations") as task:
        for r, n, d in combos:
            rows.append(gsi_gears(setting.fields, declutched, min_reserve_nm=r, min_upshift_rpm=n, dwell_s=d))
            task.advance()
    gears = np.stack(rows)
    batch = evaluate(setting.fields, gears)
    limit = setting.min_post_upshift_rad_s
    evaluated = []
    for k, (r, n, d) in enumerate(combos):
        post = batch.min_post_upshift_speed_rad_s[k]
        evaluated.append(GsiCalibration(
            min_reserve_Nm=r, min_upshift_rpm=n, dwell_s=d,
            fuel_g=fuel_dict(setting.phase_names, batch.fuel_kg_by_phase[k]),
            feasible=bool(batch.infeasible[k] == 0),
            min_post_upshift_rpm=None if not np.isfinite(post) else float(post * RPM_PER_RAD_S),
            mean_reserve_Nm=None if not np.isfinite(batch.reserve_mean_nm[k]) else float(batch.reserve_mean_nm[k]),
        ))
    ok = [e for e, k in zip(evaluated, range(len(combos)))
          if e.feasible and (not np.isfinite(limit) or (e.min_post_upshift_rpm or 0) >= limit * RPM_PER_RAD_S - 1e-6)]
    if not ok:
        raise UserError(f"no GSI calibration of the {len(combos)} tried is feasible within the constraints",
                        field=field, hint="widen the parameter lists or relax the constraints")
    best = min(ok, key=lambda e: (e.fuel_g["total"], e.min_reserve_Nm, e.min_upshift_rpm, e.dwell_s))
    return GsiSearchResult(candidates=len(combos), viable=len(ok), best=best,
                           evaluated=evaluated)
