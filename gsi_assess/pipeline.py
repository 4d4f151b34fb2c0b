"""The assessment pipeline: dossier → resolved plan → results → reports.

Resolution (:func:`resolve`) checks everything a run needs — plugin names,
plugin parameters, files, schedule validity against the vehicle — before any
computation, so ``gsi-assess validate`` and a real run fail the same way.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import platform
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from .context import RunContext
from .contract import (
    CycleData,
    FuelBound,
    ProposedSchedule,
    ReportInput,
    RunCache,
    SearchOutcome,
    SearchReport,
)
from .driver.assess import assess_driver_response, resolve_driver_model
from .dossier import LoadedDossier, ModelSelector, VehicleSection, _loc, load_dossier
from .consistency import check_fuel_rates
from .distributions import installed_version
from .errors import UserError
from .workload import Workload, estimate_work
from .cold_start import check_cold_start_cycles, cold_start_result, prepare_cold_start
from .models.base import COLD_START_LIMITATION, cold_start_model
from .models.validity import validity_domain
from .plugins import Entry, PluginFault, Registry, build_registry, fault, guarded
from .progress import SILENT, Reporter
from .results import (
    AssessmentResult,
    CycleResult,
    Infeasible,
    InputFile,
    PhaseInfo,
    PluginUse,
    ScheduleResult,
    SearchBlock,
    Shifts,
    TorqueReserve,
    UpshiftSpeeds,
    ValiditySummary,
)
from .settings import AuthoritySettings, applied
from .shifting import upshift_speeds_kmh
from .simulate import cold_start_fuel, evaluate, fuel_kg_by_phase, gear_fields, shift_events, trace  # noqa: F401
from .units import G_PER_KG, M_PER_KM, rad_s_to_rpm
from .validation import validate
from .plausibility import model_checks, result_checks, road_load_checks
from .verdict import build_verdict
from .drivability import constraint_violations, limit_misses  # noqa: F401 - limit_misses: public here too
from .validity import check_vehicle_full_load, domain_shares, judge_shares, unknown_domain_warning

DEPENDENCIES = ("numpy", "scipy", "pandas", "pydantic", "pluggy", "PyYAML", "Jinja2", "matplotlib", "weasyprint",
                "pyHanko", "pymoo", "dask", "distributed", "pyarrow")


@dataclass
class Plan:
    """A dossier with every name resolved and every parameter validated."""

    loaded: LoadedDossier
    registry: Registry
    context: RunContext
    vehicle_section: VehicleSection
    vehicle_origin: str
    vehicle: Any
    model: Any
    model_backend: str
    model_entry: Entry | None = None
    """Registry entry of the model backend."""
    cycles: list = field(default_factory=list)
    """(CycleEntry, registry Entry, field path)"""
    schedules: list = field(default_factory=list)
    """(selector, registry Entry, schedule object)"""
    writers: list = field(default_factory=list)
    """(name, registry Entry)"""
    searches: list = field(default_factory=list)
    """(registry Entry, validated params, field path, key of the cycle searched on)"""
    measurements: Any = None
    """Validated measurements section, if any."""
    measurements_cycle: str | None = None
    model_domain: Any = None
    """The model's validity domain (:mod:`gsi_assess.models.validity`)."""
    warnings: list = field(default_factory=list)
    """:class:`~gsi_assess.results.ResultWarning` found while resolving."""
    priced: list = field(default_factory=list)
    """(field path, validated parameter model, index of its cycle or None) of every part whose
    ``estimated_work`` counts (:mod:`gsi_assess.workload`)."""
    workload: Workload | None = None
    """The run's estimated work, checked against the limits when the plan was resolved."""
    loaded_cycles: dict = field(default_factory=dict)
    """Recorded trips read while resolving (index → (cycle, repairs)), so a run reads each once."""
    comparisons: list = field(default_factory=list)
    """(label, backend name, model) of the dossier's comparison models."""
    driver_model: Any = None
    """The dossier's driver model, built (None when switched off)."""
    driver_entry: Any = None
    """Its registry entry."""
    comparison_entries: list = field(default_factory=list)
    """Registry entries of their backends, in the same order."""


@dataclass
class Computation:
    """What :func:`compute` produced: the results and the data report writers draw from."""

    result: AssessmentResult
    cycles: dict[str, CycleData]
    """Figure data per cycle key."""
    searches: list[SearchReport]
    """Every search with its typed result block."""


@dataclass
class Outcome:
    """What a run produced."""

    result: AssessmentResult
    outdir: Path | None
    files: list[Path]
    artefacts: dict[str, CycleData]
    """Figure data per cycle key (the cycle, its per-gear physics, every schedule's trace)."""
    report: ReportInput | None = None
    """What the report writers received (or would have)."""


def _where(plan_or_loaded) -> str:
    loaded = getattr(plan_or_loaded, "loaded", plan_or_loaded)
    return str(loaded.path)


def resolve(loaded: LoadedDossier, registry: Registry, *, progress: Reporter = SILENT) -> Plan:
    """Resolve every plugin name and validate every plugin section of ``loaded``.

    An error located at a field of this dossier without a line (an unknown plugin name, say)
    gets the field's line, so every message reads ``dossier.yaml:LINE: field: what``.
    ``progress`` is handed to the plugins through the run context (``ctx.progress``).
    """
    try:
        return _resolve(loaded, registry, progress)
    except UserError as exc:
        raise _with_line(exc, loaded) from None


def _with_line(exc: UserError, loaded: LoadedDossier) -> UserError:
    if exc.line is not None or not exc.field or exc.file is None or Path(exc.file) != loaded.path:
        return exc
    located = copy.copy(exc)
    located.line = loaded.document.line_of(_loc(exc.field))
    return located


