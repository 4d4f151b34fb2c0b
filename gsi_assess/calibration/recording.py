"""Pedal-ramp recordings from the chassis dynamometer: reading and checking them.

The CSV format is described in ``FORMAT.md`` beside this module. A file holds one
ramp test (gear and speed set-point in ``# gear:`` / ``# speed_setpoint_kmh:`` header
lines or in columns) or many (``gear`` and ``speed_setpoint_kmh`` columns). Reading
converts to SI once: speeds in m/s, forces in N, fuel in kg/s, the pedal as a fraction.

Every problem a user can make in such a file (missing column, a cell that is not a
number, NaN, time running backwards, a gap, a column in the wrong unit) is a
:class:`~gsi_assess.errors.UserError` that names the file, the line and the column.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..csvtable import CsvSyntaxError, CsvTable, read_table
from ..errors import UserError, excerpt
from ..inputfiles import read_bytes
from ..units import G_PER_KG, KMH_PER_M_S, M3_PER_L, MOLAR_MASS_C_G_MOL

# ---------------------------------------------------------------------- format
TIME, SPEED, FORCE, PEDAL = "time_s", "speed_kmh", "force_N", "pedal_pct"
FUEL, CO2, FLOW_M3, FLOW_L = "fuel_g_s", "co2_pct", "exhaust_flow_m3_s", "exhaust_flow_l_s"
GEAR, SETPOINT = "gear", "speed_setpoint_kmh"
REQUIRED_COLUMNS = (TIME, SPEED, FORCE, PEDAL)
KNOWN_COLUMNS = REQUIRED_COLUMNS + (FUEL, CO2, FLOW_M3, FLOW_L, GEAR, SETPOINT)
METADATA_KEYS = (GEAR, SETPOINT)
"""Keys read from ``# key: value`` header lines (the same meaning as the columns)."""

STANDARD_MOLAR_VOLUME_M3_MOL = 22.414e-3
"""Molar volume of an ideal gas at standard conditions, 273.15 K and 101.325 kPa [m³/mol]
(the conditions UN/ECE R83 states exhaust volumes at)."""

DEFAULT_CARBON_MASS_FRACTION = 0.866
"""Carbon mass fraction of the fuel [-] when none is given: the R83 reference diesel (CH1.86)."""

MIN_ROWS = 20
"""Fewer data rows than this cannot be a ramp test."""
MAX_MEDIAN_STEP_S = 1.0
"""Coarsest sampling accepted [s]: a 2-minute ramp needs at least 1 Hz (the study: 10 Hz)."""
GAP_FACTOR = 3.0
"""A time step longer than this many median steps is a gap."""
MAX_FUEL_G_S = 40.0
"""Fuel flows above this [g/s] are taken for a unit mistake (g/h, mg/s)."""

