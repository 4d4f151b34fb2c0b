"""Cold starts: the model a map-based backend carries, the conditions and fit a dossier gives, what a cold cycle reports.

A backend with measured cold and hot maps (``lookup`` with ``cold_start``) carries a
:class:`MapColdStart`: the thermal model of :mod:`gsi_assess.thermal` driven by one schedule's
warm-engine trace — the hot fuel is the trace's, the cold fuel is the cold map on the same
engine speeds and torques (by the kernel's own rules, :func:`gsi_assess.simulate.trace_fuel_rate_kg_s`),
the brake power is engine speed × net torque / driveline efficiency under traction. It
implements the ``cold_start`` capability of :mod:`gsi_assess.models.base` with every optional
method (``warm_up``, ``check``, ``fitted``).

A dossier's cold cycle (``cycles[i]`` with ``start: cold``) gives the soak and test-cell
temperatures and, optionally, measured cold and hot fuel to fit the warm-up to
(``warmup_fit``); :func:`prepare_cold_start` turns them into a :class:`ColdStartRun` for that
cycle, :func:`cold_start_result` into the cycle's ``cold_start`` block of results.json.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from .models.base import ColdStartConditions
from .params import ParamsModel
from .thermal import MapBlend, ThermalParameters, WarmUp, WarmUpFit

R83_SOAK_C = (20.0, 30.0)
"""R83 Annex 4a: the vehicle is soaked at 20–30 °C before the Type 1 test (and the cell kept there)."""

DEFAULT_SOAK_C = 25.0
"""Soak temperature when a cold cycle names none [°C]: the middle of R83's range, and the study's test cell."""

MAX_EXTRAPOLATION_K = 10.0
"""How far below the cold map's temperature a soak may be [K]: the blend is extrapolated there."""

TEMPERATURE_TRACE_STEP_S = 5.0
"""Step of the temperature trace in results.json [s]: a warm-up moves well under a kelvin in it."""


# ------------------------------------------------------------------ dossier and model sections
class ThermalSection(ParamsModel):
    """The lumped engine of the thermal model (gsi_assess/thermal.py), in trade units."""

    heat_capacity_J_K: float = Field(gt=0, description="Heat capacity of engine structure, oil and coolant "
                                                       "together [J/K] (e.g. mass × specific heat of each, summed).")
    ambient_conductance_W_K: float = Field(ge=0, description="Heat lost to the surroundings per kelvin above "
                                                             "the test cell, thermostat shut [W/K].")
    exhaust_heat_fraction: float = Field(ge=0, lt=1, description="Share of the waste heat (fuel energy − brake "
                                                                  "work) that leaves with the exhaust [-].")
    thermostat_C: float = Field(gt=0, le=130, description="Coolant temperature the thermostat holds [°C].")
    lower_heating_value_MJ_kg: float = Field(gt=30, lt=60, description="Lower heating value of the fuel the maps "
                                                                       "were measured with [MJ/kg].")
    source: str = Field("", description="Where the numbers come from (shown in reports).")

    def parameters(self) -> ThermalParameters:
        return ThermalParameters(heat_capacity_j_k=self.heat_capacity_J_K,
                                 ambient_conductance_w_k=self.ambient_conductance_W_K,
                                 exhaust_heat_fraction=self.exhaust_heat_fraction, thermostat_c=self.thermostat_C,
                                 lower_heating_value_j_kg=self.lower_heating_value_MJ_kg * 1e6)


class ColdStartSection(ParamsModel):
    """A map backend's cold-start data: the cold map, the temperatures both maps stand for, the thermal model."""

    cold_map_file: str = Field(description="Fuel map of the cold engine, in the format and on the torque basis of "
                                           "the model's hot map (the same driveline efficiency applies).")
    cold_map_temperature_C: float = Field(description="Engine temperature the cold map was measured at [°C] "
                                                      "(blend weight 1).")
    hot_map_temperature_C: float = Field(description="Engine temperature from which the hot map applies [°C] "
                                                     "(blend weight 0); below the thermostat's.")
    cold_excess_scale: float = Field(1.0, ge=0, le=10, description="How many times the cold map's excess over the "
                                     "hot one a soaked engine at the cold map's temperature costs [-]; 1 takes the "
                                     "cold map as measured (a warm-up fit may change it).")
    thermal: ThermalSection = Field(description="The lumped engine heated by its fuel.")
    source: str = Field("", description="Where the cold map and the temperatures come from.")

    @model_validator(mode="after")
    def _ordered(self):
        if not self.hot_map_temperature_C > self.cold_map_temperature_C:
            raise ValueError("hot_map_temperature_C must be above cold_map_temperature_C")
        if not self.hot_map_temperature_C < self.thermal.thermostat_C:
            raise ValueError("hot_map_temperature_C must be below thermal.thermostat_C: an engine whose coolant "
                             "dips below the thermostat on an overrun is still warm")
        return self

    def blend(self) -> MapBlend:
        return MapBlend(cold_map_c=self.cold_map_temperature_C, hot_map_c=self.hot_map_temperature_C,
                        cold_excess_scale=self.cold_excess_scale)