def _resolve(loaded: LoadedDossier, registry: Registry, progress: Reporter) -> Plan:
    d = loaded.dossier
    doc = loaded.document
    ctx = RunContext(loaded=loaded, registry=registry, progress=progress)
    file = str(loaded.path)

    model_data = None if d.model is None else d.model.model_dump()
    supplied_model = None
    model_package = None
    if isinstance(d.vehicle, str):
        vehicle_entry = registry.entry("vehicle", d.vehicle, field="vehicle", file=file)
        with guarded(vehicle_entry, "load()", field="vehicle", file=file):
            supplied = vehicle_entry.spec.load()
        if not isinstance(supplied, dict) or not isinstance(supplied.get("vehicle"), dict):
            raise fault(vehicle_entry, "load()", f"returned {type(supplied).__name__}, expected a dict with a "
                        f"'vehicle' section (and optionally 'model')", field="vehicle", file=file)
        vehicle_section = validate(VehicleSection, supplied["vehicle"], doc=None,
                                   prefix=(f"<vehicle {vehicle_entry.name}>",))
        origin = f"vehicle plugin {vehicle_entry.name!r} ({vehicle_entry.provider.distribution})"
        supplied_model = supplied.get("model")
        model_package = vehicle_entry.spec.resource_package  # relative files of its model are its resources
        if model_data is None and supplied_model is None:
            raise ctx.error(f"vehicle plugin {d.vehicle!r} supplies no model", field="vehicle",
                            hint="add a `model` section")
    else:
        vehicle_section = d.vehicle
        origin = "inline in the dossier"
        if model_data is None:
            raise ctx.error("an inline vehicle needs a `model` section", field="vehicle",
                            hint="add `model:` with a backend and its coefficients")
    check_vehicle_full_load(loaded, ctx, vehicle_section)
    input_warnings = road_load_checks(loaded, vehicle_section)
    vehicle = vehicle_section.to_vehicle()
    ctx.vehicle = vehicle
    ctx.vehicle_section = vehicle_section

    priced: list = []

    def build_model(data: dict | None, where: str):
        """(backend's registry entry, model) of a model section: from the dossier at ``where``, or the vehicle
        plugin's (``data`` None), whose relative files are resources of the plugin's package."""
        from .models.base import VehicleModel

        from_dossier = data is not None
        if not from_dossier:
            data, doc_, prefix, package = supplied_model, None, (f"<model of vehicle {d.vehicle}>",), model_package
        else:
            doc_, prefix, package = doc, _loc(where), None
        name = data.get("backend") or ModelSelector.model_fields["backend"].default
        entry = registry.entry("vehicle_model", name, field=f"{where}.backend", file=file)
        if name != entry.name:  # a qualified name: the backend sees its own
            data = {**data, "backend": entry.name}
        params = validate(entry.spec.params_model, data, doc=doc_, prefix=prefix)
        priced.append((where, params, None))
        label = f"vehicle model ({entry.name})" if where == "model" else f"comparison model ({entry.name})"
        with progress.step(label), guarded(entry, "build()", field=where, file=file):
            built = entry.spec.build(params, vehicle, ctx.at(where, package=package))
        if not isinstance(built, VehicleModel):
            raise fault(entry, "build()", f"returned {type(built).__name__}, which lacks what a VehicleModel has "
                        f"(backend, idle_fuel_rate_kg_s, fuel_rate_kg_s(), describe())", field=where, file=file)
        with guarded(entry, "fuel_rate_kg_s()", field=where, file=file):
            check_fuel_rates(built, vehicle, error=lambda message, hint: ctx.error(
                message if from_dossier else f"{message} (the model of vehicle plugin {d.vehicle!r})",
                field=where if from_dossier else "vehicle", hint=hint))
        return entry, built

    backend_entry, model = build_model(model_data, "model")

    plan = Plan(loaded=loaded, registry=registry, context=ctx, vehicle_section=vehicle_section,
                vehicle_origin=origin, vehicle=vehicle, model=model, model_backend=backend_entry.name,
                model_entry=backend_entry, model_domain=validity_domain(model),
                warnings=input_warnings + model_checks(model, vehicle))
    for i, entry in enumerate(d.compare_models):
        where = f"compare_models[{i}].model"
        if entry.model is None and supplied_model is None:
            raise ctx.error("a comparison model without a `model` section means the vehicle plugin's own model, "
                            "and this vehicle comes with none", field=f"compare_models[{i}]",
                            hint="give the comparison model's section under `model:`")
        backend, other = build_model(None if entry.model is None else entry.model.model_dump(), where)
        plan.comparisons.append((entry.label, backend.name, other))
        plan.comparison_entries.append(backend)
    plan.priced.extend(priced)
    _refuse_cold_start_without_a_model(plan)

    schedule_names = [sel.name for sel in d.schedules]
    for i, entry in enumerate(d.cycles):
        where = f"cycles[{i}]"
        if entry.baseline is not None and entry.baseline not in schedule_names:
            raise ctx.error(f"baseline {entry.baseline!r} is not one of the schedules "
                            f"({', '.join(schedule_names)})", field=f"{where}.baseline")
        cycle_entry = registry.entry("cycle", entry.name, field=f"{where}.name", file=file)
        if entry.file is not None:
            if cycle_entry.spec.read_file is None:
                raise ctx.error(f"cycle {cycle_entry.name!r} is a built-in trace and takes no file",
                                field=f"{where}.file", hint="remove `file`, or name a cycle that reads one (csv)")
            loaded.resolve_path(entry.file, field=f"{where}.file")  # checked now, read when the cycle runs
        elif cycle_entry.spec.load is None:
            raise ctx.error(f"cycle {cycle_entry.name!r} is read from a file: give it in `file`",
                            field=f"{where}", hint="e.g. {name: csv, file: trip.csv}")
        plan.cycles.append((entry, cycle_entry, where))
    check_cold_start_cycles(plan, lambda index: [ph.name for ph in _cycle_phases(plan, index)])

    for i, selector in enumerate(d.schedules):
        where = f"schedules[{i}]"
        strategy = registry.entry("shift_strategy", selector.strategy, field=f"{where}.strategy", file=file)
        sparams = validate(strategy.spec.params_model, {**selector.model_dump(), "strategy": strategy.name},
                           doc=doc, prefix=("schedules", i))
        plan.priced.append((where, sparams, None))
        plan.schedules.append((selector, strategy, build_schedule(strategy, sparams, ctx.at(where))))

    cycle_names = [cycle_key(c) for c in d.cycles]
    names = {s[0].name for s in plan.schedules}
    known = [s[0].name for s in plan.schedules]  # the same, in dossier order, then the searches' proposals
    for i, selector in enumerate(d.search):
        where = f"search[{i}]"
        strategy = registry.entry("search_strategy", selector.strategy, field=f"{where}.strategy", file=file)
        sparams = validate(strategy.spec.params_model, {**selector.model_dump(), "strategy": strategy.name},
                           doc=doc, prefix=("search", i))
        cycle_name = sparams.cycle or cycle_names[0]
        if cycle_name not in cycle_names:
            raise ctx.error(f"search cycle {cycle_name!r} is not one of the dossier's cycles "
                            f"({', '.join(cycle_names)})", field=f"{where}.cycle")
        with guarded(strategy, "proposed_names()", field=where, file=file):
            proposed = list(sparams.proposed_names())
        for chosen in proposed:
            if chosen in names:
                raise ctx.error(f"the search would propose a schedule named {chosen!r}, which is already the name "
                                f"of a schedule", field=f"{where}.chosen_name" if "chosen_name" in
                                type(sparams).model_fields else where, hint="pick another name, e.g. OPT")
            names.add(chosen)
            known.append(chosen)
        plan.searches.append((strategy, sparams, where, cycle_name))
        plan.priced.append((where, sparams, cycle_names.index(cycle_name)))

    if d.measurements is not None:
        from .measurements import check_measurements, parse_measurements

        try:
            plan.measurements = parse_measurements(d.measurements)
            # found by validate, not after the searches
            check_measurements(plan.measurements, fuel=plan.vehicle.fuel, baseline=d.baseline, schedule_names=known)
        except UserError as exc:
            raise ctx.error(exc.message, field=exc.field or "measurements", hint=exc.hint) from None
        nedc_like = [cycle_key(c) for c, entry, _ in plan.cycles
                     if c.file is None and {"part1", "part2"} <= {p.name for p in _phases_of(entry)}]
        if not nedc_like:
            raise ctx.error("measurements are given per part1/part2, but no cycle of the dossier has those phases",
                            field="measurements", hint="add the NEDC (nedc_automatic) to cycles")
        plan.measurements_cycle = nedc_like[0]

    plan.driver_model = resolve_driver_model(plan)
    for i, name in enumerate(d.outputs.writers):
        where = f"outputs.writers[{i}]"
        writer = registry.entry("report_writer", name, field=where, file=file)
        if writer.spec.check is not None:
            with guarded(writer, "check()", field=where, file=file):
                writer.spec.check(loaded, ctx.at(where))
        plan.writers.append((name, writer))
    plan.priced.append(("uncertainty", d.uncertainty, None))
    plan.workload = estimate_work(plan, [_intervals_of(plan, i) for i in range(len(plan.cycles))])
    plan.workload.check(file=loaded.path, line_of=lambda f: loaded.document.line_of(_loc(f)))
    return plan


