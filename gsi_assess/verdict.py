"""The verdict: the judged schedule's saving, and every caveat that limits it.

An authority quotes one saving; it must know what the number rests on. For every cycle the
verdict states whether the baseline and the judged schedule can be driven as defined and
meet the drivability limits, the share of their fuel computed outside the model's validity
domain and, where the baseline is R83's standard schedule, the saving against the *other*
reading of R83 as well:

* **times** — R83's manual-NEDC gear changes happen at fixed *times*; the study applies
  those times to the automatic-transmission trace it drives. Where the automatic trace
  accelerates in one straight line instead of R83's stepped accelerations, a shift time
  falls at another speed than on the manual trace: 1st→2nd comes at about 10 km/h instead of
  15 km/h in one microtrip, which drags the engine below its minimum drive speed.
* **speeds** — the gear changes read as the road *speeds* at which R83 makes them (15, 35, 50
  and 70 km/h into 2nd…5th on the manual trace), applied like any speed-threshold schedule:
  downshift 0.5 km/h below, de-clutch points those of the times reading. This is how the
  study's Table 3 states its STD.

The dossier's ``r83`` schedule chooses the legal baseline (``reading``, default ``times``);
the other is shown beside it, each labelled with its definition. Where measured tests
exist the verdict adds the measured saving and its significance, and flags every NEDC part
whose simulated fuel misses the measured mean by more than the dossier's limit
(``validity.validation_error_limit_pct``, default 5 %: beyond the 1–2 % spread of repeated
Type 1 tests and the 1 % by which the study's model missed its totals).
"""

from __future__ import annotations

import numpy as np

from .results import (
    BaselineStatus,
    CycleVerdict,
    MeasuredVerdict,
    ModelValidationVerdict,
    PhaseValidation,
    ReferenceSaving,
    Verdict,
)
from .units import G_PER_KG, rad_s_to_rpm

PHASE_LABELS = {"part1": "Part 1", "part2": "Part 2", "total": "the total"}


def _definition(plan, schedule) -> str:
    from .builtins.r83_schedule import R83_READING_LABELS

    if schedule.strategy == "r83":
        return R83_READING_LABELS[schedule.parameters.get("reading", "times")]
    rule = schedule.parameters.get("rule")
    if rule:
        return rule
    if schedule.strategy == "speed_thresholds":
        return "upshifts at " + "/".join(f"{v:g}" for v in schedule.parameters["upshift_kmh"]) + " km/h"
    entry = plan.registry.entry("shift_strategy", schedule.strategy)
    return entry.spec.description or schedule.strategy


def _infeasible_phrase(infeasible) -> str:
    i = infeasible
    parts = [(n, what) for n, what in ((i.below_min_speed, "below the minimum drive speed"),
                                       (i.above_full_load, "above full load or with no gear engaged"),
                                       (i.over_speed, "over the maximum engine speed")) if n]
    where = parts[0][1] if len(parts) == 1 else ", ".join(f"{n} {what}" for n, what in parts)
    return f"{i.total} samples ({i.seconds:.1f} s) cannot be driven ({'all ' if len(parts) == 1 else ''}{where})"


def _limit_phrases(constraints, post_rpm, reserve_min_nm) -> list[str]:
    from .drivability import limit_misses

    return [f"its lowest post-upshift engine speed is {value:.0f} rpm, below the {limit:g} rpm limit"
            if kind == "post_upshift" else f"its lowest torque reserve is {value:.1f} N·m, below the {limit:g} N·m limit"
            for kind, value, limit in limit_misses(constraints, post_rpm, reserve_min_nm)]


def _failure_phrase(s, constraints) -> str:
    """What is wrong with a schedule that misses its limits, with the figures."""
    phrases = []
    if s.infeasible_samples.total:
        phrases.append(_infeasible_phrase(s.infeasible_samples))
    phrases += _limit_phrases(constraints, s.min_post_upshift_rpm, s.torque_reserve.min_Nm)
    return " and ".join(phrases)


def _status(name, s, definition) -> BaselineStatus:
    return BaselineStatus(name=name, definition=definition, feasible=s.feasible, meets_constraints=s.meets_constraints,
                          constraint_violations=list(s.constraint_violations),
                          infeasible_samples=s.infeasible_samples.total, infeasible_s=s.infeasible_samples.seconds,
                          min_post_upshift_rpm=s.min_post_upshift_rpm)


