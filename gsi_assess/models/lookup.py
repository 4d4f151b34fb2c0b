"""The lookup-table model: a fuel map on an engine-speed × net-engine-torque grid.

The map is a CSV file in long form, one grid point per row (``#`` lines are provenance)::

    # Fuel map of ... measured on ...
    speed_rpm,torque_Nm,fuel_g_s
    800,0,0.0815
    800,10,0.1203
    ...

Every combination of the speeds and torques that occur must be present once (a complete
rectangular grid). By default the torque axis is *net* engine torque, the torque delivered to
the wheels referred to the engine (the study's definition), so driveline losses are inside the
map. An engine-dynamometer map is in *brake* torque at the crankshaft instead; the model then
divides the net torque by a declared driveline efficiency η before looking it up
(T_brake = T_net/η: gearbox, final drive and wheel bearings take the rest). The full-load
curve comes from an optional second CSV (``speed_rpm,torque_Nm``, on the map's torque basis),
else from the vehicle.

In gear g at road speed v [m/s] with tractive force F [N], the engine runs at ω = v·i_g/r
and delivers T = F·r/i_g (i_g the overall ratio, r the wheel radius); the fuel rate is the
map at (ω, T) (or (ω, T/η) for a brake-torque map), interpolated linearly (``scipy.interpolate.RegularGridInterpolator``) and
extrapolated linearly from the edge cells outside the grid, never below zero. The kernel
asks a model only about traction samples, and flags samples above full load as infeasible
itself, so the map's values beyond full load matter only for those flagged samples.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any
from pathlib import Path

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from ..csvtable import CsvSyntaxError, read_table
from ..errors import UserError, excerpt
from ..inputfiles import read_bytes
from ..units import G_PER_KG, RPM_PER_RAD_S
from ..vehicle import FullLoadCurve
from .base import road_to_engine
from .validity import MapDomain

MAP_COLUMNS = ("speed_rpm", "torque_Nm", "fuel_g_s")
FULL_LOAD_COLUMNS = ("speed_rpm", "torque_Nm")

MIN_PEAK_FUEL_G_S = 0.05
"""A fuel map whose largest value is below this [g/s] is taken for kg/s (a light-duty engine idles at about
0.1 g/s and burns several g/s at full load)."""

UNIT_LOOKALIKES = {
    # column named in another unit → (the column it stands for, how to convert); matched case-insensitively.
    "fuel_g_h": ("fuel_g_s", "fuel flow must be in g/s: divide g/h by 3600 and name the column fuel_g_s"),
    "fuel_kg_h": ("fuel_g_s", "fuel flow must be in g/s: divide kg/h by 3.6 and name the column fuel_g_s"),
    "fuel_kg_s": ("fuel_g_s", "fuel flow must be in g/s: multiply kg/s by 1000 and name the column fuel_g_s"),
    "fuel_mg_s": ("fuel_g_s", "fuel flow must be in g/s: divide mg/s by 1000 and name the column fuel_g_s"),
    "fuel_g_min": ("fuel_g_s", "fuel flow must be in g/s: divide g/min by 60 and name the column fuel_g_s"),
    "fuel_l_h": ("fuel_g_s", "fuel flow must be a mass flow in g/s: multiply l/h by the fuel's density [kg/l], "
                             "divide by 3.6 and name the column fuel_g_s"),
    "speed_rad_s": ("speed_rpm", "engine speed must be in rpm: multiply rad/s by 9.5493 and name the column "
                                 "speed_rpm"),
    "speed_rps": ("speed_rpm", "engine speed must be in rpm: multiply rev/s by 60 and name the column speed_rpm"),
    "torque_knm": ("torque_Nm", "torque must be in N·m: multiply kN·m by 1000 and name the column torque_Nm"),
    "torque_lbft": ("torque_Nm", "torque must be in N·m: multiply lbf·ft by 1.35582 and name the column torque_Nm"),
    "torque_ftlb": ("torque_Nm", "torque must be in N·m: multiply lbf·ft by 1.35582 and name the column torque_Nm"),
}
"""Columns whose name says they hold a quantity in another unit: a unit mistake, not a missing column."""


@dataclass(frozen=True, eq=False)
class FuelMap:
    """Fuel rate on a rectangular grid of engine speed and net engine torque (SI)."""

    speed_rad_s: np.ndarray
    """Grid engine speeds [rad/s], strictly increasing."""
    torque_nm: np.ndarray
    """Grid net engine torques [N·m], strictly increasing."""
    fuel_kg_s: np.ndarray
    """Fuel rate [kg/s], shape (speeds, torques)."""
    provenance: tuple[str, ...] = ()
    """The file's ``#`` lines."""
    cell_lines: np.ndarray | None = None
    """Line of the file each grid point was read from, shape (speeds, torques); None for a map not read."""

    def interpolator(self) -> RegularGridInterpolator:
        return RegularGridInterpolator((self.speed_rad_s, self.torque_nm), self.fuel_kg_s, method="linear",
                                       bounds_error=False, fill_value=None)

    def __call__(self, speed_rad_s, torque_nm) -> np.ndarray:
        """Fuel rate [kg/s] at engine speed [rad/s] and net torque [N·m] (arrays of one shape)."""
        omega = np.asarray(speed_rad_s, dtype=float)
        torque = np.asarray(torque_nm, dtype=float)
        shape = np.broadcast(omega, torque).shape
        pts = np.stack([np.broadcast_to(omega, shape).ravel(), np.broadcast_to(torque, shape).ravel()], axis=-1)
        return np.maximum(self.interpolator()(pts).reshape(shape), 0.0)