def _intervals_of(plan: Plan, index: int) -> tuple[int, float]:
    """(simulated intervals, interval length [s]) of cycle ``index``, known before anything is simulated: a
    registered cycle's duration × hz; a recorded trip is read now (within the file limits) and kept."""
    entry, cycle_entry, _ = plan.cycles[index]
    if entry.file is not None:
        cycle, _ = load_cycle_of(plan, index)
        return int(round(cycle.duration_s * entry.hz)), 1.0 / entry.hz
    with guarded(cycle_entry, "load()", field=f"cycles[{index}]", file=_where(plan)):
        native = cycle_entry.spec.load()
    return int(round(native.duration_s * entry.hz)), 1.0 / entry.hz


def _refuse_cold_start_without_a_model(plan: Plan) -> None:
    """``start: cold`` needs the model's ``cold_start`` capability: a warm-engine model cannot give it."""
    if cold_start_model(plan.model) is not None:
        return
    for i, entry in enumerate(plan.loaded.dossier.cycles):
        if entry.start == "cold":
            raise plan.context.error(
                f"start: cold needs a model of the engine's warm-up, and the {plan.model_backend!r} model provides "
                f"none: it represents a warm engine, which, as the GSI-methodology study says of its own (section "
                f"3.2), \"{COLD_START_LIMITATION}\"", field=f"cycles[{i}].start",
                hint="simulate start: hot (the study's procedure), or use a model backend with a cold-start model")


def build_schedule(strategy: Entry, params, context: RunContext):
    """A shift strategy's schedule from validated parameters, checked against the schedule contract."""
    with guarded(strategy, "build()", field=context.field, file=_where(context)):
        schedule = strategy.spec.build(params, context)
    if not all(callable(getattr(schedule, m, None)) for m in ("gears", "describe")):
        raise fault(strategy, "build()", f"returned {type(schedule).__name__}, expected a schedule with gears(cycle, "
                    f"context) and describe()", field=context.field, file=_where(context))
    return schedule


def _cycle_phases(plan: Plan, index: int):
    """Phases of the dossier's cycle ``index`` (a recorded trip is read for them)."""
    entry, cycle_entry, _ = plan.cycles[index]
    return load_cycle_of(plan, index)[0].phases if entry.file is not None else _phases_of(cycle_entry)


def _phases_of(cycle_entry):
    with guarded(cycle_entry, "load()"):
        return cycle_entry.spec.load().phases


def _none_if_nan(x) -> float | None:
    x = float(x)
    return None if not np.isfinite(x) else x


@dataclass
class Prepared:
    """One cycle of the dossier, ready to run schedules on."""

    entry: Any
    cycle: Any
    fields: Any
    baseline: Any
    """Gear sequence of the baseline schedule."""
    baseline_name: str = ""
    repairs: list = field(default_factory=list)
    """Repairs applied to a recorded trip."""
    cold: Any = None
    """The cycle's cold start (:class:`~gsi_assess.cold_start.ColdStartRun`), for start: cold."""


