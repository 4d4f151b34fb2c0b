"""The typed results of an assessment: the public output contract (``results.json``).

Format ``gsi-assess-results`` version 1. Field names are stable; every
quantity carries its unit in its name or description. Values are computed by
the pipeline from the dossier; nothing here is a default result.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from .driver.outcome import DriverResponseResult
from .uncertainty.outcome import ScheduleUncertainty, UncertaintySummary

FORMAT_NAME = "gsi-assess-results"
FORMAT_VERSION = 1


class Out(BaseModel):
    model_config = ConfigDict(extra="forbid")


class TorqueReserve(Out):
    min_Nm: float | None = Field(description="Lowest torque reserve under traction [N·m].")
    p5_Nm: float | None = Field(description="5th percentile of the torque reserve under traction [N·m].")
    mean_Nm: float | None = Field(description="Mean torque reserve under traction [N·m].")


class Infeasible(Out):
    below_min_speed: int = Field(description="Samples pulling below the minimum drive speed in 2nd gear or "
                                             "higher (simulated with the clutch slipping at that speed).")
    above_full_load: int = Field(description="Samples needing more than full-load torque, or traction with "
                                             "no gear engaged.")
    over_speed: int = Field(description="Samples above the maximum engine speed.")
    total: int = Field(description="Sum of the above.")
    seconds: float = Field(description="Infeasible time [s].")


class Shifts(Out):
    up: int = Field(description="Upshifts.")
    down: int = Field(description="Downshifts.")
    total: int = Field(description="All gear changes (moving off from neutral not counted, as in the study).")
    by_phase: dict[str, int] = Field(description="Gear changes per phase.")


class UpshiftSpeeds(Out):
    count: int = Field(description="Upshifts into this gear.")
    first_kmh: float = Field(description="Road speed at the first upshift into this gear [km/h].")
    min_kmh: float = Field(description="Lowest road speed at an upshift into this gear [km/h].")
    max_kmh: float = Field(description="Highest road speed at an upshift into this gear [km/h].")


class GearDomainShare(Out):
    time_s: float = Field(description="Time in this gear computed outside the model's validity domain [s].")
    time_pct: float = Field(description="The same as a share of the cycle's duration [%].")
    fuel_g: float = Field(description="Fuel computed outside the domain in this gear [g].")
    fuel_pct: float = Field(description="The same as a share of the schedule's fuel on the cycle [%].")


class DomainShare(Out):
    """How much of a schedule's run the model computed outside its validity domain."""

    known: bool = Field(description="False when the schedule drives (under traction) in a gear whose domain is "
                                    "unknown; the shares then cover the other gears only.")
    time_pct: float = Field(description="Share of the cycle's time computed outside the domain [%].")
    fuel_pct: float = Field(description="Share of the schedule's fuel computed outside the domain [%].")
    by_gear: dict[str, GearDomainShare] = Field(description="The same per gear (only gears with a share).")
    unknown_gears: list[int] = Field(default_factory=list, description="Gears driven under traction whose domain "
                                                                       "is unknown.")
    unknown_fuel_pct: float = Field(0.0, description="Share of the schedule's fuel computed in those gears [%].")


class ResultWarning(Out):
    """A caveat the assessment found: an implausible input, a model used outside its data, a weak baseline."""

    code: str = Field(description="Stable identifier of the check (README: 'What the checks look at').")
    field: str = Field(description="Where: the input's field path (e.g. vehicle.road_load.f2_N_per_kmh2, "
                                   "model.file) or the path of the result concerned.")
    file: str | None = Field(None, description="File the field is in, when it is not the dossier.")
    line: int | None = Field(None, description="Line in that file, when known.")
    message: str = Field(description="What was found, in one sentence, with the figure.")
    value: float | None = Field(None, description="The figure, in `unit`.")
    unit: str = Field("", description="Unit of `value` and `expected`.")
    expected: list[float | None] | None = Field(None, description="Plausible (or permitted) range [low, high] of "
                                                                  "the figure, in `unit`; None for an open end.")
    basis: str = Field("", description="The physics or source the check rests on.")


