"""The conformance check: every item a plugin registers, run through its contract.

A plugin author calls it in one line of their own tests::

    from gsi_assess.testing import check_plugin

    def test_my_plugin_conforms():
        check_plugin("my_package.plugin")          # or the module, or the distribution's name

It raises :class:`ConformanceError` (an ``AssertionError``) listing every
problem found, each naming the item and saying what to fix, and otherwise
returns a :class:`ConformanceReport`. In a pytest suite the same is available
as the fixture ``gsi_plugin_check`` once ``pytest_plugins = ["gsi_assess.testing"]``
is in the ``conftest.py``.

What is checked, per item (the kind's spec is documented in :mod:`gsi_assess.contract`):

* **hooks**: every function named like a hook is a marked hook implementation
  of a hook that exists, with the hook's arguments (pluggy's own validation
  and ``check_pending``); every hook returns a list of the kind's specs, each
  valid, no name twice.
* **names and documentation**: names follow :data:`~gsi_assess.contract.NAME_PATTERN`;
  every spec has a description; every parameter and result model has a
  docstring, a JSON schema and a description for every field, and a float
  field says its unit (in its name, e.g. ``upshift_kmh``, or in brackets in
  its description, e.g. ``[km/h]``; ``[-]`` for a pure number).
* **the contract in action**: each item is used in a small assessment (the
  *world*: a vehicle on the 1 Hz NEDC with a speed-threshold baseline), which
  runs twice and must give byte-identical outputs (determinism: a random
  search or driver model takes its seed from its parameters). Cycles load
  and carry a provenance; vehicles load, validate and build their model,
  whose fuel rate must be finite and positive wherever the vehicle drives
  and whose optional capabilities must be what
  :data:`~gsi_assess.contract.MODEL_CAPABILITIES` says; searches return
  their result block and proposals; writers write what they say; every
  package resource an item uses exists and is recorded with its SHA-256;
  results.json holds no absolute path.

Items that need parameters without defaults are run with the examples of
their ``params_model`` (``model_config = ConfigDict(json_schema_extra={"examples":
[...]})``) or those given to :func:`check_plugin` (``examples={"my_rule":
{...}}``); an item that cannot be run is listed in the report's ``notes``.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import math
import tempfile
import types
import typing
import warnings
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np
import pluggy
import yaml
from pydantic import BaseModel

from . import PROJECT_NAME, hookspecs
from .contract import (
    KINDS,
    MODEL_CAPABILITIES,
    QUALIFIER_SEPARATOR,
    CycleSpec,
    Kind,
    VehicleSpec,
    kind,
    model_capability,
)
from .errors import UserError

__all__ = ["CAPABILITY_CHECKS", "ConformanceError", "ConformanceReport", "Problem", "capability_problems", "check_plugin",
           "gsi_plugin_check"]

UNIT_SUFFIXES = ("_s", "_kmh", "_rpm", "_nm", "_Nm", "_n", "_N", "_kg", "_g", "_g_s", "_kg_s", "_pct", "_m",
                 "_m_s", "_m_s2", "_kw", "_kW", "_w", "_W", "_j", "_J", "_hz", "_Hz", "_c", "_C", "_k", "_K",
                 "_rad_s", "_l", "_km", "_g_km", "_g_kwh", "_ratio", "_share", "_fraction")
"""Name endings that state a float field's unit (or that it is a pure number: ratio, share, fraction)."""

REFERENCE_UPSHIFT_KMH = (15.0, 35.0, 50.0, 70.0)
"""Upshift speeds of the world's baseline [km/h]: R83's shift points of the NEDC manual cycle."""

GSI_UPSHIFT_KMH = (13.0, 25.0, 38.0, 52.0)
"""Upshift speeds of the world's indicator schedule [km/h] (earlier than the baseline's, so advice exists)."""


# ------------------------------------------------------------------ the report
@dataclass(frozen=True)
class Problem:
    """One way an item breaks its contract."""

    item: str
    """The item, e.g. ``search strategy 'my_search'``, or ``plugin 'my_plugin'`` for the plugin as a whole."""
    check: str
    """Which check: ``hooks``, ``name``, ``documentation``, ``schema``, ``run``, ``determinism``, ``model``,
    ``resources``."""
    message: str
    """What is wrong and what to fix."""

    def __str__(self) -> str:
        return f"{self.item} [{self.check}]: {self.message}"


