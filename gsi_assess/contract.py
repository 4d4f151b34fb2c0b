"""The plugin contract: what each kind of plugin contributes, what it receives and what it returns.

gsi-assess has seven kinds of extension point. A plugin contributes items of a
kind by implementing the kind's hook (:mod:`gsi_assess.hookspecs`), which
returns a **list of specs** — the frozen records defined here. Built-in items
are contributed exactly the same way (:mod:`gsi_assess.builtins`).

=====================  ==========================  ================================================
kind                   spec                        the dossier names it in
=====================  ==========================  ================================================
cycle                  :class:`CycleSpec`          ``cycles[].name``
vehicle                :class:`VehicleSpec`        ``vehicle``
vehicle-model backend  :class:`ModelBackendSpec`   ``model.backend``
shift strategy         :class:`ShiftStrategySpec`  ``schedules[].strategy``
search strategy        :class:`SearchStrategySpec` ``search[].strategy``
report writer          :class:`ReportWriterSpec`   ``outputs.writers``
driver model           :class:`DriverModelSpec`    ``driver_response.model``
=====================  ==========================  ================================================

Every spec is checked when it is created (:meth:`validate`): a wrong field
raises :class:`SpecError` saying what to fix, and discovery then skips the
plugin with one warning naming it. :func:`gsi_assess.testing.check_plugin`
goes further and runs every item through its contract.

Names (:data:`NAME_PATTERN`): lower-case letters, digits, ``_``, ``-`` and
``.``, starting with a letter or digit, at most 64 characters. ``:`` is
reserved: a dossier may qualify a name as ``distribution:name`` (or
``plugin:name``) to choose between two plugins offering the same name.

Units follow the project's rule: SI inside the code (m/s, N, kg/s, rad/s,
N·m), trade units (km/h, rpm, g, g/km) only in dossier fields and results,
and every name or docstring says which.

Adding a kind is declarative: a spec class here (with ``validate``), a hook in
:mod:`gsi_assess.hookspecs`, and one :class:`Kind` in :data:`KINDS`;
discovery, ``gsi-assess plugins``, name lookup and the conformance check
follow from that table.
"""

from __future__ import annotations

import inspect
import re
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, ClassVar, Protocol, runtime_checkable

if TYPE_CHECKING:
    import numpy as np
    from pydantic import BaseModel

    from .context import RunContext
    from .driver.situation import AdviceSituation
    from .cycle import DriveCycle
    from .dossier import CycleEntry, LoadedDossier, VehicleSection
    from .params import SearchParams
    from .results import AssessmentResult, PluginUse
    from .search.common import SearchSetting
    from .shifting import GearSequence
    from .simulate import GearFields
    from .vehicle import Vehicle

NAME_PATTERN = re.compile(r"[a-z0-9][a-z0-9_.\-]{0,63}")
"""What a registered name must match (whole): e.g. ``nedc_automatic``, ``caddy-tdi``, ``csv``."""

QUALIFIER_SEPARATOR = ":"
"""Separates a distribution (or plugin) name from an item name: ``gsi-assess-berlingo:berlingo``."""


class SpecError(TypeError):
    """A spec a plugin contributed does not follow its contract; the message says what to fix."""


def check_name(name: Any, what: str) -> None:
    """Raise :class:`SpecError` unless ``name`` is a valid registered name."""
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
        raise SpecError(f"{what} name {name!r} is not valid: use lower-case letters, digits, '_', '-' or '.', "
                        f"starting with a letter or digit, at most 64 characters (e.g. 'my_cycle')")


def _check_callable(value: Any, what: str, arguments: int, *, optional: bool = False) -> None:
    if value is None and optional:
        return
    if not callable(value):
        raise SpecError(f"{what} must be a callable taking {arguments} argument(s), got {type(value).__name__}")
    try:
        signature = inspect.signature(value)
    except (TypeError, ValueError):  # builtins without a signature: accepted as they are
        return
    try:
        signature.bind(*range(arguments))
    except TypeError:
        raise SpecError(f"{what} must accept {arguments} positional argument(s); its signature is "
                        f"{value.__name__ if hasattr(value, '__name__') else value}{signature}") from None


def _check_model(value: Any, what: str, base: type[BaseModel] | None = None) -> None:
    from pydantic import BaseModel  # a spec with a model has its pydantic imported already

    base = base or BaseModel
    if not (isinstance(value, type) and issubclass(value, base)):
        raise SpecError(f"{what} must be a pydantic model class (a subclass of {base.__module__}.{base.__qualname__})"
                        f", got {value!r}")


