"""Report-writer plugin: ``schedule_csv``, one CSV row per cycle and schedule of the results.

A writer receives a :class:`gsi_assess.ReportInput` — the typed results (``report.result``, exactly
what results.json holds), the dossier and its input files, the plugins used, the vehicle, the model,
figure data per cycle and every search with its typed result block — and writes its files into a
private staging folder. It returns their names; the pipeline publishes them only when every writer
has succeeded, so a failure leaves nothing behind.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from gsi_assess import ReportInput, ReportWriterSpec, hookimpl

FILE_NAME = "schedules.csv"

COLUMNS = (
    "cycle", "schedule", "origin", "strategy", "fuel_g", "fuel_l_per_100km", "co2_g_km", "saving_pct",
    "co2_saving_g_km", "min_post_upshift_rpm", "meets_constraints",
)
"""The header: cycle key and schedule name, where the schedule came from ('dossier' or 'search'), its
shift strategy, then the whole-cycle figures of results.json ``cycles[c].schedules[s]``: fuel [g],
fuel consumption [l/100 km], CO2 [g/km], saving against the baseline [%], CO2 saving [g/km], lowest
engine speed after an upshift [rpm] (empty without upshifts) and whether the drivability limits are met."""


def rows(report: ReportInput) -> list[dict]:
    """One row per cycle (in results order) and schedule (in the order the cycle reports them)."""
    out = []
    for cycle_key, cycle in report.result.cycles.items():
        for name, schedule in cycle.schedules.items():
            out.append({
                "cycle": cycle_key, "schedule": name, "origin": schedule.origin, "strategy": schedule.strategy,
                "fuel_g": schedule.fuel_g["total"], "fuel_l_per_100km": schedule.fuel_l_per_100km["total"],
                "co2_g_km": schedule.co2_g_km["total"], "saving_pct": schedule.saving_pct["total"],
                "co2_saving_g_km": schedule.co2_saving_g_km["total"],
                "min_post_upshift_rpm": "" if schedule.min_post_upshift_rpm is None else schedule.min_post_upshift_rpm,
                "meets_constraints": "yes" if schedule.meets_constraints else "no",
            })
    return out


def write_csv(report: ReportInput, staging_dir: Path) -> list[str]:
    """Write ``schedules.csv`` (full-precision numbers, ``repr`` of each float) into ``staging_dir``."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows(report))
    (staging_dir / FILE_NAME).write_text(buffer.getvalue(), encoding="utf-8")
    return [FILE_NAME]


@hookimpl
def gsi_assess_report_writers():
    return [ReportWriterSpec("schedule_csv", write_csv, "schedules.csv: fuel, CO2 and saving per cycle and schedule")]
