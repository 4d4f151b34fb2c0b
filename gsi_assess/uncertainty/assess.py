"""Intervals on an assessment's modelled results: the replicates and model-form terms, per cycle and schedule.

:class:`ModelUncertainty` is built once per run from the calibrated model: the refit design,
R replicate surfaces and idle fuellings, and each gear's model-form error model. For every
cycle :meth:`ModelUncertainty.intervals` evaluates every schedule under every replicate (paired:
the same replicate for baseline and schedule) and under each gear's model-form error, and turns
the spread into intervals and a budget:

* scatter term: the standard deviation over the replicates (of the fuel, and of the saving
  computed per replicate);
* model-form terms: one per gear, the change its cross-validated error field makes;
* combined standard uncertainty u = root-sum-square of the terms (they are independent by
  construction); interval = value ± k·u with k the normal quantile of the confidence level.
"""

from __future__ import annotations

from dataclasses import dataclass
from statistics import NormalDist

import numpy as np

from ..units import G_PER_KG
from .model_form import GearErrorModel, error_models
from .outcome import BudgetItem, GearModelForm, Interval, ScheduleUncertainty, UncertaintySummary
from .propagate import CycleFuel
from .refit import CalibrationDesign
from .settings import UncertaintySection

METHOD = ("Bayesian bootstrap over the ramp tests (each test reweighted with an independent Exp(1) weight, every "
          "surface refitted, the idle recordings resampled in blocks), each replicate evaluated on every schedule "
          "through the cycle's per-gear decomposition; plus, per gear, the error of the surface's form measured by "
          "the ramp data (mapped gears: the surface's lack of fit at its set-points and, beyond them, the error of "
          "predicting the outermost set-point from the others; extrapolated gears: leave a mapped gear out and "
          "extrapolate it from the others). Terms combined as independent standard uncertainties; interval = value ± k·u.")

COVERS = [
    "scatter of the ramp-test data (which tests, at which set-points, happened to be measured)",
    "error of the quadratic form: its lack of fit at the mapped speed set-points, and beyond them the error of "
    "predicting the outermost set-point from the others (cross-validation)",
    "error of extrapolating unmapped gears through engine speed × net torque (cross-validation on the mapped gears)",
    "idle fuelling from the idle recordings (block bootstrap)",
]

NOT_COVERED = [
    "systematic errors of the measurement itself that every test shares (analyser calibration, the tracer's "
    "dynamics at low load, hysteresis that averaging the ramps does not cancel)",
    "differences between steady-state ramp data and transient driving (turbocharger, thermal state: the model is warm)",
    "the vehicle data (road load, inertia, ratios) and the cycle, taken as exact",
]


@dataclass(frozen=True, eq=False)
class Groups:
    """The keys results are reported under and the phases each sums."""

    keys: list[str]
    phases: list[list[int]]
    distance_km: list[float]


def _groups(phase_names: list[str], phase_kinds: list[str], distance_km: list[float]) -> tuple[Groups, Groups]:
    keys = list(phase_names) + ["total"]
    sets = [[j] for j in range(len(phase_names))] + [list(range(len(phase_names)))]
    dist = list(distance_km) + [sum(distance_km)]
    kinds = sorted({k for k in phase_kinds if k})
    kind_sets = [[j for j, k in enumerate(phase_kinds) if k == kind] for kind in kinds]
    return Groups(keys, sets, dist), Groups(kinds, kind_sets, [sum(distance_km[j] for j in s) for s in kind_sets])


def _sum(values: np.ndarray, groups: Groups) -> np.ndarray:
    """Sum over the phases of each group: (items, phases, …) → (items, groups, …)."""
    return np.stack([values[:, s].sum(axis=1) for s in groups.phases], axis=1)


def _saving_pct(fuel: np.ndarray, base: np.ndarray) -> np.ndarray:
    return (base - fuel) / base * 100.0