def fuel_map_from_function(fuel_rate_kg_s, speed_rpm, torque_nm, provenance=()) -> FuelMap:
    """A map sampled from a function ``fuel_rate_kg_s(omega [rad/s], torque [N·m])`` on the given axes."""
    omega = np.asarray(speed_rpm, dtype=float) / RPM_PER_RAD_S
    torque = np.asarray(torque_nm, dtype=float)
    om, tq = np.meshgrid(omega, torque, indexing="ij")
    return FuelMap(speed_rad_s=omega, torque_nm=torque, fuel_kg_s=np.asarray(fuel_rate_kg_s(om, tq), dtype=float),
                   provenance=tuple(provenance))


def _read_csv(path: Path, columns: tuple[str, ...], what: str) -> tuple[list[str], np.ndarray, list[int]]:
    """The ``#`` lines, the named columns as floats (rows × columns) and each row's line number."""
    source = str(path)
    try:
        text = read_bytes(path, what=what, kind="data").decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise UserError(f"{what} is not UTF-8 text ({exc.reason})", file=source) from None
    try:
        table = read_table(text)
    except CsvSyntaxError as exc:
        raise UserError(f"{what} line not readable as CSV: {exc.reason}", file=source, line=exc.line) from None
    comments = [stripped[1:].strip() for _, stripped in table.comments]
    if table.header_line is None:
        raise UserError(f"{what} has no header row", file=source, hint=f"name the columns {','.join(columns)}")
    header = (table.header_line, table.header)
    names = {n.lower(): j for j, n in enumerate(header[1])}
    missing = [c for c in columns if c.lower() not in names]
    wrong_unit = [n for n in header[1] if n.lower() in UNIT_LOOKALIKES and UNIT_LOOKALIKES[n.lower()][0] in missing]
    if wrong_unit:
        col = wrong_unit[0]
        needed, hint = UNIT_LOOKALIKES[col.lower()]
        raise UserError(f"{what}: column {col!r} is in a unit gsi-assess does not read; it needs {needed}",
                        file=source, line=header[0], field=col, hint=hint)
    if missing:
        raise UserError(f"{what}: missing column(s) {', '.join(missing)}", file=source, line=header[0],
                        field=missing[0], hint=f"the header must name {','.join(columns)}")
    if not table.rows:
        raise UserError(f"{what} holds no data rows", file=source, line=header[0])
    lines = table.lines.tolist()
    faults = []  # (row, column order, error): the first in the file is reported
    wrong = np.flatnonzero(table.widths != len(header[1]))
    if len(wrong):
        i = int(wrong[0])
        faults.append((i, -1, UserError(f"row has {int(table.widths[i])} cells, the header has {len(header[1])}",
                                        file=source, line=lines[i])))
    out = np.empty((table.rows, len(columns)))
    for k, col in enumerate(columns):
        j = names[col.lower()]
        numbers = table.numbers(j)
        bad = np.flatnonzero(numbers.bad | ~np.isfinite(numbers.values))
        if len(bad):
            i = int(bad[0])
            cell = table.cell(i, j)
            if numbers.bad[i]:
                error = UserError("empty cell" if not cell else f"not a number: {excerpt(cell)}", file=source,
                                  line=lines[i], field=col)
            else:
                error = UserError(f"missing value ({excerpt(cell)})", file=source, line=lines[i], field=col,
                                  hint="every grid point needs a value")
            faults.append((i, k, error))
        out[:, k] = numbers.values
    if faults:
        raise min(faults, key=lambda f: (f[0], f[1]))[2]
    return comments, out, lines