@dataclass
class ConformanceReport:
    """What :func:`check_plugin` found."""

    plugin: str
    """The plugin checked."""
    items: list[str] = field(default_factory=list)
    """Every item the plugin registers, e.g. ``cycle 'hill_loop'``."""
    problems: list[Problem] = field(default_factory=list)
    """Every contract violation (empty: the plugin conforms)."""
    notes: list[str] = field(default_factory=list)
    """What could not be exercised, and why (not failures)."""
    unexercised: dict[tuple[str, str], str] = field(default_factory=dict, repr=False)
    """(kind, name) → why, of items not run alone; those no run used become notes."""
    used: set[tuple[str, str, str]] = field(default_factory=set, repr=False)
    """(kind, name, plugin) of every item the runs used (from results.json ``plugins``)."""

    def ran(self, outcome: Any) -> None:
        """Count the items an assessment used as exercised."""
        self.used.update((p.kind, p.name, p.plugin) for p in outcome.result.plugins)

    @property
    def ok(self) -> bool:
        return not self.problems

    def pending(self, k: Kind, spec: Any, why: str) -> None:
        self.unexercised[(k.key, spec.name)] = f"{_label(k, spec)} {why}"

    def add(self, item: str, check: str, message: str) -> None:
        self.problems.append(Problem(item, check, message))

    def __str__(self) -> str:
        head = f"plugin {self.plugin!r}: {len(self.items)} item(s) checked, {len(self.problems)} problem(s)"
        lines = [head] + [f"  - {p}" for p in self.problems] + [f"  (note) {n}" for n in self.notes]
        return "\n".join(lines)


class ConformanceError(AssertionError):
    """A plugin does not conform; the message lists every problem."""

    def __init__(self, report: ConformanceReport) -> None:
        super().__init__(str(report))
        self.report = report


# ------------------------------------------------------------------ loading the plugin
@dataclass(frozen=True)
class _Target:
    label: str
    objects: tuple[tuple[str, Any], ...]
    """(plugin name, plugin object) of each entry point / module."""
    distribution: str | None = None
    version: str = "unversioned"


def _target(plugin: Any) -> _Target:
    if not isinstance(plugin, str):
        name = getattr(plugin, "__name__", None) or type(plugin).__name__
        return _Target(name, ((name, plugin),))
    wanted = plugin.replace("_", "-").lower()
    points = [ep for ep in entry_points(group=PROJECT_NAME)
              if ep.name == plugin or (getattr(ep, "dist", None) is not None
                                       and ep.dist.name.replace("_", "-").lower() == wanted)]
    if points:
        dist = points[0].dist
        return _Target(plugin, tuple((ep.name, ep.load()) for ep in points),
                       dist.name if dist is not None else None, dist.version if dist is not None else "unknown")
    try:
        module = importlib.import_module(plugin)
    except ModuleNotFoundError as exc:
        if exc.name is None or not plugin.startswith(exc.name):
            raise  # the plugin module exists; something it imports does not
        installed = sorted({ep.name for ep in entry_points(group=PROJECT_NAME)})
        raise ValueError(f"check_plugin({plugin!r}): no entry point, distribution or importable module of that name "
                         f"(installed entry points: {', '.join(installed) or 'none'}); give the plugin's "
                         f"distribution name, its entry-point name, a module path or the module itself") from None
    return _Target(plugin, ((plugin, module),))


def _collect(report: ConformanceReport, name: str, plugin: Any) -> list[tuple[Kind, Any]]:
    """The plugin's specs, called through a plugin manager of its own (pluggy validates the hooks)."""
    from .plugins import _contributions, _no_such_hook, _unmarked_hooks

    where = f"plugin {name!r}"
    for reason in _unmarked_hooks(plugin):
        report.add(where, "hooks", reason)
    manager = pluggy.PluginManager(PROJECT_NAME)
    manager.add_hookspecs(hookspecs)
    try:
        manager.register(plugin, name=name)
    except pluggy.PluginValidationError as exc:
        report.add(where, "hooks", f"pluggy refuses it: {' '.join(str(exc).split())}")
        return []
    try:
        manager.check_pending()  # every hook implementation matches a specification
    except pluggy.PluginValidationError:
        for caller in manager.get_hookcallers(plugin) or []:
            if caller.spec is None:
                report.add(where, "hooks", _no_such_hook(caller.name))
    items, reasons, _ = _contributions(manager, plugin, [])
    for reason in reasons:
        report.add(where, "hooks", reason)
    return items


# ------------------------------------------------------------------ static checks
def _label(k: Kind, spec: Any) -> str:
    return f"{k.label} {spec.name!r}"


def _is_float(annotation: Any) -> bool:
    if annotation is float:
        return True
    return any(_is_float(a) for a in typing.get_args(annotation))


def _states_unit(name: str, description: str) -> bool:
    if name.endswith(UNIT_SUFFIXES) or name.lower().startswith("c_") or name.lower() in ("c0",):
        return True
    return "[" in description and "]" in description.split("[", 1)[1]


