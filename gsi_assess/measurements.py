"""The dossier's measured Type 1 tests: efficacy statistics, CO2 and model validation.

The ``measurements`` section holds repeated chassis-dynamometer tests, each
with the fuel used per NEDC part (or the bag results it is derived from by
carbon balance), and/or published summaries (n, mean, SD) where only those
exist, as in the study's Tables 4, 5 and 7. :func:`assess_measurements` turns
it into ``results["measurements"][start][phase][schedule]``;
:func:`validate_model` compares those with the simulation (Table 6, Figure 6).

Field paths in every :class:`~gsi_assess.errors.UserError` raised here start
at the dossier root, e.g. ``measurements.tests[3].part2.fuel_g``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import ConfigDict, Field, ValidationError, model_validator

from gsi_assess import stats
from gsi_assess.errors import UserError
from gsi_assess.params import Date, ParamsModel

SECTION = "measurements"
"""Name of the dossier section; the root of every field path reported from here."""

START_CONDITIONS: tuple[str, ...] = ("hot", "cold")
TEST_PHASES: tuple[str, ...] = ("part1", "part2")
PHASES: tuple[str, ...] = ("part1", "part2", "total")
POWER_TARGET = 0.8
"""Power [-] at which :func:`assess_measurements` plans the number of repeats."""

Start = Literal["hot", "cold"]
SummaryPhase = Literal["part1", "part2", "total"]


# --------------------------------------------------------------------------------------
# Dossier models
# --------------------------------------------------------------------------------------


class PhaseResult(ParamsModel):
    """One NEDC part of one test: the fuel used, or the bag results to derive it from."""

    model_config = ConfigDict(extra="forbid")

    fuel_g: float | None = Field(
        None, gt=0, description="Fuel used over this part [g], e.g. from a gravimetric or "
                                "carbon-balance result. Give this or the four bag fields.")
    co2_g_km: float | None = Field(None, gt=0, description="Bag CO2 emission over this part [g/km].")
    co_g_km: float | None = Field(None, ge=0, description="Bag CO emission over this part [g/km].")
    hc_g_km: float | None = Field(None, ge=0, description="Bag total hydrocarbon emission over this part [g/km].")
    distance_km: float | None = Field(None, gt=0, description="Distance actually driven over this part [km].")

    @model_validator(mode="after")
    def _fuel_or_complete_bag(self) -> "PhaseResult":
        bag = {"co2_g_km": self.co2_g_km, "co_g_km": self.co_g_km,
               "hc_g_km": self.hc_g_km, "distance_km": self.distance_km}
        given = [name for name, value in bag.items() if value is not None]
        if self.fuel_g is not None and given:
            raise ValueError(f"give either fuel_g or the bag results, not both (also given: {', '.join(given)})")
        if self.fuel_g is None and len(given) < len(bag):
            missing = [name for name in bag if name not in given]
            raise ValueError(f"give fuel_g or all of co2_g_km, co_g_km, hc_g_km, distance_km "
                             f"(missing: {', '.join(missing)})")
        return self

    @property
    def has_bag(self) -> bool:
        """True when the fuel is to be derived from bag results."""
        return self.fuel_g is None


class MeasuredTest(ParamsModel):
    """One Type 1 test on the chassis dynamometer with one shift schedule."""

    model_config = ConfigDict(extra="forbid")

    schedule: str = Field(min_length=1, description="Name of the shift schedule driven, as in the dossier (text).")
    start: Start = Field(description="Engine start condition: 'hot' (warmed-up engine) or 'cold' "
                                     "(Type 1 cold start) (text).")
    test_id: str = Field(min_length=1, description="Identifier of the test, unique in the dossier (text).")
    date: Date | None = Field(None, description="Date the test was run (ISO date, YYYY-MM-DD).")
    part1: PhaseResult = Field(description="NEDC Part 1 (urban): fuel [g] or bag results [g/km, km].")
    part2: PhaseResult = Field(description="NEDC Part 2 (extra-urban): fuel [g] or bag results [g/km, km].")


class PublishedSummary(ParamsModel):
    """A group of tests known only by its published statistics."""

    model_config = ConfigDict(extra="forbid")

    schedule: str = Field(min_length=1, description="Name of the shift schedule, as in the dossier (text).")
    start: Start = Field(description="Engine start condition: 'hot' or 'cold' (text).")
    phase: SummaryPhase = Field(description="NEDC part summarised: 'part1', 'part2' or 'total' (text).")
    n: int = Field(ge=2, description="Number of repeats [-]; at least 2, since an SD needs two tests.")
    mean_fuel_g: float = Field(gt=0, description="Mean fuel used over the phase [g].")
    sd_fuel_g: float = Field(ge=0, description="Sample standard deviation (n - 1) of the fuel used [g].")
    source: str | None = Field(None, description="Where the figures come from, e.g. 'study Table 4' (text).")


class MeasurementsSection(ParamsModel):
    """The dossier's ``measurements`` section."""

    model_config = ConfigDict(extra="forbid")

    fuel_from_bags: stats.BagMethod = Field(
        "r101", description="How fuel [g] is derived from bag results: 'r101' (the regulation's formula for "
                            "diesel or petrol, using the fuel density [kg/l]) or 'carbon_mass_balance' (the "
                            "fuel's carbon mass fraction [-]) (text).")
    tests: list[MeasuredTest] = Field(default_factory=list, description="Individual tests (no unit).")
    summaries: list[PublishedSummary] = Field(default_factory=list, description="Published summaries (no unit).")