def load_cycle_of(plan: Plan, index: int):
    """The cycle of ``cycles[index]`` at its simulation rate (read from its file where the dossier gives one),
    with the repairs made to it; its package resources are recorded as inputs."""
    from .cycle import DriveCycle

    entry, cycle_entry, where = plan.cycles[index]
    file = _where(plan)
    repairs: list = []
    if entry.file is not None:
        if index in plan.loaded_cycles:  # read once, when the dossier was resolved
            return plan.loaded_cycles[index]
        path = plan.context.resolve_path(entry.file, field=f"{where}.file")
        with guarded(cycle_entry, "read_file()", field=where, file=file):
            loaded = cycle_entry.spec.read_file(path, entry)
        if not (isinstance(loaded, tuple) and len(loaded) == 2 and isinstance(loaded[0], DriveCycle)):
            raise fault(cycle_entry, "read_file()", f"returned {type(loaded).__name__}, expected (DriveCycle, "
                        f"list of repairs)", field=where, file=file)
        cycle, repairs = loaded[0], list(loaded[1])
    else:
        with guarded(cycle_entry, "load()", field=where, file=file):
            cycle = cycle_entry.spec.load()
        if not isinstance(cycle, DriveCycle):
            raise fault(cycle_entry, "load()", f"returned {type(cycle).__name__}, expected a DriveCycle",
                        field=where, file=file)
    for resource in cycle.resources:
        plan.context.record_resource(resource, role=f"{where}.name")
    if abs(cycle.hz - entry.hz) > 1e-9 * entry.hz:
        try:
            cycle = cycle.resample(entry.hz)
        except ValueError as exc:
            raise plan.context.error(str(exc), field=f"{where}.hz", hint="choose a rate that divides the cycle "
                                                                         "duration") from None
    if entry.file is not None:
        plan.loaded_cycles[index] = (cycle, repairs)
    return cycle, repairs


def cycle_key(entry) -> str:
    """Key of a dossier cycle in the results: its label, the stem of its file, or its name."""
    if entry.label:
        return entry.label
    if entry.file is not None:
        return Path(entry.file).stem
    return entry.name


def schedule_gears(plan: Plan, strategy: Entry, schedule, cycle, fields, context: RunContext):
    """``schedule.gears(cycle, context)``, checked against the schedule contract (one gear 0…G per interval)."""
    from .shifting import GearSequence, NotApplicable

    file = _where(plan)
    with guarded(strategy, "gears()", field=context.field, file=file, passthrough=(NotApplicable,)):
        sequence = schedule.gears(cycle, context)
    if not isinstance(sequence, GearSequence):
        raise fault(strategy, "gears()", f"returned {type(sequence).__name__}, expected a GearSequence",
                    field=context.field, file=file)
    gear = np.asarray(sequence.gear)
    if gear.shape != (fields.intervals,) or np.asarray(sequence.declutched).shape != (fields.intervals,):
        raise fault(strategy, "gears()", f"returned {gear.shape} gears for the {fields.intervals} intervals of "
                    f"{cycle.name}", field=context.field, file=file)
    if gear.size and (gear.min() < 0 or gear.max() > plan.vehicle.gear_count):
        raise fault(strategy, "gears()", f"returned gears outside 0…{plan.vehicle.gear_count}",
                    field=context.field, file=file)
    return sequence


def baseline_of(plan: Plan, entry) -> str:
    return entry.baseline or plan.loaded.dossier.baseline


def prepare_cycle(plan: Plan, index: int) -> Prepared:
    """Load and resample cycle ``index`` of the dossier, compute its per-gear physics and its baseline."""
    from .shifting import NotApplicable

    entry, cycle_entry, where = plan.cycles[index]
    cycle, repairs = load_cycle_of(plan, index)
    if plan.model_entry is not None:
        with guarded(plan.model_entry, "fuel_rate_kg_s()", field="model", file=_where(plan)):
            fields = gear_fields(cycle, plan.vehicle, plan.model)
    else:
        fields = gear_fields(cycle, plan.vehicle, plan.model)
    baseline_name = baseline_of(plan, entry)
    k, (selector, strategy, schedule) = next((k, s) for k, s in enumerate(plan.schedules) if s[0].name == baseline_name)
    try:
        baseline = schedule_gears(plan, strategy, schedule, cycle, fields,
                                  plan.context.at(f"schedules[{k}]", fields=fields, baseline_sequence=None))
    except NotApplicable as exc:
        raise plan.context.error(f"the baseline {baseline_name!r} cannot be used on {cycle_key(entry)}: {exc}",
                                 field=f"{where}.baseline",
                                 hint="give this cycle its own baseline, e.g. a typical_driver or gtr15 schedule")
    cold = None
    if entry.start == "cold" and cold_start_model(plan.model) is not None:
        cold = prepare_cold_start(plan, entry, where, fields, baseline.gear)
    return Prepared(entry=entry, cycle=cycle, fields=fields, baseline=baseline, baseline_name=baseline_name,
                    repairs=repairs, cold=cold)


