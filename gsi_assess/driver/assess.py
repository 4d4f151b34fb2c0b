"""Monte Carlo over simulated drivers on every cycle: the distribution of real-world savings.

For one cycle the fuel of a driver who is in the advised gear where ``follows`` is True and in the
fallback gear elsewhere is

    fuel[d, phase] = fuel_fallback[phase] + Σ_i follows[d, i] · (rate_advice[i] − rate_fallback[i]) · dt,

one matrix product per block of drivers, over the intervals where advice and fallback differ
(elsewhere the difference is 0); the fuel rates are the cycle's per-gear decomposition. A driver
model that describes each driver by the interval from which they follow each advice segment to its
end (``switches()``, as the built-ins do) is evaluated from cumulative sums instead: a few
operations per driver and segment, so 100 000 drivers on the 10 Hz NEDC take well under a second.

The real-world saving of a driver is against the same driver without the indicator (the
fallback): 0 for a driver who never follows, the schedule's saving against the fallback for one
who follows every advice at once. Its distribution over the drivers (mean, 5th–95th percentile)
and the curve of the saving against compliance (0–100 %) are reported per cycle; the mean's
interval from the model's uncertainty uses the same calibration replicates as every modelled
saving, applied to the drivers' average use of each gear.
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from ..validation import validate
from .outcome import CompliancePoint, Distribution, DriverCycleResult, DriverResponseResult
from .situation import AdviceSituation, advice_situation

CHUNK_DRIVERS = 256
"""Drivers simulated per block (bounds memory at this many × intervals booleans)."""

BASIS = {
    "fallback": "what drivers do without the indicator: the dossier's baseline unless it names another behaviour",
}


def _distribution(values: np.ndarray) -> Distribution:
    v = np.asarray(values, dtype=float)
    sd = float(v.std(ddof=1)) if v.size > 1 else 0.0
    p5, p50, p95 = (float(x) for x in np.percentile(v, [5, 50, 95]))
    return Distribution(mean=float(v.mean()), sd=sd, p5=p5, p50=p50, p95=p95, mean_se=sd / np.sqrt(v.size))


class DriverSimulation:
    """The fuel of simulated drivers on one cycle, from its per-gear fuel rates."""

    def __init__(self, fields, situation: AdviceSituation) -> None:
        self.situation = situation
        n = fields.intervals
        cols = np.arange(n)
        rate_a = fields.fuel_rate_kg_s[situation.advice, cols]
        rate_f = fields.fuel_rate_kg_s[situation.fallback, cols]
        phases = int(fields.phase_index.max()) + 1
        onehot = np.zeros((n, phases))
        onehot[cols, fields.phase_index] = 1.0
        self.fallback_kg = (rate_f * fields.dt_s) @ onehot
        self.advised = np.flatnonzero(situation.segment_of >= 0)
        self.delta_kg = ((rate_a - rate_f) * fields.dt_s)[self.advised, None] * onehot[self.advised]
        self.advice_kg = self.fallback_kg + self.delta_kg.sum(axis=0)
        # Cumulative advised-minus-fallback fuel per phase, for drivers described by their switch intervals.
        full = np.zeros((n, phases))
        full[self.advised] = self.delta_kg
        self.cumulative_kg = np.vstack([np.zeros((1, phases)), np.cumsum(full, axis=0)])

    def run(self, model, rng: np.random.Generator, drivers: int, where: str) -> tuple[np.ndarray, np.ndarray]:
        """Fuel [kg] per driver and phase (drivers, phases) and the share of drivers in the advised gear per
        interval (intervals,)."""
        s = self.situation
        if callable(getattr(model, "switches", None)):
            return self._run_switches(model, rng, drivers, where)
        fuel = np.empty((drivers, len(self.fallback_kg)))
        followed = np.zeros(s.intervals)
        for start in range(0, drivers, CHUNK_DRIVERS):
            m = min(CHUNK_DRIVERS, drivers - start)
            mask = np.asarray(model.follow(s, rng, m))
            if mask.shape != (m, s.intervals) or mask.dtype != bool:
                raise UserError(f"the driver model returned an array of shape {mask.shape} and type {mask.dtype}; "
                                f"it must return booleans of shape (drivers, intervals) = ({m}, {s.intervals})",
                                field=where, hint="see gsi_assess.driver.models.DriverModel.follow")
            fuel[start:start + m] = self.fallback_kg + mask[:, self.advised].astype(float) @ self.delta_kg
            followed += mask.sum(axis=0)
        return fuel, followed / drivers

    def _run_switches(self, model, rng, drivers: int, where: str) -> tuple[np.ndarray, np.ndarray]:
        s = self.situation
        switch = np.asarray(model.switches(s, rng, drivers))
        if switch.shape != (drivers, s.segments) or not np.issubdtype(switch.dtype, np.integer):
            raise UserError(f"the driver model's switches() returned an array of shape {switch.shape} and type "
                            f"{switch.dtype}; it must return integers of shape (drivers, segments) = "
                            f"({drivers}, {s.segments})", field=where,
                            hint="see gsi_assess.driver.models.DriverModel")
        at = np.clip(switch, s.segment_start[None, :], s.segment_end[None, :])
        gain = (self.cumulative_kg[s.segment_end][None, :, :] - self.cumulative_kg[at]).sum(axis=1)
        fuel = self.fallback_kg[None, :] + gain
        followed = np.zeros(s.intervals)
        for k, (a, b) in enumerate(zip(s.segment_start, s.segment_end)):
            ordered = np.sort(at[:, k])
            followed[a:b] = np.searchsorted(ordered, np.arange(a, b), side="right") / drivers
        return fuel, followed


def resolve_driver_model(plan):
    """The dossier's driver model, built and checked at resolve time (None when switched off)."""
    section = plan.loaded.dossier.driver_response
    ctx = plan.context
    entry = plan.registry.entry("driver_model", section.model, field="driver_response.model",
                                file=str(plan.loaded.path))
    plan.driver_entry = entry
    params_model, build = entry.spec.params_model, entry.spec.build
    params = validate(params_model, {"model": entry.name, **section.model_fields_given()},
                      doc=plan.loaded.document, prefix=("driver_response",))
    names = [s.name for s in plan.loaded.dossier.schedules]
    if section.fallback not in ("baseline", "typical_driver", *names):
        raise ctx.error(f"fallback {section.fallback!r} is neither 'baseline', 'typical_driver' nor a schedule "
                        f"({', '.join(names)})", field="driver_response.fallback")
    # Checked even when switched off, so that a section kept for later is not silently wrong.
    return build(params, ctx.at("driver_response")) if section.enabled else None


