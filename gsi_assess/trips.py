"""A user's recorded trip as a drive cycle.

:func:`load_trip` reads a CSV with a time column [s] and a speed column (km/h,
m/s or mph), optionally a road grade column [%] and a ``phase`` column, at any
sampling rate, checks it, and returns a :class:`~gsi_assess.cycle.DriveCycle`
resampled to a uniform rate (10 Hz unless told) together with the list of
repairs it applied.

Nothing is changed silently. Each fault below is either refused with a
:class:`~gsi_assess.errors.UserError` naming the file, line and column, or
repaired and the repair listed (``repairs="strict"`` refuses every repair):

==============================  ==============================================================
fault                           what happens
==============================  ==============================================================
missing column, bad header      refused, listing the columns found
non-numeric cell, inf           refused (decimal commas get a hint)
time missing (empty/NaN)        refused
time going backwards            refused ("sort the rows or split the file")
duplicated time                 identical rows: the copies are dropped (repair);
                                conflicting rows: refused
speed missing (empty/NaN)       the rows are dropped and the hole bridged like a gap
                                (repair); refused when longer than ``max_gap_s``
gap in the time column          bridged by the resampling interpolation when at most
                                ``max_gap_s`` long (repair), refused when longer
negative speed                  down to ``-negative_tolerance_kmh``: set to 0 (GPS noise,
                                repair); below: refused
speed in the wrong unit         refused with a hint naming the unit the data fit (column
                                names such as ``speed_m_s`` are checked against
                                ``speed_unit`` too); ``check_unit=False`` skips the check.
                                m/s for km/h (a factor 3.6) shows in the speeds; mph for
                                km/h (1.6) fits ordinary driving either way and is caught
                                only by the column name or when it gives impossible values
isolated speed spikes           replaced by interpolation between their neighbours (repair)
impossible acceleration         refused when ``|a| > max_accel_m_s2`` over any 0.5-s span
grade beyond ±30 %              refused ("grade is in percent")
vehicle never moves             refused
==============================  ==============================================================

Resampling (not a repair: it is what loading a trip means, recorded in the
cycle's ``metadata["trip"]["notes"]``): the time axis is shifted so the first
sample is t = 0; speed is interpolated onto ``k / hz`` for every k up to the
last whole sample (a final fraction of one sample interval is dropped); grade
[%] is taken at the middle of each interval (linear between the recorded
samples), so that interval's grade force does not depend on the rate; phase
boundaries are rounded to the nearest new sample.

Speed interpolation: ``pchip`` (default), a shape-preserving piecewise cubic
(Fritsch–Carlson; scipy's ``PchipInterpolator``): it passes through every
recorded sample, never leaves the range of two neighbouring samples (so never
below 0 km/h) and has continuous acceleration, as a real car's speed does.
``linear`` joins the samples with straight lines, which makes acceleration jump
at every recorded sample. On the example trip (examples/trips, recorded at
1 Hz and at 10 Hz, both simulated at 10 Hz with the Berlingo) the 1-Hz fuel is
0.4 % below the 10-Hz fuel with ``linear`` on a level road (the straight lines
hide what the within-second changes of acceleration cost) and within 0.1 % with
``pchip``. Data already at the target rate are used sample for sample either way.
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from .cycle import DriveCycle, Phase
from .csvtable import CsvSyntaxError, CsvTable, read_table
from .cycle_data import PHASE_KINDS
from . import limits as _limits
from .errors import UserError, excerpt, excerpt_list
from .inputfiles import read_bytes
from .units import KMH_PER_M_S, M_PER_KM

DEFAULT_HZ = 10.0
"""Rate [Hz] a trip is resampled to unless ``hz`` is given (the study simulates at 10 Hz)."""

SPEED_UNITS = {"km/h": 1.0, "m/s": KMH_PER_M_S, "mph": 1.609344}
"""Accepted ``speed_unit`` values → km/h per unit (1 mile = 1.609344 km exactly)."""

DEFAULT_SPEED_COLUMNS = {"km/h": "speed_kmh", "m/s": "speed_m_s", "mph": "speed_mph"}
"""Column looked for when ``speed_column`` is not given (then ``speed``)."""

MAX_GAP_S = 5.0
"""Default longest hole [s] in the recording that is bridged by interpolation."""

MAX_ACCEL_M_S2 = 6.0
"""Default largest |acceleration| [m/s²] accepted (well beyond normal driving, about 0.6 g)."""

ACCEL_SPAN_S = 0.5
"""Accelerations are checked over spans of at least this [s], so that a fast logger's speed
resolution (e.g. 1 km/h steps at 50 Hz) is not mistaken for an impossible acceleration."""

NEGATIVE_TOLERANCE_KMH = 1.0
"""Default: negative speeds down to −this [km/h] are GPS noise and set to 0."""

MAX_GRADE_PCT = 30.0
"""Steeper grades [%] are refused."""

GAP_FACTOR = 1.5
"""An interval longer than this many times the median interval is a gap (missing samples)."""

# Unit plausibility (see _unit_problem): a trip whose speeds, read in the declared unit, are
# beyond any car, or far too slow and gentle for its length, is refused with a hint.
_MAX_CAR_SPEED_KMH = 250.0
_MAX_P99_ACCEL_M_S2 = 4.0
_SLOW_CHECK_MIN_DURATION_S = 300.0
_SLOW_MAX_SPEED_KMH = 45.0
_SLOW_P99_ACCEL_M_S2 = 0.75

_MISSING = ("", "nan", "na", "n/a", "null", "none")
_UNIT_IN_NAME = (
    (re.compile(r"km_?/?h|kmh|kph", re.IGNORECASE), "km/h"),
    (re.compile(r"mph", re.IGNORECASE), "mph"),
    (re.compile(r"m_?/_?s\b|m_s\b|mps\b|\(m/s\)", re.IGNORECASE), "m/s"),
)


@dataclass(frozen=True)
class _Table:
    """The CSV as read by the shared reader, with its header and the file's digest."""

    header: list[str]
    header_line: int
    csv: CsvTable
    sha256: str


