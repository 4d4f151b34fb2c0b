"""The fit: one quadratic fuel surface per gear from the usable ramp data (study section 2.1).

Mapped gears
    fuel rate = c0 + c_v·v + c_f·F + c_vv·v² + c_vf·v·F + c_ff·F² (v road speed, F tractive
    force), least squares on the selected points, in SI and with the coefficients in the
    convention of the ``quadratic`` backend (:mod:`gsi_assess.models.quadratic`). A gear is
    fitted only with enough data (:class:`FitSettings`); otherwise it is refused with the
    reason (:class:`CalibrationRefused`), never fitted silently.

Unmapped gears (extrapolation, study section 4.1: "2 or 3 gears mapped, data extrapolated")
    **Assumption: the fuel rate is a function of engine speed and net engine torque alone,
    the same in every gear** — i.e. the driveline losses inside the map scale with torque
    the same way in every gear. Every mapped gear's points are carried into the engine-speed
    × net-torque domain (ω = v·i/r, T = F·r/i) and from there into the unmapped gear's road
    speed and force; the surface is fitted to them. It is valid only over the engine-speed
    range those data cover, which the diagnostics state as a road-speed range in that gear.

Full load
    The saturated part of every test (pedal at or above saturation, speed on its set-point)
    gives one point of the full-load curve: the median net torque at the median engine speed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydantic import Field

from ..errors import UserError
from ..models.quadratic import QuadraticModel, coefficients_from_si, design_matrix
from ..models.validity import LeverageRegion, ValiditySection, surface_domain, validity_document
from ..params import ParamsModel
from ..units import G_PER_KG, KMH_PER_M_S, RPM_PER_RAD_S
from .recording import RampTest, check_against_vehicle
from .selection import DROP_REASONS, FALLING, RISING, SelectionSettings, TestSelection, averaged_points, \
    direction_difference, select

EXTRAPOLATION_ASSUMPTION = (
    "Unmapped gears: the fuel rate is taken to be a function of engine speed and net engine torque alone, the "
    "same in every gear (driveline losses scale with torque alike in every gear). The mapped gears' data are "
    "carried into that gear's road speed and tractive force through the gear ratios and fitted there; the "
    "surface is valid over the engine-speed range those data cover."
)

VALIDITY_SOURCE = ("the points each surface was fitted to (mapped gears: its ramp recordings; extrapolated gears: "
                   "the mapped gears' points carried through engine speed × net torque)")

FULL_LOAD_MERGE_RPM = 25.0
"""Full-load points from different tests closer than this in engine speed are averaged [rpm]."""


class FitSettings(ParamsModel):
    """When a gear has enough usable data to be fitted; a gear short of any of these is refused."""

    min_setpoints: int = Field(3, ge=3, description="Speed set-points with enough usable data a gear needs "
                               "(at least 3: the surface is quadratic in road speed).")
    min_samples_per_setpoint: int = Field(50, ge=1, description="Usable samples a speed set-point needs to "
                                          "count (5 s at 10 Hz).")
    min_samples: int = Field(300, ge=6, description="Usable samples a gear needs in all.")


class CalibrationRefused(UserError):
    """The data cannot give a calibrated model (too little usable data, gears not covered)."""


@dataclass(eq=False)
class GearFit:
    """The surface of one gear, how it was obtained, and the data behind it (SI units)."""

    gear: int
    kind: str
    """``mapped`` (fitted to this gear's recordings) or ``extrapolated``."""
    coefficients_si: np.ndarray
    """In :data:`~gsi_assess.models.quadratic.COEFFICIENT_NAMES` order, kg/s with v in m/s, F in N."""
    from_gears: tuple[int, ...]
    setpoints_m_s: tuple[float, ...]
    point_speed_m_s: np.ndarray
    """Points the surface was fitted to (averaged per force bin with direction 'average')."""
    point_force_n: np.ndarray
    point_fuel_kg_s: np.ndarray
    sample_speed_m_s: np.ndarray
    """Usable samples of the directions used, for the residual statistics and figures."""
    sample_force_n: np.ndarray
    sample_fuel_kg_s: np.ndarray
    sample_setpoint_m_s: np.ndarray
    sample_direction: np.ndarray
    direction_coefficients: dict[str, np.ndarray] | None = None
    """direction 'both': the surface of each ramp direction."""
    selections: tuple[TestSelection, ...] = ()
    """The ramp tests whose data the surface was fitted to (for an extrapolated gear: every mapped gear's)."""
    diagnostics: dict = field(default_factory=dict)

    def fuel_rate_kg_s(self, speed_m_s, force_n) -> np.ndarray:
        return design_matrix(speed_m_s, force_n) @ self.coefficients_si


@dataclass(frozen=True, eq=False)
class FullLoadPoints:
    """The full-load curve found in the saturated data: net engine torque against engine speed."""

    speed_rad_s: np.ndarray
    torque_nm: np.ndarray
    tests: np.ndarray
    """Number of tests averaged into each point."""


@dataclass(eq=False)
class Calibration:
    """Everything a calibration produced: surfaces, diagnostics and the data behind them."""

    vehicle: object
    selection_settings: SelectionSettings
    fit_settings: FitSettings
    selections: list[TestSelection]
    """The ramp tests (idle recordings excluded), in input order."""
    gears: dict[int, GearFit]
    full_load: FullLoadPoints
    idle_fuel_kg_s: float
    idle_source: str
    idle_tests: list[RampTest] = field(default_factory=list)

    @property
    def mapped_gears(self) -> list[int]:
        return sorted(g for g, f in self.gears.items() if f.kind == "mapped")

    @property
    def extrapolated_gears(self) -> list[int]:
        return sorted(g for g, f in self.gears.items() if f.kind == "extrapolated")

    @property
    def coefficients_si(self) -> dict[int, np.ndarray]:
        return {g: f.coefficients_si for g, f in sorted(self.gears.items())}

    @property
    def share_used(self) -> float:
        """Fraction of all ramp-test samples the fit used [-] (the study: about 0.45)."""
        total = sum(s.samples for s in self.selections)
        return sum(s.used for s in self.selections) / total if total else 0.0

    @property
    def figure_gears(self) -> dict[str, int]:
        """Gear of the single-gear figures: the study's (Figure 2: 4th, Figure 3: 3rd) when mapped."""
        mapped = self.mapped_gears
        return {"fuel_vs_force": 4 if 4 in mapped else mapped[-1],
                "bsfc": 3 if 3 in mapped else mapped[len(mapped) // 2]}

    def describe_source(self) -> str:
        files = sorted({s.test.source for s in self.selections} | {t.source for t in self.idle_tests})
        text = (f"calibrated from {len(self.selections)} pedal-ramp test(s) in {len(files)} file(s); gears "
                f"{', '.join(map(str, self.mapped_gears))} mapped")
        if self.extrapolated_gears:
            text += f", gears {', '.join(map(str, self.extrapolated_gears))} extrapolated through engine speed × net torque"
        return text

    def validity_document(self) -> dict:
        """The surfaces' validity domain in model-file form: per gear, the fit points' region (by leverage)."""
        regions = {g: LeverageRegion.of_points(f.point_speed_m_s, f.point_force_n) for g, f in self.gears.items()}
        return validity_document(regions, VALIDITY_SOURCE)

    def model(self, source: str | None = None) -> "CalibratedModel":
        """The calibrated model (a :class:`~gsi_assess.models.quadratic.QuadraticModel`); its validity domain is
        read from :meth:`validity_document`, exactly as from a model file written by ``gsi-assess calibrate``."""
        domain = surface_domain(ValiditySection.model_validate(self.validity_document()), default_reason="")
        return CalibratedModel(coefficients_si=self.coefficients_si, idle_fuel_rate_kg_s=self.idle_fuel_kg_s,
                               source=source or self.describe_source(), validity_domain=domain, calibration=self)

    def diagnostics(self) -> dict:
        """JSON-ready diagnostics: settings, data used, per-gear fit quality, full-load curve."""
        v = self.vehicle
        samples = sum(s.samples for s in self.selections)
        used = sum(s.used for s in self.selections)
        ramp = sum(s.ramp_samples for s in self.selections)
        dropped = {name: sum(s.dropped()[name] for s in self.selections) for name in DROP_REASONS}
        declared = v.full_load(self.full_load.speed_rad_s)
        with np.errstate(divide="ignore", invalid="ignore"):
            diff = np.where(declared > 0, (self.full_load.torque_nm - declared) / declared * 100.0, np.nan)
        return {
            "method": ("pedal-ramp calibration at steady speeds (study section 2.1): one quadratic fuel surface per "
                       "gear in road speed and tractive force, least squares"),
            "assumption": EXTRAPOLATION_ASSUMPTION if self.extrapolated_gears else "",
            "settings": {"selection": self.selection_settings.model_dump(), "fit": self.fit_settings.model_dump()},
            "data": {
                "files": len({s.test.source for s in self.selections} | {t.source for t in self.idle_tests}),
                "tests": len(self.selections),
                "samples": samples,
                "used": used,
                "share_used_pct": _r(100.0 * used / samples if samples else 0.0),
                "ramp_samples": ramp,
                "share_of_ramps_pct": _r(100.0 * used / ramp if ramp else 0.0),
                "dropped": dropped,
                "drop_reasons": dict(DROP_REASONS),
            },
            "idle": {"fuel_g_s": _r(self.idle_fuel_kg_s * G_PER_KG), "source": self.idle_source},
            "figures": self.figure_gears,
            "mapped_gears": self.mapped_gears,
            "extrapolated_gears": self.extrapolated_gears,
            "gears": [self.gears[g].diagnostics for g in sorted(self.gears)],
            "full_load": {
                "speed_rpm": [_r(x * RPM_PER_RAD_S) for x in self.full_load.speed_rad_s],
                "torque_Nm": [_r(x) for x in self.full_load.torque_nm],
                "tests": [int(x) for x in self.full_load.tests],
                "declared_torque_Nm": [_r(x) for x in declared],
                "difference_pct": [None if not np.isfinite(x) else _r(x) for x in diff],
            },
            "tests": [s.summary() for s in self.selections],
        }


@dataclass(frozen=True)
class CalibratedModel(QuadraticModel):
    """A :class:`~gsi_assess.models.quadratic.QuadraticModel` that knows its calibration.

    ``describe()`` adds the diagnostics under ``calibration``; :attr:`calibration` keeps the
    data (selected samples, fitted points, full-load points) for the report's figures.
    """

    backend: str = "ramp_calibration"
    calibration: Calibration | None = field(default=None, compare=False, repr=False)

    def describe(self) -> dict:
        out = super().describe()
        if self.calibration is not None:
            out["calibration"] = self.calibration.diagnostics()
        return out


# ---------------------------------------------------------------------- helpers
def _r(x, digits: int = 6) -> float:
    """``x`` to ``digits`` significant digits, as a plain float (stable, readable YAML and JSON)."""
    return float(f"{float(x):.{digits}g}")


def _lstsq(speed: np.ndarray, force: np.ndarray, fuel: np.ndarray) -> np.ndarray:
    a = design_matrix(speed, force)
    scale = np.max(np.abs(a), axis=0)
    scale[scale == 0] = 1.0
    coef, *_ = np.linalg.lstsq(a / scale, fuel, rcond=None)
    return coef / scale


def _range(values: np.ndarray, factor: float = 1.0) -> list[float]:
    return [_r(values.min() * factor), _r(values.max() * factor)] if len(values) else []


def _residual_stats(coef: np.ndarray, speed, force, fuel) -> dict:
    res = (fuel - design_matrix(speed, force) @ coef) * G_PER_KG
    total = np.sum((fuel - fuel.mean()) ** 2) * G_PER_KG**2
    rmse = float(np.sqrt(np.mean(res**2)))
    return {
        "r2": _r(1.0 - np.sum(res**2) / total) if total > 0 else None,
        "rmse_g_s": _r(rmse),
        "rmse_pct": _r(rmse / (fuel.mean() * G_PER_KG) * 100.0),
        "residual_g_s": {
            "mean": _r(res.mean()), "sd": _r(res.std(ddof=1) if len(res) > 1 else 0.0),
            "p5": _r(np.percentile(res, 5)), "p50": _r(np.percentile(res, 50)), "p95": _r(np.percentile(res, 95)),
            "max_abs": _r(np.abs(res).max()),
        },
    }


def point_sets(sel: list[TestSelection], direction: str) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The point sets (speed [m/s], force [N], fuel [kg/s]) one surface each is fitted to, from the tests
    ``sel`` (several sets for direction 'both'; the model is the mean of their surfaces)."""
    def cat(parts):
        return tuple(np.concatenate([p[k] for p in parts]) if parts else np.zeros(0) for k in range(3))

    if direction == "average":
        return [cat([averaged_points(s) for s in sel])]
    if direction == "rising":
        return [cat([s.samples_of(RISING) for s in sel])]
    if direction == "falling":
        return [cat([s.samples_of(FALLING) for s in sel])]
    return [cat([s.samples_of(RISING) for s in sel]), cat([s.samples_of(FALLING) for s in sel])]


def _directions_used(direction: str) -> tuple[int, ...]:
    return {"rising": (RISING,), "falling": (FALLING,)}.get(direction, (RISING, FALLING))


def _refusal(gear: int, sels: list[TestSelection], reason: str, fit: FitSettings) -> CalibrationRefused:
    lines = []
    for s in sels:
        drops = sorted(((n, k) for k, n in s.dropped().items() if n), reverse=True)[:3]
        detail = "; ".join(f"{DROP_REASONS[k].split(' (')[0]}: {n}" for n, k in drops)
        lines.append(f"{s.test.label}: {s.used} of {s.samples} samples usable ({detail})")
    return CalibrationRefused(
        f"gear {gear} cannot be calibrated: {reason}. " + " | ".join(lines),
        field="recordings",
        hint=(f"record ramps at {fit.min_setpoints} or more road speeds in gear {gear} reaching beyond the pedal "
              f"threshold, relax the selection settings, or drop the gear's recordings and extrapolate it"))


def _fit_mapped(gear: int, sels: list[TestSelection], settings: SelectionSettings, fit: FitSettings,
                vehicle) -> GearFit:
    directions = _directions_used(settings.direction)
    # Which set-points have enough usable samples (of the directions the fit uses)?
    counts: dict[float, int] = {}
    points_per_setpoint: dict[float, int] = {}
    for s in sels:
        key = round(s.test.setpoint_m_s * KMH_PER_M_S, 1)
        n = int((s.usable & np.isin(s.direction, directions)).sum())
        counts[key] = counts.get(key, 0) + n
        if settings.direction == "average":
            points_per_setpoint[key] = points_per_setpoint.get(key, 0) + len(averaged_points(s)[0])
    good = sorted(k for k, n in counts.items() if n >= fit.min_samples_per_setpoint
                  and (settings.direction != "average" or points_per_setpoint.get(k, 0) >= 3))
    total = sum(counts.values())
    which = {"rising": "rising-ramp ", "falling": "falling-ramp "}.get(settings.direction, "")
    if total < fit.min_samples:
        raise _refusal(gear, sels, f"{total} usable {which}samples, fewer than the {fit.min_samples} needed "
                                   f"(fit.min_samples)", fit)
    if len(good) < fit.min_setpoints:
        listed = ", ".join(f"{k:g}" for k in good) or "none"
        extra = (" (direction 'average' also needs both ramps to cover common forces: at least 3 averaged points)"
                 if settings.direction == "average" else "")
        raise _refusal(gear, sels, f"only {len(good)} speed set-point(s) have {fit.min_samples_per_setpoint} or more "
                                   f"usable {which}samples ({listed} km/h){extra}; a surface quadratic in road speed "
                                   f"needs {fit.min_setpoints} (fit.min_setpoints)", fit)
    used = [s for s in sels if round(s.test.setpoint_m_s * KMH_PER_M_S, 1) in good]
    sets = point_sets(used, settings.direction)
    coefs = [_lstsq(*pts) for pts in sets]
    coef = np.mean(coefs, axis=0)
    sample_parts = [(s.test.speed_m_s[m], s.test.force_n[m], s.fuel_kg_s[m],
                     np.full(int(m.sum()), s.test.setpoint_m_s), s.direction[m])
                    for s in used for m in [s.usable & np.isin(s.direction, directions)]]
    sv, sf, sfuel, ssp, sdir = (np.concatenate([p[k] for p in sample_parts]) for k in range(5))
    pv, pf, pfuel = (np.concatenate([p[k] for p in sets]) for k in range(3))
    result = GearFit(gear=gear, kind="mapped", coefficients_si=coef, from_gears=(gear,),
                     setpoints_m_s=tuple(k / KMH_PER_M_S for k in good), point_speed_m_s=pv, point_force_n=pf,
                     point_fuel_kg_s=pfuel, sample_speed_m_s=sv, sample_force_n=sf, sample_fuel_kg_s=sfuel,
                     sample_setpoint_m_s=ssp, sample_direction=sdir,
                     direction_coefficients=({"rising": coefs[0], "falling": coefs[1]}
                                             if settings.direction == "both" else None),
                     selections=tuple(used))
    all_samples = sum(s.samples for s in sels)
    diffs = [d for d in (direction_difference(s) for s in sels) if d is not None]
    extra = {
        "share_used_pct": _r(100.0 * sum(s.used for s in sels) / all_samples),
        "tests": len(sels),
        "skipped_setpoints_kmh": sorted(k for k in counts if k not in good),
    }
    if diffs:
        extra["direction_difference"] = {"mean_pct": _r(np.mean([d["mean_pct"] for d in diffs])),
                                         "max_abs_pct": _r(max(d["max_abs_pct"] for d in diffs))}
    if settings.direction == "both":
        a, b = (design_matrix(sv, sf) @ c for c in coefs)
        extra["direction_surfaces_difference"] = {
            "mean_pct": _r(np.mean((a - b) / ((a + b) / 2)) * 100.0),
            "rms_g_s": _r(np.sqrt(np.mean((a - b) ** 2)) * G_PER_KG)}
    result.diagnostics = _gear_diagnostics(result, vehicle, extra)
    return result


def _gear_diagnostics(fit: GearFit, vehicle, extra: dict) -> dict:
    k = vehicle.engine_speed_per_road_speed(fit.gear)
    to_torque = vehicle.wheel_radius_m / vehicle.overall_ratio(fit.gear)
    out = {
        "gear": fit.gear,
        "kind": fit.kind,
        "from_gears": list(fit.from_gears),
        "setpoints_kmh": [_r(v * KMH_PER_M_S) for v in fit.setpoints_m_s],
        "samples": int(len(fit.sample_fuel_kg_s)),
        "points": int(len(fit.point_fuel_kg_s)),
    }
    out.update(_residual_stats(fit.coefficients_si, fit.sample_speed_m_s, fit.sample_force_n, fit.sample_fuel_kg_s))
    out["speed_range_kmh"] = _range(fit.sample_speed_m_s, KMH_PER_M_S)
    out["force_range_N"] = _range(fit.sample_force_n)
    out["engine_speed_range_rpm"] = _range(fit.sample_speed_m_s, k * RPM_PER_RAD_S)
    out["torque_range_Nm"] = _range(fit.sample_force_n, to_torque)
    out["coefficients"] = {name: float(f"{value:.10g}") for name, value in coefficients_from_si(fit.coefficients_si).items()}
    out.update(extra)
    return out


def _extrapolate(gear: int, mapped: dict[int, GearFit], settings: SelectionSettings, vehicle) -> GearFit:
    """The surface of an unmapped gear from the mapped gears' data, through engine speed × net torque."""
    ratio_e = vehicle.overall_ratio(gear)
    sources = sorted(mapped)

    def carry(g, speed, force):
        # Same engine speed and net torque: v_e = v·R_g/R_e, F_e = F·R_e/R_g.
        ratio_g = vehicle.overall_ratio(g)
        return speed * ratio_g / ratio_e, force * ratio_e / ratio_g

    # Re-build the fit point sets per direction so that 'both' still fits each ramp separately.
    by_direction: list[list] = []
    for g in sources:
        f = mapped[g]
        if settings.direction == "both":
            for d, slot in ((RISING, 0), (FALLING, 1)):
                m = f.sample_direction == d
                while len(by_direction) <= slot:
                    by_direction.append([])
                by_direction[slot].append((*carry(g, f.sample_speed_m_s[m], f.sample_force_n[m]), f.sample_fuel_kg_s[m]))
        else:
            if not by_direction:
                by_direction.append([])
            by_direction[0].append((*carry(g, f.point_speed_m_s, f.point_force_n), f.point_fuel_kg_s))
    sets = [tuple(np.concatenate([p[k] for p in parts]) for k in range(3)) for parts in by_direction]
    coefs = [_lstsq(*pts) for pts in sets]
    coef = np.mean(coefs, axis=0)
    sv, sf, sfuel, ssp, sdir = [], [], [], [], []
    for g in sources:
        f = mapped[g]
        v, force = carry(g, f.sample_speed_m_s, f.sample_force_n)
        sv.append(v)
        sf.append(force)
        sfuel.append(f.sample_fuel_kg_s)
        ssp.append(f.sample_setpoint_m_s * vehicle.overall_ratio(g) / ratio_e)
        sdir.append(f.sample_direction)
    pv, pf, pfuel = (np.concatenate([p[k] for p in sets]) for k in range(3))
    result = GearFit(gear=gear, kind="extrapolated", coefficients_si=coef, from_gears=tuple(sources),
                     setpoints_m_s=(), point_speed_m_s=pv, point_force_n=pf, point_fuel_kg_s=pfuel,
                     sample_speed_m_s=np.concatenate(sv), sample_force_n=np.concatenate(sf),
                     sample_fuel_kg_s=np.concatenate(sfuel), sample_setpoint_m_s=np.concatenate(ssp),
                     sample_direction=np.concatenate(sdir),
                     direction_coefficients=({"rising": coefs[0], "falling": coefs[1]}
                                             if settings.direction == "both" else None),
                     selections=tuple(s for g in sources for s in mapped[g].selections))
    result.diagnostics = _gear_diagnostics(result, vehicle, {"valid_speed_range_kmh": _range(result.sample_speed_m_s,
                                                                                              KMH_PER_M_S)})
    return result


def extract_full_load(selections: list[TestSelection], vehicle, min_samples: int) -> FullLoadPoints:
    """Full-load points (median engine speed, median net torque) of every test's saturated part."""
    pts = []
    for s in selections:
        m = s.full_load
        if m.sum() < min_samples:
            continue
        t = s.test
        omega = float(np.median(t.speed_m_s[m])) * vehicle.engine_speed_per_road_speed(t.gear)
        torque = float(np.median(t.force_n[m])) * vehicle.wheel_radius_m / vehicle.overall_ratio(t.gear)
        pts.append((omega, torque))
    pts.sort()
    merged: list[list] = []
    for omega, torque in pts:
        if merged and (omega - merged[-1][0][-1]) * RPM_PER_RAD_S < FULL_LOAD_MERGE_RPM:
            merged[-1][0].append(omega)
            merged[-1][1].append(torque)
        else:
            merged.append([[omega], [torque]])
    return FullLoadPoints(speed_rad_s=np.array([np.mean(m[0]) for m in merged]),
                          torque_nm=np.array([np.mean(m[1]) for m in merged]),
                          tests=np.array([len(m[0]) for m in merged], dtype=int))


def calibrate(tests: list[RampTest], vehicle, *, selection: SelectionSettings = SelectionSettings(),
              fit: FitSettings = FitSettings(), extrapolate: list[int] | tuple[int, ...] = (),
              idle_fuel_kg_s: float | None = None) -> Calibration:
    """Calibrate a quadratic model of ``vehicle`` from ramp ``tests``.

    :param tests: ramp tests (and optional idle recordings, gear 0) of the mapped gears.
    :param extrapolate: unmapped gears to extrapolate; every gear of the vehicle must be mapped or listed here.
    :param idle_fuel_kg_s: idle fuelling [kg/s]; default: the mean of the idle recordings.
    :raises CalibrationRefused: a gear with too little usable data, a gear neither mapped nor extrapolated, no idle
        fuelling. (Its ``field`` is the calibration setting concerned: ``recordings``, ``extrapolate`` or
        ``idle_fuel_g_s``.)
    :raises UserError: a test that does not fit the vehicle (gear, engine speed).
    """
    for t in tests:
        check_against_vehicle(t, vehicle)
    idle_tests = [t for t in tests if t.is_idle]
    ramp_tests = [t for t in tests if not t.is_idle]
    selections = [select(t, selection) for t in ramp_tests]
    by_gear: dict[int, list[TestSelection]] = {}
    for s in selections:
        by_gear.setdefault(s.test.gear, []).append(s)
    gears = list(range(1, vehicle.gear_count + 1))
    extrapolate = list(dict.fromkeys(int(g) for g in extrapolate))
    for g in extrapolate:
        if g not in gears:
            raise CalibrationRefused(f"cannot extrapolate gear {g}: the vehicle has gears 1–{vehicle.gear_count}",
                                     field="extrapolate")
        if g in by_gear:
            raise CalibrationRefused(f"gear {g} has recordings and is also listed to be extrapolated",
                                     field="extrapolate",
                                     hint=f"remove gear {g} from extrapolate, or drop its recordings")
    if not by_gear:
        raise CalibrationRefused("no ramp test among the recordings (only idle recordings)", field="recordings",
                                 hint="add pedal-ramp recordings of at least one gear")
    missing = [g for g in gears if g not in by_gear and g not in extrapolate]
    if missing:
        raise CalibrationRefused(
            f"gear(s) {', '.join(map(str, missing))} have no recordings and are not listed to be extrapolated",
            field="extrapolate",
            hint=f"add them to extrapolate (mapped: {', '.join(map(str, sorted(by_gear)))}), or add recordings")

    fits = {g: _fit_mapped(g, by_gear[g], selection, fit, vehicle) for g in sorted(by_gear)}
    mapped = dict(fits)
    for g in sorted(extrapolate):
        fits[g] = _extrapolate(g, mapped, selection, vehicle)

    if idle_fuel_kg_s is not None:
        idle, idle_source = float(idle_fuel_kg_s), "given (idle_fuel_g_s)"
    elif idle_tests:
        idle = float(np.mean(np.concatenate([t.fuel_kg_s for t in idle_tests])))
        idle_source = "mean of the idle recording(s) " + ", ".join(t.source for t in idle_tests)
    else:
        raise CalibrationRefused("the idle fuelling is unknown: no idle recording (gear 0, standstill) among the "
                                 "recordings", field="idle_fuel_g_s",
                                 hint="add an idle recording, or give idle_fuel_g_s")
    if not idle > 0:
        raise CalibrationRefused(f"the idle fuelling from the idle recording(s) is {idle * G_PER_KG:g} g/s; it must "
                                 f"be positive", field="recordings")
    return Calibration(vehicle=vehicle, selection_settings=selection, fit_settings=fit, selections=selections,
                       gears=dict(sorted(fits.items())), full_load=extract_full_load(
                           selections, vehicle, selection.min_full_load_samples),
                       idle_fuel_kg_s=idle, idle_source=idle_source, idle_tests=idle_tests)


__all__ = ["Calibration", "CalibratedModel", "CalibrationRefused", "EXTRAPOLATION_ASSUMPTION",
           "FitSettings", "FullLoadPoints", "GearFit", "calibrate", "extract_full_load"]