def read_fuel_map(path: str | Path) -> FuelMap:
    """Read a fuel-map CSV (see module docstring); every problem is a :class:`UserError` naming line and column."""
    path = Path(path)
    source = str(path)
    comments, data, lines = _read_csv(path, MAP_COLUMNS, "fuel map")
    rpm, torque, fuel = data[:, 0], data[:, 1], data[:, 2]
    if (rpm <= 0).any():
        i = int(np.flatnonzero(rpm <= 0)[0])
        raise UserError(f"engine speed must be positive, got {rpm[i]:g} rpm", file=source, line=lines[i],
                        field="speed_rpm")
    if (fuel < 0).any():
        i = int(np.flatnonzero(fuel < 0)[0])
        raise UserError(f"negative fuel rate {fuel[i]:g} g/s", file=source, line=lines[i], field="fuel_g_s")
    if fuel.max() > 40.0:
        raise UserError(f"fuel_g_s reaches {fuel.max():g}: that looks like g/h, not g/s", file=source,
                        line=lines[int(np.argmax(fuel))], field="fuel_g_s", hint="divide g/h by 3600")
    if 0 < fuel.max() < MIN_PEAK_FUEL_G_S:
        # A light-duty engine at full load burns 2–10 g/s; a map topping out at a few mg/s is in kg/s.
        raise UserError(f"fuel_g_s never exceeds {fuel.max():g}: that looks like kg/s, not g/s", file=source,
                        line=lines[int(np.argmax(fuel))], field="fuel_g_s", hint="multiply kg/s by 1000")
    speeds, torques = np.unique(rpm), np.unique(torque)
    if len(speeds) < 2 or len(torques) < 2:
        raise UserError(f"the grid needs at least 2 engine speeds and 2 torques, got {len(speeds)} × {len(torques)}",
                        file=source, line=lines[0])
    grid = np.full((len(speeds), len(torques)), np.nan)
    cell_lines = np.zeros((len(speeds), len(torques)), dtype=int)
    i_s = np.searchsorted(speeds, rpm)
    i_t = np.searchsorted(torques, torque)
    for k in range(len(rpm)):
        if np.isfinite(grid[i_s[k], i_t[k]]):
            raise UserError(f"grid point {rpm[k]:g} rpm, {torque[k]:g} N·m appears twice", file=source, line=lines[k])
        grid[i_s[k], i_t[k]] = fuel[k]
        cell_lines[i_s[k], i_t[k]] = lines[k]
    holes = np.argwhere(np.isnan(grid))
    if len(holes):
        a, b = holes[0]
        raise UserError(f"incomplete grid: no value at {speeds[a]:g} rpm, {torques[b]:g} N·m ({len(holes)} grid "
                        f"point(s) missing)", file=source,
                        hint="give every combination of the speeds and torques used, once")
    return FuelMap(speed_rad_s=speeds / RPM_PER_RAD_S, torque_nm=torques, fuel_kg_s=grid / G_PER_KG,
                   provenance=tuple(comments), cell_lines=cell_lines)