class ValiditySummary(Out):
    domain: dict = Field(description="The model's validity domain as its backend declares it: kind (grid, data, "
                                     "declared, unknown), criterion and extents.")
    outside_domain: str = Field(description="The dossier's policy above the limit: refuse or warn.")
    limit_pct: float = Field(description="Largest share of a schedule's fuel allowed outside the domain [%].")
    largest_fuel_pct: float | None = Field(description="Largest share of any reported schedule's fuel computed "
                                                       "outside the domain, over every cycle [%].")
    largest: str | None = Field(description="Where that share occurs: 'schedule on cycle', or None if nowhere.")


class ScheduleResult(Out):
    name: str = Field(description="Schedule name from the dossier.")
    strategy: str = Field(description="Shift strategy that produced it.")
    origin: str = Field(description="'dossier' for the dossier's schedules, 'search' for one a search chose.")
    parameters: dict = Field(description="The schedule's definition (strategy-specific).")
    fuel_g: dict[str, float] = Field(description="Fuel used per phase and 'total' [g].")
    fuel_l_per_100km: dict[str, float] = Field(description="Fuel consumption per phase and 'total' [l/100 km].")
    co2_g_km: dict[str, float] = Field(description="CO2 per phase and 'total' [g/km], from the fuel's carbon.")
    saving_pct: dict[str, float] = Field(description="Fuel saving against the baseline per phase and 'total' "
                                                     "[%]; positive = less fuel.")
    co2_saving_g_km: dict[str, float] = Field(description="CO2 saving against the baseline [g/km].")
    saving_by_kind_pct: dict[str, float] = Field(default_factory=dict, description="Saving against the baseline "
                                                                               "over the phases of each road type "
                                                                               "(urban, rural, motorway) [%].")
    optimality_gap_pct: float | None = Field(None, description="Total fuel above the DP bound of this cycle [%], "
                                                               "where a dp search ran on it.")
    gear_time_s: dict[str, float] = Field(description="Time in each gear [s]; '0' = no gear engaged.")
    shifts: Shifts
    upshift_speeds: dict[str, UpshiftSpeeds] = Field(description="Observed road speeds at upshifts, by gear "
                                                                 "shifted into.")
    min_post_upshift_rpm: float | None = Field(description="Lowest engine speed right after an upshift [rpm].")
    torque_reserve: TorqueReserve
    infeasible_samples: Infeasible
    feasible: bool = Field(description="True when no sample is infeasible.")
    meets_constraints: bool = Field(description="Feasible and within the dossier's drivability constraints.")
    constraint_violations: list[str] = Field(description="Why the schedule misses the constraints, if it does.")
    uncertainty: ScheduleUncertainty | None = Field(None, description="Intervals on the modelled figures above and "
                                                                      "their budget (None where the model has no "
                                                                      "calibration data: see AssessmentResult."
                                                                      "uncertainty).")
    validity: DomainShare | None = Field(None, description="Time and fuel computed outside the model's validity "
                                                           "domain.")


class PhaseInfo(Out):
    name: str
    label: str
    kind: str
    start_s: float
    end_s: float
    distance_km: float = Field(description="Distance of the phase [km].")


class ColdStartSchedule(Out):
    hot_fuel_g: dict[str, float] = Field(description="The same schedule with a warm engine (hot start), per phase "
                                                     "and 'total' [g].")
    cold_start_penalty_g: dict[str, float] = Field(description="Cold-start fuel − hot-start fuel, per phase and "
                                                               "'total' [g].")
    cold_start_penalty_pct: dict[str, float] = Field(description="Cold-start penalty over the hot-start fuel, per "
                                                                 "phase and 'total' [%].")
    hot_saving_pct: dict[str, float] = Field(description="The schedule's saving against the baseline with a warm "
                                                         "engine, per phase and 'total' [%] (the cold-start saving "
                                                         "is the schedule's saving_pct).")
    never_warm_fuel_g: dict[str, float] | None = Field(None, description="Bound: the fuel of an engine that stayed "
                                                       "at its soak temperature all run, per phase and 'total' [g].")
    end_temperature_C: dict[str, float] | None = Field(None, description="Engine temperature at the end of each "
                                                                         "phase [°C].")
    time_to_hot_map_s: float | None = Field(None, description="Time until the engine first reaches the hot map's "
                                                              "temperature [s]; None: it does not.")
    time_to_thermostat_s: float | None = Field(None, description="Time until the thermostat first opens [s]; "
                                                                 "None: it does not.")
    energy_balance: dict[str, float] | None = Field(None, description="Heat into the engine, stored in it, lost to "
                                                    "the test cell and rejected by the radiator over the run, and "
                                                    "the residual in − stored − rejected [J].")