class WarmUpFitSection(ParamsModel):
    """Measured cold- and hot-start fuel of the cycle's baseline: the warm-up is fitted to their ratio, or compared."""

    measured_cold_fuel_g: dict[str, float] = Field(description="Measured cold-start fuel per phase (e.g. part1, "
                                                               "part2) and/or 'total' [g].")
    measured_hot_fuel_g: dict[str, float] = Field(description="Measured hot-start fuel of the same schedule, with the "
                                                              "same keys [g].")
    fit: Literal["heat_capacity", "cold_excess", "heat_capacity_and_cold_excess", "none"] = Field(
        "heat_capacity", description="What is fitted so that the modelled cold/hot ratios of the baseline match: "
        "'heat_capacity' (the warm-up's speed, to the total), 'cold_excess' (the size of the cold penalty, to the "
        "total), 'heat_capacity_and_cold_excess' (both, to every phase), or 'none' (the measured ratios are only "
        "reported beside the modelled ones).")
    source: str = Field("", description="Where the measured figures come from.")

    @model_validator(mode="after")
    def _paired(self):
        if set(self.measured_cold_fuel_g) != set(self.measured_hot_fuel_g):
            raise ValueError("measured_cold_fuel_g and measured_hot_fuel_g need the same phases")
        if not self.measured_cold_fuel_g:
            raise ValueError("give at least the 'total' of the measured fuel")
        bad = [k for k, v in {**self.measured_cold_fuel_g, **self.measured_hot_fuel_g}.items() if not v > 0]
        if bad:
            raise ValueError(f"measured fuel must be positive (see {bad[0]!r})")
        return self

    def ratios(self, phase_names: list[str]) -> dict[str, float]:
        """Measured cold/hot per phase and 'total' (the total from the phases when it is not given) [-]."""
        unknown = [k for k in self.measured_cold_fuel_g if k != "total" and k not in phase_names]
        if unknown:
            raise ValueError(f"phase {unknown[0]!r} is not a phase of this cycle ({', '.join(phase_names)})")
        cold, hot = dict(self.measured_cold_fuel_g), dict(self.measured_hot_fuel_g)
        if "total" not in cold:
            if not all(p in cold for p in phase_names):
                raise ValueError("give the measured 'total', or every phase")
            cold["total"], hot["total"] = sum(cold.values()), sum(hot.values())
        return {k: cold[k] / hot[k] for k in cold}


