"""The dossier: the public input contract of gsi-assess (format version 1).

A dossier is a YAML file. Every section is a pydantic model here; the
README's *Dossier reference* and ``gsi-assess schema`` are generated from
the same field descriptions. Units are those of the trade (km/h, rpm, kg,
N, g/s) and are named in every field; :meth:`VehicleSection.to_vehicle`
converts to SI once.

Sections whose content belongs to a plugin (``model`` and each entry of
``schedules``) are validated in two steps: here for the selector
(``backend``, ``strategy``), then by the plugin's own ``params_model`` with
the same field paths.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import ConfigDict, Discriminator, Field, Tag, field_validator, model_validator

from . import limits as _limits
from .driver.settings import DriverResponseSection
from .cold_start import WarmUpFitSection
from .errors import UserError
from .inputfiles import confine
from .params import Date, Name, NotBool, ParamsModel
from .uncertainty.settings import UncertaintySection
from .units import rpm_to_rad_s
from .validation import validate
from .vehicle import Fuel, FullLoadCurve, Vehicle
from .yamlsource import YamlDocument, read_yaml

FORMAT_NAME = "gsi-assess-dossier"
FORMAT_VERSION = 1

FUEL_DEFAULTS = {
    # Density: middle of the R83 Annex 10 reference-fuel ranges at 15 °C (diesel 833–837,
    # petrol 743–756 kg/m³). Carbon fraction: the fuel compositions behind the R101
    # carbon-balance coefficients 0.1155 (diesel, CH1.86) and 0.1154 (petrol):
    # w_C = 0.1 / coefficient.
    "diesel": {"density_kg_l": 0.835, "carbon_mass_fraction": 0.866},
    "petrol": {"density_kg_l": 0.7495, "carbon_mass_fraction": 0.8666},
}


def _count_within(values: Any, limit: str, what: str) -> Any:
    """``values`` (raw input, before its items are validated) if it is no longer than limit ``limit``."""
    if isinstance(values, list):
        message = _limits.check(limit, len(values), what)
        if message:
            raise ValueError(message)
    return values


def _curve_points(values: Any) -> Any:
    return _count_within(values, "curve_points", "the number of points")


def _same_length(model, first: str, second: str) -> None:
    a, b = getattr(model, first), getattr(model, second)
    if len(a) != len(b):
        raise ValueError(f"{first} has {len(a)} points but {second} has {len(b)}")


def _rising(values: list[float], name: str) -> None:
    for k, (a, b) in enumerate(zip(values, values[1:])):
        if b <= a:
            raise ValueError(f"{name} must be strictly increasing: point {k + 2} ({b:g}) is not above point "
                             f"{k + 1} ({a:g})")


Strict = ParamsModel
"""Dossier sections are strict, finite, frozen and closed (:class:`~gsi_assess.params.ParamsModel`)."""


# ----------------------------------------------------------------- assessment
class VehicleIdentification(Strict):
    make: str = Field(description="Make (trade name of the manufacturer).")
    type: str = Field(description="Vehicle type as approved.")
    variant: str = Field("", description="Variant.")
    version: str = Field("", description="Version.")
    commercial_name: str = Field("", description="Commercial name.")
    category: str = Field("", description="Vehicle category, e.g. M1 or N1.")
    vin: str = Field("", description="VIN of the test vehicle (means of identification).")


class AssessmentSection(Strict):
    report_number: str = Field(description="Number of the report; printed on every page.")
    title: str = Field("Efficacy of the gear shift indicator", description="Report title.")
    authority: str = Field(description="Approval authority.")
    technical_service: str = Field(description="Technical service responsible for the assessment.")
    laboratory: str = Field("", description="Test laboratory, if different.")
    manufacturer: str = Field(description="Manufacturer's name.")
    manufacturer_address: str = Field("", description="Manufacturer's address.")
    vehicle: VehicleIdentification = Field(description="Identification of the vehicle type.")
    test_dates: list[str] = Field(default_factory=list, description="Dates of the tests, ISO 8601.")
    report_date: Date = Field(description="Date of the report (ISO 8601). Part of the inputs, so "
                                             "reruns give identical reports.")
    place: str = Field("", description="Place of issue.")
    signatory: str = Field("", description="Name and function of the signatory.")
    remarks: list[str] = Field(default_factory=list, description="Remarks printed in the report.")


# -------------------------------------------------------------------- vehicle
class RoadLoad(Strict):
    f0_N: float = Field(ge=0, description="Constant road-load term F0 [N].")
    f1_N_per_kmh: float = Field(0.0, ge=0, description="Linear road-load term F1 [N/(km/h)].")
    f2_N_per_kmh2: float = Field(ge=0, description="Quadratic road-load term F2 [N/(km/h)²].")


class Gear(Strict):
    ratio: float = Field(ge=0.05, le=100, description="Gearbox ratio: engine speed / gearbox output speed [-], "
                                                      "e.g. 3.45 for a first gear; 0.05 to 100.")


class FullLoadSection(Strict):
    speed_rpm: list[float] = Field(min_length=2, description="Engine speeds [rpm], strictly increasing.")
    torque_Nm: list[float] = Field(min_length=2, description="Maximum net engine torque at each speed [N·m]: "
                                                             "torque delivered to the wheels, referred to the "
                                                             "engine (the study's 'net engine torque').")

    @field_validator("speed_rpm", "torque_Nm", mode="before")
    @classmethod
    def _bounded(cls, values):
        return _curve_points(values)

    @model_validator(mode="after")
    def _consistent(self):
        _same_length(self, "speed_rpm", "torque_Nm")
        _rising(self.speed_rpm, "speed_rpm")
        if any(t < 0 for t in self.torque_Nm):
            raise ValueError("torque_Nm values must not be negative")
        return self


class EngineSection(Strict):
    description: str = Field("", description="Engine, e.g. '1.6 HDi 90 hp diesel'.")
    idle_rpm: float = Field(gt=0, description="Idle speed [rpm].")
    min_drive_rpm: float = Field(gt=0, description="Lowest engine speed at which the engine pulls in gear [rpm]; "
                                                   "1st gear slips its clutch below it, higher gears are infeasible.")
    max_rpm: float = Field(gt=0, description="Highest permitted engine speed [rpm].")
    cutoff_rpm: float = Field(gt=0, description="Overrun fuel cut-off is active above this engine speed [rpm].")
    rated_power_kW: float | None = Field(None, gt=0, description="Rated power [kW] (informative).")
    rated_speed_rpm: float | None = Field(None, gt=0, description="Rated speed [rpm] (informative).")
    full_load: FullLoadSection = Field(description="Full-load (torque-limit) curve.")

    @model_validator(mode="after")
    def _ordered(self):
        if self.max_rpm <= self.idle_rpm:
            raise ValueError(f"max_rpm ({self.max_rpm:g}) must be above idle_rpm ({self.idle_rpm:g})")
        if self.min_drive_rpm < self.idle_rpm:
            raise ValueError(f"min_drive_rpm ({self.min_drive_rpm:g}) must not be below idle_rpm "
                             f"({self.idle_rpm:g}): the engine cannot pull below its idle speed")
        if self.min_drive_rpm >= self.max_rpm:
            raise ValueError(f"min_drive_rpm ({self.min_drive_rpm:g}) must be below max_rpm ({self.max_rpm:g})")
        if not self.idle_rpm <= self.cutoff_rpm < self.max_rpm:
            raise ValueError(f"cutoff_rpm ({self.cutoff_rpm:g}) must lie between idle_rpm ({self.idle_rpm:g}) "
                             f"and max_rpm ({self.max_rpm:g})")
        if self.rated_speed_rpm is not None and not self.idle_rpm < self.rated_speed_rpm <= self.max_rpm:
            raise ValueError(f"rated_speed_rpm ({self.rated_speed_rpm:g}) must lie above idle_rpm and at most "
                             f"max_rpm ({self.max_rpm:g})")
        return self


class FuelSection(Strict):
    type: Literal["diesel", "petrol"] = Field(description="Fuel type.")
    density_kg_l: float | None = Field(None, gt=0.5, lt=1.0, description="Density at 15 °C [kg/l]; default from "
                                                                         "the R83 reference fuel.")
    carbon_mass_fraction: float | None = Field(None, gt=0.5, lt=1.0,
                                               description="Mass of carbon per mass of fuel [-]; default 0.866.")

    def to_fuel(self) -> Fuel:
        defaults = FUEL_DEFAULTS[self.type]
        density = self.density_kg_l if self.density_kg_l is not None else defaults["density_kg_l"]
        carbon = self.carbon_mass_fraction if self.carbon_mass_fraction is not None else defaults["carbon_mass_fraction"]
        return Fuel(kind=self.type, density_kg_m3=density * 1000.0, carbon_mass_fraction=carbon)


class Gtr15FullLoad(Strict):
    speed_rpm: list[float] = Field(min_length=2, description="Engine speeds [rpm], strictly increasing.")
    power_kW: list[float] = Field(min_length=2, description="Full-load engine power P_wot at each speed [kW].")
    asm_pct: list[float] | None = Field(None, description="Additional safety margin at each speed [%] (optional).")

    @field_validator("speed_rpm", "power_kW", "asm_pct", mode="before")
    @classmethod
    def _bounded(cls, values):
        return _curve_points(values)

    @model_validator(mode="after")
    def _consistent(self):
        _same_length(self, "speed_rpm", "power_kW")
        if self.asm_pct is not None:
            _same_length(self, "speed_rpm", "asm_pct")
            if any(not 0 <= a < 100 for a in self.asm_pct):
                raise ValueError("asm_pct values must lie in [0, 100) %")
        _rising(self.speed_rpm, "speed_rpm")
        if any(p < 0 for p in self.power_kW):
            raise ValueError("power_kW values must not be negative")
        return self


class Gtr15Section(Strict):
    """What UN GTR 15 Annex 2 needs beyond the rest of the vehicle section."""

    rated_power_kW: float = Field(gt=0, description="Rated power P_rated [kW].")
    rated_speed_rpm: float = Field(gt=0, description="Rated speed n_rated [rpm].")
    full_load: Gtr15FullLoad = Field(description="Full-load engine power curve (engine, not net).")
    test_mass_kg: float | None = Field(None, gt=0, description="WLTP test mass TM [kg] (default: test_mass_kg).")
    f0_N: float | None = Field(None, ge=0, description="WLTP road load f0 [N] (default: road_load.f0_N).")
    f1_N_per_kmh: float | None = Field(None, ge=0, description="WLTP road load f1 [N/(km/h)] (default: road_load).")
    f2_N_per_kmh2: float | None = Field(None, ge=0, description="WLTP road load f2 [N/(km/h)²] (default: road_load).")
    ndv_rpm_per_kmh: list[float] | None = Field(None, description="n/v per gear [rpm per km/h] (default: from the "
                                                                  "gear ratios, final drive and wheel radius).")
    safety_margin: float = Field(0.10, ge=0, lt=1, description="Safety margin SM [fraction] (GTR: 0.10).")
    n_min_drive_set_rpm: float | None = Field(None, gt=0, description="n_min_drive_set for gears > 2 [rpm].")
    n_min_drive_up_rpm: float | None = Field(None, gt=0, description="Manufacturer's n_min_drive_up [rpm].")
    n_min_drive_down_rpm: float | None = Field(None, gt=0, description="Manufacturer's n_min_drive_down [rpm].")

    @field_validator("ndv_rpm_per_kmh")
    @classmethod
    def _positive_ndv(cls, ndv: list[float] | None) -> list[float] | None:
        if ndv is not None and any(v <= 0 for v in ndv):
            raise ValueError("every n/v must be positive")
        return ndv


class VehicleSection(Strict):
    name: Name = Field(description="Vehicle designation used in reports.")
    kerb_mass_kg: float | None = Field(None, gt=0, description="Kerb mass [kg] (informative).")
    test_mass_kg: float = Field(gt=0, description="Test mass [kg]: road-load and grade forces.")
    equivalent_inertia_kg: float = Field(gt=0, description="Equivalent inertia set on the dynamometer [kg]: "
                                                           "acceleration force.")
    road_load: RoadLoad = Field(description="Road-load coefficients.")
    wheel_radius_m: float = Field(gt=0.1, lt=1.0, description="Dynamic rolling radius of the driven wheels [m].")
    gears: list[Gear] = Field(min_length=1, description="Forward gears, 1st first.")
    final_drive_ratio: float = Field(ge=0.05, le=100, description="Final-drive ratio: gearbox output / wheel "
                                                                  "speed [-]; 0.05 to 100.")
    engine: EngineSection = Field(description="Engine speeds and full-load curve.")
    fuel: FuelSection = Field(description="Fuel.")
    gtr15: Gtr15Section | None = Field(None, description="Data for the GTR 15 (WLTP) gear-shift baseline.")

    @model_validator(mode="after")
    def _gtr15_per_gear(self):
        if self.gtr15 is not None and self.gtr15.ndv_rpm_per_kmh is not None \
                and len(self.gtr15.ndv_rpm_per_kmh) != len(self.gears):
            raise ValueError(f"gtr15.ndv_rpm_per_kmh has {len(self.gtr15.ndv_rpm_per_kmh)} values for "
                             f"{len(self.gears)} gears")
        return self

    @field_validator("gears")
    @classmethod
    def _falling_ratios(cls, gears: list[Gear]) -> list[Gear]:
        for i in range(1, len(gears)):
            if gears[i].ratio >= gears[i - 1].ratio:
                raise ValueError(f"gear ratios must fall from 1st to top gear: gear {i + 1} ({gears[i].ratio}) "
                                 f"is not below gear {i} ({gears[i - 1].ratio})")
        return gears

    def to_vehicle(self) -> Vehicle:
        """The SI :class:`~gsi_assess.vehicle.Vehicle` this section describes."""
        e = self.engine
        rl = self.road_load
        return Vehicle(
            name=self.name,
            test_mass_kg=self.test_mass_kg,
            inertia_mass_kg=self.equivalent_inertia_kg,
            f0_n=rl.f0_N,
            f1_n_per_m_s=rl.f1_N_per_kmh * 3.6,
            f2_n_per_m2_s2=rl.f2_N_per_kmh2 * 3.6 * 3.6,
            wheel_radius_m=self.wheel_radius_m,
            gear_ratios=tuple(g.ratio for g in self.gears),
            final_drive_ratio=self.final_drive_ratio,
            idle_speed_rad_s=rpm_to_rad_s(e.idle_rpm),
            min_drive_speed_rad_s=rpm_to_rad_s(e.min_drive_rpm),
            max_speed_rad_s=rpm_to_rad_s(e.max_rpm),
            cutoff_speed_rad_s=rpm_to_rad_s(e.cutoff_rpm),
            full_load=FullLoadCurve(rpm_to_rad_s(np.asarray(e.full_load.speed_rpm, dtype=float)),
                                    np.asarray(e.full_load.torque_Nm, dtype=float)),
            fuel=self.fuel.to_fuel(),
        )


# ---------------------------------------------------------- model, schedules
class ModelSelector(ParamsModel):
    model_config = ConfigDict(extra="allow", frozen=True)
    backend: str = Field("quadratic", description="Vehicle-model backend (a registered plugin name); the other "
                                                  "fields of this section belong to the backend.")


class ModelComparisonEntry(Strict):
    """A second vehicle model the dossier's schedules are also simulated with."""

    label: Name = Field(min_length=1, description="Name of the comparison model in results and report, e.g. "
                                                 "'quadratic, calibrated from ramp tests'.")
    model: ModelSelector | None = Field(None, description="A model section (backend and its fields, as the "
                                                          "dossier's `model`); omitted: the vehicle plugin's own "
                                                          "model.")


