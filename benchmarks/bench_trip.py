"""A 10-hour recorded trip at 10 Hz, end to end with JSON output.

Builds the trip from the example trip (examples/trips/trip_10hz.csv, 1022 s, with grade) repeated
back to back up to 36 000 s (360 001 rows), and a dossier that runs it with the Berlingo plugin:
baseline the typical driver (TYP), the study's schedule C, results.json only. Prints one JSON line
per run: ``wall_s``/``cpu_s``/``peak_rss_mib`` of one ``gsi-assess`` process, and ``load_trip_s``,
the reader alone (best of three, in this process).

Usage: python benchmarks/bench_trip.py [--hours 10] [--repeat 1]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import REPO, code_version, emit, python, run_child

SOURCE = REPO / "examples" / "trips" / "trip_10hz.csv"

DOSSIER = """format: gsi-assess-dossier
format_version: 1
assessment:
  report_number: BENCH-TRIP
  authority: benchmark
  technical_service: benchmark
  laboratory: benchmark
  manufacturer: benchmark
  vehicle: {make: Citroen, type: Berlingo, variant: bench, version: bench, category: N1}
  report_date: 2026-12-12
vehicle: berlingo
cycles:
  - {name: csv, file: trip.csv, hz: 10, grade_column: grade_pct, label: trip}
baseline: TYP
schedules:
  - {name: TYP, strategy: typical_driver}
  - {name: C, strategy: speed_thresholds, upshift_kmh: [19.3, 30.0, 36.9, 50.0]}
outputs:
  writers: [json]
"""


def write_trip(path: Path, hours: float) -> int:
    """The example trip repeated to ``hours``; returns the number of data rows."""
    data = np.loadtxt(SOURCE, delimiter=",", comments="#", skiprows=4)
    period = data[-1, 0]
    one = data[:-1]
    copies = int(np.ceil(hours * 3600.0 / period))
    rows = np.concatenate([one + [k * period, 0.0, 0.0] for k in range(copies)] + [data[-1:] + [(copies - 1) * period, 0, 0]])
    rows = rows[rows[:, 0] <= hours * 3600.0 + 1e-9]
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(f"# benchmark trip: {SOURCE.name} repeated to {hours:g} h\ntime_s,speed_kmh,grade_pct\n")
        for t, v, g in rows:
            handle.write(f"{t:.1f},{v:.2f},{g:.2f}\n")
    return len(rows)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=10.0)
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    from gsi_assess.trips import load_trip

    with tempfile.TemporaryDirectory(prefix="bench-trip-") as tmp:
        folder = Path(tmp)
        rows = write_trip(folder / "trip.csv", args.hours)
        (folder / "dossier.yaml").write_text(DOSSIER, encoding="utf-8")
        reads = []
        for _ in range(3):
            start = time.perf_counter()
            load_trip(folder / "trip.csv", hz=10, grade_column="grade_pct")
            reads.append(time.perf_counter() - start)
        for _ in range(args.repeat):
            run = run_child([python(), "-m", "gsi_assess.cli", str(folder / "dossier.yaml"), "-o", str(folder / "out")])
            result = json.loads((folder / "out" / "results.json").read_text(encoding="utf-8"))
            trip = result["cycles"]["trip"]
            emit({"bench": "trip", "hours": args.hours, "rows": rows, "samples": trip["samples"],
                  "wall_s": round(run["wall_s"], 3), "cpu_s": round(run["cpu_s"], 3),
                  "peak_rss_mib": round(run["peak_rss_mib"], 1), "load_trip_s": round(min(reads), 3),
                  "fuel_g": {k: v["fuel_g"]["total"] for k, v in trip["schedules"].items()},
                  "code": code_version()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
