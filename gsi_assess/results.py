"""The typed results of an assessment: the public output contract (``results.json``).

Format ``gsi-assess-results`` version 1. Field names are stable; every
quantity carries its unit in its name or description. Values are computed by
the pipeline from the dossier; nothing here is a default result.
"""

from __future__ import annotations

from typing import Annotated, Union

from pydantic import BaseModel, ConfigDict, Field

from .search.gsi_search import GsiSearchResult
from .search.outcome import DpBoundResult, GeneticSearchResult, GridSearchResult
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


class PhaseInfo(Out):
    name: str
    label: str
    kind: str
    start_s: float
    end_s: float
    distance_km: float = Field(description="Distance of the phase [km].")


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


SearchResult = Annotated[Union[GridSearchResult, GeneticSearchResult, DpBoundResult, GsiSearchResult],
                         Field(discriminator="strategy")]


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
    kind: str
    name: str
    plugin: str
    distribution: str
    version: str


class InputFile(Out):
    role: str = Field(description="What the file is, e.g. 'dossier' or 'model.file'.")
    path: str = Field(description="Path as given (relative to the dossier where it was relative).")
    sha256: str


class AssessmentResult(Out):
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
    search: list[SearchResult] = Field(default_factory=list, description="Results of the dossier's searches, "
                                                                         "in order.")
    measurements: dict[str, dict[str, dict[str, MeasuredStats]]] | None = Field(
        None, description="Statistics of the measured tests: [start][phase][schedule].")
    measurements_cycle: str | None = Field(None, description="Cycle whose phase distances turn measured fuel into "
                                                             "g CO2/km and that the validation compares with.")
    validation: dict | None = Field(None, description="Simulated against measured fuel: per-schedule errors, the "
                                                      "trendline measured = a·simulated + b, corrected predictions.")
    uncertainty: UncertaintySummary | None = Field(None, description="What the intervals on modelled results "
                                                                     "cover and how they were computed.")
    plugins: list[PluginUse] = Field(description="Plugins that supplied what this assessment used.")
    environment: dict[str, str] = Field(description="Versions of Python and the main dependencies.")