# Column names that suggest a unit mistake, with how to fix them (matched case-insensitively).
_LOOKALIKES = {
    "speed_m_s": "road speed must be in km/h: multiply by 3.6 and name the column speed_kmh",
    "speed_ms": "road speed must be in km/h: multiply by 3.6 and name the column speed_kmh",
    "speed_mps": "road speed must be in km/h: multiply by 3.6 and name the column speed_kmh",
    "speed_mph": "road speed must be in km/h: multiply by 1.609344 and name the column speed_kmh",
    "speed": "name the road-speed column speed_kmh (km/h)",
    "force_kn": "tractive force must be in N: multiply by 1000 and name the column force_N",
    "force": "name the tractive-force column force_N (N, at the wheels)",
    "fuel_g_h": "fuel flow must be in g/s: divide by 3600 and name the column fuel_g_s",
    "fuel_kg_h": "fuel flow must be in g/s: divide by 3.6 and name the column fuel_g_s",
    "fuel_kg_s": "fuel flow must be in g/s: multiply by 1000 and name the column fuel_g_s",
    "fuel_mg_s": "fuel flow must be in g/s: divide by 1000 and name the column fuel_g_s",
    "fuel": "name the fuel-flow column fuel_g_s (g/s)",
    "pedal_frac": "the pedal must be in percent: multiply by 100 and name the column pedal_pct",
    "pedal": "name the pedal column pedal_pct (percent, 0–100)",
    "throttle_pct": "name the pedal column pedal_pct (percent, 0–100)",
    "throttle": "name the pedal column pedal_pct (percent, 0–100)",
    "co2_ppm": "CO2 must be in volume percent: divide by 10000 and name the column co2_pct",
    "co2_frac": "CO2 must be in volume percent: multiply by 100 and name the column co2_pct",
    "co2": "name the CO2 column co2_pct (volume %)",
    "exhaust_flow_m3_h": "exhaust flow must be in m³/s or l/s: divide by 3600 and name the column exhaust_flow_m3_s",
    "exhaust_flow_l_min": "exhaust flow must be in l/s or m³/s: divide by 60 and name the column exhaust_flow_l_s",
    "exhaust_flow": "name the exhaust-flow column exhaust_flow_l_s (l/s) or exhaust_flow_m3_s (m³/s)",
    "time": "name the time column time_s (seconds)",
    "time_ms": "time must be in seconds: divide by 1000 and name the column time_s",
}


def fuel_from_co2(co2_pct: np.ndarray, exhaust_flow_m3_s: np.ndarray, carbon_mass_fraction: float) -> np.ndarray:
    """Fuel mass flow [kg/s] by carbon balance from tailpipe CO2 and exhaust volume flow.

    ``fuel = (co2_pct / 100) · Q / V_m · M_C / w_C``, with Q the exhaust volume flow at
    standard conditions [m³/s], V_m the molar volume at those conditions, M_C the molar
    mass of carbon and w_C the fuel's carbon mass fraction. All carbon is taken to leave as
    CO2 (CO, HC and particulates neglected: below 1 % of the carbon for a warm diesel).
    """
    moles_co2 = np.asarray(co2_pct, dtype=float) / 100.0 * np.asarray(exhaust_flow_m3_s, dtype=float) \
        / STANDARD_MOLAR_VOLUME_M3_MOL
    return moles_co2 * (MOLAR_MASS_C_G_MOL / G_PER_KG) / carbon_mass_fraction


def co2_pct_from_fuel(fuel_kg_s: np.ndarray, exhaust_flow_m3_s: np.ndarray, carbon_mass_fraction: float) -> np.ndarray:
    """Inverse of :func:`fuel_from_co2`: the CO2 concentration [volume %] a fuel flow gives."""
    moles_co2 = np.asarray(fuel_kg_s, dtype=float) * carbon_mass_fraction / (MOLAR_MASS_C_G_MOL / G_PER_KG)
    return moles_co2 * STANDARD_MOLAR_VOLUME_M3_MOL / np.asarray(exhaust_flow_m3_s, dtype=float) * 100.0


# ---------------------------------------------------------------------- records
@dataclass(frozen=True, eq=False)
class RampTest:
    """One ramp test: a gear at one road-speed set-point, in SI units."""

    source: str
    """The file, as named by the user (used in messages and reports)."""
    gear: int
    """Gear engaged (1 = first); 0 for an idle recording at standstill."""
    setpoint_m_s: float
    """Road-speed set-point of the dynamometer's speed control [m/s]."""
    time_s: np.ndarray
    speed_m_s: np.ndarray
    """Measured road speed [m/s]."""
    force_n: np.ndarray
    """Tractive force at the wheels [N]."""
    pedal_frac: np.ndarray
    """Pedal position [-], 0…1."""
    fuel_kg_s: np.ndarray
    """Fuel mass flow [kg/s] (measured, or from CO2 by carbon balance)."""
    line: np.ndarray
    """Line of the file each sample comes from (1-based)."""
    fuel_source: str = ""
    """Where the fuel flow comes from (column, or carbon balance)."""
    setpoint_inferred: bool = False
    """True when the file gives no set-point and it was taken from the measured speed."""

    @property
    def samples(self) -> int:
        return len(self.time_s)

    @property
    def is_idle(self) -> bool:
        """An idle recording (gear 0, standstill): it gives the idle fuelling."""
        return self.gear == 0

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1] - self.time_s[0]) if self.samples > 1 else 0.0

    @property
    def label(self) -> str:
        """E.g. ``gear3_050kmh.csv (gear 3, 50 km/h)``."""
        what = "idle" if self.is_idle else f"gear {self.gear}, {self.setpoint_m_s * KMH_PER_M_S:g} km/h"
        return f"{self.source} ({what})"