@dataclass(frozen=True)
class _Columns:
    """Column names used, for messages."""

    time: str
    speed: str
    grade: str | None
    phase: str | None


@dataclass(frozen=True)
class _Samples:
    """The recorded samples as they are cleaned: one entry per kept row."""

    time: np.ndarray
    """[s], as recorded."""
    speed_kmh: np.ndarray
    """[km/h], converted from the declared unit; NaN where missing."""
    lines: np.ndarray
    """File line of each sample."""
    grade: np.ndarray | None
    """[%]; NaN where missing."""
    phase: np.ndarray | None
    """Phase label of each sample."""

    def select(self, keep) -> "_Samples":
        """The samples picked by ``keep`` (a mask, index array or slice)."""
        return _Samples(self.time[keep], self.speed_kmh[keep], self.lines[keep],
                        None if self.grade is None else self.grade[keep],
                        None if self.phase is None else self.phase[keep])

    def with_speed(self, speed_kmh: np.ndarray) -> "_Samples":
        return _Samples(self.time, speed_kmh, self.lines, self.grade, self.phase)


class _Repairs:
    """Collects repairs; in strict mode the first one is raised as a UserError instead."""

    def __init__(self, path: Path, strict: bool) -> None:
        self.path = path
        self.strict = strict
        self.applied: list[str] = []

    def add(self, message: str, *, line: int | None = None, field: str | None = None) -> None:
        if self.strict:
            raise UserError(f"the trace needs a repair, and repairs='strict' refuses it: {message}", file=self.path,
                            line=line, field=field,
                            hint="fix the file, or load it with repairs='report' to apply and list the repair")
        self.applied.append(f"{self.path.name}: {message}")


def _lines_text(lines) -> str:
    """'line 7', 'lines 7-9' or 'lines 7, 12, 30 and 4 more'."""
    lines = sorted(set(int(x) for x in lines))
    if len(lines) == 1:
        return f"line {lines[0]}"
    if lines == list(range(lines[0], lines[-1] + 1)):
        return f"lines {lines[0]}-{lines[-1]}"
    shown = ", ".join(str(x) for x in lines[:5])
    return f"lines {shown}" + (f" and {len(lines) - 5} more" if len(lines) > 5 else "")


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index pairs of the runs of True in ``mask``."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist()))


def _unit_of_name(column: str) -> str | None:
    """The speed unit a column name states (``speed_m_s`` → m/s), if any."""
    for pattern, unit in _UNIT_IN_NAME:
        if pattern.search(column):
            return unit
    return None


# ---- reading ---------------------------------------------------------------------------------
def _read_table(path: Path, delimiter: str | None) -> _Table:
    data = read_bytes(path, what="trip file", kind="data")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise UserError(f"trip file is not UTF-8 text ({exc.reason} at byte {exc.start})", file=path,
                        hint="save it as UTF-8 CSV") from None
    try:
        table = read_table(text, delimiter=delimiter)
    except CsvSyntaxError as exc:
        raise UserError(f"not readable as CSV: {exc.reason}", file=path, line=exc.line,
                        hint="one sample per line, cells separated by commas") from None
    if table.header_line is None:
        raise UserError("trip file has no header and no data", file=path,
                        hint="expected a CSV header such as time_s,speed_kmh and one row per sample")
    header = table.header
    if len(set(header)) != len(header):
        twice = next(name for name in header if header.count(name) > 1)
        raise UserError(f"column {excerpt(twice)} appears twice in the header", file=path, line=table.header_line)
    return _Table(header=header, header_line=table.header_line, csv=table, sha256=hashlib.sha256(data).hexdigest())