# ------------------------------------------------------------------ the other reading of R83
def _r83_reference(plan, prepared, key, cycle_result, judged, legal_reading: str, baseline_name: str):
    """The judged schedule against the other reading of an R83 baseline, simulated on this cycle."""
    from .builtins.r83_schedule import R83_READINGS, R83Schedule
    from .drivability import constraint_violations
    from .simulate import cold_start_fuel, evaluate, fuel_kg_by_phase

    other = "speeds" if legal_reading == "times" else "times"
    schedule = R83Schedule(f"{baseline_name} (R83 {other})", other)
    p = prepared[key]
    fields = p.fields
    ctx = plan.context.at("verdict", fields=fields, baseline_sequence=p.baseline)
    sequence = schedule.gears(p.cycle, ctx)
    batch = evaluate(fields, sequence.gear[None, :])
    fuel_by_phase = batch.fuel_kg_by_phase[0]
    cold = p.cold
    if cold is not None:
        fuel_by_phase = fuel_kg_by_phase(cold_start_fuel(cold, fields, sequence.gear[None, :]), fields)[0]
    keys = [ph.name for ph in p.cycle.phases] + ["total"]
    fuel_g = dict(zip(keys, [float(x) * G_PER_KG for x in fuel_by_phase] + [float(fuel_by_phase.sum()) * G_PER_KG]))
    post = batch.min_post_upshift_speed_rad_s[0]
    post_rpm = None if not np.isfinite(post) else float(rad_s_to_rpm(post))
    r_min = float(batch.reserve_min_nm[0]) if np.isfinite(batch.reserve_min_nm[0]) else None
    infeasible = int(batch.infeasible[0])
    violations = constraint_violations(plan.loaded.dossier.constraints, infeasible, post_rpm, r_min)
    co2_per_fuel = plan.vehicle.fuel.co2_per_fuel
    co2 = fuel_g["total"] * co2_per_fuel / cycle_result.distance_km
    saving = co2_saving = None
    if judged is not None:
        saving = {k: (fuel_g[k] - judged.fuel_g[k]) / fuel_g[k] * 100.0 for k in keys}
        co2_saving = co2 - judged.co2_g_km["total"]
    described = schedule.describe()
    return ReferenceSaving(
        name=schedule.name, reading=other, definition=R83_READINGS[other], role="comparison",
        upshift_kmh=described.get("upshift_kmh"), fuel_g=fuel_g, co2_g_km=co2, feasible=infeasible == 0,
        meets_constraints=not violations, constraint_violations=violations, infeasible_samples=infeasible,
        min_post_upshift_rpm=post_rpm, min_torque_reserve_Nm=r_min, saving_pct=saving, co2_saving_g_km=co2_saving)


def _legal_reference(base, judged, reading: str) -> ReferenceSaving:
    from .builtins.r83_schedule import R83_READINGS

    saving = None if judged is None else dict(judged.saving_pct)
    return ReferenceSaving(
        name=base.name, reading=reading, definition=R83_READINGS[reading], role="legal baseline",
        upshift_kmh=base.parameters.get("upshift_kmh"), fuel_g=dict(base.fuel_g), co2_g_km=base.co2_g_km["total"],
        feasible=base.feasible, meets_constraints=base.meets_constraints,
        constraint_violations=list(base.constraint_violations), infeasible_samples=base.infeasible_samples.total,
        min_post_upshift_rpm=base.min_post_upshift_rpm, min_torque_reserve_Nm=base.torque_reserve.min_Nm,
        saving_pct=saving,
        co2_saving_g_km=None if judged is None else judged.co2_saving_g_km["total"])


def _r83_reading_of(plan, baseline_name: str) -> str | None:
    """The reading of the baseline when it is an ``r83`` schedule of the dossier, else None."""
    for selector, strategy, schedule in plan.schedules:
        if selector.name == baseline_name and strategy.name == "r83":
            return getattr(schedule, "reading", "times")
    return None


def _reference_sentence(ref: ReferenceSaving, legal: ReferenceSaving, judged_name: str, constraints,
                        reserve_min_nm: float | None) -> str:
    speeds = "" if not ref.upshift_kmh else " (upshifts at " + "/".join(f"{v:g}" for v in ref.upshift_kmh) + " km/h)"
    if ref.feasible:
        limits = _limit_phrases(constraints, ref.min_post_upshift_rpm, reserve_min_nm)
        state = "can be driven throughout" + (f", though {' and '.join(limits)} set for the candidates,"
                                              if limits else " within the drivability limits")
    else:
        state = f"cannot be driven as defined either ({ref.infeasible_samples} infeasible samples)"
    return (f"Read as R83's gear-change {ref.reading}{speeds}, the standard schedule {state} and uses "
            f"{ref.fuel_g['total']:.1f} g: against it schedule {judged_name} saves {ref.saving_pct['total']:.1f} % "
            f"({ref.co2_saving_g_km:.1f} g CO₂/km), against {legal.saving_pct['total']:.1f} % "
            f"({legal.co2_saving_g_km:.1f} g CO₂/km) with R83's gear-change {legal.reading}, the dossier's legal "
            f"baseline.")