def run_cycle(plan: Plan, prepared: Prepared, extra: list, bound: FuelBound | None = None
              ) -> tuple[CycleResult, CycleData]:
    """Simulate every schedule of ``plan`` (and the ``extra`` ones a search chose) on one cycle.

    :param extra: (name, strategy entry, schedule object) of schedules added by searches.
    :param bound: a search's fuel bound on this cycle, if one was computed.
    """
    from .shifting import NotApplicable

    ctx = plan.context
    entry, cycle, fields = prepared.entry, prepared.cycle, prepared.fields
    baseline_name = prepared.baseline_name
    candidates = [(sel.name, strategy, schedule, f"schedules[{k}]", "dossier")
                  for k, (sel, strategy, schedule) in enumerate(plan.schedules)]
    candidates += [(name, strategy, schedule, "search", "search") for name, strategy, schedule in extra]
    sequences: dict[str, Any] = {baseline_name: prepared.baseline}
    not_applicable: dict[str, str] = {}
    where_of: dict[str, str] = {}
    all_schedules = []
    for name, strategy, schedule, where, origin in candidates:
        if name not in sequences:
            sctx = ctx.at(where, fields=fields, baseline_sequence=prepared.baseline)
            try:
                sequences[name] = schedule_gears(plan, strategy, schedule, cycle, fields, sctx)
            except NotApplicable as exc:
                not_applicable[name] = str(exc)
                continue
        all_schedules.append((name, strategy, schedule, origin))
        where_of[name] = where

    names = [n for n, *_ in all_schedules]
    gears = np.stack([sequences[n].gear for n in names])
    batch = evaluate(fields, gears)
    cold = prepared.cold
    cold_rates = hot_by_phase = warm_ups = None
    if cold is not None:
        with guarded(plan.model_entry, "cold_start.fuel_rate_kg_s()", field="model", file=_where(plan)):
            cold_rates, warm_ups = cold.simulate(fields, gears)
        by_phase = fuel_kg_by_phase(cold_rates, fields)
        hot_by_phase = batch.fuel_kg_by_phase
        batch = dataclasses.replace(batch, fuel_kg_by_phase=by_phase)
        if bound is not None:  # a DP bound of the warm engine bounds no cold-start fuel
            cold.notes.append("the DP bound is of the warm engine: no optimality gaps on a cold start")
            bound = None
    cols = np.arange(fields.intervals)[None, :]
    shares = domain_shares(fields, gears, cold_rates if cold_rates is not None else fields.fuel_rate_kg_s[gears, cols])
    phases = cycle.phases
    distance_km = [cycle.phase_distance_m(p) / M_PER_KM for p in phases]
    total_km = cycle.distance_m / M_PER_KM
    fuel = plan.vehicle.fuel
    base_idx = names.index(baseline_name)
    up_all, down_all = shift_events(gears, fields.standstill)
    constraints = plan.loaded.dossier.constraints
    bound_g = None if bound is None else bound.fuel_g["total"]

    results = {}
    kinds = sorted({p.kind for p in phases if p.kind})
    for k, (name, strategy, schedule, origin) in enumerate(all_schedules):
        fuel_g = batch.fuel_kg_by_phase[k] * G_PER_KG
        total_g = float(fuel_g.sum())
        base_g = batch.fuel_kg_by_phase[base_idx] * G_PER_KG
        base_total = float(base_g.sum())
        per_phase = list(fuel_g) + [total_g]
        base_phase = list(base_g) + [base_total]
        dists = distance_km + [total_km]
        keys = [p.name for p in phases] + ["total"]
        litres = [g / G_PER_KG / fuel.density_kg_per_l for g in per_phase]
        co2 = [g * fuel.co2_per_fuel / d for g, d in zip(per_phase, dists)]
        co2_base = [g * fuel.co2_per_fuel / d for g, d in zip(base_phase, dists)]
        post = batch.min_post_upshift_speed_rad_s[k]
        post_rpm = None if not np.isfinite(post) else float(rad_s_to_rpm(post))
        shifts_by_phase = {p.name: int((up_all[k] | down_all[k])[fields.phase_index == j].sum())
                           for j, p in enumerate(phases)}
        infeasible_total = int(batch.infeasible[k])
        r_min = _none_if_nan(batch.reserve_min_nm[k])
        violations = constraint_violations(constraints, infeasible_total, post_rpm, r_min)
        ups = upshift_speeds_kmh(gears[k], fields.speed_m_s, fields.standstill)
        with guarded(strategy, "describe()", field=where_of[name], file=_where(plan)):
            parameters = schedule.describe()
        results[name] = ScheduleResult(
            name=name,
            strategy=strategy.name,
            origin=origin,
            parameters=parameters,
            fuel_g=dict(zip(keys, map(float, per_phase))),
            fuel_l_per_100km={key: float(l / d * 100.0) for key, l, d in zip(keys, litres, dists)},
            co2_g_km=dict(zip(keys, map(float, co2))),
            saving_pct={key: float((b - s) / b * 100.0) for key, s, b in zip(keys, per_phase, base_phase)},
            co2_saving_g_km={key: float(b - s) for key, s, b in zip(keys, co2, co2_base)},
            saving_by_kind_pct={kind: _kind_saving(fuel_g, base_g, phases, kind) for kind in kinds},
            optimality_gap_pct=None if bound_g is None else float((total_g - bound_g) / bound_g * 100.0),
            gear_time_s={str(g): float(t) for g, t in enumerate(batch.gear_time_s[k])},
            shifts=Shifts(up=int(batch.upshifts[k]), down=int(batch.downshifts[k]),
                          total=int(batch.upshifts[k] + batch.downshifts[k]), by_phase=shifts_by_phase),
            upshift_speeds={str(g): UpshiftSpeeds(count=len(v), first_kmh=v[0], min_kmh=min(v), max_kmh=max(v))
                            for g, v in ups.items()},
            min_post_upshift_rpm=post_rpm,
            torque_reserve=TorqueReserve(min_Nm=r_min, p5_Nm=_none_if_nan(batch.reserve_p5_nm[k]),
                                         mean_Nm=_none_if_nan(batch.reserve_mean_nm[k])),
            infeasible_samples=Infeasible(below_min_speed=int(batch.below_min_speed[k]),
                                          above_full_load=int(batch.above_full_load[k]),
                                          over_speed=int(batch.over_speed[k]), total=infeasible_total,
                                          seconds=infeasible_total * fields.dt_s),
            feasible=infeasible_total == 0,
            meets_constraints=not violations,
            constraint_violations=violations,
            validity=shares[k],
        )
    summary = cycle.summary()
    cycle_result = CycleResult(
        name=cycle.name, description=cycle.description, provenance=cycle.provenance, hz=cycle.hz,
        samples=fields.intervals, start=entry.start, duration_s=cycle.duration_s,
        distance_km=total_km, max_speed_kmh=summary["max_speed_kmh"], microtrips=summary["microtrips"],
        phases=[PhaseInfo(**p) for p in summary["phases"]], baseline=baseline_name, schedules=results,
        dp_bound_g=None if bound is None else dict(bound.fuel_g),
        not_applicable=not_applicable, repairs=list(prepared.repairs),
        cold_start=None if cold is None else cold_start_result(cold, fields, names, baseline_name, hot_by_phase,
                                                               batch.fuel_kg_by_phase, warm_ups, gears),
    )
    traces = {n: trace(fields, sequences[n].gear) for n in names}
    if cold_rates is not None:
        for k, n in enumerate(names):
            traces[n]["fuel_rate_kg_s"] = cold_rates[k]
    bound_trace = None if bound is None else trace(fields, np.asarray(bound.gear))
    return cycle_result, CycleData(cycle=cycle, fields=fields, traces=traces, bound_trace=bound_trace,
                                   sequences={n: sequences[n].gear for n in names},
                                   baseline_sequence=prepared.baseline)


def _kind_saving(fuel_g, base_g, phases, kind: str) -> float:
    """Saving [%] over the phases of one road type (urban, rural, motorway)."""
    mask = [p.kind == kind for p in phases]
    s = float(sum(f for f, m in zip(fuel_g, mask) if m))
    b = float(sum(f for f, m in zip(base_g, mask) if m))
    return (b - s) / b * 100.0