def _column_index(table: _Table, name: str, what: str, parameter: str, path: Path) -> int:
    try:
        return table.header.index(name)
    except ValueError:
        raise UserError(f"no {what} column {excerpt(name)}", file=path, line=table.header_line, field=name,
                        hint=f"columns found: {excerpt_list(table.header)}; name the right one with "
                             f"{parameter}=...") from None


def _speed_column(table: _Table, speed_column: str | None, speed_unit: str, path: Path) -> str:
    """The speed column: the one named, else the default for the unit; its name must not state another unit."""
    if speed_column is None:
        candidates = [DEFAULT_SPEED_COLUMNS[speed_unit], "speed"]
        speed_column = next((c for c in candidates if c in table.header), None)
        if speed_column is None:
            others = [c for c in table.header if _unit_of_name(c) not in (None, speed_unit)]
            hint = (f"column {excerpt(others[0])} names another unit: pass speed_unit='{_unit_of_name(others[0])}'"
                    if others else f"columns found: {excerpt_list(table.header)}; name it with speed_column=...")
            raise UserError(f"no speed column (looked for {' and '.join(candidates)})", file=path,
                            line=table.header_line, hint=hint)
    named_unit = _unit_of_name(speed_column)
    if named_unit is not None and named_unit != speed_unit:
        raise UserError(f"column {excerpt(speed_column)} is named for {named_unit} but speed_unit is {speed_unit!r}",
                        file=path, line=table.header_line, field=speed_column,
                        hint=f"pass speed_unit='{named_unit}' if the values are in {named_unit}, "
                             f"otherwise rename the column")
    return speed_column


def _not_a_number(text: str, path: Path, line: int, field: str) -> UserError:
    hint = ("use '.' as the decimal separator" if re.fullmatch(r"[-+]?\d+,\d+", text)
            else "expected a plain number such as 12.5")
    return UserError(f"{excerpt(text)} is not a number", file=path, line=line, field=field, hint=hint)


def _parse(table: _Table, columns: _Columns, speed_factor: float, path: Path) -> _Samples:
    """Every row's numbers; a missing speed or grade is NaN, anything else unreadable is refused.

    Of several faults the first in the file is reported (within a row: its width, then time, speed,
    grade and phase), as a reader going row by row would.
    """
    t = table.csv
    index = {key: None if name is None else table.header.index(name) for key, name in vars(columns).items()}
    width = len(table.header)
    lines = t.lines
    faults: list[tuple[int, int, object]] = []  # (row, order within the row, how to report it)

    wrong = t.widths != width
    for i in np.flatnonzero(wrong).tolist():
        if t.widths[i] > width and not "".join(t.extra_cells(i)).strip():
            continue  # empty cells after the last column are harmless
        cells = int(t.widths[i])
        faults.append((i, 0, lambda i=i, cells=cells: UserError(
            f"row has {cells} cells, the header has {width}", file=path, line=int(lines[i]),
            hint="every row needs one cell per header column" + (
                "; a decimal comma splits a number in two: write decimals with '.'" if cells > width else ""))))
        break

    def numbers(key: str, order: int, allow_missing: bool) -> np.ndarray:
        j, field = index[key], getattr(columns, key)
        col = t.numbers(j, missing=_MISSING)
        if col.missing.any() and not allow_missing:
            i = int(np.flatnonzero(col.missing)[0])
            faults.append((i, order, lambda i=i: UserError(
                "value is missing", file=path, line=int(lines[i]), field=field,
                hint="every row needs a time; remove the row or fill it in")))
        if col.bad.any():
            i = int(np.flatnonzero(col.bad)[0])
            faults.append((i, order, lambda i=i: _not_a_number(t.cell(i, j), path, int(lines[i]), field)))
        infinite = np.isinf(col.values)
        if infinite.any():
            i = int(np.flatnonzero(infinite)[0])
            faults.append((i, order, lambda i=i: UserError(
                f"{excerpt(t.cell(i, j))} is not a finite number", file=path, line=int(lines[i]), field=field)))
        return np.where(col.missing, np.nan, col.values)

    time = numbers("time", 1, allow_missing=False)
    speed = numbers("speed", 2, allow_missing=True)
    grade = numbers("grade", 3, allow_missing=True) if columns.grade is not None else None
    labels = None
    if columns.phase is not None:
        labels = t.strings(index["phase"])
        empty = labels == ""
        if empty.any():
            i = int(np.flatnonzero(empty)[0])
            faults.append((i, 4, lambda i=i: UserError(
                "phase is empty", file=path, line=int(lines[i]), field=columns.phase,
                hint="give every row a phase name, or remove the column")))
    if faults:
        raise min(faults, key=lambda f: (f[0], f[1]))[2]()
    if t.rows < 2:
        raise UserError("trip has fewer than two samples", file=path)
    return _Samples(time=time, speed_kmh=speed * speed_factor, lines=np.asarray(lines), grade=grade, phase=labels)