def parse_measurements(data: Any) -> MeasurementsSection:
    """Validate raw dossier data for the section; UserError naming the first bad field."""
    if isinstance(data, MeasurementsSection):
        return data
    try:
        return MeasurementsSection.model_validate(data)
    except ValidationError as exc:
        raise _user_error_from_validation(exc) from None


def _user_error_from_validation(exc: ValidationError) -> UserError:
    errors = exc.errors()
    first = errors[0]
    message = first["msg"].removeprefix("Value error, ")
    hints = {"missing": "add the missing field", "extra_forbidden": "remove it or check its spelling",
             "model_type": f"{SECTION} is a mapping with a 'tests' and/or a 'summaries' list"}
    hint = hints.get(first["type"])
    if len(errors) > 1:
        more = f"{len(errors) - 1} more problem(s) in the {SECTION} section"
        hint = f"{hint}; {more}" if hint else more
    return UserError(message, field=_field_path(first["loc"]), hint=hint)


def _field_path(loc: Iterable[str | int]) -> str:
    path = SECTION
    for part in loc:
        path += f"[{part}]" if isinstance(part, int) else f".{part}"
    return path


def _test_path(index: int) -> str:
    return f"{SECTION}.tests[{index}]"


def _summary_path(index: int) -> str:
    return f"{SECTION}.summaries[{index}]"


# --------------------------------------------------------------------------------------
# Repeats grouped by (start, phase, schedule)
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _PhaseValue:
    """Fuel [g] of one repeat over one phase, and its bag CO2 [g/km] and distance [km] if measured."""

    fuel_g: float
    co2_g_km: float | None
    distance_km: float | None


@dataclass
class _Group:
    """All repeats of one schedule for one start condition and phase."""

    field: str
    """Path of the first dossier entry of the group, for error messages."""
    summary: stats.SampleSummary
    bag_co2_g_km: list[float] | None
    """Per-repeat bag CO2 [g/km]; None when any repeat (or a summary) has no bag."""


GroupKey = tuple[str, str, str]  # (start, phase, schedule)


def _phase_value(phase: PhaseResult, fuel: stats.FuelProperties, method: stats.BagMethod,
                 field: str) -> _PhaseValue:
    if not phase.has_bag:
        return _PhaseValue(fuel_g=float(phase.fuel_g), co2_g_km=None, distance_km=None)
    try:
        fuel_g = stats.fuel_mass_g_from_bag(phase.co2_g_km, phase.co_g_km, phase.hc_g_km,
                                            phase.distance_km, fuel, method=method)
    except ValueError as exc:
        raise UserError(str(exc), field=field,
                        hint=f"set {SECTION}.fuel_from_bags: carbon_mass_balance, or give fuel_g") from None
    return _PhaseValue(fuel_g=fuel_g, co2_g_km=float(phase.co2_g_km), distance_km=float(phase.distance_km))


def _total_value(part1: _PhaseValue, part2: _PhaseValue) -> _PhaseValue:
    fuel_g = part1.fuel_g + part2.fuel_g
    if part1.co2_g_km is None or part2.co2_g_km is None:
        return _PhaseValue(fuel_g=fuel_g, co2_g_km=None, distance_km=None)
    distance = part1.distance_km + part2.distance_km
    # g/km of the whole cycle: the parts' CO2 masses add, so weight by distance
    co2 = (part1.co2_g_km * part1.distance_km + part2.co2_g_km * part2.distance_km) / distance
    return _PhaseValue(fuel_g=fuel_g, co2_g_km=co2, distance_km=distance)