def _check_model_class(report: ConformanceReport, item: str, model: type[BaseModel], what: str,
                       own: Iterable[str] = ()) -> None:
    """Docstring, JSON schema and field documentation of a pydantic model an item declares."""
    if not (model.__doc__ or "").strip() or model.__doc__ == BaseModel.__doc__:
        report.add(item, "documentation", f"{what} {model.__name__} has no docstring: say what the parameters "
                                          f"are for")
    try:
        json.dumps(model.model_json_schema())
    except Exception as exc:  # noqa: BLE001 - any failure means the reference cannot be generated
        report.add(item, "schema", f"{what} {model.__name__} has no JSON schema ({type(exc).__name__}: {exc}): use "
                                   f"types pydantic can describe")
    for name, info in model.model_fields.items():
        if name in own:
            continue
        description = (info.description or "").strip()
        if not description:
            report.add(item, "documentation", f"{what} field {name!r} has no description: give it "
                                              f"Field(description=...) with its unit")
        elif _is_float(info.annotation) and not _states_unit(name, description):
            report.add(item, "documentation", f"{what} field {name!r} does not state its unit: end its name with "
                                              f"one (e.g. _kmh) or put it in brackets in its description "
                                              f"(e.g. '[km/h]', '[-]' for a pure number)")


def _static(report: ConformanceReport, k: Kind, spec: Any) -> None:
    item = _label(k, spec)
    if not spec.description.strip():
        report.add(item, "documentation", "its description is empty: give one sentence for `gsi-assess plugins`")
    own = {"vehicle_model": ("backend",), "shift_strategy": ("name", "strategy"),
           "search_strategy": ("strategy", "cycle"), "driver_model": ("model",)}.get(k.key, ())
    if getattr(spec, "params_model", None) is not None:
        _check_model_class(report, item, spec.params_model, "params_model", own)
    if getattr(spec, "result_model", None) is not None:
        _check_model_class(report, item, spec.result_model, "result_model")


# ------------------------------------------------------------------ the world items run in
def _reference_vehicle() -> tuple[dict, dict]:
    """(vehicle section, model section) of the world's reference vehicle, in dossier units.

    The vehicle is the study's Citroen Berlingo 1.6 HDi (its Table 2: masses, gear and final-drive teeth; R83
    inertia class); the fuel model is a Willans line per gear, fuel = idle share + friction ∝ engine speed +
    work / (42 % × 42.6 kJ/g, diesel's lower heating value), which the quadratic backend expresses exactly
    (c_v, c_vf). It is there to exercise plugins, not to assess anything.
    """
    ratios = [38 / 11, 28 / 15, 37 / 32, 37 / 45, 33 / 50]
    final, radius_m = 73 / 17, 0.314
    vehicle = {
        "name": "conformance reference van", "kerb_mass_kg": 1354, "test_mass_kg": 1454,
        "equivalent_inertia_kg": 1470, "road_load": {"f0_N": 150.0, "f2_N_per_kmh2": 0.0444},
        "wheel_radius_m": radius_m, "gears": [{"ratio": r} for r in ratios], "final_drive_ratio": final,
        "engine": {"idle_rpm": 800, "min_drive_rpm": 900, "max_rpm": 4750, "cutoff_rpm": 1100,
                   "full_load": {"speed_rpm": [800, 1500, 2000, 3000, 4000, 4750],
                                 "torque_Nm": [87.0, 184.0, 198.0, 177.0, 145.0, 97.0]}},
        "fuel": {"type": "diesel"},
    }
    brake_kw = [t / 0.92 * n * 2.0 * math.pi / 60.0 / 1000.0 for n, t in zip(vehicle["engine"]["full_load"]["speed_rpm"],
                                                                        vehicle["engine"]["full_load"]["torque_Nm"])]
    vehicle["gtr15"] = {"rated_power_kW": round(max(brake_kw), 3), "rated_speed_rpm": 4000,
                        "full_load": {"speed_rpm": vehicle["engine"]["full_load"]["speed_rpm"],
                                      "power_kW": [round(p, 3) for p in brake_kw]}}
    per_work_g_s_per_kmh_n = 1.0 / (3.6 * 0.42 * 42600.0)  # g/s per (km/h · N): F·v / (η·LHV)
    friction_g_s_per_rpm = 0.02 / 1000.0
    surfaces = []
    for gear, ratio in enumerate(ratios, start=1):
        rpm_per_kmh = ratio * final / (3.6 * radius_m) * 60.0 / (2.0 * math.pi)
        surfaces.append({"gear": gear, "c0": 0.04, "c_v": friction_g_s_per_rpm * rpm_per_kmh, "c_f": 0.0,
                         "c_vv": 0.0, "c_vf": per_work_g_s_per_kmh_n, "c_ff": 0.0})
    model = {"backend": "gsi-assess:quadratic", "idle_fuel_g_s": 0.08, "surfaces": surfaces,
             "source": "Willans line per gear (gsi_assess.testing reference vehicle)"}
    return vehicle, model