class ScheduleSelector(ParamsModel):
    model_config = ConfigDict(extra="allow", frozen=True)
    name: Name = Field(description="Schedule name used in results, e.g. STD, A, B, C.")
    strategy: str = Field(description="Shift strategy (a registered plugin name); the other fields of this "
                                      "entry belong to the strategy.")


class SearchSelector(ParamsModel):
    model_config = ConfigDict(extra="allow", frozen=True)
    strategy: str = Field(description="Search strategy (a registered plugin name, e.g. grid, genetic, dp, "
                                      "gsi_logic); the other fields of this entry belong to the strategy.")


class CycleEntry(Strict):
    name: str = Field(description="Registered cycle name, e.g. nedc_automatic (`gsi-assess cycle --list`); "
                                  "`csv` for a recorded trip given in `file`.")
    baseline: str | None = Field(None, description="Baseline schedule on this cycle (default: the dossier's "
                                                   "baseline), e.g. a gtr15 schedule on a WLTC.")
    label: Name | None = Field(None, description="Key of this cycle in the results (default: its name, or the "
                                                "trip file's stem).")
    file: str | None = Field(None, description="File the cycle is read from, relative to the dossier, for cycles "
                                               "that take one (`csv`: a recorded trip).")
    speed_unit: Literal["km/h", "m/s", "mph"] = Field("km/h", description="Unit of the trip's speed column.")
    time_column: str = Field("time_s", description="Trip: time column [s].")
    speed_column: str | None = Field(None, description="Trip: speed column (default: speed_kmh, speed_m_s, "
                                                       "speed_mph or speed).")
    grade_column: str | None = Field(None, description="Trip: road-grade column [%], positive uphill.")
    repairs: Literal["report", "strict"] = Field("report", description="Trip: 'report' applies and lists small "
                                                                       "repairs; 'strict' refuses them.")
    hz: float = Field(10.0, ge=1, le=100, description="Simulation sampling rate [Hz], 1 to 100 (the study: 10 Hz).")
    start: Literal["hot", "cold"] = Field("hot", description="Engine start condition simulated: 'hot' (a warm "
                                                             "engine, the study's procedure) or 'cold', which needs "
                                                             "a model backend with a cold-start model (a warm-engine "
                                                             "model is refused; study section 3.2).")
    soak_temperature_C: float | None = Field(None, ge=-40, le=130, description="start: cold: engine, oil and "
                                             "coolant temperature at the start [°C]; default 25 (R83 soaks at "
                                             "20–30 °C; the study's test cell was at 25 °C).")
    ambient_temperature_C: float | None = Field(None, ge=-40, le=60, description="start: cold: test-cell "
                                                "temperature during the run [°C]; default: the soak temperature.")
    warmup_fit: WarmUpFitSection | None = Field(None, description="start: cold: measured cold- and hot-start "
                                                "fuel of this cycle's baseline, to fit the model's warm-up to "
                                                "(or to compare with).")