# ------------------------------------------------------------------ per cycle
def _cycle_verdict(plan, prepared, key, c, judged_name, drivers=None) -> CycleVerdict:
    constraints = plan.loaded.dossier.constraints
    base = c.schedules[c.baseline]
    definition = _definition(plan, base)
    status = _status(c.baseline, base, definition)
    judged = c.schedules.get(judged_name) if judged_name else None
    caveats = []
    references = []
    reading = _r83_reading_of(plan, c.baseline)
    if reading is not None and key in prepared:
        legal = _legal_reference(base, judged, reading)
        references = [legal, _r83_reference(plan, prepared, key, c, judged, reading, c.baseline)]
    if not base.meets_constraints:
        sentence = (f"On {key} the baseline {c.baseline} ({definition}) fails its own limits: "
                    f"{_failure_phrase(base, constraints)}")
        if judged is not None:
            sentence += f", yet the saving of {judged_name} is quoted against it"
            if not references:
                sentence += ", as no other reading of this baseline is defined"
        caveats.append(sentence + ".")
    if references and judged is not None:
        caveats.append(_reference_sentence(references[1], references[0], judged_name, constraints,
                                           references[1].min_torque_reserve_Nm))
    if judged_name and judged is None:
        reason = c.not_applicable.get(judged_name, "not simulated on this cycle")
        caveats.append(f"On {key}, the judged schedule {judged_name} does not apply: {reason}.")
    if judged is not None and not judged.meets_constraints:
        caveats.append(f"On {key}, the judged schedule {judged_name} itself fails the limits: "
                       f"{_failure_phrase(judged, constraints)}.")
    outside = {}
    for role, s in (("schedule", judged), ("baseline", base)):
        if s is None or s.validity is None:
            continue
        outside[role] = s.validity.fuel_pct if s.validity.known else None
        if s.validity.fuel_pct:
            caveats.append(f"On {key}, {s.validity.fuel_pct:.1f} % of the fuel of {s.name} is computed outside the "
                           f"model's validity domain.")
    interval = None
    if judged is not None and getattr(judged, "uncertainty", None) is not None:
        total = judged.uncertainty.saving_pct.get("total")
        if total is not None:
            interval = [total.low, total.high]
    threshold = plan.loaded.dossier.uncertainty.demonstration_threshold_pct
    demonstrated = None if judged is None else (interval is not None and interval[0] > threshold)
    real_world = None
    if judged is not None and drivers is not None and key in drivers.cycles:
        real_world = drivers.cycles[key].saving_pct["total"].mean
    return CycleVerdict(
        cycle=key, baseline=status, schedule=judged_name if judged is not None else None,
        schedule_feasible=None if judged is None else judged.feasible,
        schedule_meets_constraints=None if judged is None else judged.meets_constraints,
        schedule_violations=[] if judged is None else list(judged.constraint_violations),
        fuel_g=None if judged is None else {"schedule": judged.fuel_g["total"], "baseline": base.fuel_g["total"]},
        saving_pct=None if judged is None else judged.saving_pct["total"],
        saving_by_phase_pct={} if judged is None else {p.name: judged.saving_pct[p.name] for p in c.phases},
        co2_saving_g_km=None if judged is None else judged.co2_saving_g_km["total"],
        saving_interval_pct=interval, model_demonstrated=demonstrated, real_world_saving_pct=real_world,
        references=references, outside_domain_fuel_pct=outside, caveats=caveats)


# ------------------------------------------------------------------ measured tests and validation
def _measured(result, judged_name, baseline) -> list[MeasuredVerdict]:
    if not result.measurements or not judged_name:
        return []
    out = []
    modelled = None
    if result.measurements_cycle and judged_name in result.cycles[result.measurements_cycle].schedules:
        modelled = result.cycles[result.measurements_cycle].schedules[judged_name].saving_pct["total"]
    for start, phases in result.measurements.items():
        total = phases.get("total", {})
        if judged_name in total and baseline in total:
            m = total[judged_name]
            out.append(MeasuredVerdict(start=start, n_baseline=total[baseline].n, n_schedule=m.n,
                                       saving_pct=m.saving_pct, saving_ci_pct=m.saving_ci_pct, p_value=m.p_value,
                                       significant=m.significant, co2_saving_g_km=m.co2_saving_g_km,
                                       modelled_saving_pct=modelled if start == "hot" else None))
    return out