def _groups_from_tests(section: MeasurementsSection, fuel: stats.FuelProperties) -> dict[GroupKey, _Group]:
    repeats: dict[GroupKey, list[_PhaseValue]] = {}
    first_entry: dict[GroupKey, int] = {}
    for index, test in enumerate(section.tests):
        values = {name: _phase_value(getattr(test, name), fuel, section.fuel_from_bags,
                                     f"{_test_path(index)}.{name}")
                  for name in TEST_PHASES}
        values["total"] = _total_value(values["part1"], values["part2"])
        for phase, value in values.items():
            key = (test.start, phase, test.schedule)
            repeats.setdefault(key, []).append(value)
            first_entry.setdefault(key, index)
    return {key: _group_of_repeats(values, first_entry[key], key) for key, values in repeats.items()}


def _group_of_repeats(values: list[_PhaseValue], first_index: int, key: GroupKey) -> _Group:
    start, _phase, schedule = key
    if len(values) < 2:
        raise UserError(
            f"schedule {schedule!r} has only one {start}-start test; a t-test needs at least 2 repeats per schedule",
            field=_test_path(first_index),
            hint=f"add at least one more {start}-start test of {schedule!r}, or remove this one")
    bag = [v.co2_g_km for v in values]
    return _Group(
        field=_test_path(first_index),
        summary=stats.summarize([v.fuel_g for v in values]),
        bag_co2_g_km=None if any(c is None for c in bag) else bag,
    )


def _add_summaries(groups: dict[GroupKey, _Group], section: MeasurementsSection) -> None:
    from_summaries: dict[GroupKey, int] = {}
    for index, entry in enumerate(section.summaries):
        key = (entry.start, entry.phase, entry.schedule)
        if key in from_summaries:
            raise UserError(
                f"a second summary of schedule {entry.schedule!r}, {entry.start} start, {entry.phase}",
                field=_summary_path(index), hint=f"it repeats {_summary_path(from_summaries[key])}; keep one")
        if key in groups:
            raise UserError(
                f"schedule {entry.schedule!r}, {entry.start} start, {entry.phase} is given both as individual "
                "tests and as a summary", field=_summary_path(index),
                hint=f"keep either the tests (first: {groups[key].field}) or the summary")
        from_summaries[key] = index
        groups[key] = _Group(field=_summary_path(index),
                             summary=stats.from_published(entry.n, entry.mean_fuel_g, entry.sd_fuel_g),
                             bag_co2_g_km=None)


# --------------------------------------------------------------------------------------
# Cross-entry checks
# --------------------------------------------------------------------------------------


def _check_baseline_known(baseline: str, schedule_names: list[str]) -> None:
    if baseline not in schedule_names:
        raise UserError(f"the baseline schedule {baseline!r} is not one of the dossier's schedules",
                        field=SECTION, hint=f"schedules are: {', '.join(schedule_names)}")


def _check_schedules_known(section: MeasurementsSection, schedule_names: list[str]) -> None:
    entries = [(_test_path(i), t.schedule) for i, t in enumerate(section.tests)]
    entries += [(_summary_path(i), s.schedule) for i, s in enumerate(section.summaries)]
    for path, name in entries:
        if name not in schedule_names:
            raise UserError(f"schedule {name!r} is not defined in the dossier", field=f"{path}.schedule",
                            hint=f"use one of: {', '.join(schedule_names)}")


def _check_unique_test_ids(section: MeasurementsSection) -> None:
    seen: dict[str, int] = {}
    for index, test in enumerate(section.tests):
        if test.test_id in seen:
            raise UserError(f"test id {test.test_id!r} is used twice", field=f"{_test_path(index)}.test_id",
                            hint=f"it is also the id of {_test_path(seen[test.test_id])}; ids must be unique")
        seen[test.test_id] = index


def _check_not_empty(section: MeasurementsSection) -> None:
    if not section.tests and not section.summaries:
        raise UserError("the measurements section has neither tests nor summaries", field=SECTION,
                        hint="add tests or summaries, or remove the section")