@dataclass(frozen=True, eq=False)
class Recording:
    """A recording file as read: one or more ramp tests."""

    source: str
    """The file, as named by the user."""
    path: Path
    comments: tuple[str, ...]
    """Text of the ``#`` lines (provenance), in order."""
    tests: tuple[RampTest, ...]
    fuel_source: str
    columns: tuple[str, ...] = field(default=())
    """Column names of the header, as written."""


# ---------------------------------------------------------------------- reading
def _error(message: str, source: str, *, line: int | None = None, column: str | None = None,
           hint: str | None = None) -> UserError:
    return UserError(message, file=source, line=line, field=column, hint=hint)


def _read_text(path: Path, source: str) -> str:
    try:
        return read_bytes(path, what="recording", kind="data").decode("utf-8-sig")
    except UserError as exc:
        raise _error(exc.message, source, hint=exc.hint) from None
    except UnicodeDecodeError as exc:
        raise _error(f"not UTF-8 text ({exc.reason} at byte {exc.start})", source,
                     hint="save the recording as UTF-8 CSV") from None


def _to_numbers(table: CsvTable, j: int, source: str, column: str) -> np.ndarray:
    numbers = table.numbers(j)
    if numbers.bad.any():
        i = int(np.flatnonzero(numbers.bad)[0])
        text = table.cell(i, j)
        what = "empty cell (missing value)" if not text else f"not a number: {excerpt(text)}"
        raise _error(what, source, line=int(table.lines[i]), column=column,
                     hint="every cell of a data row must hold a number")
    values = numbers.values
    bad = ~np.isfinite(values)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        what = "missing value (NaN)" if np.isnan(values[i]) else f"infinite value ({excerpt(table.cell(i, j))})"
        raise _error(what, source, line=int(table.lines[i]), column=column,
                     hint="remove or repair the row; gsi-assess does not fill in missing samples")
    return values