def run_searches(plan: Plan, prepared: dict[str, Prepared]
                 ) -> tuple[list[SearchReport], list, dict[str, FuelBound]]:
    """Run the dossier's searches; return each one's report, the schedules they proposed (resolved through the
    registry like the dossier's own), and the fuel bounds by cycle key."""
    from .search.common import SearchSetting

    constraints = plan.loaded.dossier.constraints
    reports: list[SearchReport] = []
    extra: list = []
    bounds: dict[str, FuelBound] = {}
    taken = {sel.name for sel, _, _ in plan.schedules}
    for entry, params, where, cycle_name in plan.searches:
        p = prepared[cycle_name]
        observed = upshift_speeds_kmh(p.baseline.gear, p.fields.speed_m_s, p.fields.standstill)
        base_up = [observed[g][0] if g in observed else None for g in range(2, plan.vehicle.gear_count + 1)]
        setting = SearchSetting(
            cycle=p.cycle, fields=p.fields, vehicle=plan.vehicle, baseline_sequence=p.baseline,
            baseline_upshift_kmh=base_up, min_post_upshift_rpm=constraints.min_post_upshift_rpm,
            min_torque_reserve_nm=constraints.min_torque_reserve_Nm,
            phase_names=[ph.name for ph in p.cycle.phases], progress=plan.context.progress,
        )
        ctx = plan.context.at(where, fields=p.fields, baseline_sequence=p.baseline)
        with plan.context.progress.step(f"search {entry.name} on {cycle_name}"), \
                guarded(entry, "run()", field=where, file=_where(plan)):
            outcome = entry.spec.run(setting, params, ctx)
        _check_outcome(plan, entry, where, outcome, p.fields.intervals)
        for proposal in outcome.proposals:
            if proposal.name in taken:
                raise fault(entry, "run()", f"it proposed a schedule named {proposal.name!r}, which is taken",
                            field=where, file=_where(plan))
            taken.add(proposal.name)
            strategy, schedule = resolve_proposal(plan, entry, proposal, ctx)
            extra.append((proposal.name, strategy, schedule))
        if outcome.bound is not None:
            bounds[cycle_name] = outcome.bound
        provider = entry.provider
        reports.append(SearchReport(
            strategy=entry.name, cycle=cycle_name,
            plugin=PluginUse(kind=entry.kind, name=entry.name, plugin=provider.plugin,
                             distribution=provider.distribution, version=provider.version),
            result=outcome.result, proposed=tuple(pr.name for pr in outcome.proposals), summary=outcome.summary))
    return reports, extra, bounds


def _check_outcome(plan: Plan, entry: Entry, where: str, outcome, intervals: int) -> None:
    """A search's outcome must be what the contract says: the typed block, proposals, an optional bound."""
    file = _where(plan)
    if not isinstance(outcome, SearchOutcome):
        raise fault(entry, "run()", f"returned {type(outcome).__name__}, expected a SearchOutcome",
                    field=where, file=file)
    if not isinstance(outcome.result, entry.spec.result_model):
        raise fault(entry, "run()", f"its result is a {type(outcome.result).__name__}, expected its "
                    f"result_model {entry.spec.result_model.__name__}", field=where, file=file)
    bad = [p for p in outcome.proposals if not isinstance(p, ProposedSchedule)]
    if bad:
        raise fault(entry, "run()", f"proposals must be ProposedSchedule, got {type(bad[0]).__name__}",
                    field=where, file=file)
    bound = outcome.bound
    if bound is not None and (not isinstance(bound, FuelBound) or "total" not in bound.fuel_g
                              or np.shape(bound.gear) != (intervals,)):
        raise fault(entry, "run()", "its bound must be a FuelBound with fuel_g['total'] and one gear per "
                    "interval", field=where, file=file)


def resolve_proposal(plan: Plan, search: Entry, proposal: ProposedSchedule, context: RunContext):
    """(shift-strategy entry, schedule) of a search's proposal, resolved and validated like a dossier entry."""
    where = context.field
    strategy = plan.registry.entry("shift_strategy", proposal.strategy, field=where, file=_where(plan))
    try:
        params = strategy.spec.params_model.model_validate({**proposal.as_entry(), "strategy": strategy.name})
    except Exception as exc:  # noqa: BLE001 - a search proposing an invalid schedule is the search's fault
        raise fault(search, "run()", f"it proposed {proposal.name!r}, which is not a valid {strategy.name} "
                    f"schedule: {exc}", field=where, file=_where(plan)) from None
    try:
        schedule = build_schedule(strategy, params, context.at(where, fields=None, baseline_sequence=None))
    except UserError as exc:
        if isinstance(exc, PluginFault):
            raise
        raise fault(search, "run()", f"it proposed {proposal.name!r}, which {strategy.name} refuses: {exc.message}",
                    field=where, file=_where(plan)) from None
    return strategy, schedule


def _choose_gsi_schedule(plan: Plan, cycles: dict[str, CycleResult]) -> tuple[str | None, str]:
    d = plan.loaded.dossier
    if d.gsi_schedule:
        return d.gsi_schedule, "named in the dossier (gsi_schedule)"
    first = next(iter(cycles.values()))
    candidates = [s for s in first.schedules.values() if s.name != d.baseline and s.meets_constraints]
    if not candidates:
        return None, "no candidate schedule is feasible and within the constraints"
    best = min(candidates, key=lambda s: (s.fuel_g["total"], s.name))
    return best.name, f"lowest-fuel candidate on {first.name} that is feasible and within the constraints"