def _check_text(value: Any, what: str) -> None:
    if not isinstance(value, str):
        raise SpecError(f"{what} must be a string, got {type(value).__name__}")


class Spec:
    """Common behaviour of every spec: checked on creation."""

    kind: ClassVar[str]
    name: str
    description: str

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`SpecError` if a field breaks the contract (called on creation)."""
        check_name(self.name, self.kind)
        _check_text(self.description, f"{self.kind} {self.name!r}: description")


# ==========================================================================
# Cycles
# ==========================================================================
@dataclass(frozen=True)
class CycleSpec(Spec):
    """A drive cycle: a speed trace with phases.

    ``load()`` returns a :class:`~gsi_assess.cycle.DriveCycle` at its native
    sampling rate (the pipeline resamples it to the dossier's ``hz``). It is
    called lazily, once per run, so registering many cycles costs nothing.

    Building a cycle (times in s, speeds in **m/s**; phases cover the trace
    from 0 to its end; ``kind`` is one of ``urban``, ``rural``, ``motorway``,
    ``mixed``; ``gear``/``clutch`` only where the regulation prescribes them)::

        import numpy as np
        from gsi_assess import CycleSpec, DriveCycle, Phase, hookimpl

        def hill_loop() -> DriveCycle:
            time_s = np.arange(0.0, 121.0)                         # 1 Hz, 0 … 120 s
            speed_kmh = np.interp(time_s, [0, 30, 90, 120], [0, 50, 50, 0])
            return DriveCycle(
                name="hill_loop", time_s=time_s, speed_m_s=speed_kmh / 3.6,
                phases=(Phase("out", 0.0, 60.0, "Outbound", "urban"),
                        Phase("back", 60.0, 120.0, "Return", "rural")),
                description="Test-track loop, 2 × 60 s",
                provenance="recorded on track T1, 2026-03-02 (lab report 17)",
                grade_pct=np.where(time_s < 60, 2.0, -2.0))         # optional road grade [%]

        @hookimpl
        def gsi_assess_cycles():
            return [CycleSpec("hill_loop", hill_loop, "test-track loop with a 2 % grade")]

    A trace kept as a CSV in the plugin's package is read as a resource
    (:func:`gsi_assess.resources.plugin_resource`); give it in
    ``DriveCycle.resources`` so results.json records it with its SHA-256.

    ``read_file(path, entry)`` (optional) makes the cycle take a file named in
    the dossier (``cycles[i].file``), as the built-in ``csv`` recorded trip
    does: it returns ``(DriveCycle, repairs)``, where ``repairs`` lists, one
    sentence each, what was changed in the data. ``entry`` is the dossier's
    :class:`~gsi_assess.dossier.CycleEntry` (columns, units, ``hz``).
    A spec needs ``load``, ``read_file`` or both.
    """

    kind: ClassVar[str] = "cycle"
    name: str
    load: Callable[[], "DriveCycle"] | None
    description: str = ""
    read_file: Callable[[Path, "CycleEntry"], tuple["DriveCycle", list[str]]] | None = None

    def validate(self) -> None:
        super().validate()
        if self.load is None and self.read_file is None:
            raise SpecError(f"cycle {self.name!r}: give load() (a built-in trace), read_file(path, entry) "
                            f"(a trace read from a dossier file), or both")
        _check_callable(self.load, f"cycle {self.name!r}: load", 0, optional=True)
        _check_callable(self.read_file, f"cycle {self.name!r}: read_file", 2, optional=True)


# ==========================================================================
# Vehicles
# ==========================================================================
@dataclass(frozen=True)
class VehicleSpec(Spec):
    """A vehicle a dossier can name (``vehicle: NAME``) instead of describing it inline.

    ``load()`` returns ``{"vehicle": {...}, "model": {...}}`` in the dossier's
    own format (``vehicle`` as :class:`~gsi_assess.dossier.VehicleSection`,
    ``model`` a model section with its ``backend``; ``model`` may be omitted,
    the dossier must then give one). Both are validated exactly like inline
    sections.

    Relative file names inside those sections (a lookup map's ``file``, a
    ramp calibration's ``recordings``) are **package resources** of
    ``package`` — not paths beside the dossier — so the results are the same
    wherever the plugin is installed; results.json records them by package
    and relative path with their SHA-256. ``package`` defaults to the package
    of the module defining ``load``.

    ``truth_engine()`` (optional) returns the engine the vehicle's data were
    generated from, for the virtual dynamometer and known-truth tests: an
    object with ``fuel_rate_kg_s(omega, torque)`` [kg/s] at engine speed
    [rad/s] and net engine torque [N·m], ``full_load_net_torque_nm(omega)``
    [N·m] and ``idle_fuel_rate_kg_s()`` [kg/s].
    """

    kind: ClassVar[str] = "vehicle"
    name: str
    load: Callable[[], dict]
    description: str = ""
    truth_engine: Callable[[], Any] | None = None
    package: str | None = None

    def validate(self) -> None:
        super().validate()
        _check_callable(self.load, f"vehicle {self.name!r}: load", 0)
        _check_callable(self.truth_engine, f"vehicle {self.name!r}: truth_engine", 0, optional=True)
        if self.package is not None:
            _check_text(self.package, f"vehicle {self.name!r}: package")

    @property
    def resource_package(self) -> str:
        """The import package the vehicle's relative files are resources of."""
        if self.package:
            return self.package
        import sys

        module_name = getattr(self.load, "__module__", None) or ""
        module = sys.modules.get(module_name)
        spec = getattr(module, "__spec__", None)
        if spec is not None and spec.submodule_search_locations is not None:
            return module_name  # load() is defined in the package's __init__
        return (spec.parent if spec is not None else module_name.rpartition(".")[0]) or module_name


# ==========================================================================
# Vehicle-model backends
# ==========================================================================
@dataclass(frozen=True)
class ModelBackendSpec(Spec):
    """A vehicle-model backend: how fuel rate follows from gear, road speed and tractive force.

    The dossier's ``model`` section names it in ``backend``; ``params_model``
    (a pydantic model that accepts a ``backend`` field) validates the whole
    section with its field paths. Then ``build(params, vehicle, context)``
    returns the model:

    :param params: the validated ``params_model`` instance.
    :param vehicle: the SI :class:`~gsi_assess.vehicle.Vehicle`.
    :param context: the :class:`~gsi_assess.context.RunContext` at field
        ``model``: ``context.resolve_path(value, field=...)`` finds a file
        named in the section (beside the dossier, or a package resource when
        the section comes from a vehicle plugin) and records it as an input;
        ``context.error(message, field=..., hint=...)`` makes an error that
        names the dossier file, field and line.
    :returns: a :class:`~gsi_assess.models.base.VehicleModel`: attributes
        ``backend`` (its name) and ``idle_fuel_rate_kg_s`` [kg/s], methods
        ``fuel_rate_kg_s(gear, speed_m_s, force_n)`` [kg/s] (gear 1-based;
        road speed [m/s] and tractive force at the wheels [N], arrays of one
        shape; called only for traction samples) and ``describe()`` (a
        JSON-ready dict for results.json, with a ``backend`` key).

    Optional capabilities: a model may offer further attributes or methods
    beyond the protocol; the pipeline looks for them by name
    (:func:`model_capability`). Those gsi-assess knows are listed in
    :data:`MODEL_CAPABILITIES`, each with what it must be; the conformance
    check verifies those a model has.
    """

    kind: ClassVar[str] = "vehicle_model"
    name: str
    params_model: type[BaseModel]
    build: Callable[[BaseModel, "Vehicle", "RunContext"], Any]
    description: str = ""

    def validate(self) -> None:
        super().validate()
        _check_model(self.params_model, f"vehicle-model backend {self.name!r}: params_model")
        _check_callable(self.build, f"vehicle-model backend {self.name!r}: build", 3)


MODEL_CAPABILITIES: dict[str, str] = {
    "cold_start": (
        "a gsi_assess.models.base.ColdStartModel: fuel_rate_kg_s(trace, dt_s, conditions) [kg/s] per interval of "
        "a run from a cold start and describe() (a JSON-ready dict); optionally warm_up(trace, dt_s, conditions), "
        "check(conditions) and fitted(...). Without it a cycle with start: cold is refused."),
    "validity_domain": (
        "a gsi_assess.models.validity.ValidityDomain: kind ('grid', 'data', 'declared' or 'unknown'), "
        "outside(gear, speed_m_s, force_n) (True where a fuel rate lies outside the model's data, or None where "
        "unknown) and describe() (a JSON-ready dict with kind and criterion). Without it the domain is unknown "
        "and the results say so."),
    "calibration": (
        "a gsi_assess.calibration.fit.Calibration: the ramp-test fit the model came from; the uncertainty "
        "intervals propagate its data. Without it the modelled results carry no interval."),
    "fuel_map": (
        "a gsi_assess.models.lookup.FuelMap (engine speed [rad/s] × torque [N·m] → fuel rate [kg/s]) the model "
        "looks its fuel rate up in; with map_file, the map's cells are checked for plausibility (MAP_* warnings), "
        "which also needs map_torque_nm(net_torque_nm) and full_load (a FullLoadCurve on the map's torque basis, "
        "or None for the vehicle's)."),
    "map_file": (
        "a str: the name of the file fuel_map was read from, as the dossier or the vehicle plugin gave it "
        "(relative, never an absolute path); warnings about the map's cells name it."),
}
"""Optional capabilities of a vehicle model, by attribute name → what it must be (documentation and
conformance: :func:`gsi_assess.testing.check_plugin` checks every capability a model has). A backend
offers one by giving its model that attribute; the pipeline asks for it through :func:`model_capability`
and uses it where present."""


def model_capability(model: Any, name: str) -> Any:
    """The optional capability ``name`` of ``model`` (one of :data:`MODEL_CAPABILITIES`), or None.

    :raises KeyError: ``name`` is not a known capability (so every capability the code uses is documented).
    """
    if name not in MODEL_CAPABILITIES:
        raise KeyError(f"{name!r} is not a model capability; known: {', '.join(MODEL_CAPABILITIES)}")
    return getattr(model, name, None)


# ==========================================================================
# Shift strategies
# ==========================================================================
@runtime_checkable
class Schedule(Protocol):
    """What a shift strategy's ``build`` returns: one named schedule, ready to run on any cycle."""

    name: str
    """The schedule's name in the results (the dossier entry's ``name``)."""

    def gears(self, cycle: "DriveCycle", context: "RunContext") -> "GearSequence":
        """The gear of every interval of ``cycle`` (at the simulation rate).

        ``context.fields`` holds the cycle's per-gear physics
        (:class:`~gsi_assess.simulate.GearFields`: engine speed [rad/s], net
        torque [N·m], fuel rate [kg/s], torque reserve [N·m] and feasibility
        for every gear and interval), ``context.vehicle`` the SI vehicle,
        ``context.baseline_sequence`` the baseline's
        :class:`~gsi_assess.shifting.GearSequence` on this cycle (None while
        the baseline itself is being computed), ``context.load_cycle(name)``
        another registered cycle. Raise
        :class:`~gsi_assess.shifting.NotApplicable` when the schedule cannot
        be used on this cycle (it is then left out there, with the reason).

        :returns: a :class:`~gsi_assess.shifting.GearSequence` with one gear
            (int, 0 = none engaged) and one de-clutch flag per interval.
        """
        ...

    def describe(self) -> dict:
        """JSON-ready definition of the schedule (results.json ``parameters``), with a ``strategy`` key."""
        ...


@dataclass(frozen=True)
class ShiftStrategySpec(Spec):
    """A shift strategy: a rule that turns parameters into a schedule.

    Each dossier entry ``schedules[i]`` (and each schedule a search proposes)
    names it in ``strategy``; ``params_model`` validates the whole entry,
    which always has ``name`` and ``strategy`` besides the strategy's own
    fields. ``build(params, context)`` returns a :class:`Schedule`;
    ``context.field`` is the entry's field path (``schedules[2]``) and
    ``context.vehicle`` / ``context.vehicle_section`` the vehicle (SI /
    dossier units), so a bad value can be reported where it was written.
    """

    kind: ClassVar[str] = "shift_strategy"
    name: str
    params_model: type[BaseModel]
    build: Callable[[BaseModel, "RunContext"], Schedule]
    description: str = ""

    def validate(self) -> None:
        super().validate()
        _check_model(self.params_model, f"shift strategy {self.name!r}: params_model")
        _check_callable(self.build, f"shift strategy {self.name!r}: build", 2)


# ==========================================================================
# Search strategies
# ==========================================================================
def __getattr__(name: str) -> Any:
    """:class:`SearchParams` (defined in :mod:`gsi_assess.params`), imported when first asked for: it is a
    pydantic model, and importing the contract (every plugin does) should not import pydantic."""
    if name == "SearchParams":
        from .params import SearchParams

        return SearchParams
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass(frozen=True)
class ProposedSchedule:
    """A schedule a search proposes, in the form of a dossier ``schedules`` entry.

    The pipeline resolves it through the registry exactly like the dossier's
    own schedules (``strategy`` names a registered shift strategy, whose
    ``params_model`` validates ``{"name": name, "strategy": strategy,
    **parameters}``) and simulates it on every cycle of the dossier, where it
    appears with ``origin: "search"``.
    """

    name: str
    """Name of the schedule in the results, e.g. ``OPT``."""
    strategy: str
    """Registered shift strategy that builds it, e.g. ``speed_thresholds``."""
    parameters: dict = field(default_factory=dict)
    """The strategy's fields, in dossier units (e.g. ``{"upshift_kmh": [16.6, 26.7, 38.4, 47.6]}``)."""

    def as_entry(self) -> dict:
        """The proposal as a dossier ``schedules`` entry."""
        return {"name": self.name, "strategy": self.strategy, **self.parameters}


@dataclass(frozen=True)
class FuelBound:
    """A lower bound on the fuel any schedule can reach on the searched cycle (e.g. dynamic programming).

    The pipeline reports every schedule's optimality gap against it
    (``optimality_gap_pct``) and plots its gear sequence.
    """

    fuel_g: dict[str, float]
    """Lowest fuel per phase and ``total`` [g]."""
    gear: "np.ndarray"
    """Gear per interval of the sequence that reaches it (int, 0 = none engaged)."""


@dataclass(frozen=True)
class SearchOutcome:
    """What a search strategy's ``run`` returns."""

    result: BaseModel
    """The strategy's own result block: an instance of its spec's ``result_model``. results.json carries
    it under ``search[i]``, next to ``strategy``, ``plugin``, ``distribution``, ``version``, ``cycle`` and
    ``proposed`` (names the result model may therefore not use: :data:`SEARCH_ENVELOPE_FIELDS`)."""
    proposals: tuple[ProposedSchedule, ...] = ()
    """Schedules it proposes (simulated on every cycle)."""
    bound: FuelBound | None = None
    """A fuel lower bound on the searched cycle, if the strategy computes one."""
    summary: str | None = None
    """One or two plain sentences for the report (what was searched, what was found), if any."""


SEARCH_ENVELOPE_FIELDS = ("strategy", "plugin", "distribution", "version", "cycle", "proposed", "summary")
"""Fields of a ``search[i]`` block that the pipeline fills; a search's ``result_model`` may not define them."""


@dataclass(frozen=True)
class SearchStrategySpec(Spec):
    """A search strategy: looks for good schedules on one cycle.

    The dossier's ``search[i]`` names it in ``strategy``; ``params_model`` (a
    subclass of :class:`SearchParams`) validates the entry. Then
    ``run(setting, params, context)`` searches:

    :param setting: a :class:`~gsi_assess.search.common.SearchSetting`: the
        cycle at the simulation rate, its per-gear physics ``fields``, the SI
        ``vehicle``, the ``baseline_sequence`` and its first upshift speeds
        [km/h], the dossier's drivability limits (``min_post_upshift_rpm``
        [rpm], ``min_torque_reserve_nm`` [N·m]) and the ``phase_names``.
        :func:`gsi_assess.simulate.evaluate` simulates many gear sequences
        at once.
    :param params: the validated ``params_model`` instance.
    :param context: the :class:`~gsi_assess.context.RunContext` at field
        ``search[i]`` (``context.error(...)`` for errors naming the field).
    :returns: a :class:`SearchOutcome`: the strategy's result block (an
        instance of ``result_model``, a pydantic model, carried in
        results.json), the schedules it proposes, and optionally a fuel
        bound and a summary sentence.

    The result must depend only on the inputs (a random search takes its
    seed from its parameters): results.json is byte-identical for identical
    dossiers.
    """

    kind: ClassVar[str] = "search_strategy"
    name: str
    params_model: type[SearchParams]
    result_model: type[BaseModel]
    run: Callable[["SearchSetting", SearchParams, "RunContext"], SearchOutcome]
    description: str = ""

    def validate(self) -> None:
        super().validate()
        from .params import SearchParams

        _check_model(self.params_model, f"search strategy {self.name!r}: params_model", SearchParams)
        _check_model(self.result_model, f"search strategy {self.name!r}: result_model")
        clash = [f for f in SEARCH_ENVELOPE_FIELDS if f in self.result_model.model_fields]
        if clash:
            raise SpecError(f"search strategy {self.name!r}: result_model may not define {', '.join(clash)} "
                            f"(results.json fills those fields itself); rename them")
        _check_callable(self.run, f"search strategy {self.name!r}: run", 3)


# ==========================================================================
# Report writers
# ==========================================================================
class RunCache:
    """Work shared by the report writers of one run, e.g. a figure drawn once for both HTML and PDF.

    Keys are any hashable values; by convention a tuple starting with the
    writer's or module's name (``("figures", "pareto", "nedc_automatic")``).
    """

    def __init__(self) -> None:
        self._values: dict[Any, Any] = {}
        self._on_close: list[Callable[[], Any]] = []

    def get(self, key: Any, compute: Callable[[], Any]) -> Any:
        """The value cached under ``key``, computed by ``compute()`` the first time it is asked for."""
        if key not in self._values:
            self._values[key] = compute()
        return self._values[key]

    def __contains__(self, key: Any) -> bool:
        return key in self._values

    def on_close(self, release: Callable[[], Any]) -> None:
        """Have :meth:`close` call ``release()`` (stop a helper process a writer started, say)."""
        self._on_close.append(release)

    def close(self) -> None:
        """Release what writers began (:meth:`on_close`), last registered first; the pipeline calls it
        once the writers are done or the run failed. Each release runs even if one before it raised."""
        releases, self._on_close = self._on_close[::-1], []
        errors = []
        for release in releases:
            try:
                release()
            except BaseException as exc:  # noqa: BLE001 - every release runs; the first error is raised after
                errors.append(exc)
        if errors:
            raise errors[0]


@dataclass(frozen=True)
class InputSource:
    """One input file of a run, as report writers may read or embed it."""

    role: str
    """Where it was named, e.g. ``model.recordings[0]`` or ``dossier``."""
    given: str
    """The name as written (relative to the dossier, or to its plugin package)."""
    path: Path
    """Where the file is on this machine (readable during the run)."""
    package: str | None = None
    """Import package the file is a resource of, or None for a file beside the dossier."""


@dataclass(frozen=True)
class CycleData:
    """What the built-in writers plot for one cycle of the results."""

    cycle: "DriveCycle"
    """The cycle at the simulation rate."""
    fields: "GearFields"
    """Its per-gear physics."""
    traces: dict[str, dict[str, "np.ndarray"]]
    """Per schedule name: per-interval ``time_s`` [s], ``speed_m_s`` [m/s], ``force_n`` [N], ``gear``,
    ``engine_speed_rad_s`` [rad/s], ``torque_nm`` [N·m], ``fuel_rate_kg_s`` [kg/s], ``reserve_nm`` [N·m]
    (:func:`gsi_assess.simulate.trace`)."""
    bound_trace: dict[str, "np.ndarray"] | None = None
    """The same for the gear sequence of a fuel bound on this cycle, if a search computed one."""
    sequences: dict[str, "np.ndarray"] = field(default_factory=dict)
    """Gear per interval of every schedule simulated on this cycle, by name."""
    baseline_sequence: "GearSequence | None" = None
    """The baseline's gear sequence (gears and de-clutch points) on this cycle."""


@dataclass(frozen=True)
class SearchReport:
    """One search of the run, with its typed result block (results.json has the same data as JSON)."""

    strategy: str
    cycle: str
    """Key of the searched cycle in ``result.cycles``."""
    plugin: "PluginUse"
    result: BaseModel
    proposed: tuple[str, ...]
    summary: str | None


@dataclass(frozen=True)
class ReportInput:
    """Everything a report writer receives: the results and what they were computed from."""

    result: "AssessmentResult"
    """The typed results (exactly what results.json holds)."""
    dossier: "LoadedDossier"
    """The dossier: ``path``, parsed ``dossier``, its YAML ``document`` and ``sha256``."""
    inputs: tuple[InputSource, ...]
    """Every further input file (recordings, maps, trips, plugin resources), in the order used."""
    plugins: tuple["PluginUse", ...]
    """Plugins that supplied what this assessment used (as in results.json)."""
    vehicle: "Vehicle"
    """The SI vehicle."""
    vehicle_section: "VehicleSection"
    """The vehicle in dossier units."""
    model: Any
    """The vehicle model as built (:class:`~gsi_assess.models.base.VehicleModel`)."""
    cycles: dict[str, CycleData]
    """Figure data per cycle key of ``result.cycles``."""
    searches: tuple[SearchReport, ...]
    """Every search, in dossier order, with its typed result."""
    cache: RunCache
    """Shared between the writers of this run."""
    error: Callable[..., Exception]
    """``error(message, field=..., hint=...)``: a user error located in the dossier (raise it)."""
    signer: Any = None
    """The authority's loaded signing key (:class:`~gsi_assess.signing.keys.ReportSigner`), given only when a
    writer that ``signs`` runs; never one a dossier names."""
    signing: Any = None
    """The authority's signature settings that go with ``signer`` (reason, location)."""
    progress: Any = None
    """Where long work reports (:class:`gsi_assess.progress.Reporter`): ``with report.progress.step("…"):``;
    silent unless the run shows progress."""

    def __post_init__(self) -> None:
        if self.progress is None:
            from .progress import SILENT

            object.__setattr__(self, "progress", SILENT)

    def resolve_path(self, value: str, *, field: str) -> Path:
        """A file named in the dossier (e.g. a signing key), relative to it; a missing one is a user error."""
        return self.dossier.resolve_path(value, field=field)


@dataclass(frozen=True)
class ReportWriterSpec(Spec):
    """A report writer: turns the results into files.

    ``write(report, staging_dir)`` writes into ``staging_dir`` (a fresh,
    private directory) and returns the names of the files it wrote, relative
    to it. The pipeline moves them into the output folder only when every
    writer has succeeded, so a failure leaves nothing behind.

    :param report: a :class:`ReportInput`.
    :param staging_dir: a :class:`pathlib.Path`.
    :returns: ``list[str]`` of relative file names, e.g. ``["summary.csv"]``.

    ``check(dossier, context)`` (optional) runs when the dossier is resolved,
    before any computation, to refuse what the writer could not do later
    (a section it needs, an option it cannot honour): raise
    ``context.error(...)``. ``context.field`` is the writer's
    ``outputs.writers[i]``.

    ``signs`` (default False): the writer signs its output with the
    authority's key. The pipeline then loads the key from the authority's
    settings before any computation (a run without one is refused, naming the
    writer) and passes it as ``report.signer`` and ``report.signing``.

    ``start(report)`` (optional) runs for every writer that has one, after the
    computation and before the first ``write()``: a writer may begin there
    what ``write()`` finishes (a slow rendering in a helper process, say, while
    the other writers write), keeping it in ``report.cache`` and registering
    its clean-up with ``report.cache.on_close`` (run when the writers are done
    or the run fails). It returns nothing, and a problem of the input is left
    to ``write()`` to report, so the run's messages do not depend on it.
    """

    kind: ClassVar[str] = "report_writer"
    name: str
    write: Callable[[ReportInput, Path], list[str]]
    description: str = ""
    check: Callable[["LoadedDossier", "RunContext"], None] | None = None
    signs: bool = False
    start: Callable[[ReportInput], None] | None = None

    def validate(self) -> None:
        super().validate()
        _check_callable(self.write, f"report writer {self.name!r}: write", 2)
        _check_callable(self.check, f"report writer {self.name!r}: check", 2, optional=True)
        _check_callable(self.start, f"report writer {self.name!r}: start", 1, optional=True)
        if not isinstance(self.signs, bool):
            raise SpecError(f"report writer {self.name!r}: signs must be True or False, got {self.signs!r}")


# ==========================================================================
# Driver models
# ==========================================================================
@runtime_checkable
class DriverModel(Protocol):
    """What a driver model's ``build`` returns: how simulated drivers respond to the indicator's advice.

    On each cycle the pipeline gives it an :class:`~gsi_assess.driver.situation.AdviceSituation`:
    the advised gear (the GSI schedule's) and the fallback gear (what the driver does without the
    indicator) of every interval, the **advice segments** where they differ and the **advice
    events** (segment starts and changes of the advised gear inside one), time [s] and road speed
    [m/s]. A simulated driver drives, in every interval, either the advised gear or the fallback:
    the model decides which. Every advice followed at once must give the advice itself and none the
    fallback itself (the pipeline relies on both limits).
    """

    def follow(self, situation: "AdviceSituation", rng: "np.random.Generator", drivers: int) -> "np.ndarray":
        """For ``drivers`` simulated drivers, True where a driver is in the advised gear and False where they
        keep the fallback: a bool array (drivers, intervals). Random draws come from ``rng`` only, so a seed
        gives the same drivers. The pipeline calls it for blocks of drivers."""
        ...

    def at_compliance(self, compliance: float) -> "DriverModel":
        """The same model with its compliance (the share of advice followed, 0…1) set: the points of the
        saving-against-compliance curve."""
        ...

    @property
    def compliance(self) -> float:
        """The compliance this model assumes (0…1), where the assessed drivers sit on that curve."""
        ...

    def describe(self) -> dict:
        """The model's parameters, JSON-ready: the assumptions results.json and the report state."""
        ...

    # Optional, for speed: ``switches(situation, rng, drivers)`` -> int array (drivers, segments), the
    # interval from which each driver follows each advice segment to its end (at or past the segment's end:
    # not followed). A model whose drivers keep to an advice once they follow it may offer it; the Monte
    # Carlo then costs a few operations per driver and segment instead of per interval.


@dataclass(frozen=True)
class DriverModelSpec(Spec):
    """A driver model: a rule for how drivers respond to the indicator's advice.

    The dossier's ``driver_response.model`` names it; ``params_model``
    validates that section's fields other than the pipeline's own
    (``enabled``, ``fallback``, ``drivers``, ``curve_points``,
    ``curve_drivers``, ``seed``) plus ``model`` itself — every parameter is
    an assumption about drivers, so give each a documented default and its
    basis in the field description. ``build(params, context)`` returns a
    :class:`DriverModel`; ``context.field`` is ``driver_response``.
    """

    kind: ClassVar[str] = "driver_model"
    name: str
    params_model: type[BaseModel]
    build: Callable[[BaseModel, "RunContext"], DriverModel]
    description: str = ""

    def validate(self) -> None:
        super().validate()
        _check_model(self.params_model, f"driver model {self.name!r}: params_model")
        _check_callable(self.build, f"driver model {self.name!r}: build", 2)


# ==========================================================================
# The kinds
# ==========================================================================
@dataclass(frozen=True)
class Kind:
    """One kind of extension point: everything discovery, lookup and listing need to know of it."""

    key: str
    """Registry key, e.g. ``shift_strategy`` (also ``kind`` in results.json ``plugins``)."""
    hook: str
    """The hook that contributes it (:mod:`gsi_assess.hookspecs`)."""
    spec_type: type
    """Spec class every contribution must be an instance of."""
    label: str
    """In messages: ``shift strategy``."""
    plural: str
    """In listings: ``shift strategies``."""
    named_in: str
    """Where a dossier names one."""


KINDS: tuple[Kind, ...] = (
    Kind("cycle", "gsi_assess_cycles", CycleSpec, "cycle", "cycles", "cycles[].name"),
    Kind("vehicle_model", "gsi_assess_vehicle_models", ModelBackendSpec, "vehicle-model backend",
         "vehicle-model backends", "model.backend"),
    Kind("vehicle", "gsi_assess_vehicles", VehicleSpec, "vehicle", "vehicles", "vehicle"),
    Kind("shift_strategy", "gsi_assess_shift_strategies", ShiftStrategySpec, "shift strategy",
         "shift strategies", "schedules[].strategy"),
    Kind("search_strategy", "gsi_assess_search_strategies", SearchStrategySpec, "search strategy",
         "search strategies", "search[].strategy"),
    Kind("report_writer", "gsi_assess_report_writers", ReportWriterSpec, "report writer", "report writers",
         "outputs.writers"),
    Kind("driver_model", "gsi_assess_driver_models", DriverModelSpec, "driver model", "driver models",
         "driver_response.model"),
)
"""Every kind, in the order ``gsi-assess plugins`` lists them."""

_BY_KEY = {k.key: k for k in KINDS}


def kind(key: str) -> Kind:
    """The :class:`Kind` registered under ``key``."""
    return _BY_KEY[key]


def spec_fields(spec_type: type) -> list[str]:
    """Field names of a spec class, in declaration order (for listings and checks)."""
    return [f.name for f in fields(spec_type)]