def read_recording(path: str | Path, *, carbon_mass_fraction: float = DEFAULT_CARBON_MASS_FRACTION,
                   name: str | None = None) -> Recording:
    """Read and check one recording file.

    :param path: the CSV file.
    :param carbon_mass_fraction: the fuel's carbon mass fraction [-], for fuel from CO2.
    :param name: how to name the file in messages (default: ``path`` as given).
    :raises UserError: for anything wrong with the file, naming the file, line and column.
    """
    path = Path(path)
    source = name or str(path)
    text = _read_text(path, source)

    try:
        table = read_table(text)
    except CsvSyntaxError as exc:
        raise _error(f"not readable as CSV: {exc.reason}", source, line=exc.line) from None
    comments: list[str] = []
    metadata: dict[str, tuple[str, int]] = {}
    for no, stripped in table.comments:
        body = stripped[1:].strip()
        comments.append(body)
        key, sep, value = body.partition(":")
        if sep and key.strip() in METADATA_KEYS:
            metadata[key.strip()] = (value.strip(), no)
    if table.header_line is None:
        raise _error("no header row: the file holds no data", source,
                     hint=f"the first line that is not a # comment names the columns: {', '.join(REQUIRED_COLUMNS)}, "
                          f"{FUEL} (see FORMAT.md)")
    header_line, names = table.header_line, table.header
    index: dict[str, int] = {}
    canonical = {c.lower(): c for c in KNOWN_COLUMNS}
    for j, col in enumerate(names):
        if not col:
            raise _error(f"column {j + 1} of the header has no name", source, line=header_line)
        key = canonical.get(col.lower())
        if key is None:
            hint = _LOOKALIKES.get(col.lower())
            if hint:
                raise _error(f"column {excerpt(col)} is not in a unit gsi-assess reads", source, line=header_line,
                             column=col, hint=hint)
            continue  # other columns (engine speed, comments, ...) are ignored
        if key in index:
            raise _error(f"column {excerpt(col)} appears twice", source, line=header_line, column=col)
        index[key] = j
    missing = [c for c in REQUIRED_COLUMNS if c not in index]
    if missing:
        raise _error(f"missing column(s): {', '.join(missing)}", source, line=header_line, column=missing[0],
                     hint=f"the header must name {', '.join(REQUIRED_COLUMNS)} and {FUEL} (or {CO2} with "
                          f"{FLOW_M3} or {FLOW_L}); see FORMAT.md")
    if FLOW_M3 in index and FLOW_L in index:
        raise _error(f"both {FLOW_M3} and {FLOW_L} are given", source, line=header_line, column=FLOW_L,
                     hint="give the exhaust flow once")
    flow_col = FLOW_M3 if FLOW_M3 in index else (FLOW_L if FLOW_L in index else None)
    if FUEL in index:
        fuel_source = f"{FUEL} column"
    elif CO2 in index and flow_col:
        fuel_source = (f"carbon balance from {CO2} and {flow_col} (carbon mass fraction {carbon_mass_fraction:g}, "
                       f"gas at 273.15 K and 101.325 kPa)")
    elif CO2 in index:
        raise _error(f"{CO2} is given without the exhaust volume flow", source, line=header_line, column=CO2,
                     hint=f"add {FLOW_L} (l/s) or {FLOW_M3} (m³/s) at standard conditions, or give {FUEL}")
    else:
        raise _error(f"no fuel signal: neither {FUEL} nor {CO2}", source, line=header_line, column=FUEL,
                     hint=f"add {FUEL} (g/s), or {CO2} (volume %) with {FLOW_L} or {FLOW_M3} for a carbon balance")

    width = len(names)
    data_lines = table.lines
    wrong = np.flatnonzero(table.widths != width)
    if len(wrong):
        i = int(wrong[0])
        raise _error(f"row has {int(table.widths[i])} cells, the header has {width}", source, line=int(data_lines[i]),
                     hint="check for a missing or extra comma")
    if table.rows < MIN_ROWS:
        raise _error(f"only {table.rows} data row(s); a ramp test has thousands (2 × 2 min at 10 Hz)", source,
                     line=int(data_lines[-1]) if table.rows else header_line)

    def column(name: str) -> np.ndarray:
        return _to_numbers(table, index[name], source, name)

    lines = np.asarray(data_lines)
    time = column(TIME)
    speed_kmh = column(SPEED)
    force = column(FORCE)
    pedal_pct = column(PEDAL)
    n = len(time)

    # Gear and set-point: per row from columns, or from the header lines.
    def meta_number(key: str) -> float | None:
        if key not in metadata:
            return None
        value, line = metadata[key]
        try:
            return float(value)
        except ValueError:
            raise _error(f"header line '# {key}: {value}' does not hold a number", source, line=line,
                         column=key) from None

    if GEAR in index:
        gear = column(GEAR)
    elif GEAR in metadata:
        gear = np.full(n, meta_number(GEAR))
    else:
        raise _error("the gear is not given", source, line=header_line, column=GEAR,
                     hint=f"add a header line '# {GEAR}: 3' or a {GEAR} column (0 for an idle recording)")
    bad = (gear != np.round(gear)) | (gear < 0)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        where = lines[i] if GEAR in index else metadata[GEAR][1]
        raise _error(f"gear must be a whole number ≥ 0, got {gear[i]:g}", source, line=int(where), column=GEAR)
    gear = gear.astype(int)
    if GEAR in index and GEAR in metadata and not np.all(gear == meta_number(GEAR)):
        raise _error(f"the {GEAR} column disagrees with the header line '# {GEAR}: {metadata[GEAR][0]}'", source,
                     line=metadata[GEAR][1], column=GEAR, hint="give the gear in one place")

    inferred = False
    if SETPOINT in index:
        setpoint_kmh = column(SETPOINT)
        if SETPOINT in metadata and not np.allclose(setpoint_kmh, meta_number(SETPOINT)):
            raise _error(f"the {SETPOINT} column disagrees with the header line "
                         f"'# {SETPOINT}: {metadata[SETPOINT][0]}'", source, line=metadata[SETPOINT][1],
                         column=SETPOINT, hint="give the set-point in one place")
    elif SETPOINT in metadata:
        setpoint_kmh = np.full(n, meta_number(SETPOINT))
    elif np.all(gear == 0):
        setpoint_kmh = np.zeros(n)
    elif len(np.unique(gear)) == 1:
        setpoint_kmh = np.full(n, round(float(np.median(speed_kmh)) * 2.0) / 2.0)
        inferred = True
    else:
        raise _error(f"a file with several gears needs a {SETPOINT} column", source, line=header_line,
                     column=SETPOINT, hint="add the dynamometer's speed set-point [km/h] to every row")
    if (setpoint_kmh < 0).any():
        i = int(np.flatnonzero(setpoint_kmh < 0)[0])
        raise _error(f"negative speed set-point {setpoint_kmh[i]:g} km/h", source, line=int(lines[i]),
                     column=SETPOINT)

    # Time: strictly increasing, regular enough, no gaps inside a test.
    step = np.diff(time)
    back = np.flatnonzero(step <= 0)
    if len(back):
        i = int(back[0]) + 1
        raise _error(f"time_s does not increase: {time[i]:g} s follows {time[i - 1]:g} s", source,
                     line=int(lines[i]), column=TIME, hint="rows must be in time order, without repeated rows")
    median_step = float(np.median(step))
    if median_step > MAX_MEDIAN_STEP_S:
        if median_step >= 10.0:
            raise _error(f"samples are {median_step:g} s apart: time_s looks like milliseconds", source,
                         line=int(lines[1]), column=TIME, hint="give time in seconds (divide by 1000)")
        raise _error(f"samples are {median_step:g} s apart", source, line=int(lines[1]), column=TIME,
                     hint="ramp tests need at least 1 Hz (the study recorded at 10 Hz)")
    boundary = np.zeros(n - 1, dtype=bool)
    boundary |= gear[1:] != gear[:-1]
    boundary |= setpoint_kmh[1:] != setpoint_kmh[:-1]
    gaps = np.flatnonzero((step > GAP_FACTOR * median_step) & ~boundary)
    if len(gaps):
        i = int(gaps[0]) + 1
        raise _error(f"gap of {step[i - 1]:g} s in time_s after {time[i - 1]:g} s (samples are {median_step:g} s "
                     f"apart)", source, line=int(lines[i]), column=TIME,
                     hint="a ramp test must be recorded without interruption; split the file at the gap")

    # Units.
    if pedal_pct.max() <= 1.0 and pedal_pct.max() > 0:
        raise _error(f"pedal_pct looks like a 0–1 fraction (largest value {pedal_pct.max():g})", source,
                     line=int(lines[int(np.argmax(pedal_pct))]), column=PEDAL, hint="give the pedal in percent, 0–100")
    out = np.flatnonzero((pedal_pct < -0.5) | (pedal_pct > 100.5))
    if len(out):
        i = int(out[0])
        raise _error(f"pedal_pct {pedal_pct[i]:g} is outside 0–100 %", source, line=int(lines[i]), column=PEDAL)
    neg = np.flatnonzero(speed_kmh < -0.5)
    if len(neg):
        i = int(neg[0])
        raise _error(f"negative road speed {speed_kmh[i]:g} km/h", source, line=int(lines[i]), column=SPEED)
    driving = gear > 0
    if driving.any() and np.abs(force[driving]).max() < 20.0:
        raise _error(f"force_N never exceeds {np.abs(force[driving]).max():g} in magnitude: it looks like kN", source,
                     line=int(lines[int(np.argmax(np.abs(force)))]), column=FORCE,
                     hint="give the tractive force at the wheels in N")

    if FUEL in index:
        fuel_g_s = column(FUEL)
        if fuel_g_s.max() > MAX_FUEL_G_S:
            i = int(np.argmax(fuel_g_s))
            raise _error(f"fuel_g_s reaches {fuel_g_s[i]:g}: that looks like g/h (or mg/s), not g/s", source,
                         line=int(lines[i]), column=FUEL, hint="divide g/h by 3600 (mg/s by 1000)")
        if 0 < fuel_g_s.max() < 0.01:
            raise _error(f"fuel_g_s never exceeds {fuel_g_s.max():g}: that looks like kg/s, not g/s", source,
                         line=int(lines[int(np.argmax(fuel_g_s))]), column=FUEL, hint="multiply kg/s by 1000")
        low = np.flatnonzero(fuel_g_s < -0.5)
        if len(low):
            i = int(low[0])
            raise _error(f"negative fuel flow {fuel_g_s[i]:g} g/s", source, line=int(lines[i]), column=FUEL)
        fuel_kg_s = fuel_g_s / G_PER_KG
    else:
        co2 = column(CO2)
        flow = column(flow_col)
        if 0 < co2.max() <= 0.25:
            raise _error(f"co2_pct never exceeds {co2.max():g}: it looks like a volume fraction, not percent", source,
                         line=int(lines[int(np.argmax(co2))]), column=CO2, hint="multiply by 100")
        if co2.max() > 25.0:
            i = int(np.argmax(co2))
            raise _error(f"co2_pct reaches {co2[i]:g} %, more than combustion can give (about 15 %)", source,
                         line=int(lines[i]), column=CO2, hint="give CO2 in volume percent (ppm / 10000)")
        for values, col in ((co2, CO2), (flow, flow_col)):
            low = np.flatnonzero(values < -0.1)
            if len(low):
                i = int(low[0])
                raise _error(f"negative value {values[i]:g}", source, line=int(lines[i]), column=col)
        if flow_col == FLOW_M3:
            if np.median(flow) > 1.0:
                raise _error(f"exhaust_flow_m3_s has a median of {np.median(flow):g} m³/s: that looks like l/s",
                             source, line=int(lines[0]), column=FLOW_M3,
                             hint="name the column exhaust_flow_l_s, or divide by 1000")
            flow_m3_s = flow
        else:
            if np.median(flow) < 1.0:
                raise _error(f"exhaust_flow_l_s has a median of {np.median(flow):g} l/s: that looks like m³/s",
                             source, line=int(lines[0]), column=FLOW_L,
                             hint="name the column exhaust_flow_m3_s, or multiply by 1000")
            flow_m3_s = flow * M3_PER_L
        fuel_kg_s = fuel_from_co2(co2, flow_m3_s, carbon_mass_fraction)

    # Split into tests (contiguous rows of one gear and set-point) and check each.
    starts = np.concatenate([[0], np.flatnonzero(boundary) + 1, [n]])
    tests = []
    for a, b in zip(starts[:-1], starts[1:]):
        g = int(gear[a])
        sp = float(setpoint_kmh[a])
        if b - a < MIN_ROWS:
            raise _error(f"the test in gear {g} at {sp:g} km/h has only {b - a} row(s)", source, line=int(lines[a]),
                         column=GEAR if GEAR in index else None)
        measured = float(np.median(speed_kmh[a:b]))
        if g == 0 and sp > 0:
            raise _error(f"an idle recording (gear 0) needs speed set-point 0, got {sp:g} km/h", source,
                         line=int(lines[a]), column=SETPOINT)
        if g == 0 and measured > 1.0:
            raise _error(f"an idle recording (gear 0) must be at standstill; median speed {measured:g} km/h", source,
                         line=int(lines[a]), column=SPEED)
        if g > 0 and sp > 5.0:
            ratio = measured / sp
            if 0.22 < ratio < 0.34:
                raise _error(f"speed_kmh looks like m/s: median {measured:g} for a {sp:g} km/h set-point", source,
                             line=int(lines[a]), column=SPEED, hint="multiply m/s by 3.6")
            if abs(measured - sp) > max(2.0, 0.1 * sp):
                raise _error(f"speed_kmh does not follow the set-point: median {measured:g} km/h for a {sp:g} km/h "
                             f"set-point", source, line=int(lines[a]), column=SPEED,
                             hint="check the speed column and the set-point")
        tests.append(RampTest(
            source=source, gear=g, setpoint_m_s=sp / KMH_PER_M_S, time_s=time[a:b],
            speed_m_s=speed_kmh[a:b] / KMH_PER_M_S, force_n=force[a:b], pedal_frac=pedal_pct[a:b] / 100.0,
            fuel_kg_s=fuel_kg_s[a:b], line=lines[a:b], fuel_source=fuel_source, setpoint_inferred=inferred,
        ))
    return Recording(source=source, path=path, comments=tuple(comments), tests=tuple(tests),
                     fuel_source=fuel_source, columns=tuple(names))