class Constraints(Strict):
    min_post_upshift_rpm: float | None = Field(None, gt=0, description="Drivability limit: lowest engine speed "
                                                                       "allowed right after an upshift [rpm].")
    min_torque_reserve_Nm: float | None = Field(None, description="Drivability limit: lowest torque reserve "
                                                                  "allowed under traction [N·m].")


class ValiditySettings(Strict):
    """How the assessment treats its own limits: fuel computed outside the model's data, a poorly validated model."""

    outside_domain: Literal["refuse", "warn"] = Field("refuse", description="A schedule computing more than "
                                                      "outside_domain_limit_pct of its fuel outside the model's "
                                                      "validity domain: 'refuse' the run (exit 2) or 'warn' (the "
                                                      "share on the report's cover).")
    outside_domain_limit_pct: float = Field(1.0, ge=0, le=100, description="Largest share of a schedule's fuel on a "
                                                                           "cycle that may be computed outside the "
                                                                           "model's validity domain [%] (default 1).")
    validation_error_limit_pct: float = Field(5.0, gt=0, le=100, description="Model validation: a phase whose "
                                                                             "simulated fuel misses the measured "
                                                                             "mean by more than this is flagged "
                                                                             "in the verdict [%] (default 5).")


class StatisticsSection(Strict):
    confidence: float = Field(0.95, gt=0.5, lt=1.0, description="Confidence level for significance and "
                                                                "confidence intervals [-] (default 0.95).")
    test: Literal["student", "welch"] = Field("student", description="Two-tailed unpaired t-test: 'student' "
                                                                     "(pooled variance, the study's) or 'welch'.")