@dataclass
class _World:
    """Builds small dossiers around one item and runs them."""

    registry: Any
    folder: Path
    vehicle: str | None
    """A registered vehicle name, or None for the reference vehicle."""

    def dossier(self, **changes) -> dict:
        upshift = {"name": "STD", "strategy": "gsi-assess:speed_thresholds", "upshift_kmh": list(REFERENCE_UPSHIFT_KMH)}
        d = {
            "format": "gsi-assess-dossier", "format_version": 1,
            "assessment": {"report_number": "CONFORMANCE-1", "authority": "conformance check",
                           "technical_service": "conformance check", "manufacturer": "plugin author",
                           "vehicle": {"make": "reference", "type": "conformance"}, "report_date": "2026-01-01"},
            "cycles": [{"name": "gsi-assess:nedc_manual", "hz": 1}],
            "schedules": [upshift],
            "baseline": "STD",
            "outputs": {"writers": ["gsi-assess:json"]},
            "uncertainty": {"enabled": False},
            "driver_response": {"enabled": False},
        }
        if self.vehicle is None:
            d["vehicle"], d["model"] = _reference_vehicle()
        else:
            d["vehicle"] = self.vehicle
        d.update(changes)
        return d

    def run_twice(self, report: ConformanceReport, item: str, dossier: dict, name: str):
        """Run ``dossier`` twice; the outcome of the first run (None after a problem, which is reported)."""
        from .pipeline import run_assessment

        folder = self.folder / name
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / "dossier.yaml"
        path.write_text(yaml.safe_dump(dossier, sort_keys=False), encoding="utf-8")
        outcomes = []
        for attempt in ("first", "second"):
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    outcomes.append(run_assessment(path, outdir=folder / attempt, registry=self.registry))
            except UserError as exc:
                report.add(item, "run", f"an assessment using it failed: {exc.message}"
                           + (f" (at {exc.field})" if exc.field else "") + (f"; {exc.hint}" if exc.hint else ""))
                return None
            except Exception as exc:  # noqa: BLE001 - a plugin's bug, reported with the item
                report.add(item, "run", f"an assessment using it raised {type(exc).__name__}: {exc}")
                return None
        first, second = outcomes
        names_1 = [p.relative_to(folder / "first").as_posix() for p in first.files]
        names_2 = [p.relative_to(folder / "second").as_posix() for p in second.files]
        if names_1 != names_2:
            report.add(item, "determinism", f"two identical runs wrote different files ({names_1} / {names_2})")
        for rel in sorted(set(names_1) & set(names_2)):
            if (folder / "first" / rel).read_bytes() != (folder / "second" / rel).read_bytes():
                report.add(item, "determinism", f"two identical runs gave different {rel}: the output must depend "
                                                f"only on the inputs (take any random seed from the parameters)")
        _check_results_file(report, item, folder / "first" / "results.json", folder)
        report.ran(first)
        return first


def _check_results_file(report: ConformanceReport, item: str, path: Path, folder: Path) -> None:
    """results.json names every file by a relative path (package resources with their hash), never absolutely."""
    if not path.is_file():
        return
    text = path.read_text(encoding="utf-8")
    data = json.loads(text)
    for marker in {str(folder.resolve()), str(folder), str(Path.home())}:
        if marker and marker != "/" and marker in text:
            report.add(item, "resources", f"results.json holds the absolute path {marker!r}: name files as package "
                                          f"resources (gsi_assess.resources.plugin_resource) or relative to the "
                                          f"dossier")
            break
    for record in data.get("inputs", []):
        package = record.get("package")
        if package is None:
            continue
        from .resources import PluginResource

        resource = PluginResource(package, record["path"])
        if not resource.exists():
            report.add(item, "resources", f"results.json records {package}:{record['path']}, which the package does "
                                          f"not ship: put the file inside the package and its wheel")
        elif resource.sha256() != record.get("sha256"):
            report.add(item, "resources", f"the SHA-256 recorded for {package}:{record['path']} is not the file's")


# ------------------------------------------------------------------ per-kind exercise
def _params_examples(spec: Any, base: dict, given: Mapping[str, Any]) -> list[dict] | None:
    """The parameter sets to run an item with: the caller's examples, its params_model's, or its defaults."""
    if spec.name in given:
        chosen = given[spec.name]
        return [dict(e) for e in (chosen if isinstance(chosen, list) else [chosen])]
    schema_examples = (spec.params_model.model_config.get("json_schema_extra") or {})
    if isinstance(schema_examples, dict) and schema_examples.get("examples"):
        return [dict(e) for e in schema_examples["examples"]]
    try:
        spec.params_model.model_validate(base)
    except Exception:  # noqa: BLE001 - it needs parameters: no example, cannot be run alone
        return None
    return [{}]


