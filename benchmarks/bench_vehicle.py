"""One fleet vehicle with its HTML report, as a batch worker runs it (warm process).

Generates the example fleet (examples/fleet/make_fleet.py: the NEDC at 10 Hz, STD, C and a 9⁴ grid
search; results.json and report.html), assesses one warm-up variant, then each variant with
:func:`gsi_assess.fleet.tasks.assess_dossier` in this process, and prints one JSON line::

  {"bench": "vehicle", "vehicles": 8, "median_s": …, "min_s": …, "max_s": …, "steps_s": {…}, "estimate": {…}}

``steps_s`` is the median split of one vehicle (exclusive times, as in bench_example.py).
``cpu_median_s`` is the median CPU time of one vehicle (less sensitive to other work on a shared
machine than the wall time). ``estimate`` scales the median wall time to the EU-sized fleet (10 000 variants in one hour): vehicles per
hour per core, and how many machines of this size (cores × one worker each) that needs, assuming
the workers scale linearly (they share nothing but the file system).

Usage: python benchmarks/bench_vehicle.py [--vehicles 8]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from _common import code_version, emit
from bench_example import Timers, instrument

EU_VARIANTS = 10_000


def _make_fleet_module():
    """The fleet generator of the code being measured (its dossiers follow that code's format)."""
    path = Path(code_version()) / "examples" / "fleet" / "make_fleet.py"
    spec = importlib.util.spec_from_file_location("make_fleet", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", type=int, default=8)
    args = parser.parse_args()
    from gsi_assess.fleet.tasks import DossierTask, assess_dossier

    timers = Timers()
    instrument(timers)
    with tempfile.TemporaryDirectory(prefix="bench-vehicle-") as tmp:
        fleet = _make_fleet_module().write_fleet(Path(tmp) / "fleet", count=args.vehicles + 1)
        dossiers = sorted((fleet.parent / "dossiers").glob("*.yaml"))
        warm = assess_dossier(DossierTask("warm", str(dossiers[0]), f"{tmp}/out/warm"))
        if warm["status"] != "ok":
            raise SystemExit(f"bench_vehicle: {warm['error']}")
        seconds, cpu, splits = [], [], []
        for k, path in enumerate(dossiers[1:]):
            timers.totals.clear()
            start, cpu_start = time.perf_counter(), time.process_time()
            report = assess_dossier(DossierTask(path.stem, str(path), f"{tmp}/out/{path.stem}"))
            seconds.append(time.perf_counter() - start)
            cpu.append(time.process_time() - cpu_start)
            if report["status"] != "ok":
                raise SystemExit(f"bench_vehicle: {report['error']}")
            split = dict(timers.totals)
            split["other"] = seconds[-1] - sum(split.values())
            splits.append(split)
    median = statistics.median(seconds)
    steps = {key: round(statistics.median(s.get(key, 0.0) for s in splits), 4) for key in splits[0]}
    cores = os.cpu_count() or 1
    per_core_hour = 3600.0 / median
    emit({"bench": "vehicle", "vehicles": len(seconds), "median_s": round(median, 4),
          "min_s": round(min(seconds), 4), "max_s": round(max(seconds), 4),
          "cpu_median_s": round(statistics.median(cpu), 4),
          "steps_s": dict(sorted(steps.items(), key=lambda kv: -kv[1])),
          "estimate": {"variants": EU_VARIANTS, "vehicles_per_core_hour": round(per_core_hour),
                       "cores_needed_for_one_hour": round(EU_VARIANTS / per_core_hour, 1),
                       "machines_of_this_size": round(EU_VARIANTS / per_core_hour / cores, 1)},
          "code": code_version()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
