"""Which part of a pedal-ramp test is usable for the fuel fit (study section 2.1).

The study found that the engine gives no positive tractive force until the pedal is above
about 25 %, and that the force saturates at about 70 %; of 4 minutes of ramps only about
45 % is useful. It also found strong hysteresis between the rising and the falling ramp at
low speed and load. This module makes each of these a setting with the study's value as
default, and accounts for every sample: each one is either used or dropped for one named
reason (:data:`DROP_REASONS`).

Ramp direction is found from the pedal signal (its rate over a 1-s window). The options for
the two directions (``direction``):

* ``average`` (default): per test, the usable samples are put into force bins; in every bin
  that both ramps fill, the mean of the rising and the mean of the falling ramp are averaged.
  The fit uses these averaged points. A lagging fuel signal reads low on the rising and high
  on the falling ramp by the same amount, so averaging cancels the lag to first order, and
  it puts the fit midway through the hysteresis loop;
* ``rising`` or ``falling``: only that ramp's samples;
* ``both``: one surface is fitted to each ramp, the model uses their mean, and the
  difference between the two surfaces is reported.

Whatever the option, the rising-minus-falling difference of every test is reported.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ..params import ParamsModel
from ..units import KMH_PER_M_S
from .recording import RampTest

RISING, HOLD, FALLING = 1, 0, -1

DROP_REASONS = {
    "below_pedal_min": "pedal at or below pedal_min_pct (no positive tractive force)",
    "saturated": "pedal at or above pedal_saturation_pct (full load: used for the full-load curve)",
    "transient": "within transient_s of a ramp end",
    "not_ramping": "pedal not ramping (held)",
    "off_setpoint": "road speed farther than speed_tolerance_kmh from the set-point",
    "force_too_low": "tractive force not above min_force_N",
    "no_fuel_sample": "no fuel sample after shifting the fuel signal by fuel_delay_s",
}
"""Why a sample is not used, in the order the reasons are tested (a sample gets the first that applies)."""

MIN_BIN_SAMPLES = 3
"""A force bin is averaged only when each ramp has at least this many samples in it."""


class SelectionSettings(ParamsModel):
    """Which samples of a pedal-ramp test are used (study section 2.1); defaults are the study's values."""

    pedal_min_pct: float = Field(25.0, ge=0, lt=100, description="Samples at or below this pedal position are "
                                 "not used: no positive tractive force there [%] (study: above 25 %).")
    pedal_saturation_pct: float = Field(70.0, gt=0, le=100, description="Samples at or above this pedal position "
                                        "are saturated (full load): they give the full-load curve, not the fuel "
                                        "fit [%] (study: about 70 %).")
    direction: Literal["average", "rising", "falling", "both"] = Field(
        "average", description="Ramp directions: 'average' (rising and falling averaged in force bins), "
                               "'rising' or 'falling' (one only), 'both' (a surface per direction, their mean used, "
                               "the difference reported).")
    transient_s: float = Field(3.0, ge=0, description="Dropped at each end of every ramp [s].")
    speed_tolerance_kmh: float = Field(1.0, gt=0, description="Samples farther than this from the speed "
                                       "set-point are dropped [km/h].")
    min_force_N: float = Field(0.0, description="Usable samples need a tractive force above this [N].")
    min_ramp_rate_pct_s: float = Field(0.2, gt=0, description="The pedal counts as ramping when it moves faster "
                                       "than this [%/s] (a 2-minute ramp: 0.83 %/s).")
    fuel_delay_s: float = Field(0.0, ge=0, description="Delay of the fuel signal behind force and pedal, e.g. the "
                                "CO2 analyser's transport time [s]; the fuel signal is shifted back by it.")
    average_bins: int = Field(20, ge=2, description="direction 'average': force bins per test.")
    min_full_load_samples: int = Field(10, ge=1, description="Saturated samples a test needs to give a point of "
                                       "the full-load curve.")

    @model_validator(mode="after")
    def _ordered(self):
        if self.pedal_saturation_pct <= self.pedal_min_pct:
            raise ValueError(f"pedal_saturation_pct ({self.pedal_saturation_pct:g}) must be above pedal_min_pct "
                             f"({self.pedal_min_pct:g})")
        return self