def _no_example(report: ConformanceReport, k: Kind, spec: Any) -> None:
    own = ("name", "strategy", "model", "backend")
    required = [n for n, f in spec.params_model.model_fields.items() if f.is_required() and n not in own]
    report.pending(k, spec, f"was not run: its parameters ({', '.join(required) or 'see params_model'}) have no "
                        f"defaults; give an example (check_plugin(..., examples={{{spec.name!r}: {{...}}}}) or "
                        f"json_schema_extra examples on its params_model)")


def _exercise(report: ConformanceReport, world: _World, k: Kind, spec: Any, qualified: str,
              examples: Mapping[str, Any]) -> None:
    item = _label(k, spec)
    if k.key == "cycle":
        _exercise_cycle(report, world, item, spec, qualified)
    elif k.key == "vehicle_model":
        report.pending(k, spec, "was not run: a model section names files only a vehicle or a dossier can "
                                "supply; give check_plugin a dossier that uses it (dossiers=[...])")
    elif k.key == "shift_strategy":
        sets = _params_examples(spec, {"name": "X", "strategy": spec.name}, examples)
        if sets is None:
            return _no_example(report, k, spec)
        for i, params in enumerate(sets):
            entry = {**params, "name": "CHECKED", "strategy": qualified}
            outcome = world.run_twice(report, item, world.dossier(
                schedules=world.dossier()["schedules"] + [entry]), f"{k.key}-{spec.name}-{i}")
            if outcome is not None:
                schedules = next(iter(outcome.result.cycles.values())).schedules
                if "CHECKED" not in schedules:
                    report.notes.append(f"{item} declined the world's cycle (NotApplicable)")
    elif k.key == "search_strategy":
        sets = _params_examples(spec, {"strategy": spec.name}, examples)
        if sets is None:
            return _no_example(report, k, spec)
        for i, params in enumerate(sets):
            world.run_twice(report, item, world.dossier(search=[{**params, "strategy": qualified}]),
                            f"{k.key}-{spec.name}-{i}")
    elif k.key == "report_writer":
        if spec.signs:
            report.notes.append(f"{item} signs its output: it needs the authority's key and is not run here")
            return
        world.run_twice(report, item, world.dossier(outputs={"writers": ["gsi-assess:json", qualified]}),
                        f"{k.key}-{spec.name}")
    elif k.key == "driver_model":
        sets = _params_examples(spec, {"model": spec.name}, examples)
        if sets is None:
            return _no_example(report, k, spec)
        base = world.dossier()
        gsi = {"name": "GSI", "strategy": "gsi-assess:speed_thresholds", "upshift_kmh": list(GSI_UPSHIFT_KMH)}
        for i, params in enumerate(sets):
            section = {"drivers": 64, "curve_points": 3, "curve_drivers": 32, **params, "enabled": True,
                       "model": qualified}
            world.run_twice(report, item, world.dossier(schedules=base["schedules"] + [gsi], gsi_schedule="GSI",
                                                        driver_response=section), f"{k.key}-{spec.name}-{i}")


def _exercise_cycle(report: ConformanceReport, world: _World, item: str, spec: CycleSpec, qualified: str) -> None:
    from .cycle import DriveCycle

    if spec.load is None:
        report.pending(kind("cycle"), spec, "was not run: it reads a file a dossier names; give check_plugin a "
                                            "dossier that uses it (dossiers=[...])")
        return
    try:
        first, second = spec.load(), spec.load()
    except Exception as exc:  # noqa: BLE001
        report.add(item, "run", f"load() raised {type(exc).__name__}: {exc}")
        return
    if not isinstance(first, DriveCycle):
        report.add(item, "run", f"load() returned {type(first).__name__}: return a gsi_assess.DriveCycle")
        return
    if not (np.array_equal(first.time_s, second.time_s) and np.array_equal(first.speed_m_s, second.speed_m_s)):
        report.add(item, "determinism", "load() gave a different trace the second time")
    if not np.all(np.isfinite(first.speed_m_s)) or np.any(first.speed_m_s < 0):
        report.add(item, "run", "its speeds must be finite and not negative [m/s]")
    if not (first.provenance or "").strip():
        report.add(item, "documentation", "the DriveCycle has no provenance: say where the trace comes from")
    for resource in first.resources:
        if not resource.exists():
            report.add(item, "resources", f"its resource {resource} is not shipped in the package")
    entry = {"name": qualified, "hz": 1 if first.duration_s >= 2 else first.hz}
    world.run_twice(report, item, world.dossier(cycles=[entry]), f"cycle-{spec.name}")