class ColdStartResult(Out):
    soak_temperature_C: float = Field(description="Engine temperature at the start [°C].")
    ambient_temperature_C: float = Field(description="Test-cell temperature during the run [°C].")
    model: dict = Field(description="The cold-start model as used on this cycle (fitted, if warmup_fit asked).")
    warmup_fit: dict | None = Field(None, description="How the warm-up was fitted to measured cold/hot ratios: "
                                    "method, target ratios, heat capacity [J/K] and cold excess scale before and "
                                    "after with their modelled ratios, the total ratios a heat capacity alone can "
                                    "reach.")
    measured: dict | None = Field(None, description="The measured cold- and hot-start fuel of the baseline given "
                                                    "in the dossier [g], their ratios and the modelled ones.")
    schedules: dict[str, ColdStartSchedule] = Field(description="Per schedule reported on the cycle.")
    temperature_trace: dict | None = Field(None, description="Engine temperature every 5 s from the start: "
                                                             "time_s [s] and temperature_C per schedule [°C].")
    notes: list[str] = Field(default_factory=list, description="What limits these figures, e.g. a soak outside "
                                                               "R83's range.")


class CycleResult(Out):
    name: str = Field(description="Registered cycle name.")
    description: str
    provenance: str
    hz: float = Field(description="Simulation sampling rate [Hz].")
    samples: int = Field(description="Simulated intervals.")
    start: str = Field(description="Start condition simulated (hot/cold).")
    duration_s: float = Field(description="Duration [s].")
    distance_km: float = Field(description="Distance [km].")
    max_speed_kmh: float = Field(description="Maximum speed [km/h].")
    microtrips: int = Field(description="Number of microtrips (from rest to rest).")
    phases: list[PhaseInfo]
    baseline: str = Field(description="Baseline schedule name.")
    schedules: dict[str, ScheduleResult]
    dp_bound_g: dict[str, float] | None = Field(None, description="Lowest fuel any gear sequence can reach on "
                                                                  "this cycle, per phase and total [g] (dp search).")
    not_applicable: dict[str, str] = Field(default_factory=dict, description="Schedules left out on this cycle, "
                                                                             "with the reason.")
    repairs: list[str] = Field(default_factory=list, description="Repairs applied to a recorded trip.")
    cold_start: ColdStartResult | None = Field(None, description="A cold start (start: cold): hot-start fuel, "
                                                                 "penalty and temperatures of every schedule.")


class SearchBlock(BaseModel):
    """One search of the dossier: the fields below, filled by the pipeline, then the search strategy's own
    result fields (its ``result_model``; the built-in strategies' are in the reference below and every
    installed strategy's in ``gsi-assess schema --results``, under ``x-search-blocks``)."""

    model_config = ConfigDict(extra="allow")
    strategy: str = Field(description="Registered search strategy that ran.")
    plugin: str = Field(description="Plugin that provides the strategy.")
    distribution: str = Field(description="Distribution that ships the plugin.")
    version: str = Field(description="Version of that distribution.")
    cycle: str = Field(description="Key (in `cycles`) of the cycle searched on.")
    proposed: list[str] = Field(description="Names of the schedules it proposed; each is simulated on every "
                                            "cycle, with origin 'search'.")
    summary: str | None = Field(None, description="What the strategy says it searched and found, in words.")


class MeasuredStats(Out):
    n: int = Field(description="Number of repeats.")
    mean_g: float = Field(description="Mean fuel used [g].")
    sd_g: float = Field(description="Sample standard deviation [g].")
    cv_pct: float = Field(description="Coefficient of variation [%].")
    sem_g: float = Field(description="Standard error of the mean [g].")
    saving_pct: float = Field(description="Saving against the baseline's mean [%] (0 for the baseline).")
    saving_ci_pct: list[float] | None = Field(description="Confidence interval of the saving [%] (low, high).")
    p_value: float | None = Field(description="Two-tailed unpaired t-test p-value against the baseline.")
    significant: bool | None = Field(description="p below 1 − confidence.")
    test: str | None = Field(description="Name of the t-test used.")
    repeats_for_80pct_power: int | None = Field(description="Repeats per schedule needed to detect the observed "
                                                            "saving at 80 % power.")
    co2_g_km: float = Field(description="CO2 [g/km].")
    co2_saving_g_km: float = Field(description="CO2 saving against the baseline [g/km].")
    co2_saving_pct: float = Field(description="CO2 saving against the baseline [%].")
    co2_source: str = Field(description="'bag' (measured CO2) or 'fuel' (from the fuel's carbon).")