class ModelUncertainty:
    """Replicates and model-form error models of a calibrated model, for every cycle of a run."""

    def __init__(self, calibration, settings: UncertaintySection) -> None:
        self.settings = settings
        self.design = CalibrationDesign(calibration, idle_block_s=settings.idle_block_s)
        rng = np.random.default_rng(settings.seed)
        weights = self.design.bootstrap_weights(rng, settings.replicates)
        self.coefficients = self.design.coefficients(weights)
        self.idle_kg_s = self.design.idle_replicates(rng, settings.replicates)
        self.errors: dict[int, GearErrorModel] = error_models(self.design) if settings.model_form else {}
        self.k = NormalDist().inv_cdf(0.5 + settings.confidence / 2.0)

    def summary(self) -> UncertaintySummary:
        s = self.settings
        design = self.design
        forms = [GearModelForm(gear=m.gear, kind=m.kind, method=m.method, measured=m.field is not None,
                               reason=m.missing, source_gear=m.source_gear, steps=m.steps,
                               rms_error_pct=None if m.field is None else m.field.rms() * 100.0)
                 for m in self.errors.values()]
        limits = [f"gear {f.gear}: {f.reason}" for f in forms if f.reason]
        covers = list(COVERS) if s.model_form else [COVERS[0], COVERS[3]]
        not_covered = list(NOT_COVERED)
        if not s.model_form:
            not_covered.insert(0, "the error of the model's form (switched off in the dossier: uncertainty.model_form)")
        if limits:
            not_covered.insert(0, "model-form errors that could not be measured: " + "; ".join(limits))
        return UncertaintySummary(
            status="computed",
            reason=("the intervals lack part of the model-form error: " + "; ".join(limits)) if limits else "",
            method=METHOD if s.model_form else METHOD.split("; plus")[0] + ".",
            covers=covers, not_covered=not_covered, confidence=s.confidence, coverage_factor=self.k,
            replicates=s.replicates, seed=s.seed, tests_resampled=len(design.blocks),
            idle=("idle recordings resampled in blocks of "
                  f"{s.idle_block_s:g} s" if design.idle is not None else "idle fuelling given, taken as exact"),
            model_form=forms,
        )

    # ------------------------------------------------------------------ per cycle
    def evaluate(self, fields, items: dict[str, np.ndarray]) -> "CycleEvaluation":
        """Fuel of ``items`` (name → gear sequence or gear use) under every replicate and model-form error."""
        fuel = CycleFuel(fields, items)
        replicate = fuel.fuel_kg(self.coefficients, self.idle_kg_s)
        deltas = {}
        for g, m in self.errors.items():
            if m.field is None:
                continue
            _, v, f = fuel.operating_points(g)
            deltas[g] = fuel.perturbed_kg(g, m.relative_error(self.design, v, f))
        return CycleEvaluation(names=fuel.names, point=fuel.point_fuel_kg(), replicate=replicate, deltas=deltas,
                               kinds={g: m.kind for g, m in self.errors.items()}, k=self.k)


@dataclass(frozen=True, eq=False)
class CycleEvaluation:
    """Fuel [kg] of items on one cycle: point (items, phases), replicates (items, phases, R), and per-gear
    model-form changes (gear → (items, phases))."""

    names: list[str]
    point: np.ndarray
    replicate: np.ndarray
    deltas: dict[int, np.ndarray]
    kinds: dict[int, str]
    k: float

    def index(self, name: str) -> int:
        return self.names.index(name)

    def terms(self, groups: Groups, item: int, base: int):
        """Standard-uncertainty terms of one item against a baseline, per group:
        (label, component, gear, u_fuel_kg, u_diff_kg, u_saving_pct), each array (groups,)."""
        point = _sum(self.point, groups)
        rep = _sum(self.replicate, groups)
        out = []
        s_rep = _saving_pct(rep[item], rep[base])
        out.append(("ramp-data scatter (bootstrap over the ramp tests)", "scatter", None,
                    rep[item].std(axis=-1, ddof=1) if rep.shape[-1] > 1 else np.zeros(len(groups.keys)),
                    (rep[base] - rep[item]).std(axis=-1, ddof=1) if rep.shape[-1] > 1 else np.zeros(len(groups.keys)),
                    s_rep.std(axis=-1, ddof=1) if rep.shape[-1] > 1 else np.zeros(len(groups.keys))))
        s0 = _saving_pct(point[item], point[base])
        for g, d in sorted(self.deltas.items()):
            dd = _sum(d, groups)
            s1 = _saving_pct(point[item] + dd[item], point[base] + dd[base])
            out.append((f"model form, gear {g} ({self.kinds[g]})", "model_form", g, np.abs(dd[item]),
                        np.abs(dd[base] - dd[item]), np.abs(s1 - s0)))
        return out


def saving_interval(evaluation: CycleEvaluation, name: str, baseline: str, saving_pct: float,
                    co2_saving_g_km: float, *, phase_names, phase_kinds, distance_km, fuel) -> tuple[Interval, Interval]:
    """Intervals of a saving over the whole cycle [%] and of its CO2 saving [g/km] (given their values) of item
    ``name`` against ``baseline``: e.g. the mean real-world saving of a mixture of simulated drivers."""
    groups, _ = _groups(phase_names, phase_kinds, distance_km)
    terms = evaluation.terms(groups, evaluation.index(name), evaluation.index(baseline))
    total = len(groups.keys) - 1
    u_saving = float(np.sqrt(sum(t[5][total] ** 2 for t in terms)))
    u_diff_g = float(np.sqrt(sum(t[4][total] ** 2 for t in terms))) * G_PER_KG
    k = evaluation.k
    return (_interval(saving_pct, u_saving, k),
            _interval(co2_saving_g_km, u_diff_g * fuel.co2_per_fuel / groups.distance_km[total], k))


def _interval(value: float, u: float, k: float) -> Interval:
    return Interval(low=float(value - k * u), high=float(value + k * u), u=float(u))


