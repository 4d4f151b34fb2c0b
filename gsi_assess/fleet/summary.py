"""The fleet summary: one row per dossier and cycle, and what the fleet's GSIs add up to.

The registration-weighted mean CO2 saving of a cycle is Σ rᵢ·sᵢ / Σ rᵢ over the dossiers assessed
on it, where rᵢ are the registrations and sᵢ the CO2 saving of the verdict's (GSI) schedule
[g/km]; a dossier for which no schedule meets the constraints has no GSI advice and counts with
sᵢ = 0. Dossiers that failed are left out (their registrations are reported). The share of the
target is that mean over the complementary-measures target (10 g/km by default).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .tasks import SUMMARY_FIELDS

CSV_FILE = "fleet-summary.csv"
PARQUET_FILE = "fleet-summary.parquet"

COLUMNS = (
    "dossier", "vehicle", "variant", "registrations", "status", "error",
    *SUMMARY_FIELDS,
    "report_number", "dossier_path",
)
"""Columns of the summary table, in order."""

TEXT_COLUMNS = ("dossier", "vehicle", "variant", "status", "error", "cycle", "baseline", "gsi_schedule",
                "report_number", "dossier_path")
BOOL_COLUMNS = ("gsi_meets_constraints", "measured_significant")
INT_COLUMNS = ("registrations",)
FLOAT_COLUMNS = tuple(c for c in COLUMNS if c not in TEXT_COLUMNS + BOOL_COLUMNS + INT_COLUMNS)

UNITS = {
    "registrations": "vehicles",
    "baseline_fuel_g": "g", "gsi_fuel_g": "g",
    "baseline_l_per_100km": "l/100 km", "gsi_l_per_100km": "l/100 km",
    "baseline_co2_g_km": "g/km", "gsi_co2_g_km": "g/km",
    "saving_pct": "%", "co2_saving_g_km": "g/km", "measured_saving_pct": "%",
    "saving_low_pct": "%", "saving_high_pct": "%", "co2_saving_low_g_km": "g/km", "co2_saving_high_g_km": "g/km",
    "real_world_saving_pct": "%", "real_world_co2_saving_g_km": "g/km", "real_world_co2_saving_low_g_km": "g/km",
    "real_world_co2_saving_high_g_km": "g/km", "real_world_co2_p5_g_km": "g/km", "real_world_co2_p95_g_km": "g/km",
}


@dataclass
class CycleStats:
    """What the fleet's GSIs give on one cycle."""

    cycle: str
    variants: int
    """Dossiers assessed on this cycle."""
    with_gsi: int
    """Of those, dossiers with a GSI schedule (one that meets the constraints)."""
    registrations: int
    weighted_co2_saving_g_km: float | None
    """Registration-weighted mean CO2 saving [g/km]; None when the registrations add up to 0."""
    weighted_saving_pct: float | None
    weighted_baseline_co2_g_km: float | None
    weighted_gsi_co2_g_km: float | None
    share_of_target_pct: float | None
    """weighted_co2_saving_g_km as a share of the target [%]."""
    mean_co2_saving_g_km: float
    """Unweighted mean over the variants [g/km] (0 for variants without GSI schedule)."""
    min_co2_saving_g_km: float
    median_co2_saving_g_km: float
    max_co2_saving_g_km: float
    measured: int = 0
    """Dossiers whose GSI schedule has measured tests."""
    significant: int = 0
    """Of those, dossiers whose measured saving is significant."""
    weighted_co2_saving_low_g_km: float | None = None
    """Interval of weighted_co2_saving_g_km [g/km]: the weighted mean of the variants' interval ends (their model
    errors taken as fully correlated: they share the calibration method, often the engine). A variant without an
    interval (its model has no calibration data) enters with its value at both ends."""
    weighted_co2_saving_high_g_km: float | None = None
    without_interval: int = 0
    """Variants with a GSI schedule but no interval on its saving."""
    real_world_co2_saving_g_km: float | None = None
    """Registration-weighted mean real-world CO2 saving [g/km]: drivers who respond as each dossier's driver model
    assumes, over the variants that have a driver-response result (a variant without GSI schedule counts 0)."""
    real_world_co2_saving_low_g_km: float | None = None
    """Interval of the real-world saving [g/km], weighted like the modelled one."""
    real_world_co2_saving_high_g_km: float | None = None
    real_world_share_of_target_pct: float | None = None
    real_world_variants: int = 0
    without_real_world: int = 0
    """Variants left out of the real-world saving (no driver-response result)."""


@dataclass
class FleetSummary:
    """Everything the fleet outputs are made of."""

    title: str
    report_number: str
    report_date: str | None
    prepared_by: str
    remarks: list[str]
    target_g_co2_km: float
    weighted: bool
    """True when registrations come from a fleet file; else every variant counts once."""
    source: str
    """The fleet file's name, or a description of the files given."""
    rows: list[dict[str, Any]]
    """The summary table, row by row (:data:`COLUMNS`)."""
    stats: list[CycleStats]
    failures: list[dict[str, str]] = field(default_factory=list)
    """``{dossier, dossier_path, registrations, error}`` of every dossier that failed."""
    tool_version: str = ""

    @property
    def dossiers(self) -> int:
        return len({r["dossier"] for r in self.rows})

    @property
    def failed_registrations(self) -> int:
        return sum(int(f["registrations"] or 0) for f in self.failures)

    def dataframe(self):
        return summary_dataframe(self.rows)


