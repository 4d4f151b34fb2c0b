"""Benchmark: virtual-dynamometer recordings and the pedal-ramp calibration (issue 3).

Usage: ``python benchmarks/bench_calibration.py [--gears 2 3 4] [--repeat N]``

Generates the ramp tests of the Berlingo example (six speed set-points per gear and an idle
recording, 10 Hz, 270 s each), writes them as CSV, reads them back and calibrates (the other
gears extrapolated). Prints one JSON line with the best of ``--repeat`` runs of each step:
``generate_seconds``, ``write_seconds``, ``read_seconds``, ``calibrate_seconds`` and
``total_seconds``, plus ``tests``, ``samples`` and ``megabytes`` written.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gsi_assess.calibration import calibrate, dyno  # noqa: E402
from gsi_assess.calibration.recording import all_tests, read_recordings  # noqa: E402
from gsi_assess.dossier import VehicleSection  # noqa: E402
from gsi_assess.plugins import build_registry  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gears", type=int, nargs="+", default=[2, 3, 4], help="gears to map (default 2 3 4)")
    ap.add_argument("--repeat", type=int, default=3, help="runs; the best of each step is reported")
    args = ap.parse_args(argv)
    spec = build_registry().get("vehicle", "berlingo")
    vehicle = VehicleSection.model_validate(spec.load()["vehicle"]).to_vehicle()
    engine = spec.truth_engine()
    others = [g for g in range(1, vehicle.gear_count + 1) if g not in args.gears]
    best: dict[str, float] = {}
    facts: dict = {}
    for _ in range(max(1, args.repeat)):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            sims = dyno.simulate_campaign(engine, vehicle, args.gears, seed=1)
            t1 = time.perf_counter()
            paths = [s.write_csv(Path(tmp) / s.file_name) for s in sims]
            t2 = time.perf_counter()
            tests = all_tests(read_recordings(paths, carbon_mass_fraction=vehicle.fuel.carbon_mass_fraction))
            t3 = time.perf_counter()
            cal = calibrate(tests, vehicle, extrapolate=others)
            t4 = time.perf_counter()
            facts = {"tests": len(cal.selections), "samples": sum(t.samples for t in tests),
                     "megabytes": round(sum(p.stat().st_size for p in paths) / 1e6, 3),
                     "share_used_pct": round(100 * cal.share_used, 2)}
        for name, seconds in (("generate_seconds", t1 - t0), ("write_seconds", t2 - t1), ("read_seconds", t3 - t2),
                              ("calibrate_seconds", t4 - t3), ("total_seconds", t4 - t0)):
            best[name] = min(best.get(name, float("inf")), seconds)
    print(json.dumps({"gears": args.gears, **facts, **{k: round(v, 4) for k, v in best.items()}}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