class PluginUse(Out):
    kind: str = Field(description="Kind of item: cycle, vehicle, vehicle_model, shift_strategy, "
                                  "search_strategy, report_writer.")
    name: str = Field(description="Registered name of the item.")
    plugin: str = Field(description="Plugin that provides it (entry-point name; module for built-ins).")
    distribution: str = Field(description="Distribution that ships the plugin.")
    version: str = Field(description="Version of that distribution.")


class InputFile(Out):
    role: str = Field(description="What the file is, e.g. 'dossier' or 'model.file'.")
    path: str = Field(description="Path as given (relative to the dossier where it was relative), or, for a "
                                  "plugin's resource, relative to its package.")
    package: str | None = Field(None, description="Import package the file is a resource of (a plugin's data, "
                                                  "recorded independently of where it is installed); null for "
                                                  "the dossier's own files.")
    sha256: str = Field(description="SHA-256 of the file's bytes.")


class BaselineStatus(Out):
    """Whether a cycle's baseline can be driven as defined and meets the drivability limits."""

    name: str = Field(description="Baseline schedule name.")
    definition: str = Field(description="What the baseline is, in one phrase.")
    feasible: bool = Field(description="No infeasible sample.")
    meets_constraints: bool = Field(description="Feasible and within the dossier's drivability limits.")
    constraint_violations: list[str] = Field(description="Why not, if it does not.")
    infeasible_samples: int = Field(description="Infeasible samples.")
    infeasible_s: float = Field(description="Infeasible time [s].")
    min_post_upshift_rpm: float | None = Field(description="Lowest engine speed right after an upshift [rpm].")


class ReferenceSaving(Out):
    """The judged schedule's saving against another reading of the baseline, labelled with its definition."""

    name: str = Field(description="Label, e.g. 'STD (R83 speeds)'.")
    reading: str = Field(description="'times' or 'speeds': how R83's prescription is carried onto the trace.")
    definition: str = Field(description="The reading, in one phrase.")
    role: str = Field(description="'legal baseline' (the dossier's) or 'comparison'.")
    upshift_kmh: list[float] | None = Field(None, description="Upshift speeds into gears 2…G [km/h], where the "
                                                              "reading has them.")
    fuel_g: dict[str, float] = Field(description="Fuel of the reference per phase and 'total' [g].")
    co2_g_km: float = Field(description="CO2 of the reference [g/km].")
    feasible: bool = Field(description="No infeasible sample.")
    meets_constraints: bool = Field(description="Feasible and within the drivability limits.")
    constraint_violations: list[str] = Field(description="Why not, if it does not.")
    infeasible_samples: int = Field(description="Infeasible samples.")
    min_post_upshift_rpm: float | None = Field(description="Lowest engine speed right after an upshift [rpm].")
    min_torque_reserve_Nm: float | None = Field(description="Lowest torque reserve under traction [N·m].")
    saving_pct: dict[str, float] | None = Field(description="The judged schedule's fuel saving against this "
                                                            "reference per phase and 'total' [%].")
    co2_saving_g_km: float | None = Field(description="The judged schedule's CO2 saving against it [g/km].")