def schedule_uncertainty(evaluation: CycleEvaluation, name: str, baseline: str, result, *, phase_names, phase_kinds,
                         distance_km, fuel) -> ScheduleUncertainty:
    """The intervals of one :class:`~gsi_assess.results.ScheduleResult` ``result`` and its budget."""
    groups, kinds = _groups(phase_names, phase_kinds, distance_km)
    item, base = evaluation.index(name), evaluation.index(baseline)
    k = evaluation.k
    terms = evaluation.terms(groups, item, base)
    u_fuel_g = np.sqrt(sum(t[3] ** 2 for t in terms)) * G_PER_KG
    u_diff_g = np.sqrt(sum(t[4] ** 2 for t in terms)) * G_PER_KG
    u_saving = np.sqrt(sum(t[5] ** 2 for t in terms))
    fuel_g, litres, co2, saving, co2_saving = {}, {}, {}, {}, {}
    for j, key in enumerate(groups.keys):
        d = groups.distance_km[j]
        fuel_g[key] = _interval(result.fuel_g[key], u_fuel_g[j], k)
        litres[key] = _interval(result.fuel_l_per_100km[key], u_fuel_g[j] / G_PER_KG / fuel.density_kg_per_l / d
                                * 100.0, k)
        co2[key] = _interval(result.co2_g_km[key], u_fuel_g[j] * fuel.co2_per_fuel / d, k)
        saving[key] = _interval(result.saving_pct[key], u_saving[j], k)
        co2_saving[key] = _interval(result.co2_saving_g_km[key], u_diff_g[j] * fuel.co2_per_fuel / d, k)
    by_kind = {}
    if kinds.keys:
        kind_terms = evaluation.terms(kinds, item, base)
        u_kind = np.sqrt(sum(t[5] ** 2 for t in kind_terms))
        by_kind = {key: _interval(result.saving_by_kind_pct[key], u_kind[j], k)
                   for j, key in enumerate(kinds.keys) if key in result.saving_by_kind_pct}
    total = len(groups.keys) - 1
    var_fuel = sum(t[3][total] ** 2 for t in terms)
    var_saving = sum(t[5][total] ** 2 for t in terms)
    budget = [BudgetItem(source=label, component=component, gear=gear, u_fuel_g=float(uf[total] * G_PER_KG),
                         u_saving_pct=float(us[total]),
                         share_of_fuel_pct=float(100.0 * uf[total] ** 2 / var_fuel) if var_fuel > 0 else 0.0,
                         share_of_saving_pct=(None if item == base else
                                              float(100.0 * us[total] ** 2 / var_saving) if var_saving > 0 else 0.0))
              for label, component, gear, uf, _, us in terms]
    return ScheduleUncertainty(fuel_g=fuel_g, fuel_l_per_100km=litres, co2_g_km=co2, saving_pct=saving,
                               co2_saving_g_km=co2_saving, saving_by_kind_pct=by_kind, budget=budget)


def _no_interval_reason(model) -> str:
    backend = getattr(model, "backend", "?")
    if backend == "quadratic":
        return ("the quadratic surfaces are given without the data they were fitted to, so there is nothing to "
                "propagate: the modelled results carry no interval (intervals need the ramp recordings: model "
                "backend ramp_calibration)")
    if backend == "lookup":
        return ("the fuel map is given without the data or the uncertainty behind it, so there is nothing to "
                "propagate: the modelled results carry no interval")
    return (f"the {backend} model offers no calibration data to propagate: the modelled results carry no interval")


def assess_uncertainty(plan, cycles: dict, artefacts: dict) -> tuple[UncertaintySummary, ModelUncertainty | None]:
    """Attach intervals to every schedule of every cycle in ``cycles`` (in place); return what they cover and the
    :class:`ModelUncertainty` (None when there are no intervals)."""
    from ..calibration.fit import Calibration

    settings = plan.loaded.dossier.uncertainty
    if not settings.enabled:
        return UncertaintySummary(status="off", reason="switched off in the dossier (uncertainty.enabled: false)"), None
    from ..contract import model_capability

    calibration = model_capability(plan.model, "calibration")
    if not isinstance(calibration, Calibration):
        return UncertaintySummary(status="not_available", reason=_no_interval_reason(plan.model)), None
    model_uncertainty = ModelUncertainty(calibration, settings)
    fuel = plan.vehicle.fuel
    for key, cycle_result in cycles.items():
        art = artefacts[key]
        evaluation = model_uncertainty.evaluate(art.fields, art.sequences)
        phases = art.cycle.phases
        names = [p.name for p in phases]
        kinds = [p.kind for p in phases]
        distance = [p.distance_km for p in cycle_result.phases]
        for name, schedule in cycle_result.schedules.items():
            schedule.uncertainty = schedule_uncertainty(evaluation, name, cycle_result.baseline, schedule,
                                                        phase_names=names, phase_kinds=kinds, distance_km=distance,
                                                        fuel=fuel)
    return model_uncertainty.summary(), model_uncertainty
