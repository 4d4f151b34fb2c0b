"""The assessment's own validity: coverage of the curves it relies on, and fuel computed outside the model's domain.

Two kinds of check, both meant to make "nothing is extrapolated silently" true:

Coverage (before anything runs, so ``gsi-assess validate`` refuses too)
    The full-load curve must span every engine speed the simulation asks it about, from the
    minimum drive speed (a slipping clutch holds the engine there when moving off) to the
    maximum engine speed. Outside its points the torque limit is not known: it used to be
    taken as zero, which made every launch "above full load". (A fuel map's own coverage of
    idle is checked where the map is read: :func:`gsi_assess.models.lookup.check_map_covers`.)

Shares outside the validity domain (per cycle and schedule, after the simulation)
    The model's domain (:mod:`gsi_assess.models.validity`) is judged once per gear and
    interval in the per-gear physics (:func:`gsi_assess.simulate.gear_fields`); each reported
    schedule only indexes that mask. The share of the cycle's time and of the schedule's fuel
    computed outside it are given per gear. Above the dossier's limit
    (``validity.outside_domain_limit_pct``, default :data:`DEFAULT_LIMIT_PCT`) the run is
    refused, naming the cycle, schedule, gear and share, unless the dossier says
    ``validity.outside_domain: warn``; any share above zero is a warning on the report's cover.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import UserError
from .results import DomainShare, GearDomainShare, ResultWarning
from .units import G_PER_KG

DEFAULT_LIMIT_PCT = 1.0
"""Default largest share of a schedule's fuel [%] that may be computed outside the model's validity domain.