def _fallback_sequence(plan, key, cycle_result, art) -> tuple[str, np.ndarray] | tuple[str, None]:
    section = plan.loaded.dossier.driver_response
    sequences = art.sequences
    if section.fallback == "baseline":
        return cycle_result.baseline, sequences[cycle_result.baseline]
    if section.fallback == "typical_driver":
        entry = plan.registry.entry("shift_strategy", "typical_driver")
        params = entry.spec.params_model.model_validate({"name": "typical driver", "strategy": "typical_driver"})
        ctx = plan.context.at("driver_response.fallback", fields=art.fields,
                              baseline_sequence=art.baseline_sequence)
        schedule = entry.spec.build(params, ctx)
        return "typical driver", schedule.gears(art.cycle, ctx).gear
    return section.fallback, sequences.get(section.fallback)


def assess_driver_response(plan, cycles: dict, artefacts: dict, gsi: str | None,
                           model_uncertainty=None) -> DriverResponseResult:
    """Simulate the dossier's drivers on every cycle where the GSI schedule was simulated."""
    section = plan.loaded.dossier.driver_response
    model = getattr(plan, "driver_model", None)
    if not section.enabled or model is None:
        return DriverResponseResult(status="off", reason="switched off in the dossier (driver_response.enabled: false)")
    if gsi is None:
        return DriverResponseResult(status="not_available", reason="there is no GSI schedule (no candidate meets the "
                                                                   "constraints): no advice to follow")
    given = sorted(section.model_fields_given())
    assumptions = model.describe()
    basis = {name: field.description for name, field in type(model.params).model_fields.items()
             if name != "model" and field.description}
    basis.update(BASIS)
    compliance = getattr(model, "compliance", None)
    out = DriverResponseResult(status="computed", model=section.model, assumptions=assumptions, stated=given,
                               compliance=None if compliance is None else float(compliance),
                               basis=basis, fallback=section.fallback, drivers=section.drivers,
                               curve_drivers=section.curve_drivers, seed=section.seed)
    fuel_props = plan.vehicle.fuel
    for index, (key, cycle_result) in enumerate(cycles.items()):
        art = artefacts[key]
        if gsi not in art.sequences:
            out.not_simulated[key] = f"the GSI schedule {gsi} is not simulated on this cycle"
            continue
        fallback_name, fallback = _fallback_sequence(plan, key, cycle_result, art)
        if fallback is None:
            out.not_simulated[key] = f"the fallback schedule {fallback_name} is not simulated on this cycle"
            continue
        out.cycles[key] = _cycle(plan, key, index, cycle_result, art, gsi, fallback_name, fallback, model,
                                 model_uncertainty, fuel_props)
    return out


