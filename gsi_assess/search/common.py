"""Pieces every search strategy shares: building the problem and describing a schedule."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..shifting import threshold_gears
from ..simulate import evaluate
from ..progress import SILENT
from ..units import G_PER_KG, KMH_PER_M_S, RPM_PER_RAD_S, rpm_to_rad_s
from .outcome import FoundSchedule
from .problem import ThresholdProblem

RISING_TOLERANCE_M_S = 1e-9


@dataclass
class SearchSetting:
    """What a search runs on: one cycle, its baseline, the vehicle and the dossier's limits."""

    cycle: object
    """The searched cycle at the simulation rate (:class:`~gsi_assess.cycle.DriveCycle`)."""
    fields: object
    """Its per-gear physics (:class:`~gsi_assess.simulate.GearFields`): what
    :func:`~gsi_assess.simulate.evaluate` simulates gear sequences on."""
    vehicle: object
    """The SI vehicle (:class:`~gsi_assess.vehicle.Vehicle`)."""
    baseline_sequence: object
    """The baseline's gear sequence on this cycle (:class:`~gsi_assess.shifting.GearSequence`); its
    ``declutched`` intervals are the de-clutch points speed-threshold schedules keep."""
    baseline_upshift_kmh: list[float | None] | None
    """First observed upshift speed into each gear 2…G of the baseline [km/h]; None for a gear it never
    shifts into."""
    min_post_upshift_rpm: float | None
    """The dossier's ``constraints.min_post_upshift_rpm``: lowest engine speed right after an upshift [rpm]
    (None: no limit)."""
    min_torque_reserve_nm: float | None
    """The dossier's ``constraints.min_torque_reserve_Nm``: lowest torque reserve under traction [N·m]
    (None: no limit)."""
    phase_names: list[str]
    """Names of the cycle's phases, in order (the keys of a ``fuel_g`` mapping besides ``total``)."""
    progress: Any = SILENT
    """Where the search reports its progress (:class:`gsi_assess.progress.Reporter`)."""

    def problem(self, hysteresis_kmh: float) -> ThresholdProblem:
        return ThresholdProblem(self.fields, self.baseline_sequence.declutched, hysteresis_kmh / KMH_PER_M_S)

    @property
    def min_post_upshift_rad_s(self) -> float:
        return -np.inf if self.min_post_upshift_rpm is None else rpm_to_rad_s(self.min_post_upshift_rpm)

    def rpm_per_m_s(self, gear: int) -> float:
        """Engine speed per road speed in ``gear`` [rpm/(m/s)]."""
        return self.vehicle.engine_speed_per_road_speed(gear) * RPM_PER_RAD_S


def fuel_dict(phase_names: list[str], fuel_kg_by_phase: np.ndarray) -> dict[str, float]:
    out = {name: float(v * G_PER_KG) for name, v in zip(phase_names, fuel_kg_by_phase)}
    out["total"] = float(np.sum(fuel_kg_by_phase) * G_PER_KG)
    return out


def found(setting: SearchSetting, upshift_m_s, fuel_kg_by_phase, mean_reserve, post_rad_s,
          min_reserve=None) -> FoundSchedule:
    post = float(post_rad_s)
    return FoundSchedule(
        upshift_kmh=[float(u * KMH_PER_M_S) for u in np.asarray(upshift_m_s)],
        fuel_g=fuel_dict(setting.phase_names, fuel_kg_by_phase),
        mean_reserve_Nm=None if not np.isfinite(mean_reserve) else float(mean_reserve),
        min_reserve_Nm=None if min_reserve is None or not np.isfinite(min_reserve) else float(min_reserve),
        min_post_upshift_rpm=None if not np.isfinite(post) else post * RPM_PER_RAD_S,
    )


def simulate_thresholds(setting: SearchSetting, problem: ThresholdProblem, upshift_m_s) -> float:
    """Total fuel [g] of one threshold schedule from the full per-sample kernel (for verification)."""
    gears = threshold_gears(setting.fields.speed_m_s, np.asarray(upshift_m_s), problem.hysteresis_m_s,
                            problem.declutched)
    return float(evaluate(setting.fields, gears).fuel_kg[0] * G_PER_KG)


def rising(u: np.ndarray, hysteresis_m_s: float) -> np.ndarray:
    """True where every upshift speed exceeds the previous one by more than the hysteresis; u (S, K)."""
    if u.shape[1] < 2:
        return np.ones(len(u), bool)
    return np.all(u[:, 1:] - hysteresis_m_s > u[:, :-1] + RISING_TOLERANCE_M_S, axis=1)