Why 1 %: an extrapolated fuel rate can be far off (a map extrapolated from 1500 rpm down to idle reads
idle fuelling 31 % low), so a share s outside the domain can bias the total by up to about s × 30 %.
At 1 % that is 0.3 % of the fuel: a tenth of the 3–4 % savings the study measured and below the
≈ 1 % repeatability (CV) of its Type 1 tests, so it cannot change a verdict. Above it the dossier
must say ``validity.outside_domain: warn`` to accept the figure."""


# ------------------------------------------------------------------ coverage of the full-load curve
def full_load_gap(speed_rpm: list[float], min_drive_rpm: float, max_rpm: float) -> str | None:
    """Why a full-load curve (its speeds [rpm]) does not cover min_drive_rpm … max_rpm, or None."""
    low, high = float(speed_rpm[0]), float(speed_rpm[-1])
    problems = []
    if low > min_drive_rpm * (1 + 1e-9):
        problems.append(f"it starts at {low:g} rpm, above the minimum drive speed {min_drive_rpm:g} rpm (gap "
                        f"{min_drive_rpm:g}–{low:g} rpm: the engine pulls there when moving off)")
    if high < max_rpm * (1 - 1e-9):
        problems.append(f"it ends at {high:g} rpm, below the maximum engine speed {max_rpm:g} rpm (gap "
                        f"{high:g}–{max_rpm:g} rpm)")
    if not problems:
        return None
    return ("the full-load curve does not cover the engine speeds the simulation uses: " + "; ".join(problems)
            + "; outside its points the torque limit is unknown")


def check_vehicle_full_load(loaded, context, section) -> None:
    """Refuse a vehicle whose full-load curve misses the minimum drive or maximum engine speed."""
    engine = section.engine
    gap = full_load_gap(engine.full_load.speed_rpm, engine.min_drive_rpm, engine.max_rpm)
    if gap is None:
        return
    hint = (f"give the curve from {engine.min_drive_rpm:g} rpm (or lower) to {engine.max_rpm:g} rpm (or higher), "
            f"or change min_drive_rpm / max_rpm")
    d = loaded.dossier
    if isinstance(d.vehicle, str):
        raise UserError(gap, file=loaded.path, field=f"<vehicle {d.vehicle}>.engine.full_load.speed_rpm",
                        line=loaded.document.line_of(("vehicle",)), hint=hint)
    raise context.error(gap, field="vehicle.engine.full_load.speed_rpm", hint=hint)


# ------------------------------------------------------------------ shares outside the domain
def domain_shares(fields, gears: np.ndarray, fuel_rate_kg_s: np.ndarray) -> list[DomainShare]:
    """The share of time and fuel each gear sequence computes outside the model's validity domain.

    :param fields: the cycle's :class:`~gsi_assess.simulate.GearFields` (with ``outside_domain``).
    :param gears: gear per interval (schedules, intervals).
    :param fuel_rate_kg_s: the fuel rate each schedule uses per interval [kg/s] (schedules, intervals).
    """
    gears = np.atleast_2d(gears)
    cols = np.arange(fields.intervals)[None, :]
    outside = fields.outside_domain[gears, cols]
    unknown = (~fields.domain_known)[gears] & fields.traction[None, :] & (gears > 0)
    fuel_g = np.atleast_2d(fuel_rate_kg_s) * fields.dt_s * G_PER_KG
    duration = fields.intervals * fields.dt_s
    shares = []
    for k in range(len(gears)):
        total_g = float(fuel_g[k].sum())
        by_gear = {}
        for g in np.unique(gears[k][outside[k]]):
            m = outside[k] & (gears[k] == g)
            t = float(m.sum() * fields.dt_s)
            f = float(fuel_g[k][m].sum())
            by_gear[str(int(g))] = GearDomainShare(time_s=t, time_pct=t / duration * 100.0, fuel_g=f,
                                                   fuel_pct=f / total_g * 100.0 if total_g > 0 else 0.0)
        unknown_gears = sorted(int(g) for g in np.unique(gears[k][unknown[k]]))
        t_out = float(outside[k].sum() * fields.dt_s)
        f_out = float(fuel_g[k][outside[k]].sum())
        shares.append(DomainShare(
            known=not unknown_gears,
            time_pct=t_out / duration * 100.0,
            fuel_pct=f_out / total_g * 100.0 if total_g > 0 else 0.0,
            by_gear=by_gear,
            unknown_gears=unknown_gears,
            unknown_fuel_pct=float(fuel_g[k][unknown[k]].sum()) / total_g * 100.0 if total_g > 0 else 0.0,
        ))
    return shares


@dataclass(frozen=True)
class Exceedance:
    cycle: str
    schedule: str
    share: DomainShare

    @property
    def worst_gear(self) -> tuple[str, float]:
        gear, item = max(self.share.by_gear.items(), key=lambda kv: (kv[1].fuel_pct, kv[0]))
        return gear, item.fuel_pct

    def sentence(self) -> str:
        gear, pct = self.worst_gear
        gears = ", ".join(f"gear {g} {v.fuel_pct:.1f} %" for g, v in sorted(self.share.by_gear.items()))
        return (f"on {self.cycle}, schedule {self.schedule} computes {self.share.fuel_pct:.1f} % of its fuel "
                f"({self.share.time_pct:.1f} % of the time) outside the model's validity domain, most in gear "
                f"{gear} ({pct:.1f} %; {gears})")


def domain_summary(domain: dict) -> str:
    """One phrase describing a validity domain (from its ``describe()``)."""
    kind = domain.get("kind")
    if kind == "grid":
        text = (f"the fuel map's grid {domain['speed_rpm'][0]:g}–{domain['speed_rpm'][1]:g} rpm × "
                f"{domain['torque_Nm'][0]:g}–{domain['torque_Nm'][1]:g} N·m")
        if "full_load_speed_rpm" in domain:
            fl = domain["full_load_speed_rpm"]
            text += f", full-load curve {fl[0]:g}–{fl[1]:g} rpm"
        return text
    if kind in ("data", "declared"):
        parts = [f"gear {g['gear']} {g['speed_kmh'][0]:.1f}–{g['speed_kmh'][1]:.1f} km/h × "
                 f"{g['force_N'][0]:.0f}–{g['force_N'][1]:.0f} N" for g in domain.get("gears", [])]
        what = "the region of the surfaces' fit points (by leverage)" if kind == "data" else "the declared ranges"
        return f"{what}: " + "; ".join(parts)
    return f"unknown ({domain.get('reason', 'not declared')})"


def judge_shares(plan, cycle_key: str, cycle_result, where_of: dict[str, str]) -> list[ResultWarning]:
    """Warnings for the schedules of one cycle computed partly outside the domain; refuse above the limit.

    :param where_of: dossier field path of each schedule name (``schedules[k]`` or ``search[i]``).
    :raises UserError: a share above the limit with ``validity.outside_domain: refuse``.
    """
    settings = plan.loaded.dossier.validity
    limit = settings.outside_domain_limit_pct
    warnings = []
    for name, s in cycle_result.schedules.items():
        share = s.validity
        if share is None or not share.fuel_pct:
            continue
        over = Exceedance(cycle_key, name, share)
        if share.fuel_pct > limit and settings.outside_domain == "refuse":
            domain = plan.model_domain.describe()
            raise plan.context.error(
                f"{over.sentence()}: above the limit of {limit:g} % (validity.outside_domain_limit_pct); the "
                f"model's domain is {domain_summary(domain)}",
                field=where_of.get(name, "validity"),
                hint="extend the model's data to what the cycle asks of it, or set validity.outside_domain: warn "
                     "to run with the share stated on the report's cover")
        sentence = over.sentence()
        warnings.append(ResultWarning(
            code="OUTSIDE_VALIDITY_DOMAIN", field=f"cycles.{cycle_key}.schedules.{name}.validity.fuel_pct",
            message=sentence[0].upper() + sentence[1:]
            + (f", above the limit of {limit:g} % accepted by validity.outside_domain: warn"
               if share.fuel_pct > limit else f" (limit {limit:g} %)") + ".",
            value=share.fuel_pct, unit="%", expected=[0.0, limit],
            basis="fuel computed where the model's data do not reach is an extrapolation (models/validity.py)"))
    return warnings


def unknown_domain_warning(plan, cycles) -> ResultWarning | None:
    """One warning when some reported schedule drives in a gear whose validity domain is unknown."""
    used = sorted({g for c in cycles.values() for s in c.schedules.values() if s.validity is not None
                   for g in s.validity.unknown_gears})
    if not used:
        return None
    domain = plan.model_domain.describe()
    worst = max(((s.validity.unknown_fuel_pct, key, s.name) for key, c in cycles.items()
                 for s in c.schedules.values() if s.validity is not None), default=(0.0, "", ""))
    return ResultWarning(
        code="VALIDITY_DOMAIN_UNKNOWN", field="model",
        message=(f"The model's validity domain is unknown for gear(s) {', '.join(map(str, used))} "
                 f"({domain.get('reason', 'not declared')}): up to {worst[0]:.1f} % of a schedule's fuel "
                 f"({worst[2]} on {worst[1]}) cannot be checked against the data behind the model."),
        value=worst[0], unit="%", expected=None,
        basis="a model without a declared domain cannot show that it is used inside its data (models/validity.py)")