def _check_baseline_measured(groups: dict[GroupKey, _Group], baseline: str) -> None:
    for start, phase, schedule in groups:
        if (start, phase, baseline) not in groups:
            raise UserError(
                f"schedule {schedule!r} has {start}-start {phase} measurements but the baseline {baseline!r} "
                "has none to compare them with", field=groups[(start, phase, schedule)].field,
                hint=f"add {start}-start tests or a {phase} summary of {baseline!r}, or remove this entry")


# --------------------------------------------------------------------------------------
# Statistics per start, phase and schedule
# --------------------------------------------------------------------------------------


def _phase_distance(phase: str, phase_distance_km: Mapping[str, float]) -> float:
    if phase in phase_distance_km:
        return float(phase_distance_km[phase])
    return float(phase_distance_km["part1"]) + float(phase_distance_km["part2"])


def _check_phase_distances(phase_distance_km: Mapping[str, float]) -> None:
    for phase in TEST_PHASES:
        value = phase_distance_km.get(phase)
        if value is None or not value > 0:
            raise ValueError(f"phase_distance_km needs a positive {phase!r} distance [km], got {value!r}")


def _co2_by_schedule(groups: Mapping[str, _Group], phase: str, fuel: stats.FuelProperties,
                     phase_distance_km: Mapping[str, float]) -> tuple[dict[str, float], str]:
    """CO2 [g/km] per schedule of one (start, phase), and where it came from.

    Measured bag CO2 is used only when every repeat of every schedule has it,
    so that a CO2 saving never compares a bag value with a fuel-derived one.
    """
    if all(group.bag_co2_g_km is not None for group in groups.values()):
        return {name: math.fsum(g.bag_co2_g_km) / len(g.bag_co2_g_km) for name, g in groups.items()}, "bag"
    distance = _phase_distance(phase, phase_distance_km)
    return ({name: stats.co2_g_km_from_fuel(g.summary.mean_g, distance, fuel.carbon_mass_fraction)
             for name, g in groups.items()}, "fuel")


def _summary_entry(summary: stats.SampleSummary) -> dict[str, Any]:
    return {"n": summary.n, "mean_g": summary.mean_g, "sd_g": summary.sd_g,
            "cv_pct": summary.cv_pct, "sem_g": summary.sem_g}


def _baseline_entry(summary: stats.SampleSummary, co2_g_km: float, co2_source: str) -> dict[str, Any]:
    return {**_summary_entry(summary), "saving_pct": 0.0, "saving_ci_pct": None, "p_value": None,
            "significant": False, "test": None, "repeats_for_80pct_power": None,
            "co2_g_km": co2_g_km, "co2_saving_g_km": 0.0, "co2_saving_pct": 0.0, "co2_source": co2_source}


def _candidate_entry(baseline: stats.SampleSummary, candidate: stats.SampleSummary, *,
                     co2_baseline_g_km: float, co2_g_km: float, co2_source: str,
                     confidence: float, welch: bool) -> dict[str, Any]:
    comparison = stats.compare(baseline, candidate, confidence=confidence, welch=welch)
    co2_saving = co2_baseline_g_km - co2_g_km
    return {
        **_summary_entry(candidate),
        "saving_pct": comparison.saving.saving_pct,
        "saving_ci_pct": [comparison.saving.ci_low_pct, comparison.saving.ci_high_pct],
        "p_value": comparison.t_test.p_value,
        "significant": comparison.significant,
        "test": comparison.t_test.test,
        "repeats_for_80pct_power": stats.repeats_for_power(
            comparison.t_test.difference_g, stats.pooled_sd_g(baseline, candidate),
            power=POWER_TARGET, confidence=confidence),
        "co2_g_km": co2_g_km,
        "co2_saving_g_km": co2_saving,
        "co2_saving_pct": 100.0 * co2_saving / co2_baseline_g_km,
        "co2_source": co2_source,
    }


def _phase_results(groups: Mapping[str, _Group], phase: str, *, baseline: str, fuel: stats.FuelProperties,
                   phase_distance_km: Mapping[str, float], confidence: float,
                   welch: bool) -> dict[str, dict[str, Any]]:
    co2, co2_source = _co2_by_schedule(groups, phase, fuel, phase_distance_km)
    base = groups[baseline].summary
    results: dict[str, dict[str, Any]] = {}
    for name, group in groups.items():
        if name == baseline:
            results[name] = _baseline_entry(base, co2[name], co2_source)
        else:
            results[name] = _candidate_entry(base, group.summary, co2_baseline_g_km=co2[baseline],
                                             co2_g_km=co2[name], co2_source=co2_source,
                                             confidence=confidence, welch=welch)
    return results