# ------------------------------------------------------------------ the capability
@dataclass(frozen=True, eq=False)
class MapColdStart:
    """The ``cold_start`` capability of a model with measured cold and hot maps (see the module docstring)."""

    vehicle: Any
    """The SI vehicle (gear ratios, cut-off and idle speeds for the kernel's fuel rule)."""
    cold_model: Any
    """The vehicle model of the cold map (a :class:`~gsi_assess.models.lookup.LookupModel`)."""
    driveline_efficiency: float
    """Net / brake torque [-] (1 for a map in net torque: the wheel work then stands for the brake work)."""
    params: ThermalParameters
    blend: MapBlend
    section: ColdStartSection
    """The dossier section it was built from (for describe())."""
    cold_map_file: str = ""
    cold_map_provenance: tuple[str, ...] = ()
    fit: WarmUpFit | None = None
    """The warm-up fit this model came from, if it was fitted."""

    def brake_power_w(self, trace) -> np.ndarray:
        """Brake power of every interval [W]: engine speed × net torque / η under traction, else 0."""
        from .cycle import STANDSTILL_M_S

        traction = (trace["force_n"] > 0) & (trace["speed_m_s"] > STANDSTILL_M_S) & (np.asarray(trace["gear"]) > 0)
        return np.where(traction, trace["engine_speed_rad_s"] * trace["torque_nm"] / self.driveline_efficiency, 0.0)

    def heat_inputs(self, trace):
        from .simulate import trace_fuel_rate_kg_s
        from .thermal import heat_inputs

        cold = trace_fuel_rate_kg_s(self.cold_model, self.vehicle, trace)
        return heat_inputs(trace["fuel_rate_kg_s"], cold, self.brake_power_w(trace), self.params.lower_heating_value_j_kg)

    def check(self, conditions: ColdStartConditions) -> None:
        soak = conditions.soak_temperature_c
        if soak > self.params.thermostat_c:
            raise ValueError(f"a soak at {soak:g} °C is above the thermostat's {self.params.thermostat_c:g} °C")
        if soak < self.blend.cold_map_c - MAX_EXTRAPOLATION_K:
            raise ValueError(f"a soak at {soak:g} °C is more than {MAX_EXTRAPOLATION_K:g} K below the cold map's "
                             f"{self.blend.cold_map_c:g} °C: the fuel rate would be extrapolated that far")

    def warm_up(self, trace, dt_s: float, conditions: ColdStartConditions) -> WarmUp:
        from .thermal import warm_up

        return warm_up(self.heat_inputs(trace), dt_s, conditions.soak_temperature_c,
                       conditions.ambient_temperature_c, self.params, self.blend)

    def fuel_rate_kg_s(self, trace, dt_s: float, conditions: ColdStartConditions) -> np.ndarray:
        return self.warm_up(trace, dt_s, conditions).fuel_rate_kg_s

    def never_warm_fuel_rate_kg_s(self, trace, conditions: ColdStartConditions) -> np.ndarray:
        """The bound of an engine that stays at its soak temperature all run [kg/s]."""
        inputs = self.heat_inputs(trace)
        w = float(self.blend.weight(conditions.soak_temperature_c))
        return inputs.hot_fuel_kg_s + w * (inputs.cold_fuel_kg_s - inputs.hot_fuel_kg_s)

    def fitted(self, trace, dt_s: float, conditions: ColdStartConditions, phase_index, phase_names, targets,
               method: str) -> tuple["MapColdStart", WarmUpFit]:
        from .thermal import fit_warm_up

        params, blend, fit = fit_warm_up(self.heat_inputs(trace), dt_s, conditions.soak_temperature_c,
                                         conditions.ambient_temperature_c, self.params, self.blend, phase_index,
                                         phase_names, targets, method)
        return replace(self, params=params, blend=blend, fit=fit), fit

    def describe(self) -> dict:
        s = self.section
        return {
            "kind": "lumped engine and coolant heated by the fuel energy not turned into work (less the exhaust's "
                    "share), losing heat to the test cell, with a thermostat; fuel rate blended linearly in engine "
                    "temperature from the cold map to the hot one (gsi_assess/thermal.py)",
            "cold_map": {"file": self.cold_map_file, "temperature_C": self.blend.cold_map_c,
                         "provenance": list(self.cold_map_provenance[:2])},
            "hot_map_temperature_C": self.blend.hot_map_c,
            "cold_excess_scale": self.blend.cold_excess_scale,
            "driveline_efficiency": self.driveline_efficiency,
            "thermal": {"heat_capacity_J_K": self.params.heat_capacity_j_k,
                        "ambient_conductance_W_K": self.params.ambient_conductance_w_k,
                        "exhaust_heat_fraction": self.params.exhaust_heat_fraction,
                        "thermostat_C": self.params.thermostat_c,
                        "lower_heating_value_MJ_kg": self.params.lower_heating_value_j_kg / 1e6,
                        "source": s.thermal.source},
            "source": s.source,
            "fitted": self.fit is not None,
        }


def build_map_cold_start(section: ColdStartSection, vehicle, context, *, driveline_efficiency: float | None,
                         where: str, read_map, make_model) -> MapColdStart:
    """The capability of a map backend, from its ``cold_start`` section (the backend reads and builds the cold map).

    :param read_map: ``path -> FuelMap``; :param make_model: ``FuelMap -> VehicleModel`` of the cold engine.
    """
    path = context.resolve_path(section.cold_map_file, field=f"{where}.cold_start.cold_map_file")
    cold_map = read_map(path)
    return MapColdStart(vehicle=vehicle, cold_model=make_model(cold_map, path),
                        driveline_efficiency=1.0 if driveline_efficiency is None else driveline_efficiency,
                        params=section.thermal.parameters(), blend=section.blend(), section=section,
                        cold_map_file=section.cold_map_file, cold_map_provenance=tuple(cold_map.provenance))