def _exercise_vehicle(report: ConformanceReport, world: _World, item: str, spec: VehicleSpec,
                      qualified: str) -> bool:
    """Load the vehicle, build its model and run an assessment on it; True if that worked."""
    try:
        first, second = spec.load(), spec.load()
    except Exception as exc:  # noqa: BLE001
        report.add(item, "run", f"load() raised {type(exc).__name__}: {exc}")
        return False
    if not isinstance(first, dict) or not isinstance(first.get("vehicle"), dict):
        report.add(item, "run", f"load() returned {type(first).__name__}: return {{'vehicle': {{...}}, "
                                f"'model': {{...}}}} in dossier format")
        return False
    if first != second:
        report.add(item, "determinism", "load() gave different sections the second time")
    if spec.truth_engine is not None:
        _check_truth_engine(report, item, spec)
    if first.get("model") is None:
        report.notes.append(f"{item} supplies no model: only dossiers with a model section can use it")
        return False
    own = _World(world.registry, world.folder, qualified)
    dossier = own.dossier()
    dossier.pop("model", None)
    outcome = own.run_twice(report, item, dossier, f"vehicle-{spec.name}")
    if outcome is None:
        return False
    _check_model(report, f"{item}'s model ({outcome.result.model.get('backend', '?')})", outcome)
    return True


def _check_truth_engine(report: ConformanceReport, item: str, spec: VehicleSpec) -> None:
    try:
        engine = spec.truth_engine()
        omega = np.array([150.0, 250.0])
        torque = np.asarray(engine.full_load_net_torque_nm(omega), dtype=float)
        fuel = np.asarray(engine.fuel_rate_kg_s(omega, 0.5 * torque), dtype=float)
        idle = float(engine.idle_fuel_rate_kg_s())
    except Exception as exc:  # noqa: BLE001
        report.add(item, "run", f"truth_engine() must give fuel_rate_kg_s(omega, torque), full_load_net_torque_nm"
                                f"(omega) and idle_fuel_rate_kg_s(): {type(exc).__name__}: {exc}")
        return
    if not (np.all(np.isfinite(fuel)) and np.all(fuel > 0) and math.isfinite(idle) and idle > 0):
        report.add(item, "model", "its truth engine's fuel rates must be finite and positive [kg/s]")


def _check_model(report: ConformanceReport, item: str, outcome: Any) -> None:
    """The built model: positive finite fuel wherever the world's cycle drives, and its declared capabilities."""
    model = outcome.report.model
    idle = getattr(model, "idle_fuel_rate_kg_s", None)
    if not (isinstance(idle, (int, float)) and math.isfinite(idle) and idle > 0):
        report.add(item, "model", f"idle_fuel_rate_kg_s is {idle!r}: give the idle fuel rate [kg/s], finite and > 0")
    for data in outcome.artefacts.values():
        f = data.fields
        for gear in range(1, f.gear_count + 1):
            drives = f.traction & ~f.below_min_speed[gear] & ~f.above_full_load[gear] & ~f.over_speed[gear]
            if not drives.any():
                continue
            rate = np.asarray(model.fuel_rate_kg_s(gear, f.speed_m_s[drives], f.force_n[drives]), dtype=float)
            bad = ~np.isfinite(rate) | (rate <= 0)
            if bad.any():
                k = int(np.flatnonzero(bad)[0])
                report.add(item, "model", f"fuel_rate_kg_s in gear {gear} is {rate[k]!r} kg/s at "
                                          f"{f.speed_m_s[drives][k]:.2f} m/s and {f.force_n[drives][k]:.0f} N, where "
                                          f"the vehicle drives: it must be finite and positive there")
        break
    for problem in capability_problems(model):
        report.add(item, "model", problem)


def _json_dict(value: Any, what: str) -> str | None:
    try:
        described = value.describe()
        json.dumps(described, allow_nan=False)
    except Exception as exc:  # noqa: BLE001
        return f"{what}.describe() must return a JSON-ready dict ({type(exc).__name__}: {exc})"
    return None if isinstance(described, dict) else f"{what}.describe() returned {type(described).__name__}"


def _cold_start_problem(value: Any, model: Any) -> str | None:
    from .models.base import ColdStartModel

    if not isinstance(value, ColdStartModel):
        return "it lacks fuel_rate_kg_s(trace, dt_s, conditions) or describe()"
    optional = [name for name in ("warm_up", "check", "fitted")
                if getattr(value, name, None) is not None and not callable(getattr(value, name))]
    if optional:
        return f"{', '.join(optional)} must be methods"
    return _json_dict(value, "cold_start")


def _validity_domain_problem(value: Any, model: Any) -> str | None:
    from .models.validity import ValidityDomain

    if not isinstance(value, ValidityDomain):
        return "it lacks kind, outside(gear, speed_m_s, force_n) or describe()"
    if value.kind not in ("grid", "data", "declared", "unknown"):
        return f"its kind is {value.kind!r}"
    speed, force = np.array([5.0, 15.0]), np.array([200.0, 800.0])
    try:
        outside = value.outside(1, speed, force)
    except Exception as exc:  # noqa: BLE001
        return f"outside() raised {type(exc).__name__}: {exc}"
    if outside is not None and np.shape(outside) != speed.shape:
        return f"outside() returned shape {np.shape(outside)} for {speed.shape} samples"
    return _json_dict(value, "validity_domain")