def summary_dataframe(rows: list[dict[str, Any]]):
    """The summary table as a pandas DataFrame with fixed column types (nullable where needed)."""
    import pandas as pd

    df = pd.DataFrame([{c: r.get(c) for c in COLUMNS} for r in rows], columns=list(COLUMNS))
    for c in TEXT_COLUMNS:
        df[c] = df[c].astype("string")
    for c in BOOL_COLUMNS:
        df[c] = df[c].astype("boolean")
    for c in INT_COLUMNS:
        df[c] = df[c].astype("Int64")
    for c in FLOAT_COLUMNS:
        df[c] = pd.to_numeric(df[c], errors="raise").astype("float64")
    return df


def _median(values: list[float]) -> float:
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2.0


def _weighted(pairs: list[tuple[float, float]]) -> float | None:
    total = math.fsum(w for w, _ in pairs)
    if total <= 0:
        return None
    return math.fsum(w * x for w, x in pairs) / total


def cycle_stats(rows: list[dict[str, Any]], target_g_co2_km: float, *, weighted: bool) -> list[CycleStats]:
    """Fleet statistics per cycle, cycles in order of first appearance, from the rows of dossiers that ran."""
    ok = [r for r in rows if r["status"] == "ok" and r.get("cycle") is not None]
    cycles = list(dict.fromkeys(r["cycle"] for r in ok))
    out = []
    for cycle in cycles:
        rs = [r for r in ok if r["cycle"] == cycle]
        weights = [float(r["registrations"]) if weighted else 1.0 for r in rs]
        saving = [r["co2_saving_g_km"] if r["gsi_schedule"] is not None else 0.0 for r in rs]
        saving_pct = [r["saving_pct"] if r["gsi_schedule"] is not None else 0.0 for r in rs]
        base = [r["baseline_co2_g_km"] for r in rs]
        gsi = [r["gsi_co2_g_km"] if r["gsi_schedule"] is not None else r["baseline_co2_g_km"] for r in rs]
        w_saving = _weighted(list(zip(weights, saving)))
        measured = [r for r in rs if r.get("measured_significant") is not None]
        out.append(CycleStats(
            cycle=cycle,
            variants=len(rs),
            with_gsi=sum(r["gsi_schedule"] is not None for r in rs),
            registrations=int(sum(int(r["registrations"]) for r in rs)) if weighted else len(rs),
            weighted_co2_saving_g_km=w_saving,
            weighted_saving_pct=_weighted(list(zip(weights, saving_pct))),
            weighted_baseline_co2_g_km=_weighted(list(zip(weights, base))),
            weighted_gsi_co2_g_km=_weighted(list(zip(weights, gsi))),
            share_of_target_pct=None if w_saving is None else 100.0 * w_saving / target_g_co2_km,
            mean_co2_saving_g_km=math.fsum(saving) / len(saving),
            min_co2_saving_g_km=min(saving),
            median_co2_saving_g_km=_median(saving),
            max_co2_saving_g_km=max(saving),
            measured=len(measured),
            significant=sum(bool(r["measured_significant"]) for r in measured),
            **fleet_interval(rs, weights, target_g_co2_km),
        ))
    return out


def fleet_interval(rows: list[dict[str, Any]], weights: list[float], target_g_co2_km: float) -> dict[str, Any]:
    """The intervals of one cycle's weighted CO2 saving and its real-world saving (the :class:`CycleStats` fields
    from ``weighted_co2_saving_low_g_km`` on)."""
    low, high, missing = [], [], 0
    for r, w in zip(rows, weights):
        if r["gsi_schedule"] is None:
            lo = hi = 0.0
        else:
            lo, hi = r.get("co2_saving_low_g_km"), r.get("co2_saving_high_g_km")
            if lo is None or hi is None:
                missing += 1
                lo = hi = r["co2_saving_g_km"]
        low.append((w, lo))
        high.append((w, hi))
    real = []
    for r, w in zip(rows, weights):
        if r["gsi_schedule"] is None:
            real.append((w, 0.0, 0.0, 0.0))
        elif r.get("real_world_co2_saving_g_km") is not None:
            v = r["real_world_co2_saving_g_km"]
            lo, hi = r.get("real_world_co2_saving_low_g_km"), r.get("real_world_co2_saving_high_g_km")
            real.append((w, v, v if lo is None else lo, v if hi is None else hi))
    mean = _weighted([(w, v) for w, v, _, _ in real])
    return {
        "weighted_co2_saving_low_g_km": _weighted(low), "weighted_co2_saving_high_g_km": _weighted(high),
        "without_interval": missing, "real_world_co2_saving_g_km": mean,
        "real_world_co2_saving_low_g_km": _weighted([(w, lo) for w, _, lo, _ in real]),
        "real_world_co2_saving_high_g_km": _weighted([(w, hi) for w, _, _, hi in real]),
        "real_world_share_of_target_pct": None if mean is None else 100.0 * mean / target_g_co2_km,
        "real_world_variants": len(real), "without_real_world": len(rows) - len(real),
    }


def write_tables(summary: FleetSummary, directory: Path) -> list[str]:
    """Write the summary table as CSV and Parquet into ``directory``; return the file names."""
    df = summary.dataframe()
    df.to_csv(directory / CSV_FILE, index=False, lineterminator="\n")
    df.to_parquet(directory / PARQUET_FILE, engine="pyarrow", index=False)
    return [CSV_FILE, PARQUET_FILE]