class Outputs(Strict):
    writers: list[str] = Field(default_factory=lambda: ["json", "html"],
                               description="Report writers to run (registered plugin names): json, html, pdf. "
                                           "The pdf writer's report is signed with the authority's key "
                                           "(its settings), never one a dossier names.")

    @field_validator("writers")
    @classmethod
    def _each_once(cls, writers: list[str]) -> list[str]:
        for i, name in enumerate(writers):
            if name in writers[:i]:
                raise ValueError(f"writer {name!r} is listed twice (second time at writers[{i}])")
        return writers


def _vehicle_tag(value: Any) -> str:
    return "@name" if isinstance(value, str) else "@inline"


VehicleRef = Annotated[
    Union[Annotated[str, Tag("@name")], Annotated[VehicleSection, Tag("@inline")]],
    Discriminator(_vehicle_tag),
]


class Dossier(Strict):
    """A GSI assessment dossier."""

    format: Literal["gsi-assess-dossier"] = Field(description="Always 'gsi-assess-dossier'.")
    format_version: Annotated[Literal[1], NotBool] = Field(description="Dossier format version; this is version 1.")
    assessment: AssessmentSection = Field(description="Who assesses what: the report's cover data.")
    vehicle: VehicleRef = Field(description="A registered vehicle plugin name (`gsi-assess plugins`), or the "
                                            "vehicle described inline.")
    model: ModelSelector | None = Field(None, description="Vehicle model; may be omitted when the vehicle plugin "
                                                          "supplies one.")
    cycles: list[CycleEntry] = Field(min_length=1, description="Cycles to assess on.")
    schedules: list[ScheduleSelector] = Field(min_length=1, description="Shift schedules to assess.")
    baseline: Name = Field("STD", description="Name of the schedule savings are measured against.")
    gsi_schedule: Name | None = Field(None, description="Name of the schedule that represents the gear shift "
                                                       "indicator's advice: the one the verdict reports. "
                                                       "Default: the lowest-fuel feasible schedule that meets "
                                                       "the constraints.")
    constraints: Constraints = Field(default_factory=Constraints, description="Drivability limits.")
    search: list[SearchSelector] = Field(default_factory=list, description="Searches for the best schedule, run "
                                                                           "in order; the schedules a search "
                                                                           "proposes are simulated on every "
                                                                           "cycle, a search's fuel bound (dp) "
                                                                           "gives every schedule's optimality gap.")
    compare_models: list[ModelComparisonEntry] = Field(
        default_factory=list, description="Other vehicle models to simulate the same gear sequences with (e.g. a "
        "quadratic calibrated from ramp tests against a measured map): fuel and savings per model, and their "
        "differences from the assessment's model.")
    measurements: dict | None = Field(None, description="Measured Type 1 tests (see the measurements reference "
                                                        "below): individual tests and/or published summaries.")
    statistics: StatisticsSection = Field(default_factory=StatisticsSection,
                                          description="How measured tests are compared.")
    validity: ValiditySettings = Field(default_factory=ValiditySettings,
                                       description="How fuel computed outside the model's data is treated.")
    outputs: Outputs = Field(default_factory=Outputs, description="What to write.")
    uncertainty: UncertaintySection = Field(default_factory=UncertaintySection,
                                            description="Intervals on the modelled results (on by default).")
    driver_response: DriverResponseSection = Field(default_factory=DriverResponseSection,
                                                   description="Simulated drivers who follow the indicator's "
                                                               "advice or not: the real-world saving (on by "
                                                               "default).")

    @field_validator("schedules", mode="before")
    @classmethod
    def _schedule_count(cls, values):
        return _count_within(values, "schedules", "the number of schedules")

    @field_validator("cycles", mode="before")
    @classmethod
    def _cycle_count(cls, values):
        return _count_within(values, "cycles", "the number of cycles")

    @model_validator(mode="after")
    def _names(self):
        seen: set[str] = set()
        for i, s in enumerate(self.schedules):
            if s.name in seen:
                raise ValueError(f"schedule name {s.name!r} is used twice (second time at schedules[{i}])")
            seen.add(s.name)
        labels = [c.label for c in self.compare_models]
        if len(set(labels)) != len(labels):
            raise ValueError("compare_models: each comparison model needs its own label")
        if self.baseline not in seen:
            raise ValueError(f"baseline {self.baseline!r} is not one of the schedules ({', '.join(sorted(seen))})")
        if self.gsi_schedule is not None and self.gsi_schedule not in seen:
            raise ValueError(f"gsi_schedule {self.gsi_schedule!r} is not one of the schedules "
                             f"({', '.join(sorted(seen))})")
        return self