# ------------------------------------------------------------------ a cold cycle
@dataclass
class ColdStartRun:
    """One cold cycle's cold start: its model (fitted, if asked), conditions and measured figures."""

    model: Any
    conditions: ColdStartConditions
    where: str
    """Field path of the cycle entry, e.g. ``cycles[1]``."""
    fit: WarmUpFit | None = None
    measured: WarmUpFitSection | None = None
    measured_ratio: dict[str, float] | None = None
    notes: list[str] = field(default_factory=list)

    def simulate(self, fields, gears: np.ndarray) -> tuple[np.ndarray, list]:
        """Fuel rates [kg/s] (schedules, intervals) and the runs (WarmUp or None each) of gear sequences."""
        from .simulate import trace

        rates = np.empty(np.shape(np.atleast_2d(gears)))
        runs = []
        warm_up = getattr(self.model, "warm_up", None)
        for k, sequence in enumerate(np.atleast_2d(gears)):
            t = trace(fields, sequence)
            if warm_up is not None:
                run = warm_up(t, fields.dt_s, self.conditions)
                values = run.fuel_rate_kg_s
            else:
                run, values = None, self.model.fuel_rate_kg_s(t, fields.dt_s, self.conditions)
            values = np.asarray(values, dtype=float)
            if values.shape != (fields.intervals,) or not np.all(np.isfinite(values)) or (values < 0).any():
                raise TypeError("the model's cold_start must give one finite, non-negative fuel rate per interval "
                                f"({fields.intervals}), got shape {values.shape}")
            rates[k] = values
            runs.append(run)
        return rates, runs


def conditions_of(entry) -> ColdStartConditions:
    soak = DEFAULT_SOAK_C if entry.soak_temperature_C is None else entry.soak_temperature_C
    ambient = soak if entry.ambient_temperature_C is None else entry.ambient_temperature_C
    return ColdStartConditions(soak_temperature_c=soak, ambient_temperature_c=ambient)


def check_cold_start_cycles(plan, phases_of) -> None:
    """Resolve-time checks of every cycle's start settings: conditions the model can run, fits it can make.

    :param phases_of: ``index -> list of phase names`` of the dossier's cycle ``index``.
    """
    from .models.base import cold_start_model

    cold = cold_start_model(plan.model)
    for i, entry in enumerate(plan.loaded.dossier.cycles):
        where = f"cycles[{i}]"
        if entry.start != "cold":
            for name in ("soak_temperature_C", "ambient_temperature_C", "warmup_fit"):
                if getattr(entry, name) is not None:
                    raise plan.context.error(f"{name} applies to a cold start; this cycle starts hot",
                                             field=f"{where}.{name}", hint="remove it, or set start: cold")
            continue
        check = getattr(cold, "check", None)
        if check is not None:
            try:
                check(conditions_of(entry))
            except ValueError as exc:
                raise plan.context.error(str(exc), field=f"{where}.soak_temperature_C",
                                         hint=f"R83 soaks at {R83_SOAK_C[0]:g}–{R83_SOAK_C[1]:g} °C") from None
        if entry.warmup_fit is not None:
            try:
                entry.warmup_fit.ratios(phases_of(i))
            except ValueError as exc:
                raise plan.context.error(str(exc), field=f"{where}.warmup_fit.measured_cold_fuel_g") from None
            if entry.warmup_fit.fit != "none" and not callable(getattr(cold, "fitted", None)):
                raise plan.context.error(f"the {plan.model_backend!r} model's cold-start model cannot be fitted",
                                         field=f"{where}.warmup_fit.fit", hint="use fit: none to compare only")


def prepare_cold_start(plan, entry, where: str, fields, baseline_gears) -> ColdStartRun:
    """The cold start of one cycle: conditions, and the warm-up fitted to the baseline's measured ratios if asked."""
    from .models.base import cold_start_model
    from .simulate import trace
    from .thermal import FitOutOfReach

    model = cold_start_model(plan.model)
    conditions = conditions_of(entry)
    run = ColdStartRun(model=model, conditions=conditions, where=where)
    soak = conditions.soak_temperature_c
    if not R83_SOAK_C[0] <= soak <= R83_SOAK_C[1]:
        run.notes.append(f"soak at {soak:g} °C: outside R83's {R83_SOAK_C[0]:g}–{R83_SOAK_C[1]:g} °C, so not a "
                         f"Type 1 cold start")
    fit_section = entry.warmup_fit
    if fit_section is None:
        return run
    phase_names = [p.name for p in fields.cycle.phases]
    run.measured = fit_section
    run.measured_ratio = fit_section.ratios(phase_names)
    if fit_section.fit == "none":
        return run
    try:
        run.model, run.fit = model.fitted(trace(fields, baseline_gears), fields.dt_s, conditions, fields.phase_index,
                                          phase_names, run.measured_ratio, fit_section.fit)
    except FitOutOfReach as exc:
        raise plan.context.error(str(exc), field=f"{where}.warmup_fit",
                                 hint="check the measured figures, or choose another fit") from None
    return run