def _calibration_problem(value: Any, model: Any) -> str | None:
    from .calibration.fit import Calibration

    return None if isinstance(value, Calibration) else f"it is a {type(value).__name__}"


def _fuel_map_problem(value: Any, model: Any) -> str | None:
    from .models.lookup import FuelMap

    if not isinstance(value, FuelMap):
        return f"it is a {type(value).__name__}"
    if model_capability(model, "map_file") and not (callable(getattr(model, "map_torque_nm", None))
                                                    and hasattr(model, "full_load")):
        return "with map_file, the model must also have map_torque_nm(net_torque_nm) and full_load"
    return None


def _map_file_problem(value: Any, model: Any) -> str | None:
    if not isinstance(value, str):
        return f"it is a {type(value).__name__}"
    if Path(value).is_absolute():
        return f"{value!r} is absolute: give the name as the dossier or the plugin wrote it"
    return None


CAPABILITY_CHECKS = {"cold_start": _cold_start_problem, "validity_domain": _validity_domain_problem,
                     "calibration": _calibration_problem, "fuel_map": _fuel_map_problem,
                     "map_file": _map_file_problem}
"""The check of every capability in :data:`~gsi_assess.contract.MODEL_CAPABILITIES`: the problem, or None."""


def capability_problems(model: Any) -> list[str]:
    """What is wrong with the optional capabilities ``model`` offers (see ``MODEL_CAPABILITIES``)."""
    problems = []
    for name in MODEL_CAPABILITIES:
        value = model_capability(model, name)
        if value is None:
            continue
        problem = CAPABILITY_CHECKS[name](value, model)
        if problem:
            problems.append(f"its capability {name!r} is not what MODEL_CAPABILITIES says ({problem}): "
                            f"{MODEL_CAPABILITIES[name]}")
    return problems


# ------------------------------------------------------------------ the check
def _proxy(name: str, specs: list[tuple[Kind, Any]]) -> types.ModuleType:
    """A plugin offering exactly ``specs`` (the items that passed the hook checks), so the good items of a
    plugin with a broken hook are still run."""
    from . import hookimpl

    def returning(group: list) -> Any:
        def hook() -> list:
            return list(group)
        return hookimpl(hook)

    module = types.ModuleType(name)
    for k in KINDS:
        group = [spec for kk, spec in specs if kk is k]
        if group:
            setattr(module, k.hook, returning(group))
    return module


def _world_registry(target: _Target, collected: dict[str, list[tuple[Kind, Any]]]) -> Any:
    """The registry items run in: what the command line would see (built-ins, installed entry points), with the
    plugin under check offering the items that passed the hook checks, under its own name and distribution."""
    from .plugins import BUILTIN_DISTRIBUTION, BUILTIN_PLUGINS, Provider, _Discovery

    checked = dict(target.objects)
    discovery = _Discovery()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for module_name in BUILTIN_PLUGINS:
            if module_name in checked:
                continue
            discovery.add_builtin(module_name)
        for ep in sorted(entry_points(group=PROJECT_NAME), key=lambda e: e.name):
            dist = getattr(ep, "dist", None)
            with contextlib.suppress(Exception):  # a broken one is skipped by discovery in its turn
                if any(ep.load() is obj for obj in checked.values()):
                    continue
            discovery.add(ep.name, ep.load, Provider(ep.name, dist.name if dist is not None else "unknown",
                                                     dist.version if dist is not None else "unknown"))
        for name, specs in collected.items():
            builtin = name in BUILTIN_PLUGINS
            discovery.add(name, lambda p=_proxy(name, specs): p,
                          Provider(name, BUILTIN_DISTRIBUTION if builtin else target.distribution or
                                   "plugin-under-check", "" if builtin else target.version))
        return discovery.finish()


def _check_declared(report: ConformanceReport, name: str, specs: list[tuple[Kind, Any]]) -> None:
    """A built-in module offers exactly what :mod:`gsi_assess.builtins` declares for it (the registry lists
    built-in items from that table without importing them)."""
    from . import builtins

    if name not in builtins.MODULES:
        return
    declared = {(k, n) for k, names in builtins.offers(name).items() for n in names}
    offered = {(k.key, spec.name) for k, spec in specs}
    for kind_key, item in sorted(offered - declared):
        report.add(f"plugin {name!r}", "hooks", f"it offers {kind(kind_key).label} {item!r}, which "
                                                f"gsi_assess.builtins does not declare: add it there")
    for kind_key, item in sorted(declared - offered):
        report.add(f"plugin {name!r}", "hooks", f"gsi_assess.builtins declares {kind(kind_key).label} {item!r}, "
                                                f"which it does not offer")