@dataclass(frozen=True, eq=False)
class TestSelection:
    """The usable part of one test and why every other sample was dropped."""

    __test__ = False  # not a pytest test class

    test: RampTest
    settings: SelectionSettings
    direction: np.ndarray
    """Ramp direction of each sample: +1 rising, −1 falling, 0 held."""
    fuel_kg_s: np.ndarray
    """Fuel flow aligned with force and pedal (shifted by ``fuel_delay_s``; NaN past the end) [kg/s]."""
    reason: np.ndarray
    """0 where the sample is used, else 1 + the index of its reason in :data:`DROP_REASONS`."""
    full_load: np.ndarray
    """Saturated samples usable for the full-load curve."""

    @property
    def usable(self) -> np.ndarray:
        return self.reason == 0

    @property
    def samples(self) -> int:
        return len(self.reason)

    @property
    def used(self) -> int:
        return int(self.usable.sum())

    @property
    def share_used(self) -> float:
        """Fraction of the test's samples used by the fit [-] (the study: about 0.45)."""
        return self.used / self.samples if self.samples else 0.0

    @property
    def ramp_samples(self) -> int:
        """Samples while the pedal ramps (up or down): the study's '4 minutes of transient data'."""
        return int((self.direction != HOLD).sum())

    @property
    def share_of_ramps(self) -> float:
        """Fraction of the ramp samples used by the fit [-] (the study: 'only about 45 %')."""
        return self.used / self.ramp_samples if self.ramp_samples else 0.0

    def dropped(self) -> dict[str, int]:
        """Samples dropped, by reason."""
        counts = np.bincount(self.reason, minlength=len(DROP_REASONS) + 1)
        return {name: int(counts[k + 1]) for k, name in enumerate(DROP_REASONS)}

    def samples_of(self, direction: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Usable (speed [m/s], force [N], fuel [kg/s]) of one direction (``None``: both)."""
        mask = self.usable if direction is None else self.usable & (self.direction == direction)
        return self.test.speed_m_s[mask], self.test.force_n[mask], self.fuel_kg_s[mask]

    def summary(self) -> dict:
        """JSON-ready account of the test: samples, share used, drops by reason, direction difference."""
        t = self.test
        out = {
            "file": t.source,
            "gear": t.gear,
            "speed_setpoint_kmh": round(t.setpoint_m_s * KMH_PER_M_S, 6),
            "samples": self.samples,
            "duration_s": round(t.duration_s, 6),
            "used": self.used,
            "share_used_pct": round(100.0 * self.share_used, 3),
            "ramp_samples": self.ramp_samples,
            "share_of_ramps_pct": round(100.0 * self.share_of_ramps, 3),
            "full_load_samples": int(self.full_load.sum()),
            "dropped": self.dropped(),
            "fuel_source": t.fuel_source,
        }
        diff = direction_difference(self)
        if diff is not None:
            out["direction_difference"] = diff
        return out


def ramp_direction(time_s: np.ndarray, pedal_frac: np.ndarray, min_rate_pct_s: float) -> np.ndarray:
    """+1 where the pedal rises, −1 where it falls, 0 where it is held (rate over a 1-s window)."""
    n = len(time_s)
    if n < 2:
        return np.zeros(n, dtype=np.int8)
    step = float(np.median(np.diff(time_s)))
    half = max(1, int(round(0.5 / step)))
    hi = np.minimum(np.arange(n) + half, n - 1)
    lo = np.maximum(np.arange(n) - half, 0)
    rate = (pedal_frac[hi] - pedal_frac[lo]) * 100.0 / (time_s[hi] - time_s[lo])
    return np.where(rate > min_rate_pct_s, RISING, np.where(rate < -min_rate_pct_s, FALLING, HOLD)).astype(np.int8)


def _ramp_ends(time_s: np.ndarray, direction: np.ndarray, transient_s: float) -> np.ndarray:
    """Samples within ``transient_s`` of either end of a ramp (a run of constant, non-zero direction)."""
    n = len(direction)
    out = np.zeros(n, dtype=bool)
    if n == 0 or transient_s <= 0:
        return out
    change = np.flatnonzero(np.diff(direction) != 0) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [n]])
    for a, b in zip(starts, ends):
        if direction[a] == HOLD:
            continue
        t = time_s[a:b]
        out[a:b] = (t - t[0] < transient_s) | (t[-1] - t < transient_s)
    return out


def select(test: RampTest, settings: SelectionSettings = SelectionSettings()) -> TestSelection:
    """Classify every sample of ``test``: used by the fit, or dropped for a reason."""
    s = settings
    t = test.time_s
    pedal_pct = test.pedal_frac * 100.0
    direction = ramp_direction(t, test.pedal_frac, s.min_ramp_rate_pct_s)
    if s.fuel_delay_s > 0:
        fuel = np.interp(t + s.fuel_delay_s, t, test.fuel_kg_s, right=np.nan)
    else:
        fuel = test.fuel_kg_s
    off = np.abs(test.speed_m_s - test.setpoint_m_s) * KMH_PER_M_S > s.speed_tolerance_kmh
    transient = _ramp_ends(t, direction, s.transient_s)
    saturated = pedal_pct >= s.pedal_saturation_pct
    checks = {
        "below_pedal_min": pedal_pct <= s.pedal_min_pct,
        "saturated": saturated,
        "transient": transient,
        "not_ramping": direction == HOLD,
        "off_setpoint": off,
        "force_too_low": test.force_n <= s.min_force_N,
        "no_fuel_sample": ~np.isfinite(fuel),
    }
    reason = np.zeros(test.samples, dtype=np.int64)
    for k, name in enumerate(DROP_REASONS):
        reason = np.where((reason == 0) & checks[name], k + 1, reason)
    if test.is_idle:
        reason[:] = 1 + list(DROP_REASONS).index("not_ramping")
    full_load = saturated & ~off & ~transient & (not test.is_idle)
    return TestSelection(test=test, settings=s, direction=direction, fuel_kg_s=fuel, reason=reason,
                         full_load=full_load)


def _binned(selection: TestSelection) -> dict | None:
    """Per-force-bin means of each ramp where both fill the bin (``None`` if there is no such bin)."""
    sel = selection
    rising = sel.usable & (sel.direction == RISING)
    falling = sel.usable & (sel.direction == FALLING)
    if rising.sum() < MIN_BIN_SAMPLES or falling.sum() < MIN_BIN_SAMPLES:
        return None
    f = sel.test.force_n
    lo = max(f[rising].min(), f[falling].min())
    hi = min(f[rising].max(), f[falling].max())
    if not hi > lo:
        return None
    bins = sel.settings.average_bins
    edges = np.linspace(lo, hi, bins + 1)
    means = {}
    for name, mask in (("rising", rising), ("falling", falling)):
        idx = np.clip(np.digitize(f[mask], edges) - 1, 0, bins - 1)
        inside = (f[mask] >= lo) & (f[mask] <= hi)
        idx = idx[inside]
        count = np.bincount(idx, minlength=bins)
        with np.errstate(invalid="ignore", divide="ignore"):
            means[name] = {
                "count": count,
                "speed": np.bincount(idx, sel.test.speed_m_s[mask][inside], bins) / count,
                "force": np.bincount(idx, f[mask][inside], bins) / count,
                "fuel": np.bincount(idx, sel.fuel_kg_s[mask][inside], bins) / count,
            }
    both = (means["rising"]["count"] >= MIN_BIN_SAMPLES) & (means["falling"]["count"] >= MIN_BIN_SAMPLES)
    if not both.any():
        return None
    return {name: {k: v[both] for k, v in m.items()} for name, m in means.items()}


def averaged_points(selection: TestSelection) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Direction ``average``: (speed [m/s], force [N], fuel [kg/s]) midway between the ramps, one per force bin."""
    b = _binned(selection)
    if b is None:
        empty = np.zeros(0)
        return empty, empty, empty
    r, f = b["rising"], b["falling"]
    return (r["speed"] + f["speed"]) / 2.0, (r["force"] + f["force"]) / 2.0, (r["fuel"] + f["fuel"]) / 2.0


def direction_difference(selection: TestSelection) -> dict | None:
    """Rising minus falling ramp fuel rate over the force bins both cover (``None`` without both ramps).

    ``mean_pct`` is the mean of (rising − falling) / mean of the two, ``max_abs_pct`` its largest
    magnitude, ``mean_g_s`` the mean difference in g/s.
    """
    b = _binned(selection)
    if b is None:
        return None
    r, f = b["rising"]["fuel"], b["falling"]["fuel"]
    rel = (r - f) / ((r + f) / 2.0) * 100.0
    return {"bins": int(len(r)), "mean_g_s": round(float(np.mean(r - f)) * 1000.0, 6),
            "mean_pct": round(float(np.mean(rel)), 4), "max_abs_pct": round(float(np.max(np.abs(rel))), 4)}