def cold_start_result(run: ColdStartRun, fields, names: list[str], baseline: str, hot_fuel_kg_by_phase: np.ndarray,
                      cold_fuel_kg_by_phase: np.ndarray, warm_ups: list, gears: np.ndarray):
    """The ``cold_start`` block of a cold cycle's results (see :class:`gsi_assess.results.ColdStartResult`)."""
    from .results import ColdStartResult, ColdStartSchedule
    from .simulate import trace
    from .units import G_PER_KG

    phases = fields.cycle.phases
    keys = [p.name for p in phases] + ["total"]

    def by_key(kg_by_phase) -> dict[str, float]:
        g = [float(x) * G_PER_KG for x in kg_by_phase]
        return dict(zip(keys, g + [float(np.sum(kg_by_phase)) * G_PER_KG]))

    base = names.index(baseline)
    hot_base = by_key(hot_fuel_kg_by_phase[base])
    step = max(1, int(round(TEMPERATURE_TRACE_STEP_S / fields.dt_s)))
    blend, params = getattr(run.model, "blend", None), getattr(run.model, "params", None)
    schedules, traces = {}, {}
    never_warm = getattr(run.model, "never_warm_fuel_rate_kg_s", None)
    for k, name in enumerate(names):
        hot, cold = by_key(hot_fuel_kg_by_phase[k]), by_key(cold_fuel_kg_by_phase[k])
        w = warm_ups[k]
        bound = None
        if never_warm is not None:
            rates = never_warm(trace(fields, gears[k]), run.conditions)
            bound = by_key([rates[fields.phase_index == j].sum() * fields.dt_s for j in range(len(phases))])
        end_t = None
        if w is not None:
            time_s = fields.cycle.time_s
            end_t = {p.name: float(w.temperature_c[min(int(np.searchsorted(time_s, p.end_s - 1e-9)), len(time_s) - 1)])
                     for p in phases}
            traces[name] = [float(x) for x in w.temperature_c[::step]]
        schedules[name] = ColdStartSchedule(
            hot_fuel_g=hot,
            cold_start_penalty_g={key: cold[key] - hot[key] for key in keys},
            cold_start_penalty_pct={key: (cold[key] - hot[key]) / hot[key] * 100.0 for key in keys},
            hot_saving_pct={key: (hot_base[key] - hot[key]) / hot_base[key] * 100.0 for key in keys},
            never_warm_fuel_g=bound,
            end_temperature_C=end_t,
            time_to_hot_map_s=None if w is None or blend is None else w.first_time_at_or_above_s(blend.hot_map_c),
            time_to_thermostat_s=None if w is None or params is None else w.first_time_at_or_above_s(
                params.thermostat_c),
            energy_balance=None if w is None else w.energy_balance(),
        )
    measured = None
    if run.measured is not None:
        modelled = {key: (by_key(cold_fuel_kg_by_phase[base])[key] / hot_base[key]) for key in run.measured_ratio}
        measured = {"cold_fuel_g": dict(run.measured.measured_cold_fuel_g),
                    "hot_fuel_g": dict(run.measured.measured_hot_fuel_g),
                    "ratio": run.measured_ratio, "modelled_ratio": modelled, "schedule": baseline,
                    "source": run.measured.source}
    fit = None
    if run.fit is not None:
        f = run.fit
        fit = {"method": f.method, "target_ratio": f.target_ratio, "prior": f.prior, "fitted": f.fitted,
               "heat_capacity_only_range": list(f.heat_capacity_only_range), "evaluations": f.evaluations,
               "schedule": baseline, "source": run.measured.source}
    temperature = None
    if traces:
        temperature = {"time_s": [float(x) for x in (np.arange(len(next(iter(traces.values())))) * step * fields.dt_s)],
                       "temperature_C": traces}
    return ColdStartResult(
        soak_temperature_C=run.conditions.soak_temperature_c, ambient_temperature_C=run.conditions.ambient_temperature_c,
        model=run.model.describe(), warmup_fit=fit, measured=measured, schedules=schedules,
        temperature_trace=temperature, notes=list(run.notes))