def _model_validation(result, limit: float) -> ModelValidationVerdict | None:
    v = result.validation
    if not v or not v.get("starts"):
        return None
    start = v["starts"][0]
    errors = v["errors"].get(start, {})
    phases = []
    for phase in ("part1", "part2", "total"):
        found = [(abs(e[phase]["error_pct"]), name) for name, e in errors.items() if phase in e]
        if found:
            worst, name = max(found)
            phases.append(PhaseValidation(phase=phase, worst_schedule=name, max_abs_error_pct=worst,
                                          flagged=worst > limit))
    return ModelValidationVerdict(start=start, limit_pct=limit, phases=phases, flagged=any(p.flagged for p in phases))


def _validation_caveats(result, mv: ModelValidationVerdict, judged_name: str | None) -> list[str]:
    if mv is None or not mv.flagged:
        return []
    errors = result.validation["errors"][mv.start]
    flagged = [p for p in mv.phases if p.flagged]
    parts = []
    for p in flagged:
        e = errors[p.worst_schedule][p.phase]["error_pct"]
        parts.append(f"{PHASE_LABELS.get(p.phase, p.phase)} {abs(e):.1f} % {'low' if e < 0 else 'high'} "
                     f"(schedule {p.worst_schedule})")
    total = next((p for p in mv.phases if p.phase == "total"), None)
    sentence = (f"The model misses the measured {mv.start}-start fuel by more than the {mv.limit_pct:g} % limit: "
                f"{', '.join(parts)}")
    if total is not None and not total.flagged:
        sentence += (f", while the total is within {total.max_abs_error_pct:.1f} %: the split of the fuel, and of the "
                     f"saving, between the parts is less certain than the total")
    sentences = [sentence + "."]
    if judged_name and result.measurements_cycle:
        measured = result.measurements.get(mv.start, {})
        cycle = result.cycles[result.measurements_cycle]
        judged = cycle.schedules.get(judged_name)
        for p in flagged:
            m = measured.get(p.phase, {}).get(judged_name)
            if judged is None or m is None or p.phase == "total":
                continue
            modelled = judged.saving_pct[p.phase]
            if np.sign(modelled) != np.sign(m.saving_pct):
                significance = ("significant" if m.significant else "not significant")
                sentences.append(f"In {PHASE_LABELS[p.phase]} the model gives {judged_name} a saving of "
                                 f"{_signed(modelled)} % where {_signed(m.saving_pct)} % was measured "
                                 f"({significance}).")
    return sentences


def _signed(x: float) -> str:
    return f"{x:+.1f}".replace("-", "−")


def _measured_sentence(m: MeasuredVerdict, judged_name: str, confidence: float) -> str:
    p = "p < 0.001" if m.p_value is not None and m.p_value < 0.001 else (
        "p –" if m.p_value is None else f"p = {m.p_value:.3g}")
    ci = "" if not m.saving_ci_pct else (f" ({confidence * 100:g} % CI {m.saving_ci_pct[0]:.1f} to "
                                         f"{m.saving_ci_pct[1]:.1f} %)")
    verdict = "significant" if m.significant else "not significant"
    return (f"Measured in {m.n_baseline} + {m.n_schedule} {m.start}-start Type 1 tests, {judged_name} saves "
            f"{m.saving_pct:.1f} %{ci}, {m.co2_saving_g_km:.1f} g CO₂/km; {p}: {verdict} at the dossier's "
            f"confidence level.")


# ------------------------------------------------------------------ the verdict
def build_verdict(plan, result, prepared) -> Verdict:
    """The verdict of ``result`` (an :class:`~gsi_assess.results.AssessmentResult` with every cycle, measurement
    and validation computed); ``prepared`` holds each cycle's physics (:class:`~gsi_assess.pipeline.Prepared`)."""
    d = plan.loaded.dossier
    judged = result.gsi_schedule
    drivers = getattr(result, "driver_response", None)
    cycles = {key: _cycle_verdict(plan, prepared, key, c, judged, drivers) for key, c in result.cycles.items()}
    measured = _measured(result, judged, d.baseline)
    mv = _model_validation(result, d.validity.validation_error_limit_pct)
    caveats = [s for cv in cycles.values() for s in cv.caveats]
    caveats += _validation_caveats(result, mv, judged)
    if result.validity is not None and result.validity.domain.get("kind") == "unknown":
        caveats.append("The model declares no validity domain: whether it is used inside its data is unknown.")
    statement = _statement(result, cycles, judged, measured, d.statistics.confidence,
                           d.uncertainty.demonstration_threshold_pct)
    return Verdict(schedule=judged, rule=result.gsi_schedule_rule, statement=statement, cycles=cycles,
                   measured=measured, model_validation=mv,
                   outside_domain_limit_pct=d.validity.outside_domain_limit_pct,
                   demonstration_threshold_pct=d.uncertainty.demonstration_threshold_pct,
                   warnings=[w.code for w in result.warnings], caveats=caveats,
                   summary=_summary(cycles, judged, mv, d.constraints))


