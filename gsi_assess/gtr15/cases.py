"""Read GTR 15 gear-shift cases in the layout of the reference set (``matlab/src``).

A case directory holds seven comma-separated tables with a header line and
blank-padded fields:

``case.txt``
    case → vehicle, downscaling/capping/compensation flags, f_dsc, v_cap,
    cycle class, n_min_drive values, t_start, suppress-gear-0, crawler-gear,
    automatic-clutch flags, n_lim, legacy ASM …
``vehicle.txt``
    vehicle → P_rated [kW], n_rated, n_idle [rpm], #gears, test mass [kg],
    f0 [N], f1 [N/(km/h)], f2 [N/(km/h)²], SM [fraction] …
``engine.txt``
    (vehicle, n [rpm]) → P_wot [kW], ASM [fraction]
``gearbox.txt``
    (vehicle, gear) → n/v [rpm per km/h]
``trace.txt``
    (class, t [s]) → v [km/h]
``phase.txt``
    (class, phase) → length [s]
``scale.txt``
    class → downscaling window t_beg, t_max, t_end [s] and r0, a1, b1

Every malformed value raises :class:`~gsi_assess.errors.UserError` naming the
file and line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from gsi_assess.errors import UserError

from .algorithm import Gtr15Settings
from .annex1 import DOWNSCALE_WINDOWS, DownscaleWindow
from .vehicle import Gtr15Vehicle

__all__ = ["Gtr15Case", "Gtr15Settings", "load_cases", "CASE_FILES"]

CASE_FILES = ("case.txt", "vehicle.txt", "engine.txt", "gearbox.txt", "trace.txt", "phase.txt", "scale.txt")


@dataclass(frozen=True)
class Gtr15Case:
    """One reference case: vehicle, cycle and settings.

    number
        Case number.
    vehicle_no
        Vehicle number in ``vehicle.txt``.
    vehicle
        The vehicle.
    cycle_class
        WLTC class whose trace is driven, e.g. ``"class 3b"``.
    trace_kmh
        Original 1 Hz trace of that class [km/h].
    phase_lengths_s
        Phase lengths of the class [s].
    settings
        Run settings.
    """

    number: int
    vehicle_no: int
    vehicle: Gtr15Vehicle
    cycle_class: str
    trace_kmh: np.ndarray
    phase_lengths_s: tuple[int, ...]
    settings: Gtr15Settings


# --- table reading -------------------------------------------------------------------------------

@dataclass
class _Row:
    line: int
    values: dict[str, str]


class _Table:
    def __init__(self, path: Path, required: Iterable[str]):
        self.path = path
        if not path.is_file():
            raise UserError("file is missing", file=path,
                            hint=f"a case directory needs {', '.join(CASE_FILES)}")
        try:
            text = path.read_text(encoding="utf-8-sig")
        except (OSError, UnicodeDecodeError) as exc:
            raise UserError(f"cannot read the file: {exc}", file=path) from None
        lines = text.splitlines()
        if not lines or not lines[0].strip():
            raise UserError("file is empty or has no header line", file=path, line=1)
        self.columns = [c.strip() for c in lines[0].split(",")]
        missing = [c for c in required if c not in self.columns]
        if missing:
            raise UserError(f"header lacks column(s) {', '.join(missing)}", file=path, line=1,
                            hint=f"expected columns: {', '.join(required)}")
        self.rows: list[_Row] = []
        for no, raw in enumerate(lines[1:], start=2):
            if not raw.strip():
                continue
            fields = [f.strip() for f in raw.split(",")]
            if len(fields) != len(self.columns):
                raise UserError(f"expected {len(self.columns)} comma-separated fields, found {len(fields)}",
                                file=path, line=no)
            self.rows.append(_Row(no, dict(zip(self.columns, fields))))

    def get(self, row: _Row, col: str, conv: Callable[[str], object], what: str = "a number"):
        text = row.values[col]
        try:
            value = conv(text)
        except (TypeError, ValueError, OverflowError):
            raise UserError(f"column {col!r}: expected {what}, got {text!r}", file=self.path, line=row.line) from None
        if isinstance(value, float) and not math.isfinite(value):
            raise UserError(f"column {col!r}: expected a finite number, got {text!r}", file=self.path, line=row.line)
        return value

    def num(self, row: _Row, col: str) -> float:
        return self.get(row, col, float)

    def int_(self, row: _Row, col: str) -> int:
        def conv(s: str) -> int:
            f = float(s)
            if f != int(f):
                raise ValueError(s)
            return int(f)
        return self.get(row, col, conv, "an integer")

    def flag(self, row: _Row, col: str) -> bool:
        def conv(s: str) -> bool:
            f = float(s)
            if f not in (0.0, 1.0):
                raise ValueError(s)
            return f == 1.0
        return self.get(row, col, conv, "0 or 1")


def _class_name(table: _Table, row: _Row, col: str) -> str:
    name = " ".join(row.values[col].lower().split())
    if not name:
        raise UserError(f"column {col!r} is empty", file=table.path, line=row.line)
    return name


_CASE_COLS = ("case", "veh", "do_dsc", "do_cap", "do_cmp", "f_dsc", "v_cap", "class", "n_min3", "n_min3a",
              "n_min3d", "n_min3as", "n_min3ds", "t_start", "supp0", "excl1", "autom", "n_lim")
_UNSUPPORTED = (
    ("n_min1", "legacy n_min_drive override for gear 1"),
    ("n_min12", "legacy n_min_drive override for the transition 1→2"),
    ("n_min2d", "legacy n_min_drive override for gear 2 in decelerations to standstill"),
    ("n_min2", "legacy n_min_drive override for gear 2"),
    ("asm_0", "legacy exponential additional safety margin"),
)
_VEH_COLS = ("veh", "p_rated", "n_rated", "n_idle", "#g", "m_test", "f0", "f1", "f2", "SM")


def load_cases(directory: str | Path, only: Iterable[int] | None = None) -> dict[int, Gtr15Case]:
    """Read the cases of ``directory`` (``matlab/src`` layout), optionally only the numbers ``only``.

    Returns the cases by number, in file order.
    """
    d = Path(directory)
    if not d.is_dir():
        raise UserError("case directory does not exist", file=d,
                        hint=f"point --cases at a directory holding {', '.join(CASE_FILES)}")
    wanted = None if only is None else set(int(x) for x in only)

    cases_t = _Table(d / "case.txt", _CASE_COLS)
    veh_t = _Table(d / "vehicle.txt", _VEH_COLS)
    eng_t = _Table(d / "engine.txt", ("veh", "n", "p"))
    gb_t = _Table(d / "gearbox.txt", ("veh", "g", "ndv"))
    tr_t = _Table(d / "trace.txt", ("class", "t", "v"))
    ph_t = _Table(d / "phase.txt", ("class", "phase", "length"))
    sc_t = _Table(d / "scale.txt", ("class", "t_beg", "t_max", "t_end", "r0", "a1", "b1"))

    # traces per class
    traces: dict[str, list[tuple[int, float, int]]] = {}
    for r in tr_t.rows:
        traces.setdefault(_class_name(tr_t, r, "class"), []).append((tr_t.int_(r, "t"), tr_t.num(r, "v"), r.line))
    trace_arrays: dict[str, np.ndarray] = {}
    for cls, pts in traces.items():
        for k, (t, v, line) in enumerate(pts):
            if t != k:
                raise UserError(f"trace of {cls!r} must run t = 0, 1, 2 … at 1 Hz; expected t = {k}, got {t}",
                                file=tr_t.path, line=line)
            if v < 0:
                raise UserError(f"negative speed {v:g} km/h", file=tr_t.path, line=line)
        arr = np.array([v for _, v, _ in pts], dtype=float)
        arr.setflags(write=False)  # shared by every case of the class
        trace_arrays[cls] = arr

    phases: dict[str, list[tuple[int, int, int]]] = {}
    for r in ph_t.rows:
        length = ph_t.int_(r, "length")
        if length <= 0:
            raise UserError(f"phase length must be positive, got {length}", file=ph_t.path, line=r.line)
        phases.setdefault(_class_name(ph_t, r, "class"), []).append((ph_t.int_(r, "phase"), length, r.line))
    phase_lengths: dict[str, tuple[int, ...]] = {}
    for cls, rows in phases.items():
        rows.sort()
        phase_lengths[cls] = tuple(n for _, n, _ in rows)

    windows: dict[str, DownscaleWindow] = {}
    for r in sc_t.rows:
        cls = _class_name(sc_t, r, "class")
        # the fixed second of the downscaling-factor check (§8.3) is not in scale.txt
        std = DOWNSCALE_WINDOWS.get(cls, DOWNSCALE_WINDOWS["class 3b"])
        win = DownscaleWindow(
            sc_t.int_(r, "t_beg"), sc_t.int_(r, "t_max"), sc_t.int_(r, "t_end"),
            sc_t.num(r, "r0"), sc_t.num(r, "a1"), sc_t.num(r, "b1"),
            std.t_pmax_s, std.v_pmax_kmh, std.a_pmax_ms2)
        if not win.t_beg_s < win.t_max_s < win.t_end_s:
            raise UserError(f"downscaling window must satisfy t_beg < t_max < t_end, got "
                            f"{win.t_beg_s}, {win.t_max_s}, {win.t_end_s}", file=sc_t.path, line=r.line)
        windows[cls] = win

    curves: dict[int, list[tuple[float, float, float, int]]] = {}
    has_asm = "ASM" in eng_t.columns
    for r in eng_t.rows:
        curves.setdefault(eng_t.int_(r, "veh"), []).append(
            (eng_t.num(r, "n"), eng_t.num(r, "p"), eng_t.num(r, "ASM") if has_asm else 0.0, r.line))
    gears: dict[int, list[tuple[int, float, int]]] = {}
    for r in gb_t.rows:
        gears.setdefault(gb_t.int_(r, "veh"), []).append((gb_t.int_(r, "g"), gb_t.num(r, "ndv"), r.line))
    vehicles: dict[int, _Row] = {}
    for r in veh_t.rows:
        k = veh_t.int_(r, "veh")
        if k in vehicles:
            raise UserError(f"vehicle {k} is listed twice (first on line {vehicles[k].line})",
                            file=veh_t.path, line=r.line)
        vehicles[k] = r

    out: dict[int, Gtr15Case] = {}
    seen: dict[int, int] = {}
    for r in cases_t.rows:
        no = cases_t.int_(r, "case")
        if no in seen:
            raise UserError(f"case {no} is listed twice (first on line {seen[no]})", file=cases_t.path, line=r.line)
        seen[no] = r.line
        if wanted is not None and no not in wanted:
            continue
        for col, what in _UNSUPPORTED:
            if col in cases_t.columns and cases_t.num(r, col) != 0:
                raise UserError(f"case {no}: column {col!r} ({what}) is not supported; it must be 0",
                                file=cases_t.path, line=r.line)
        veh_no = cases_t.int_(r, "veh")
        vr = vehicles.get(veh_no)
        if vr is None:
            raise UserError(f"case {no} names vehicle {veh_no}, which vehicle.txt does not hold",
                            file=cases_t.path, line=r.line)
        cls = _class_name(cases_t, r, "class")
        if cls not in trace_arrays:
            raise UserError(f"case {no}: trace.txt has no trace for {cls!r}", file=cases_t.path, line=r.line)
        if cls not in phase_lengths:
            raise UserError(f"case {no}: phase.txt has no phases for {cls!r}", file=cases_t.path, line=r.line)
        vehicle = _build_vehicle(veh_no, vr, veh_t, curves, gears, eng_t, gb_t, r, cases_t)
        do_dsc = cases_t.flag(r, "do_dsc")
        f_dsc = cases_t.num(r, "f_dsc")
        if not 0 <= f_dsc < 1:
            raise UserError(f"f_dsc must be a fraction in [0, 1), got {f_dsc:g}", file=cases_t.path, line=r.line)
        if do_dsc and cls not in windows:
            raise UserError(f"case {no}: scale.txt has no downscaling window for {cls!r}",
                            file=cases_t.path, line=r.line)
        v_cap = cases_t.num(r, "v_cap")
        do_cap = cases_t.flag(r, "do_cap")
        if do_cap and v_cap <= 0:
            raise UserError("speed capping is on but v_cap is not positive", file=cases_t.path, line=r.line)
        settings = Gtr15Settings(
            apply_downscaling=do_dsc,
            f_dsc=f_dsc if do_dsc else 0.0,
            downscale_window=windows.get(cls),
            v_cap_kmh=v_cap if do_cap else None,
            distance_compensation=cases_t.flag(r, "do_cmp"),
            suppress_gear0=cases_t.flag(r, "supp0"),
            automatic_clutch=cases_t.flag(r, "autom"),
            exclude_crawler_gear=cases_t.flag(r, "excl1"),
            compute_f_dsc="calc_dsc" in cases_t.columns and cases_t.flag(r, "calc_dsc"),
        )
        out[no] = Gtr15Case(no, veh_no, vehicle, cls, trace_arrays[cls], phase_lengths[cls], settings)
    if wanted is not None:
        missing = sorted(wanted - set(out))
        if missing:
            raise UserError(f"no case {', '.join(map(str, missing))} in case.txt", file=cases_t.path)
    return out


def _build_vehicle(veh_no, vr, veh_t, curves, gears, eng_t, gb_t, cr, cases_t) -> Gtr15Vehicle:
    curve = sorted(curves.get(veh_no, []))
    if len(curve) < 2:
        raise UserError(f"vehicle {veh_no} has {len(curve)} full-load curve point(s) in engine.txt, needs ≥ 2",
                        file=eng_t.path)
    gb = sorted(gears.get(veh_no, []))
    if not gb:
        raise UserError(f"vehicle {veh_no} has no gears in gearbox.txt", file=gb_t.path)
    for k, (g, _, line) in enumerate(gb, start=1):
        if g != k:
            raise UserError(f"vehicle {veh_no}: gears must be numbered 1, 2, 3 …; expected {k}, got {g}",
                            file=gb_t.path, line=line)
    ng = veh_t.int_(vr, "#g")
    if ng != len(gb):
        raise UserError(f"vehicle {veh_no} declares {ng} gears but gearbox.txt lists {len(gb)}",
                        file=veh_t.path, line=vr.line)
    # an empty, 0 or NaN idle speed counts as missing (the vehicle then reports it)
    n_idle_txt = vr.values["n_idle"].lower()
    n_idle = None if n_idle_txt in ("", "nan") else veh_t.num(vr, "n_idle")
    if n_idle == 0:
        n_idle = None

    def opt(col: str) -> float | None:
        if col not in cases_t.columns:
            return None
        v = cases_t.num(cr, col)
        return v if v > 0 else None

    n_lim = opt("n_lim") or (veh_t.num(vr, "n_lim") if "n_lim" in veh_t.columns and veh_t.num(vr, "n_lim") > 0 else None)
    try:
        return Gtr15Vehicle(
            p_rated_kw=veh_t.num(vr, "p_rated"),
            n_rated_rpm=veh_t.num(vr, "n_rated"),
            n_idle_rpm=n_idle,
            ndv=[x for _, x, _ in gb],
            full_load_n_rpm=[n for n, _, _, _ in curve],
            full_load_p_kw=[p for _, p, _, _ in curve],
            full_load_asm=[a for _, _, a, _ in curve] if any(a for _, _, a, _ in curve) else None,
            test_mass_kg=veh_t.num(vr, "m_test"),
            f0_n=veh_t.num(vr, "f0"),
            f1_n_per_kmh=veh_t.num(vr, "f1"),
            f2_n_per_kmh2=veh_t.num(vr, "f2"),
            safety_margin=veh_t.num(vr, "SM"),
            n_min_drive_set_rpm=opt("n_min3"),
            n_min_drive_up_rpm=opt("n_min3a"),
            n_min_drive_down_rpm=opt("n_min3d"),
            n_min_drive_start_up_rpm=opt("n_min3as"),
            n_min_drive_start_down_rpm=opt("n_min3ds"),
            t_end_start_phase_s=opt("t_start"),
            n_lim_rpm=n_lim,
            name=f"vehicle {veh_no}",
        )
    except UserError as exc:
        # point at the line that holds the offending value
        file, line = veh_t.path, vr.line
        f = exc.field or ""
        idx = None
        if "[" in f:
            try:
                idx = int(f[f.index("[") + 1:f.index("]")])
            except ValueError:
                idx = None
        if f.startswith("full_load"):
            file, line = eng_t.path, (curve[idx][3] if idx is not None and idx < len(curve) else curve[0][3])
        elif f.startswith("ndv"):
            file, line = gb_t.path, (gb[idx][2] if idx is not None and idx < len(gb) else gb[0][2])
        elif f.startswith("n_min_drive") or f.startswith("t_end") or f == "n_lim_rpm":
            file, line = cases_t.path, cr.line
        raise UserError(f"vehicle {veh_no}: {exc.message}", file=file, field=exc.field, line=line,
                        hint=exc.hint) from None