def check_map_covers(fuel_map: FuelMap, vehicle, *, idle_from_map: bool, source: str) -> None:
    """Refuse a map that does not reach the lowest engine point the simulation reads it at.

    With the idle fuelling taken from the map (no ``idle_fuel_g_s``), that is idle: idle speed at zero
    torque. Otherwise it is the minimum drive speed, where a slipping clutch holds the engine when moving
    off. Below the grid the map would be extrapolated linearly, silently: a map starting at 1500 rpm reads
    the idle fuelling of a typical diesel some 30 % low.
    """
    lowest_rpm = float(fuel_map.speed_rad_s[0] * RPM_PER_RAD_S)
    line = None if fuel_map.cell_lines is None else int(fuel_map.cell_lines[0].min())
    if idle_from_map:
        need_rpm, what = vehicle.idle_speed_rad_s * RPM_PER_RAD_S, "idle speed"
        hint = (f"add grid points down to {need_rpm:g} rpm, or give idle_fuel_g_s (the map then need only start at "
                f"the minimum drive speed {vehicle.min_drive_speed_rad_s * RPM_PER_RAD_S:g} rpm)")
    else:
        need_rpm, what = vehicle.min_drive_speed_rad_s * RPM_PER_RAD_S, "minimum drive speed"
        hint = f"add grid points down to {need_rpm:g} rpm"
    if lowest_rpm > need_rpm * (1 + 1e-9):
        looks = (f"; speed_rpm looks like rad/s (×{RPM_PER_RAD_S:.4g} gives rpm)"
                 if fuel_map.speed_rad_s[-1] * RPM_PER_RAD_S < vehicle.idle_speed_rad_s * RPM_PER_RAD_S else "")
        raise UserError(f"the fuel map does not cover the {what} {need_rpm:g} rpm: its grid starts at "
                        f"{lowest_rpm:g} rpm, so {need_rpm:g}–{lowest_rpm:g} rpm would be extrapolated{looks}",
                        file=source, line=line, field="speed_rpm", hint=hint)
    if idle_from_map and fuel_map.torque_nm[0] > 1e-9:
        t_line = None if fuel_map.cell_lines is None else int(fuel_map.cell_lines[:, 0].min())
        raise UserError(f"the fuel map does not cover idle: its torque axis starts at {fuel_map.torque_nm[0]:g} N·m, "
                        f"so the idle fuelling (zero torque) would be extrapolated", file=source, line=t_line,
                        field="torque_Nm", hint="add grid points at 0 N·m, or give idle_fuel_g_s")