def check_plugin(plugin: Any, *, examples: Mapping[str, Any] | None = None, dossiers: Iterable[str | Path] = (),
                 vehicle: str | None = None, raise_on_failure: bool = True) -> ConformanceReport:
    """Run every item ``plugin`` registers through its contract.

    :param plugin: the plugin: a module or object with hook implementations, its import path, an entry-point
        name or a distribution's name (then every entry point of that distribution).
    :param examples: parameters per item name, for items whose parameters have no defaults (a dict, or a list
        of dicts: each is run), e.g. ``{"my_rule": {"upshift_kmh": [15, 30, 45, 60]}}``.
    :param dossiers: example dossiers using the plugin: each runs twice and must give byte-identical outputs.
    :param vehicle: a registered vehicle to run the items on (default: the plugin's first vehicle, or a
        reference van).
    :param raise_on_failure: raise :class:`ConformanceError` listing every problem (default); False returns
        the report either way.
    """
    target = _target(plugin)
    report = ConformanceReport(target.label)
    examples = dict(examples or {})
    items: list[tuple[str, Kind, Any]] = []
    collected: dict[str, list[tuple[Kind, Any]]] = {}
    for name, obj in target.objects:
        collected[name] = _collect(report, name, obj)
        items.extend((name, k, spec) for k, spec in collected[name])
    report.items = [_label(k, spec) for _, k, spec in items]
    for name, specs in collected.items():
        _check_declared(report, name, specs)
    for _, k, spec in items:
        _static(report, k, spec)

    registry = _world_registry(target, collected)
    plugin_names = set(collected)

    def entry_of(k: Kind, spec: Any):
        return next((e for e in registry._entries[k.key].get(spec.name, []) if e.provider.plugin in plugin_names),
                    None)

    def qualified(k: Kind, spec: Any) -> str:
        return f"{entry_of(k, spec).provider.plugin}{QUALIFIER_SEPARATOR}{spec.name}"

    registered = {(k.key, spec.name) for _, k, spec in items if entry_of(k, spec) is not None}
    runnable = [(k, spec) for _, k, spec in items if (k.key, spec.name) in registered]
    with tempfile.TemporaryDirectory(prefix="gsi-conformance-") as tmp:
        world = _World(registry, Path(tmp), vehicle)
        working = [qualified(k, spec) for k, spec in runnable
                   if k.key == "vehicle" and _exercise_vehicle(report, world, _label(k, spec), spec, qualified(k, spec))]
        if vehicle is None and working:  # the plugin's own vehicle, where it works, is the world's
            world = _World(registry, Path(tmp), working[0])
        for k, spec in runnable:
            if k.key != "vehicle":
                _exercise(report, world, k, spec, qualified(k, spec), examples)
        for path in dossiers:
            _check_dossier(report, world, Path(path))
    for (kind_key, name), why in report.unexercised.items():
        if not any((kind_key, name, plugin) in report.used for plugin in plugin_names):
            report.notes.append(why)
    if raise_on_failure and report.problems:
        raise ConformanceError(report)
    return report


def _check_dossier(report: ConformanceReport, world: _World, path: Path) -> None:
    """An example dossier computes twice to identical results (not written: a signing writer needs the
    authority's key), which name no file by an absolute path."""
    from .pipeline import run_assessment

    item = f"dossier {path.name!r}"
    runs = []
    for _ in range(2):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                runs.append(run_assessment(path, registry=world.registry, write=False))
        except UserError as exc:
            report.add(item, "run", f"it failed: {exc.message}" + (f" (at {exc.field})" if exc.field else ""))
            return
    report.ran(runs[0])
    texts = [run.result.model_dump_json() for run in runs]
    if texts[0] != texts[1]:
        report.add(item, "determinism", "two runs gave different results: the output must depend only on the "
                                        "inputs (take any random seed from the parameters)")
    results = world.folder / f"{path.stem}-results.json"
    results.write_text(texts[0], encoding="utf-8")
    _check_results_file(report, item, results, path.resolve().parent)
    _check_model(report, f"{item}'s model", runs[0])


# ------------------------------------------------------------------ pytest
try:  # the fixture, for suites that list this module in ``pytest_plugins``
    import pytest
except ImportError:  # pragma: no cover - pytest is only needed to use the fixture
    pytest = None

if pytest is not None:
    @pytest.fixture
    def gsi_plugin_check():
        """:func:`check_plugin`, as a fixture: ``def test_conforms(gsi_plugin_check): gsi_plugin_check("my_plugin")``."""
        return check_plugin
else:  # pragma: no cover
    def gsi_plugin_check():
        """Needs pytest."""
        raise RuntimeError("the gsi_plugin_check fixture needs pytest")