def _cycle(plan, key, index, cycle_result, art, gsi, fallback_name, fallback, model, model_uncertainty,
           fuel_props) -> DriverCycleResult:
    section = plan.loaded.dossier.driver_response
    fields = art.fields
    cycle = art.cycle
    advice = art.sequences[gsi]
    situation = advice_situation(cycle.time_s[:-1], fields.dt_s, fields.speed_m_s, advice, fallback)
    sim = DriverSimulation(fields, situation)
    phases = [p.name for p in cycle.phases]
    distance = [p.distance_km for p in cycle_result.phases]
    total_km = sum(distance)
    co2_per_kg = fuel_props.co2_per_fuel * 1000.0

    def savings(fuel):
        by_phase = (sim.fallback_kg - fuel) / sim.fallback_kg * 100.0
        total_f, total = sim.fallback_kg.sum(), fuel.sum(axis=1)
        return by_phase, (total_f - total) / total_f * 100.0, (total_f - total) * co2_per_kg / total_km

    rng = np.random.default_rng([section.seed, index, 0])
    fuel, followed = sim.run(model, rng, section.drivers, "driver_response")
    by_phase, total, co2 = savings(fuel)
    saving = {name: _distribution(by_phase[:, j]) for j, name in enumerate(phases)}
    saving["total"] = _distribution(total)
    curve = []
    for j, p in enumerate(np.linspace(0.0, 1.0, section.curve_points)):
        f_p, _ = sim.run(model.at_compliance(float(p)), np.random.default_rng([section.seed, index, 1 + j]),
                         section.curve_drivers, "driver_response")
        _, t_p, c_p = savings(f_p)
        curve.append(CompliancePoint(compliance=float(p), saving_pct=_distribution(t_p), co2_saving_g_km=float(c_p.mean())))
    full = (sim.fallback_kg.sum() - sim.advice_kg.sum())
    result = DriverCycleResult(
        advice=gsi, fallback=fallback_name, advice_segments=situation.segments, advice_events=situation.events,
        upshift_events=int(situation.event_upshift.sum()), advised_time_s=float(sim.advised.size * fields.dt_s),
        deterministic_saving_pct=float(full / sim.fallback_kg.sum() * 100.0),
        deterministic_co2_saving_g_km=float(full * co2_per_kg / total_km),
        saving_pct=saving, co2_saving_g_km=_distribution(co2),
        followed_time_pct=float(followed[sim.advised].mean() * 100.0) if sim.advised.size else 0.0,
        compliance_curve=curve)
    if model_uncertainty is not None:
        from ..uncertainty.assess import saving_interval
        from ..uncertainty.propagate import occupancy

        use = occupancy(fields, fallback) * (1.0 - followed)[None, :] + occupancy(fields, advice) * followed[None, :]
        evaluation = model_uncertainty.evaluate(fields, {"fallback": fallback, "drivers": use})
        result.mean_saving_interval_pct, result.mean_co2_saving_interval_g_km = saving_interval(
            evaluation, "drivers", "fallback", saving["total"].mean, result.co2_saving_g_km.mean,
            phase_names=phases, phase_kinds=[p.kind for p in cycle.phases], distance_km=distance, fuel=fuel_props)
    return result