def expand_paths(items: list[str | Path]) -> list[Path]:
    """Files named directly, and the ``*.csv`` files of named directories (sorted by name)."""
    out: list[Path] = []
    for item in items:
        path = Path(item)
        if path.is_dir():
            found = sorted(path.glob("*.csv"))
            if not found:
                raise UserError("directory holds no .csv recording", file=path)
            out.extend(found)
        else:
            out.append(path)
    return out


def read_recordings(paths: list[str | Path], *, carbon_mass_fraction: float = DEFAULT_CARBON_MASS_FRACTION,
                    names: list[str] | None = None) -> list[Recording]:
    """Read several recording files (see :func:`read_recording`)."""
    names = names or [str(p) for p in paths]
    return [read_recording(p, carbon_mass_fraction=carbon_mass_fraction, name=n) for p, n in zip(paths, names)]


def all_tests(recordings: list[Recording]) -> list[RampTest]:
    """Every test of every recording, in file order."""
    return [t for r in recordings for t in r.tests]


def check_against_vehicle(test: RampTest, vehicle) -> None:
    """Checks that need the vehicle: the gear exists and the engine speed is plausible."""
    if test.is_idle:
        return
    row = int(test.line[0])
    if test.gear > vehicle.gear_count:
        raise _error(f"gear {test.gear}, but the vehicle has {vehicle.gear_count} gears", test.source, line=row,
                     column=GEAR)
    omega = test.setpoint_m_s * vehicle.engine_speed_per_road_speed(test.gear)
    rpm = omega * 60.0 / (2.0 * np.pi)
    if omega < 0.9 * vehicle.idle_speed_rad_s or omega > 1.15 * vehicle.max_speed_rad_s:
        idle_rpm = vehicle.idle_speed_rad_s * 60.0 / (2.0 * np.pi)
        max_rpm = vehicle.max_speed_rad_s * 60.0 / (2.0 * np.pi)
        raise _error(f"{test.setpoint_m_s * KMH_PER_M_S:g} km/h in gear {test.gear} is {rpm:.0f} rpm, outside the "
                     f"engine's {idle_rpm:.0f}–{max_rpm:.0f} rpm", test.source, line=row,
                     column=GEAR if test.gear else SPEED, hint="check the gear and that speed_kmh is in km/h")