def check_measurements(section: MeasurementsSection, *, fuel: stats.FuelProperties, baseline: str,
                       schedule_names: list[str]) -> None:
    """Every check of :func:`assess_measurements` that needs no simulated result: entries name known
    schedules, test ids are unique, each measured (start, phase) has the baseline measured too.

    :raises UserError: naming the entry's field path.
    """
    _checked_groups(section, fuel=fuel, baseline=baseline, schedule_names=schedule_names)


def _checked_groups(section: MeasurementsSection, *, fuel: stats.FuelProperties, baseline: str,
                    schedule_names: list[str]) -> dict[GroupKey, _Group]:
    _check_not_empty(section)
    _check_baseline_known(baseline, schedule_names)
    _check_schedules_known(section, schedule_names)
    _check_unique_test_ids(section)
    groups = _groups_from_tests(section, fuel)
    _add_summaries(groups, section)
    _check_baseline_measured(groups, baseline)
    return groups


def assess_measurements(section: MeasurementsSection | Mapping[str, Any], *, fuel: stats.FuelProperties,
                        baseline: str, schedule_names: list[str], phase_distance_km: dict[str, float],
                        confidence: float = 0.95, welch: bool = False) -> dict:
    """Efficacy statistics of the measured tests: ``results["measurements"]``.

    :param section: the dossier's ``measurements`` section, validated or raw.
    :param fuel: the vehicle's fuel (kind, density [kg/l], carbon mass fraction [-]).
    :param baseline: name of the baseline schedule (e.g. the regulation's STD).
    :param schedule_names: all schedule names defined in the dossier, in report order.
    :param phase_distance_km: nominal cycle distance of ``part1`` and ``part2``
        (and optionally ``total``) [km], used for CO2 derived from fuel.
    :param confidence: the dossier's confidence level [-] for significance and CIs.
    :param welch: use Welch's t-test instead of Student's pooled-variance test.
    :returns: ``{start: {phase: {schedule: entry}}}`` for the start conditions
        and phases measured, schedules in ``schedule_names`` order. Each entry has
        ``n``, ``mean_g``, ``sd_g``, ``cv_pct``, ``sem_g``, ``saving_pct``,
        ``saving_ci_pct`` ([low, high] %), ``p_value``, ``significant``, ``test``,
        ``repeats_for_80pct_power``, ``co2_g_km``, ``co2_saving_g_km``,
        ``co2_saving_pct`` and ``co2_source`` ("bag" when every repeat of the
        (start, phase) has bag CO2, else "fuel": derived from the mean fuel with
        the fuel's carbon mass fraction). The baseline has ``saving_pct`` 0 and
        ``p_value``, ``saving_ci_pct``, ``test`` and ``repeats_for_80pct_power`` null.
    :raises UserError: for bad entries, naming the entry's field path.
    """
    section = parse_measurements(section)
    _check_phase_distances(phase_distance_km)
    groups = _checked_groups(section, fuel=fuel, baseline=baseline, schedule_names=schedule_names)

    results: dict[str, dict[str, dict[str, dict[str, Any]]]] = {}
    for start in START_CONDITIONS:
        for phase in PHASES:
            in_phase = {name: groups[(start, phase, name)] for name in schedule_names
                        if (start, phase, name) in groups}
            if in_phase:
                results.setdefault(start, {})[phase] = _phase_results(
                    in_phase, phase, baseline=baseline, fuel=fuel, phase_distance_km=phase_distance_km,
                    confidence=confidence, welch=welch)
    return results


# --------------------------------------------------------------------------------------
# Model validation against the measurements
# --------------------------------------------------------------------------------------


def _infer_baseline(measured: Mapping[str, Any], starts: list[str]) -> str | None:
    """The schedule :func:`assess_measurements` marked as baseline (no test run against it)."""
    names = {name for start in starts for phase in measured.get(start, {}).values()
             for name, entry in phase.items() if entry.get("test") is None}
    if len(names) > 1:
        raise ValueError(f"several schedules look like the baseline: {sorted(names)}; pass baseline=")
    return next(iter(names), None)