def write_fuel_map(path: str | Path, fuel_map: FuelMap, provenance=None) -> Path:
    """Write ``fuel_map`` as CSV in the format :func:`read_fuel_map` reads."""
    path = Path(path)
    lines = [f"# {p}" for p in (fuel_map.provenance if provenance is None else provenance)]
    lines.append(",".join(MAP_COLUMNS))
    for i, omega in enumerate(fuel_map.speed_rad_s):
        rpm = f"{omega * RPM_PER_RAD_S:.6g}"
        for j, torque in enumerate(fuel_map.torque_nm):
            lines.append(f"{rpm},{torque:.6g},{fuel_map.fuel_kg_s[i, j] * G_PER_KG:.6g}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def read_full_load(path: str | Path, *, span_rpm: tuple[float, float] | None = None) -> FullLoadCurve:
    """Read a full-load CSV (``speed_rpm,torque_Nm``; net engine torque, speeds strictly increasing).

    :param span_rpm: (minimum drive speed, maximum engine speed) [rpm] the curve must cover, if given.
    """
    path = Path(path)
    _, data, lines = _read_csv(path, FULL_LOAD_COLUMNS, "full-load curve")
    rpm, torque = data[:, 0], data[:, 1]
    back = np.flatnonzero(np.diff(rpm) <= 0)
    if len(back):
        raise UserError("speed_rpm must be strictly increasing", file=str(path), line=lines[int(back[0]) + 1],
                        field="speed_rpm")
    if (torque < 0).any():
        i = int(np.flatnonzero(torque < 0)[0])
        raise UserError(f"negative full-load torque {torque[i]:g} N·m", file=str(path), line=lines[i], field="torque_Nm")
    if len(rpm) < 2:
        raise UserError("a full-load curve needs at least 2 points", file=str(path))
    if span_rpm is not None:
        from ..validity import full_load_gap

        gap = full_load_gap(list(rpm), *span_rpm)
        if gap is not None:
            line = lines[0] if rpm[0] > span_rpm[0] else lines[-1]
            raise UserError(gap, file=str(path), line=line, field="speed_rpm",
                            hint=f"give the curve from {span_rpm[0]:g} rpm (or lower) to {span_rpm[1]:g} rpm (or higher)")
    return FullLoadCurve(rpm / RPM_PER_RAD_S, torque)


def write_full_load(path: str | Path, curve: FullLoadCurve, provenance=()) -> Path:
    path = Path(path)
    lines = [f"# {p}" for p in provenance] + [",".join(FULL_LOAD_COLUMNS)]
    lines += [f"{w * RPM_PER_RAD_S:.6g},{t:.6g}" for w, t in zip(curve.speed_rad_s, curve.torque_nm)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


@dataclass(frozen=True, eq=False)
class LookupModel:
    """A vehicle model from a fuel map in engine speed × net torque and the vehicle's gear ratios."""

    fuel_map: FuelMap
    overall_ratios: tuple[float, ...]
    """Engine speed / wheel speed of each gear, 1st first [-]."""
    wheel_radius_m: float
    idle_fuel_rate_kg_s: float
    full_load: FullLoadCurve | None = None
    """Full-load curve the model describes, in net engine torque [N·m]."""
    source: str = ""
    driveline_efficiency: float | None = None
    """For a map in brake (crankshaft) torque: net torque / brake torque [-]; None for a net-torque map."""
    map_file: str | None = None
    """The file the map was read from (named in plausibility warnings), if any."""
    cold_start: Any = None
    """The ``cold_start`` capability (:class:`gsi_assess.cold_start.MapColdStart`) when the backend was given
    a cold map and a thermal model; None: a warm engine only."""
    backend: str = "lookup"
    _interp: RegularGridInterpolator = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_interp", self.fuel_map.interpolator())

    @classmethod
    def for_vehicle(cls, fuel_map: FuelMap, vehicle, *, idle_fuel_rate_kg_s: float | None = None,
                    full_load: FullLoadCurve | None = None, source: str = "",
                    driveline_efficiency: float | None = None, map_file: str | None = None,
                    cold_start: Any = None) -> "LookupModel":
        """The model of ``vehicle`` with ``fuel_map``; idle fuelling default: the map at idle speed, zero torque.

        :param full_load: on the map's torque basis (brake torque when ``driveline_efficiency`` is given).
        :param driveline_efficiency: give it for a map in brake torque [-].
        """
        if idle_fuel_rate_kg_s is None:
            idle_fuel_rate_kg_s = float(fuel_map(vehicle.idle_speed_rad_s, 0.0))
        if full_load is not None and driveline_efficiency is not None:
            full_load = FullLoadCurve(full_load.speed_rad_s, full_load.torque_nm * driveline_efficiency)
        return cls(fuel_map=fuel_map, overall_ratios=tuple(vehicle.overall_ratio(g)
                                                            for g in range(1, vehicle.gear_count + 1)),
                   wheel_radius_m=vehicle.wheel_radius_m, idle_fuel_rate_kg_s=idle_fuel_rate_kg_s,
                   full_load=full_load if full_load is not None else vehicle.full_load, source=source,
                   driveline_efficiency=driveline_efficiency, map_file=map_file, cold_start=cold_start)

    def map_torque_nm(self, net_torque_nm) -> np.ndarray:
        """The map's torque coordinate [N·m] for a net engine torque [N·m]: itself, or brake torque T/η."""
        torque = np.asarray(net_torque_nm, dtype=float)
        return torque if self.driveline_efficiency is None else torque / self.driveline_efficiency

    def engine_point(self, gear: int, speed_m_s, force_n) -> tuple[np.ndarray, np.ndarray]:
        """(engine speed [rad/s], net torque [N·m]) in ``gear`` at road speed and tractive force."""
        return road_to_engine(self.overall_ratios[gear - 1], self.wheel_radius_m, speed_m_s, force_n)

    def map_point(self, gear: int, speed_m_s, force_n) -> tuple[np.ndarray, np.ndarray]:
        """The map coordinates (engine speed [rad/s], torque [N·m]) the fuel rate in ``gear`` is looked up at,
        for road speed [m/s] and tractive force [N]; the validity domain is judged at the same point."""
        omega, torque = self.engine_point(gear, speed_m_s, force_n)
        return omega, self.map_torque_nm(torque)

    @property
    def validity_domain(self) -> MapDomain:
        """The map's grid, within the engine speeds of the full-load curve (:mod:`gsi_assess.models.validity`)."""
        m = self.fuel_map
        full = None if self.full_load is None else (float(self.full_load.speed_rad_s[0]),
                                                    float(self.full_load.speed_rad_s[-1]))
        return MapDomain(engine_point=self.map_point,
                         speed_range_rad_s=(float(m.speed_rad_s[0]), float(m.speed_rad_s[-1])),
                         torque_range_nm=(float(m.torque_nm[0]), float(m.torque_nm[-1])), full_load_range_rad_s=full)

    def fuel_rate_kg_s(self, gear: int, speed_m_s: np.ndarray, force_n: np.ndarray) -> np.ndarray:
        omega, torque = self.map_point(gear, speed_m_s, force_n)
        shape = np.broadcast(omega, torque).shape
        pts = np.stack([np.broadcast_to(omega, shape).ravel(), np.broadcast_to(torque, shape).ravel()], axis=-1)
        return np.maximum(self._interp(pts).reshape(shape), 0.0)

    def describe(self) -> dict:
        m = self.fuel_map
        out = {
            "backend": self.backend,
            "source": self.source,
            "idle_fuel_g_s": self.idle_fuel_rate_kg_s * G_PER_KG,
            "grid": {
                "speed_rpm": [float(f"{m.speed_rad_s[0] * RPM_PER_RAD_S:.6g}"),
                              float(f"{m.speed_rad_s[-1] * RPM_PER_RAD_S:.6g}")],
                "speed_points": int(len(m.speed_rad_s)),
                "torque_Nm": [float(m.torque_nm[0]), float(m.torque_nm[-1])],
                "torque_points": int(len(m.torque_nm)),
                "interpolation": "linear (scipy RegularGridInterpolator), linear extrapolation outside the grid",
            },
            "provenance": list(m.provenance),
        }
        if self.driveline_efficiency is not None:
            out["map_torque"] = "brake"
            out["driveline_efficiency"] = self.driveline_efficiency
        if self.full_load is not None:
            out["full_load"] = {"speed_rpm": [float(f"{w * RPM_PER_RAD_S:.6g}") for w in self.full_load.speed_rad_s],
                                "torque_Nm": [float(t) for t in self.full_load.torque_nm]}
        return out