def assess_measured(plan: Plan, cycles: dict[str, CycleResult], extra: list):
    """Statistics of the measured tests and the model's validation against them (None, None without tests)."""
    if plan.measurements is None:
        return None, None
    from .measurements import assess_measurements, validate_model

    d = plan.loaded.dossier
    cycle = cycles[plan.measurements_cycle]
    distances = {p.name: p.distance_km for p in cycle.phases}
    distances["total"] = cycle.distance_km
    names = [s[0].name for s in plan.schedules] + [name for name, *_ in extra]
    try:
        measured = assess_measurements(plan.measurements, fuel=plan.vehicle.fuel, baseline=d.baseline,
                                       schedule_names=names, phase_distance_km=distances,
                                       confidence=d.statistics.confidence, welch=d.statistics.test == "welch")
    except UserError as exc:
        raise plan.context.error(exc.message, field=exc.field or "measurements", hint=exc.hint) from None
    simulated = {name: s.fuel_g for name, s in cycle.schedules.items()}
    validation = validate_model(simulated, measured, baseline=d.baseline)
    return measured, validation


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _environment() -> dict[str, str]:
    env = {"python": platform.python_version()}
    for dist in DEPENDENCIES:
        try:
            env[dist] = installed_version(dist)
        except PackageNotFoundError:
            env[dist] = "not installed"
    return env


def compute(plan: Plan) -> Computation:
    """Run searches and every cycle; return the typed result and the data report writers plot from."""
    progress = plan.context.progress
    prepared: dict[str, Prepared] = {}
    keys: list[str] = []
    for i, (entry, _, where) in enumerate(plan.cycles):
        key = cycle_key(entry)
        if key in prepared:
            raise plan.context.error(f"two cycles would both be reported as {key!r}", field=f"{where}.label",
                                     hint="give one of them a `label`")
        with progress.step(f"prepare {key} (per-gear physics, baseline)"):
            prepared[key] = prepare_cycle(plan, i)
        keys.append(key)
    searches, extra, bounds = run_searches(plan, prepared)
    cycles: dict[str, CycleResult] = {}
    cycle_data: dict[str, CycleData] = {}
    warnings = list(plan.warnings)
    where_of = _schedule_fields(plan)
    for key in keys:
        with progress.step(f"simulate {key}"):
            cycles[key], cycle_data[key] = run_cycle(plan, prepared[key], extra, bounds.get(key))
        warnings.extend(judge_shares(plan, key, cycles[key], where_of))
    unknown = unknown_domain_warning(plan, cycles)
    if unknown is not None:
        warnings.append(unknown)
    gsi, rule = _choose_gsi_schedule(plan, cycles)
    with progress.step("measured statistics and validation"):
        measured, validation = assess_measured(plan, cycles, extra)
    from .uncertainty.assess import assess_uncertainty  # scipy.stats: only a run that computes intervals

    with progress.step("uncertainty"):
        uncertainty, model_uncertainty = assess_uncertainty(plan, cycles, cycle_data)
    with progress.step("driver response"):
        driver_response = assess_driver_response(plan, cycles, cycle_data, gsi, model_uncertainty)
    comparisons = []
    if plan.comparisons:
        from .model_comparison import compare_models

        with progress.step("model comparison"):
            comparisons = compare_models(plan, cycles, cycle_data)

    used: list[PluginUse] = []
    seen = set()

    def use(entry):
        if (entry.kind, entry.name, entry.provider) not in seen:
            seen.add((entry.kind, entry.name, entry.provider))
            p = entry.provider
            used.append(PluginUse(kind=entry.kind, name=entry.name, plugin=p.plugin, distribution=p.distribution,
                                  version=p.version))

    d = plan.loaded.dossier
    if isinstance(d.vehicle, str):
        use(plan.registry.entry("vehicle", d.vehicle))
    use(plan.model_entry or plan.registry.entry("vehicle_model", plan.model_backend))
    for backend in plan.comparison_entries:
        use(backend)
    for _, cycle_entry, _ in plan.cycles:
        use(cycle_entry)
    for _, strategy, _ in plan.schedules:
        use(strategy)
    for _, writer in plan.writers:
        use(writer)
    for entry, *_ in plan.searches:
        use(entry)
    for _, strategy, _ in extra:
        use(strategy)
    if plan.driver_model is not None:
        use(plan.driver_entry)

    inputs = [InputFile(role="dossier", path=plan.loaded.path.name, sha256=plan.loaded.sha256)]
    for source in plan.context.inputs:
        inputs.append(InputFile(role=source.role, path=source.given, package=source.package,
                                sha256=_sha256(source.path)))

    blocks = [SearchBlock(strategy=sr.strategy, plugin=sr.plugin.plugin, distribution=sr.plugin.distribution,
                          version=sr.plugin.version, cycle=sr.cycle, proposed=list(sr.proposed), summary=sr.summary,
                          **sr.result.model_dump(mode="json"))
              for sr in searches]

    result = AssessmentResult(
        tool={"name": "gsi-assess", "version": __version__},
        dossier_sha256=plan.loaded.sha256,
        inputs=inputs,
        assessment=d.assessment.model_dump(mode="json"),
        vehicle={"origin": plan.vehicle_origin, "specification": plan.vehicle_section.model_dump(mode="json")},
        model=_model_description(plan.model),
        baseline=d.baseline,
        gsi_schedule=gsi,
        gsi_schedule_rule=rule,
        constraints=d.constraints.model_dump(mode="json"),
        cycles=cycles,
        search=blocks,
        model_comparison=comparisons,
        measurements=measured,
        measurements_cycle=plan.measurements_cycle if measured is not None else None,
        validation=validation,
        uncertainty=uncertainty,
        driver_response=driver_response,
        plugins=used,
        environment=_environment(),
        validity=_validity_summary(plan, cycles),
        warnings=warnings,
    )
    result.warnings.extend(result_checks(result, plan, cycle_data))
    result.verdict = build_verdict(plan, result, prepared)
    return Computation(result=result, cycles=cycle_data, searches=searches)


def report_input(plan: Plan, computation: Computation, *, signer=None, signing=None) -> ReportInput:
    """The typed input every report writer of the run receives (one cache shared between them).

    :param signer: the authority's loaded key, when a writer that signs runs (:func:`load_signer_for`).
    :param signing: the authority's signature settings that go with it.
    """
    return ReportInput(
        result=computation.result, dossier=plan.loaded, inputs=tuple(plan.context.inputs),
        plugins=tuple(computation.result.plugins), vehicle=plan.vehicle, vehicle_section=plan.vehicle_section,
        model=plan.model, cycles=computation.cycles, searches=tuple(computation.searches), cache=RunCache(),
        error=plan.context.error, signer=signer, signing=signing, progress=plan.context.progress,
    )