class CycleVerdict(Out):
    """The verdict on one cycle: the judged schedule against the baseline, with what limits it."""

    cycle: str = Field(description="Key of the cycle in results.cycles.")
    baseline: BaselineStatus
    schedule: str | None = Field(description="The schedule judged (None: not applicable on this cycle).")
    schedule_feasible: bool | None = Field(description="The judged schedule has no infeasible sample.")
    schedule_meets_constraints: bool | None = Field(description="It is feasible and within the limits.")
    schedule_violations: list[str] = Field(default_factory=list, description="Why not, if it is not.")
    fuel_g: dict[str, float] | None = Field(description="Total fuel of the judged schedule and of the baseline "
                                                        "[g]: {'schedule': …, 'baseline': …}.")
    saving_pct: float | None = Field(description="Modelled fuel saving against the baseline, total [%].")
    saving_by_phase_pct: dict[str, float] = Field(default_factory=dict, description="The same per phase [%].")
    co2_saving_g_km: float | None = Field(description="Modelled CO2 saving against the baseline [g/km].")
    saving_interval_pct: list[float] | None = Field(None, description="Interval of the modelled saving [%] (low, "
                                                                      "high) from the uncertainty analysis; None "
                                                                      "where none was computed.")
    model_demonstrated: bool | None = Field(None, description="The modelled saving's whole interval lies above the "
                                                              "demonstration threshold (Verdict.demonstration_"
                                                              "threshold_pct): the model demonstrates a saving. "
                                                              "False where it does not or there is no interval; "
                                                              "None without a judged schedule.")
    real_world_saving_pct: float | None = Field(None, description="Mean real-world saving of the simulated drivers "
                                                                  "(driver_response) [%]; None where not "
                                                                  "simulated.")
    references: list[ReferenceSaving] = Field(default_factory=list, description="The saving against the other "
                                                                                "reading of the baseline (R83 "
                                                                                "times and speeds), each labelled.")
    outside_domain_fuel_pct: dict[str, float | None] = Field(default_factory=dict, description="Share of the fuel "
                                                             "of the judged schedule and of the baseline computed "
                                                             "outside the model's validity domain [%].")
    caveats: list[str] = Field(default_factory=list, description="What limits this cycle's verdict, one sentence "
                                                                 "each with the figures.")


class MeasuredVerdict(Out):
    """The measured (Type 1) saving of the judged schedule over the whole cycle, for one start condition."""

    start: str = Field(description="'hot' or 'cold'.")
    n_baseline: int = Field(description="Tests of the baseline.")
    n_schedule: int = Field(description="Tests of the judged schedule.")
    saving_pct: float = Field(description="Measured fuel saving [%].")
    saving_ci_pct: list[float] | None = Field(description="Its confidence interval [%] (low, high).")
    p_value: float | None = Field(description="Two-tailed t-test p-value.")
    significant: bool | None = Field(description="Significant at the dossier's confidence level.")
    co2_saving_g_km: float = Field(description="Measured CO2 saving [g/km].")
    modelled_saving_pct: float | None = Field(description="The model's saving for the same schedule and cycle [%].")


class PhaseValidation(Out):
    phase: str = Field(description="'part1', 'part2' or 'total'.")
    worst_schedule: str = Field(description="Schedule with the largest error.")
    max_abs_error_pct: float = Field(description="Largest |simulated − measured| / measured [%].")
    flagged: bool = Field(description="Above the dossier's limit (validity.validation_error_limit_pct).")


class ModelValidationVerdict(Out):
    """How well the model reproduced the measured tests, per phase, against the dossier's limit."""

    start: str = Field(description="Start condition compared (the model is warm: hot).")
    limit_pct: float = Field(description="Largest acceptable error per phase [%].")
    phases: list[PhaseValidation]
    flagged: bool = Field(description="Any phase above the limit.")


class Verdict(Out):
    """What the assessment concludes, with every caveat that limits it (the report's verdict page)."""

    schedule: str | None = Field(description="The schedule judged: the gear shift indicator's advice.")
    rule: str = Field(description="How it was chosen.")
    statement: str = Field(description="The verdict in a few sentences, figures and caveats included.")
    cycles: dict[str, CycleVerdict] = Field(description="The verdict on every cycle assessed.")
    measured: list[MeasuredVerdict] = Field(default_factory=list, description="Measured savings of the judged "
                                                                              "schedule, per start condition.")
    model_validation: ModelValidationVerdict | None = Field(None, description="The model against the measured "
                                                                              "tests, per phase.")
    outside_domain_limit_pct: float = Field(description="The dossier's limit on fuel outside the validity domain "
                                                        "[%].")
    demonstration_threshold_pct: float = Field(0.0, description="Saving [%] a modelled saving's whole interval "
                                                                "must exceed to count as demonstrated by the model "
                                                                "(uncertainty.demonstration_threshold_pct).")
    warnings: list[str] = Field(default_factory=list, description="Codes of the warnings (results.json warnings).")
    caveats: list[str] = Field(default_factory=list, description="Every caveat, one sentence each: baselines "
                                                                 "that fail their limits, the judged schedule's, "
                                                                 "the model's validation and validity domain.")
    summary: list[str] = Field(default_factory=list, description="The same caveats in brief, with their figures "
                                                                 "(the report's cover).")