@dataclass(frozen=True)
class LoadedDossier:
    """A validated dossier with what is needed to resolve it."""

    path: Path
    document: YamlDocument
    dossier: Dossier
    sha256: str
    """SHA-256 of the dossier file's bytes."""

    @property
    def base_dir(self) -> Path:
        """Directory relative paths in the dossier resolve against: the dossier's folder, symlinks resolved."""
        return Path(os.path.realpath(self.path.parent))

    def resolve_path(self, value: str, *, field: str, kind: str = "data") -> Path:
        """The regular file ``value`` names, relative to the dossier and confined to its folder tree
        (or a folder the authority allows); otherwise a :class:`UserError` naming ``field`` and the
        resolved path (:func:`gsi_assess.inputfiles.confine`). ``kind`` ('data' or 'yaml') selects
        the size limit checked now, before the file is read."""
        return confine(value, base=self.base_dir, field=field, document=self.path, kind=kind,
                       line=self.document.line_of(_loc(field)))


def _loc(field: str) -> tuple:
    out: list = []
    for part in field.replace("]", "").split("."):
        name, *indices = part.split("[")
        if name:
            out.append(name)
        out.extend(int(i) for i in indices)
    return tuple(out)


def load_dossier(path: str | Path) -> LoadedDossier:
    """Read and validate a dossier file (not yet its plugin-specific sections)."""
    path = Path(path)
    document = read_yaml(path, what="dossier")
    if not isinstance(document.data, dict):
        raise UserError("a dossier must be a YAML mapping (key: value lines) at the top level", file=path,
                        line=1, hint="start from examples/berlingo/dossier.yaml")
    from .settings import refuse_signing_in

    refuse_signing_in(document, ("outputs", "signing"), what="dossier")
    dossier = validate(Dossier, document.data, doc=document)
    return LoadedDossier(path=path, document=document, dossier=dossier, sha256=document.sha256)


def dossier_json_schema() -> dict:
    """JSON Schema of the dossier format (plugin sections appear as open objects)."""
    schema = Dossier.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["$id"] = f"https://gsi-assess.invalid/schema/dossier-v{FORMAT_VERSION}.json"
    return schema