def _schedule_fields(plan: Plan) -> dict[str, str]:
    """Dossier field path of every schedule name: its ``schedules`` entry, or the search that proposes it."""
    out = {sel.name: f"schedules[{k}]" for k, (sel, _, _) in enumerate(plan.schedules)}
    for _, params, where, _ in plan.searches:
        chosen = getattr(params, "chosen_name", None)
        if chosen:
            out.setdefault(chosen, where)
    return out


def _validity_summary(plan: Plan, cycles: dict[str, CycleResult]) -> ValiditySummary:
    settings = plan.loaded.dossier.validity
    shares = [(s.validity.fuel_pct, f"{s.name} on {key}") for key, c in cycles.items() for s in c.schedules.values()
              if s.validity is not None]
    worst = max(shares, default=None, key=lambda x: x[0])
    return ValiditySummary(domain=plan.model_domain.describe(), outside_domain=settings.outside_domain,
                           limit_pct=settings.outside_domain_limit_pct,
                           largest_fuel_pct=None if worst is None else worst[0],
                           largest=None if worst is None or worst[0] == 0 else worst[1])


def _model_description(model) -> dict:
    out = model.describe()
    cold = cold_start_model(model)
    if cold is not None and "cold_start" not in out:
        out["cold_start"] = cold.describe()
    return out


def default_outdir(dossier_path: Path) -> Path:
    """``gsi-out/`` beside the dossier."""
    return dossier_path.resolve().parent / "gsi-out"


def write_outputs(plan: Plan, report: ReportInput, outdir: Path) -> list[Path]:
    """Run every writer into a staging folder, then publish the files into ``outdir`` atomically.

    Nothing appears in ``outdir`` unless every writer succeeded (:func:`gsi_assess.publish.publishing`).
    """
    from .publish import publishing

    with publishing(outdir, what="assessment outputs") as stage:
        stage.order = write_into(stage.path, plan, report)
    return stage.published


def write_into(staging: Path, plan: Plan, report: ReportInput) -> list[str]:
    """Run every report writer into ``staging``; return the names they wrote."""
    from .publish import io_errors_as_user_errors

    names: list[str] = []
    with io_errors_as_user_errors("assessment outputs", staging.parent):
        try:
            for name, writer in plan.writers:
                if writer.spec.start is not None:
                    with plan.context.progress.step(f"start {name}"), \
                            guarded(writer, "start()", field=_writer_field(plan, writer), file=_where(plan)):
                        writer.spec.start(report)
            for name, writer in plan.writers:
                with plan.context.progress.step(f"write {name}"):
                    names.extend(_run_writer(plan, writer, report, staging))
        finally:
            report.cache.close()
    return names


def _writer_field(plan: Plan, writer: Entry) -> str:
    return f"outputs.writers[{[w for _, w in plan.writers].index(writer)}]"


def _run_writer(plan: Plan, writer: Entry, report: ReportInput, staging: Path) -> list[str]:
    """One writer's files (names relative to ``staging``), checked against the writer contract."""
    where = _writer_field(plan, writer)
    with guarded(writer, "write()", field=where, file=_where(plan)):
        names = writer.spec.write(report, staging)
    if not isinstance(names, (list, tuple)) or not all(isinstance(n, str) for n in names):
        raise fault(writer, "write()", f"returned {type(names).__name__}, expected a list of the file names it "
                    f"wrote", field=where, file=_where(plan))
    root = staging.resolve()
    for name in names:
        target = (staging / name).resolve()
        if root not in target.parents or not target.is_file():
            raise fault(writer, "write()", f"says it wrote {name!r}, which is no file inside its staging folder",
                        field=where, file=_where(plan))
    return list(names)


def load_signer_for(plan: Plan, settings: AuthoritySettings | None):
    """The authority's signer if the dossier asks for a writer that signs (None if it does not).

    Called before the computation, so a missing key or passphrase stops the run at once.

    :raises UserError: the dossier lists a signing writer but the authority configured no key
        (naming the writer's field), or the key cannot be loaded.
    """
    asked = [i for i, (_, writer) in enumerate(plan.writers) if writer.spec.signs]
    if not asked:
        return None
    signing = None if settings is None else settings.signing
    if signing is None:
        raise plan.context.error(
            f"the dossier asks for a signed report ({plan.writers[asked[0]][1].name} writer), but no signing key "
            f"is configured", field=f"outputs.writers[{asked[0]}]",
            hint="the authority gives its key with --settings FILE (a `signing` section) or a TEST key with "
                 "--test-pki DIR")
    from .signing.authority import load_authority_signer

    return load_authority_signer(signing)


def run_assessment(dossier: str | Path, *, outdir: str | Path | None = None, registry: Registry | None = None,
                   extra_plugins=(), write: bool = True, settings: AuthoritySettings | None = None,
                   progress: Reporter = SILENT) -> Outcome:
    """Load, resolve, compute and (optionally) write an assessment.

    :param settings: the authority's settings: signing key (needed to write a signed report), resource
        limits and folders dossiers may name files in (the defaults without them).
    :param progress: where long steps report (:mod:`gsi_assess.progress`); silent by default.
    """
    with applied(settings):
        return _run_assessment(dossier, outdir=outdir, registry=registry, extra_plugins=extra_plugins, write=write,
                               settings=settings, progress=progress)


def _run_assessment(dossier, *, outdir, registry, extra_plugins, write, settings, progress) -> Outcome:
    with progress.step("resolve dossier"):
        registry = registry or build_registry(extra_plugins)
        loaded = load_dossier(dossier)
        plan = resolve(loaded, registry, progress=progress)
        signer = load_signer_for(plan, settings) if write else None
    signing = settings.signing if signer is not None and settings is not None else None
    if not write:
        computation = compute(plan)
        return Outcome(result=computation.result, outdir=None, files=[], artefacts=computation.cycles,
                       report=report_input(plan, computation))
    target = Path(outdir) if outdir is not None else default_outdir(loaded.path)
    from .publish import publishing

    # The output folder is opened (checked, locked) before the computation and held until published.
    with publishing(target, what="assessment outputs") as stage:
        computation = compute(plan)
        report = report_input(plan, computation, signer=signer, signing=signing)
        stage.order = write_into(stage.path, plan, report)
    return Outcome(result=computation.result, outdir=target, files=stage.published, artefacts=computation.cycles,
                   report=report)