def _brief_failure(status_or_ref, constraints) -> str:
    return "; ".join(status_or_ref.constraint_violations)


def _summary(cycles, judged, mv, constraints) -> list[str]:
    """The caveats in brief, for the report's cover."""
    out = []
    for key, cv in cycles.items():
        b = cv.baseline
        if not b.meets_constraints:
            text = f"{key}: baseline {b.name} fails its limits ({_brief_failure(b, constraints)})"
            comparison = next((r for r in cv.references if r.role == "comparison"), None)
            if comparison is not None and comparison.saving_pct is not None and cv.saving_pct is not None:
                text += (f"; {judged} saves {cv.saving_pct:.1f} % against it, {comparison.saving_pct['total']:.1f} % "
                         f"against {comparison.name}")
            out.append(text + ".")
        if cv.schedule and cv.schedule_meets_constraints is False:
            out.append(f"{key}: {cv.schedule} itself fails the limits "
                       f"({'; '.join(cv.schedule_violations)}).")
    if mv is not None and mv.flagged:
        flagged = [f"{PHASE_LABELS.get(p.phase, p.phase)} {p.max_abs_error_pct:.1f} %" for p in mv.phases if p.flagged]
        out.append(f"Model validation: {', '.join(flagged)} off the measured fuel, beyond the {mv.limit_pct:g} % "
                   f"limit.")
    return out


def _interval_sentence(cv: CycleVerdict, threshold: float, result) -> str:
    """Whether the model demonstrates the saving: only if its whole interval lies above the threshold."""
    if cv.saving_interval_pct is None:
        why = result.uncertainty.reason if result.uncertainty is not None and result.uncertainty.reason else \
            "no interval was computed"
        return f" The modelled saving carries no interval ({why}), so the model alone demonstrates no saving."
    low, high = cv.saving_interval_pct
    above = f"above {threshold:g} %" if threshold else "above zero"
    if cv.model_demonstrated:
        return f" Its whole interval lies {above}: the model demonstrates a saving."
    return (f" Its interval reaches {low:.1f} %, not wholly {above}: the model does not demonstrate a saving on "
            f"its own.")


def _statement(result, cycles, judged, measured, confidence, threshold: float = 0.0) -> str:
    if not judged:
        return f"No schedule is judged: {result.gsi_schedule_rule}."
    first_key = next(iter(cycles))
    first = cycles[first_key]
    if first.saving_pct is None:
        text = f"Schedule {judged} ({result.gsi_schedule_rule}) does not apply on {first_key}."
    else:
        b = first.baseline.name
        text = (f"Following schedule {judged} — {result.gsi_schedule_rule} — instead of the baseline {b} is "
                f"predicted by the model to use {first.saving_pct:.1f} % less fuel over {first_key} "
                f"({first.fuel_g['schedule']:.1f} g against {first.fuel_g['baseline']:.1f} g), "
                f"{first.co2_saving_g_km:.1f} g CO₂/km")
        if first.saving_interval_pct:
            text += (f" (modelled interval {first.saving_interval_pct[0]:.1f} to {first.saving_interval_pct[1]:.1f} "
                     f"%)")
        text += "." + _interval_sentence(first, threshold, result)
        drivers = getattr(result, "driver_response", None)
        if drivers is not None and first_key in drivers.cycles:
            dc = drivers.cycles[first_key]
            s = dc.saving_pct["total"]
            text += (f" Drivers who respond as assumed ({drivers.model}"
                     + (f", compliance {drivers.compliance * 100:.0f} %" if drivers.compliance is not None else "")
                     + f") get {s.mean:.1f} % on average against {dc.fallback} (5th–95th percentile of drivers "
                     f"{s.p5:.1f} to {s.p95:.1f} %).")
    others = [f"{key} {_signed(cv.saving_pct)} % against {cv.baseline.name}" for key, cv in cycles.items()
              if key != first_key and cv.saving_pct is not None]
    if others:
        text += " Elsewhere: " + "; ".join(others) + "."
    for m in measured:
        text += " " + _measured_sentence(m, judged, confidence)
    if not measured:
        text += " No measured Type 1 tests are part of this dossier: the saving is predicted, not demonstrated."
    return text