class ComparedSchedule(Out):
    fuel_g: dict[str, float] = Field(description="Fuel per phase and 'total' with the comparison model [g].")
    fuel_difference_pct: dict[str, float] = Field(description="(comparison − assessment model) / assessment model "
                                                              "fuel, per phase and 'total' [%].")
    saving_pct: dict[str, float] = Field(description="Saving against the cycle's baseline with the comparison model, "
                                                     "per phase and 'total' [%].")
    saving_difference_pct: dict[str, float] = Field(description="Comparison model's saving − the assessment model's "
                                                                "saving, per phase and 'total' [percentage points].")


class ComparedCycle(Out):
    baseline: str = Field(description="Baseline schedule the savings are against.")
    schedules: dict[str, ComparedSchedule] = Field(description="Every schedule reported on the cycle, simulated "
                                                               "with the same gear sequence.")


class ModelComparison(Out):
    label: str = Field(description="The comparison model's label from the dossier.")
    backend: str = Field(description="Backend that built it.")
    model: dict = Field(description="The comparison model as built by its backend (as `model`).")
    cycles: dict[str, ComparedCycle] = Field(description="Per cycle of the assessment.")
    not_compared: dict[str, str] = Field(default_factory=dict, description="Cycles left out, with the reason.")


class AssessmentResult(Out):
    """The results of one assessment: what results.json holds."""

    format: str = Field(FORMAT_NAME, description="Always 'gsi-assess-results'.")
    format_version: int = Field(FORMAT_VERSION, description="Results format version.")
    tool: dict[str, str] = Field(description="gsi-assess name and version.")
    dossier_sha256: str = Field(description="SHA-256 of the dossier file.")
    inputs: list[InputFile] = Field(description="Every input file with its SHA-256.")
    assessment: dict = Field(description="The dossier's assessment section.")
    vehicle: dict = Field(description="The vehicle as assessed (dossier format) and where it came from.")
    model: dict = Field(description="The vehicle model as built by its backend.")
    baseline: str
    gsi_schedule: str | None = Field(description="Schedule the verdict reports.")
    gsi_schedule_rule: str = Field(description="How the verdict's schedule was chosen.")
    constraints: dict
    cycles: dict[str, CycleResult]
    search: list[SearchBlock] = Field(default_factory=list, description="Results of the dossier's searches, "
                                                                        "in order.")
    model_comparison: list[ModelComparison] = Field(
        default_factory=list, description="The dossier's comparison models (compare_models): the same gear "
        "sequences simulated with each, fuel and savings against the assessment's model.")
    measurements: dict[str, dict[str, dict[str, MeasuredStats]]] | None = Field(
        None, description="Statistics of the measured tests: [start][phase][schedule].")
    measurements_cycle: str | None = Field(None, description="Cycle whose phase distances turn measured fuel into "
                                                             "g CO2/km and that the validation compares with.")
    validation: dict | None = Field(None, description="Simulated against measured fuel: per-schedule errors, the "
                                                      "trendline measured = a·simulated + b, corrected predictions.")
    uncertainty: UncertaintySummary | None = Field(None, description="What the intervals on modelled results "
                                                                     "cover and how they were computed.")
    driver_response: DriverResponseResult | None = Field(None, description="What simulated real drivers get from "
                                                                         "the indicator's advice.")
    plugins: list[PluginUse] = Field(description="Plugins that supplied what this assessment used.")
    environment: dict[str, str] = Field(description="Versions of Python and the main dependencies.")
    validity: ValiditySummary | None = Field(None, description="The model's validity domain and the largest share "
                                                               "of fuel computed outside it.")
    warnings: list[ResultWarning] = Field(default_factory=list, description="Caveats found by the checks, in the "
                                                                            "order found; also on the report's "
                                                                            "cover.")
    verdict: Verdict | None = Field(None, description="The verdict and its caveats (the report's verdict page).")