# ---- cleaning: each step refuses or repairs (and reports) -----------------------------------------
def _drop_duplicates(s: _Samples, columns: _Columns, log: _Repairs, path: Path) -> _Samples:
    """Refuse time going backwards or repeated with other values; drop rows repeated verbatim."""
    step = np.diff(s.time)
    back = np.flatnonzero(step < 0)
    if len(back):
        k = back[0]
        raise UserError(f"time goes backwards: t = {s.time[k + 1]:g} s follows t = {s.time[k]:g} s "
                        f"(line {s.lines[k]})", file=path, line=int(s.lines[k + 1]), field=columns.time,
                        hint="sort the rows by time, or split the file where the recording restarted")
    dup = np.flatnonzero(step == 0) + 1
    if len(dup) == 0:
        return s
    for k in dup:
        same = _same(s.speed_kmh[k], s.speed_kmh[k - 1]) and (s.grade is None or _same(s.grade[k], s.grade[k - 1])) \
            and (s.phase is None or s.phase[k] == s.phase[k - 1])
        if not same:
            raise UserError(f"time {s.time[k]:g} s appears twice (lines {s.lines[k - 1]} and {s.lines[k]}) with "
                            f"different values", file=path, line=int(s.lines[k]), field=columns.time,
                            hint="remove one of the two rows, or correct the time column")
    log.add(f"{len(dup)} duplicated row(s) dropped ({_lines_text(s.lines[dup])}): same time and values as the "
            f"row before", line=int(s.lines[dup[0]]), field=columns.time)
    keep = np.ones(len(s.time), dtype=bool)
    keep[dup] = False
    return s.select(keep)