def _phase_errors(simulated: Mapping[str, float], measured_start: Mapping[str, Any],
                  schedule: str) -> dict[str, dict[str, float]]:
    errors: dict[str, dict[str, float]] = {}
    for phase in PHASES:
        entry = measured_start.get(phase, {}).get(schedule)
        if entry is None or phase not in simulated:
            continue
        simulated_g = float(simulated[phase])
        errors[phase] = {"simulated_g": simulated_g, "measured_g": float(entry["mean_g"]),
                         "error_pct": stats.error_pct(simulated_g, float(entry["mean_g"])),
                         "measured_sem_g": float(entry["sem_g"])}
    return errors


def _trendline_dict(trendline: stats.Trendline | None) -> dict[str, Any] | None:
    if trendline is None:
        return None
    return {"a": trendline.a, "b": trendline.b, "r2": trendline.r2,
            "n_points": trendline.n_points, "phase": "total"}


def _fit_if_possible(points: list[tuple[float, float]]) -> stats.Trendline | None:
    if len(points) < 2 or len({x for x, _ in points}) < 2:
        return None
    return stats.fit_trendline([x for x, _ in points], [y for _, y in points])


def _corrected_predictions(simulated_fuel_g: Mapping[str, Mapping[str, float]], measured_names: set[str],
                           trendline: stats.Trendline | None,
                           baseline_measured_g: float | None) -> dict[str, dict[str, Any]]:
    if trendline is None:
        return {}
    predictions: dict[str, dict[str, Any]] = {}
    for name, simulated in simulated_fuel_g.items():
        if name in measured_names or "total" not in simulated:
            continue
        predicted = stats.corrected_prediction_g(trendline, float(simulated["total"]))
        predictions[name] = {
            "simulated_g": float(simulated["total"]), "predicted_g": predicted,
            "saving_pct": None if baseline_measured_g is None else stats.saving_pct(baseline_measured_g, predicted),
        }
    return predictions


def validate_model(simulated_fuel_g: dict[str, dict[str, float]], measured: dict, *,
                   hot_start_only: bool = True, baseline: str | None = None) -> dict:
    """Simulated against measured fuel, the Figure 6 trendline and corrected predictions.

    :param simulated_fuel_g: ``{schedule: {"part1": g, "part2": g, "total": g}}``
        from the (warm-engine) simulation; missing phases are skipped.
    :param measured: the output of :func:`assess_measurements`.
    :param hot_start_only: compare with hot-start tests only (default), since
        the model simulates a warm engine; False adds cold-start points too.
    :param baseline: the baseline schedule for the predictions' saving;
        by default the schedule :func:`assess_measurements` marked as baseline.
    :returns: ``{"starts": [...], "errors": {start: {schedule: {phase:
        {simulated_g, measured_g, error_pct, measured_sem_g}}}}, "trendline":
        {a, b, r2, n_points, phase} | None, "corrected_predictions": {schedule:
        {simulated_g, predicted_g, saving_pct}}}``. The trendline
        measured = a·simulated + b is fitted to the totals of every (start,
        schedule) with both values; it is None with fewer than two distinct
        points. Schedules simulated but not measured get the corrected
        prediction a·simulated + b and its saving [%] against the baseline's
        *measured* mean (first start used), as the study did for OPT.
    """
    starts = [s for s in (("hot",) if hot_start_only else START_CONDITIONS) if s in measured]
    baseline = baseline if baseline is not None else _infer_baseline(measured, starts)
    errors: dict[str, dict[str, dict[str, dict[str, float]]]] = {}
    points: list[tuple[float, float]] = []
    measured_names: set[str] = set()
    for start in starts:
        for name, simulated in simulated_fuel_g.items():
            by_phase = _phase_errors(simulated, measured[start], name)
            if by_phase:
                errors.setdefault(start, {})[name] = by_phase
            if "total" in by_phase:
                points.append((by_phase["total"]["simulated_g"], by_phase["total"]["measured_g"]))
        measured_names |= set(measured[start].get("total", {}))
    trendline = _fit_if_possible(points)
    baseline_g = next((float(measured[s]["total"][baseline]["mean_g"]) for s in starts
                       if baseline in measured[s].get("total", {})), None)
    return {"starts": starts, "errors": errors, "trendline": _trendline_dict(trendline),
            "corrected_predictions": _corrected_predictions(simulated_fuel_g, measured_names, trendline, baseline_g)}