def _same(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or a == b


def _check_gaps(s: _Samples, columns: _Columns, max_gap_s: float, interpolation: str, log: _Repairs,
                path: Path) -> float:
    """The usual sampling interval [s]; holes in the time column are bridged (reported) or refused."""
    nominal_dt = float(np.median(np.diff(s.time)))
    if nominal_dt > max_gap_s:
        hint = ("is the time column in milliseconds? it must be in seconds" if nominal_dt >= 100
                else "record at 1 Hz or faster, or raise max_gap_s")
        raise UserError(f"samples are {nominal_dt:g} s apart (median), more than max_gap_s = {max_gap_s:g} s",
                        file=path, field=columns.time, hint=hint)
    step = np.diff(s.time)
    gaps = np.flatnonzero(step > GAP_FACTOR * nominal_dt + 1e-9)
    for k in gaps:
        if step[k] > max_gap_s:
            raise UserError(f"gap of {step[k]:g} s in the recording between t = {s.time[k]:g} s (line {s.lines[k]}) "
                            f"and t = {s.time[k + 1]:g} s (line {s.lines[k + 1]}), longer than max_gap_s = "
                            f"{max_gap_s:g} s", file=path, line=int(s.lines[k + 1]), field=columns.time,
                            hint="split the trip at the gap; interpolating across it would invent the driving")
    if len(gaps):
        spans = ", ".join(f"{step[k]:g} s after line {s.lines[k]}" for k in gaps[:5])
        more = f" and {len(gaps) - 5} more" if len(gaps) > 5 else ""
        log.add(f"{len(gaps)} gap(s) in the recording bridged by {interpolation} interpolation ({spans}{more}; "
                f"samples are normally {nominal_dt:g} s apart)", line=int(s.lines[gaps[0] + 1]), field=columns.time)
    return nominal_dt


def _drop_missing_speeds(s: _Samples, columns: _Columns, max_gap_s: float, interpolation: str, log: _Repairs,
                         path: Path) -> _Samples:
    """Drop rows without speed (reported) unless they leave a hole longer than ``max_gap_s``."""
    missing = np.isnan(s.speed_kmh)
    if missing.all():
        raise UserError("the speed column has no values", file=path, field=columns.speed)
    first, last = np.flatnonzero(~missing)[[0, -1]]
    if first > 0 or last < len(missing) - 1:
        ends = np.r_[0:first, last + 1:len(missing)]
        log.add(f"{len(ends)} row(s) without speed at the start or end dropped ({_lines_text(s.lines[ends])})",
                line=int(s.lines[ends[0]]), field=columns.speed)
        s, missing = s.select(slice(first, last + 1)), missing[first:last + 1]
    holes = _runs(missing)
    if not holes:
        return s
    for a, b in holes:
        span = s.time[b] - s.time[a - 1]
        if span > max_gap_s:
            raise UserError(f"speed missing for {span:g} s ({_lines_text(s.lines[a:b])}), longer than max_gap_s = "
                            f"{max_gap_s:g} s", file=path, line=int(s.lines[a]), field=columns.speed,
                            hint="split the trip there, or fill in the speeds")
    log.add(f"speed missing (empty or NaN) on {int(missing.sum())} row(s) ({_lines_text(s.lines[missing])}): rows "
            f"dropped, speed bridged by {interpolation} interpolation between the neighbouring samples",
            line=int(s.lines[missing][0]), field=columns.speed)
    return s.select(~missing)


def _fill_grades(s: _Samples, columns: _Columns, log: _Repairs, path: Path) -> _Samples:
    """Refuse grades that cannot be percent; interpolate missing ones (reported)."""
    grade = s.grade
    missing = np.isnan(grade)
    if missing.all():
        raise UserError("the grade column has no values", file=path, field=columns.grade,
                        hint="leave grade_column unset for a level road")
    steep = np.flatnonzero(np.abs(np.nan_to_num(grade)) > MAX_GRADE_PCT)
    if len(steep):
        k = steep[0]
        raise UserError(f"grade {grade[k]:g} % is steeper than ±{MAX_GRADE_PCT:g} %", file=path,
                        line=int(s.lines[k]), field=columns.grade,
                        hint="grade must be in percent (100 × rise / run), positive uphill")
    if not missing.any():
        return s
    log.add(f"grade missing (empty or NaN) on {int(missing.sum())} row(s) ({_lines_text(s.lines[missing])}): "
            f"interpolated linearly (held at the ends)", line=int(s.lines[missing][0]), field=columns.grade)
    filled = grade.copy()
    filled[missing] = np.interp(s.time[missing], s.time[~missing], grade[~missing])
    return _Samples(s.time, s.speed_kmh, s.lines, filled, s.phase)


def _clamp_negative_speeds(s: _Samples, columns: _Columns, tolerance_kmh: float, speed_unit: str,
                           log: _Repairs, path: Path) -> _Samples:
    negative = np.flatnonzero(s.speed_kmh < 0)
    if len(negative) == 0:
        return s
    worst = negative[np.argmin(s.speed_kmh[negative])]
    if s.speed_kmh[worst] < -tolerance_kmh:
        raise UserError(f"negative speed {s.speed_kmh[worst] / SPEED_UNITS[speed_unit]:g} {speed_unit}",
                        file=path, line=int(s.lines[worst]), field=columns.speed,
                        hint=f"speeds must be magnitudes; small negatives down to -{tolerance_kmh:g} km/h "
                             f"(GPS noise) are set to 0 (negative_tolerance_kmh)")
    log.add(f"{len(negative)} small negative speed(s) down to {s.speed_kmh[worst]:.2f} km/h set to 0 "
            f"({_lines_text(s.lines[negative])}; GPS noise within negative_tolerance_kmh = {tolerance_kmh:g} km/h)",
            line=int(s.lines[negative[0]]), field=columns.speed)
    return s.with_speed(np.maximum(s.speed_kmh, 0.0))


# ---- plausibility ---------------------------------------------------------------------------------
def _p99_accel_m_s2(time: np.ndarray, speed_kmh: np.ndarray) -> float:
    """99th percentile of |acceleration| [m/s²] of the trace seen at 1 Hz."""
    grid = np.arange(time[0], time[-1] + 1e-9, 1.0)
    if len(grid) < 2:
        return 0.0
    accel = np.abs(np.diff(np.interp(grid, time, speed_kmh))) / KMH_PER_M_S
    return float(np.percentile(accel, 99))


def _unit_problem(top_kmh: float, p99_m_s2: float, duration_s: float) -> str | None:
    """Why a trace with these statistics cannot be a car's trip, or None if it can.

    ``top_kmh`` is the 99.5th percentile of the speeds [km/h] (robust to a few spikes),
    ``p99_m_s2`` the 99th percentile of |acceleration| at 1 Hz [m/s²].
    """
    if top_kmh > _MAX_CAR_SPEED_KMH:
        return f"the top speeds would be {top_kmh:.0f} km/h"
    if p99_m_s2 > _MAX_P99_ACCEL_M_S2:
        return f"the accelerations would be typically {p99_m_s2:.1f} m/s² (99th percentile)"
    if (duration_s >= _SLOW_CHECK_MIN_DURATION_S and 5.0 <= top_kmh < _SLOW_MAX_SPEED_KMH
            and p99_m_s2 < _SLOW_P99_ACCEL_M_S2):
        return (f"the top speeds would be only {top_kmh:.1f} km/h over {duration_s / 60:.0f} min, with accelerations "
                f"of at most {p99_m_s2:.2f} m/s² (99th percentile): far gentler than any road driving")
    return None


def _check_unit(s: _Samples, speed_unit: str, columns: _Columns, path: Path) -> None:
    """Refuse speeds implausible in the declared unit, naming the units they would fit."""
    top_kmh = float(np.percentile(s.speed_kmh, 99.5))
    p99 = _p99_accel_m_s2(s.time, s.speed_kmh)
    duration = float(s.time[-1] - s.time[0])
    problem = _unit_problem(top_kmh, p99, duration)
    if problem is None:
        return
    fits = []
    for unit, factor in SPEED_UNITS.items():
        scale = factor / SPEED_UNITS[speed_unit]
        if unit != speed_unit and _unit_problem(top_kmh * scale, p99 * scale, duration) is None:
            fits.append(unit)
    where = " or ".join(f"speed_unit='{u}'" for u in fits)
    hint = f"the values fit {', '.join(fits)}: pass {where}" if fits else "check the speed column and its unit"
    raise UserError(f"the speeds do not look like {speed_unit}: read in {speed_unit}, {problem}",
                    file=path, field=columns.speed,
                    hint=hint + f"; if {speed_unit} is right, load with check_unit=False")


def _despike(s: _Samples, max_accel: float, nominal_dt: float, columns: _Columns, log: _Repairs) -> _Samples:
    """Replace isolated samples that jump away from their neighbourhood impossibly fast (reported)."""
    speed = s.speed_kmh / KMH_PER_M_S
    n = len(speed)
    k = max(1, int(round(ACCEL_SPAN_S / nominal_dt)))
    if n < 2 * k + 1:
        return s
    centre = np.arange(k, n - k)
    jump_in = np.abs(speed[centre] - speed[centre - 1]) / (s.time[centre] - s.time[centre - 1])
    jump_out = np.abs(speed[centre + 1] - speed[centre]) / (s.time[centre + 1] - s.time[centre])
    centre = centre[(jump_in > max_accel) | (jump_out > max_accel)]  # the median only where a spike can be
    windows = np.lib.stride_tricks.sliding_window_view(speed, 2 * k + 1)[centre - k]
    deviation = np.abs(speed[centre] - np.median(windows, axis=1))
    spikes = centre[deviation > max_accel * k * nominal_dt]
    if len(spikes) == 0:
        return s
    log.add(f"{len(spikes)} speed spike(s) removed ({_lines_text(s.lines[spikes])}): each stood out from the "
            f"median of its ±{k * nominal_dt:g} s neighbourhood by more than max_accel_m_s2 = {max_accel:g} m/s² "
            f"allows; replaced by linear interpolation between its neighbours",
            line=int(s.lines[spikes[0]]), field=columns.speed)
    keep = np.ones(n, dtype=bool)
    keep[spikes] = False
    repaired = s.speed_kmh.copy()
    repaired[spikes] = np.interp(s.time[spikes], s.time[keep], s.speed_kmh[keep])
    return s.with_speed(repaired)


def _check_accelerations(s: _Samples, max_accel: float, columns: _Columns, path: Path) -> None:
    """Refuse any |acceleration| above ``max_accel`` over spans of at least :data:`ACCEL_SPAN_S`."""
    time, speed = s.time, s.speed_kmh / KMH_PER_M_S
    later = np.searchsorted(time, time + ACCEL_SPAN_S - 1e-9, side="left")
    start = np.flatnonzero(later < len(time))
    end = later[start]
    accel = (speed[end] - speed[start]) / (time[end] - time[start])
    bad = np.flatnonzero(np.abs(accel) > max_accel)
    if len(bad) == 0:
        return
    worst = bad[np.argmax(np.abs(accel[bad]))]
    i, j = start[worst], end[worst]
    raise UserError(
        f"acceleration of {accel[worst]:+.1f} m/s² between t = {time[i]:g} s (line {s.lines[i]}) and "
        f"t = {time[j]:g} s (line {s.lines[j]}) is physically impossible for a car (limit max_accel_m_s2 = "
        f"{max_accel:g} m/s²); {len(bad)} span(s) exceed it, from {_lines_text(s.lines[start[bad]])}",
        file=path, line=int(s.lines[i]), field=columns.speed,
        hint="check the speed unit and the time column (seconds); raise max_accel_m_s2 only if the vehicle "
             "really did this")


# ---- resampling -------------------------------------------------------------------------------------
def _phases(s: _Samples, origin: float, grid: np.ndarray, columns: _Columns, path: Path) -> tuple[Phase, ...]:
    """One phase per run of equal ``phase`` labels (boundaries on the new grid), or one ``trip`` phase."""
    end = float(grid[-1])
    if s.phase is None:
        return (Phase("trip", 0.0, end, "Recorded trip", "mixed"),)
    labels, time = s.phase, s.time - origin
    starts = np.flatnonzero(np.r_[True, labels[1:] != labels[:-1]])
    dt = float(grid[1] - grid[0])
    bounds = [0.0] + [round(float(time[k]) / dt) * dt for k in starts[1:]] + [end]
    phases = []
    taken: set[str] = set()
    for n, k in enumerate(starts):
        label = str(labels[k])
        if bounds[n + 1] <= bounds[n] + 1e-9:
            raise UserError(f"phase {excerpt(label)} starting at t = {time[k]:g} s lasts less than one sample",
                            file=path, line=int(s.lines[k]), field=columns.phase,
                            hint="merge it into the phase before or after")
        base = re.sub(r"[^0-9a-z]+", "_", label.lower()).strip("_") or "phase"
        phase_name, count = base, 1
        while phase_name in taken:
            count += 1
            phase_name = f"{base}_{count}"
        taken.add(phase_name)
        kind = label.lower() if label.lower() in PHASE_KINDS else "mixed"
        phases.append(Phase(phase_name, bounds[n], bounds[n + 1], label, kind))
    return tuple(phases)


# ---- the loader -------------------------------------------------------------------------------------
def load_trip(
    path: str | Path,
    *,
    hz: float | None = None,
    speed_unit: str = "km/h",
    time_column: str = "time_s",
    speed_column: str | None = None,
    grade_column: str | None = None,
    phase_column: str = "phase",
    repairs: Literal["report", "strict"] = "report",
    interpolation: Literal["pchip", "linear"] = "pchip",
    max_gap_s: float = MAX_GAP_S,
    max_accel_m_s2: float = MAX_ACCEL_M_S2,
    negative_tolerance_kmh: float = NEGATIVE_TOLERANCE_KMH,
    check_unit: bool = True,
    delimiter: str | None = None,
    name: str = "trip",
) -> tuple[DriveCycle, list[str]]:
    """Read a recorded trip and return it as a cycle at ``hz`` with the repairs applied.

    :param path: CSV file; lines starting with ``#`` are comments; the delimiter (``,``,
        ``;`` or tab) is taken from the header unless ``delimiter`` is given.
    :param hz: rate to resample to [Hz], default :data:`DEFAULT_HZ`. Pass the rate the
        simulation uses so that no second resampling happens.
    :param speed_unit: ``km/h``, ``m/s`` or ``mph``.
    :param time_column: time [s], any rate, need not be uniform or start at 0.
    :param speed_column: default ``speed_kmh`` / ``speed_m_s`` / ``speed_mph`` (after the
        unit), else ``speed``.
    :param grade_column: road grade [%] (positive uphill); None = level road.
    :param phase_column: if the file has it, each run of equal values is a phase (named
        after the value; a value of urban/rural/motorway/mixed is also its kind); without it
        the trip is one phase ``trip`` of kind ``mixed``.
    :param repairs: ``report`` applies the repairs and lists them; ``strict`` refuses any.
    :param interpolation: how speed is resampled: ``pchip`` (default) or ``linear`` (see the
        module documentation).
    :param max_gap_s: longest hole [s] bridged by interpolation; longer ones are refused.
    :param max_accel_m_s2: largest |acceleration| accepted [m/s²].
    :param negative_tolerance_kmh: negative speeds down to minus this are set to 0.
    :param check_unit: check that the speeds are plausible in ``speed_unit``.
    :param delimiter: CSV delimiter, if the header does not show it.
    :param name: the cycle's name in results.
    :returns: (cycle, repairs applied as sentences naming the file and lines).
    :raises UserError: for every fault that is not repaired.
    """
    path = Path(path)
    if repairs not in ("report", "strict"):
        raise UserError(f"repairs must be 'report' or 'strict', got {repairs!r}", field="repairs")
    if interpolation not in ("pchip", "linear"):
        raise UserError(f"interpolation must be 'pchip' or 'linear', got {interpolation!r}", field="interpolation")
    if speed_unit not in SPEED_UNITS:
        raise UserError(f"unknown speed unit {speed_unit!r}", field="speed_unit",
                        hint=f"use one of {', '.join(SPEED_UNITS)}")
    hz = DEFAULT_HZ if hz is None else float(hz)
    if not 0 < hz <= 100:
        raise UserError(f"hz must be in (0, 100], got {hz:g}", field="hz")
    for label, value in (("max_gap_s", max_gap_s), ("max_accel_m_s2", max_accel_m_s2)):
        if not value > 0:
            raise UserError(f"{label} must be positive, got {value!r}", field=label)
    if negative_tolerance_kmh < 0:
        raise UserError(f"negative_tolerance_kmh must not be negative, got {negative_tolerance_kmh!r}",
                        field="negative_tolerance_kmh")
    log = _Repairs(path, strict=repairs == "strict")
    table = _read_table(path, delimiter)

    speed_column = _speed_column(table, speed_column, speed_unit, path)
    _column_index(table, time_column, "time", "time_column", path)
    _column_index(table, speed_column, "speed", "speed_column", path)
    if grade_column is not None:
        _column_index(table, grade_column, "grade", "grade_column", path)
    columns = _Columns(time=time_column, speed=speed_column, grade=grade_column,
                       phase=phase_column if phase_column in table.header else None)
    ignored = [c for c in table.header if c not in vars(columns).values()]

    s = _parse(table, columns, SPEED_UNITS[speed_unit], path)
    s = _drop_duplicates(s, columns, log, path)
    nominal_dt = _check_gaps(s, columns, max_gap_s, interpolation, log, path)
    if s.grade is not None:
        s = _fill_grades(s, columns, log, path)
    s = _drop_missing_speeds(s, columns, max_gap_s, interpolation, log, path)
    s = _clamp_negative_speeds(s, columns, negative_tolerance_kmh, speed_unit, log, path)
    if check_unit:
        _check_unit(s, speed_unit, columns, path)
    s = _despike(s, max_accel_m_s2, nominal_dt, columns, log)
    _check_accelerations(s, max_accel_m_s2, columns, path)
    if np.max(s.speed_kmh) < 1.0:
        raise UserError("the vehicle never moves (top speed below 1 km/h)", file=path, field=columns.speed,
                        hint="a trip to assess must cover some distance")

    origin = float(s.time[0])
    duration = float(s.time[-1]) - origin
    samples = int(math.floor(duration * hz + 1e-6))
    if samples < 1:
        raise UserError(f"trip lasts {duration:g} s, less than one sample at {hz:g} Hz", file=path,
                        field=columns.time)
    too_long = _limits.check("cycle_samples", samples, f"its number of intervals at {hz:g} Hz ({duration:g} s)")
    if too_long:  # before the resampled arrays are allocated
        raise UserError(f"trip too long to simulate: {too_long}", file=path, field=columns.time,
                        hint="simulate a shorter trip or at a lower rate (hz)")
    grid = np.arange(samples + 1) / hz
    speed_m_s = s.speed_kmh / KMH_PER_M_S
    at_rate = len(grid) == len(s.time) and np.array_equal(grid + origin, s.time)
    if at_rate:  # recorded at the target rate: both interpolations pass through every sample
        new_speed = np.maximum(speed_m_s, 0.0)
    elif interpolation == "pchip":
        from scipy.interpolate import PchipInterpolator  # scipy.interpolate: only for resampling

        new_speed = np.maximum(PchipInterpolator(s.time, speed_m_s)(grid + origin), 0.0)
    else:
        new_speed = np.interp(grid + origin, s.time, speed_m_s)
    new_grade = None if s.grade is None else np.interp(grid + origin + 0.5 / hz, s.time, s.grade)
    notes = [f"{len(s.time)} samples at about {1 / nominal_dt:.3g} Hz resampled to {hz:g} Hz by {interpolation} "
             f"interpolation"]
    if origin != 0:
        notes.append(f"time shifted by {-origin:g} s so that the trip starts at t = 0 (first sample at "
                     f"t = {origin:g} s)")
    trimmed = duration - samples / hz
    if trimmed > 1e-6:
        notes.append(f"the last {trimmed:.3g} s dropped so that the trip is a whole number of samples at {hz:g} Hz")

    distance_km = float(np.sum(0.5 * (new_speed[1:] + new_speed[:-1])) / hz / M_PER_KM)
    grade_text = f", grade [%] from column {grade_column!r}" if grade_column else ", level road"
    cycle = DriveCycle(
        name=name,
        time_s=grid,
        speed_m_s=new_speed,
        phases=_phases(s, origin, grid, columns, path),
        description=f"recorded trip {path.name}: {grid[-1]:g} s, {distance_km:.2f} km",
        provenance=(f"recorded trip {path.name} (sha256 {table.sha256[:12]}), speed in {speed_unit} from column "
                    f"{speed_column!r}{grade_text}; {notes[0]}; {len(log.applied)} repair(s) applied"),
        grade_pct=new_grade,
        metadata={"trip": {
            "file": str(path),
            "sha256": table.sha256,
            "rows": table.csv.rows,
            "samples_used": int(len(s.time)),
            "source_hz": 1 / nominal_dt,
            "speed_unit": speed_unit,
            "interpolation": interpolation,
            "columns": dict(vars(columns)),
            "ignored_columns": ignored,
            "repairs": list(log.applied),
            "notes": notes,
        }},
    )
    return cycle, list(log.applied)
