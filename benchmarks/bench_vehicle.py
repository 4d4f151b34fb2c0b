"""One fleet vehicle with its HTML report, as a batch worker runs it (warm process).

Generates the example fleet (examples/fleet/make_fleet.py: the NEDC at 10 Hz, STD, C and a 9⁴ grid
search; results.json and report.html), assesses one warm-up variant, then each variant twice with
:func:`gsi_assess.fleet.tasks.assess_dossier`: in this process (``isolated=False``: the vehicle's own
cost) and in a process of its own as a batch runs it (``isolated=True``: forked from the worker's
pre-imported process where the code has one, else started for it), and prints one JSON line::

  {"bench": "vehicle", "vehicles": 8, "median_s": …, "cpu_median_s": …, "isolated": {…}, "steps_s": {…}, …}

``median_s``/``min_s``/``max_s`` and ``cpu_median_s`` are wall and CPU times of one vehicle in this
process; ``steps_s`` is its median split (exclusive times, as in bench_example.py). ``isolated`` gives
the same for the isolated run, CPU counted over every process involved (this one, the dossier's
process and, for a forked one, nothing of the zygote's own start-up, which a worker pays once), and
``overhead_s``, what isolation adds to a vehicle (median of the per-vehicle differences). ``estimate``
scales the isolated median wall time to the EU-sized fleet (10 000 variants in one hour): vehicles per
hour per core, and how many machines of this size (cores × one worker each) that needs, assuming
the workers scale linearly (they share nothing but the file system).

Usage: python benchmarks/bench_vehicle.py [--vehicles 8]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import resource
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


def _tree_cpu_s() -> float:
    """CPU time [s] of this process and of every child process that has ended: the ones it waited for and
    the ones a zygote of this process forked and waited for (its cutime and cstime)."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    total = time.process_time() + children.ru_utime + children.ru_stime
    try:
        from gsi_assess.fleet import forked
    except ImportError:  # code without one
        return total
    for z in getattr(forked, "_SHARED", {}).values():
        with open(f"/proc/{z.process.pid}/stat", encoding="ascii") as handle:
            fields = handle.read().rsplit(")", 1)[1].split()
        total += (int(fields[13]) + int(fields[14])) / os.sysconf("SC_CLK_TCK")  # cutime, cstime
    return total


def _summary(seconds: list[float], cpu: list[float]) -> dict:
    return {"median_s": round(statistics.median(seconds), 4), "min_s": round(min(seconds), 4),
            "max_s": round(max(seconds), 4), "cpu_median_s": round(statistics.median(cpu), 4)}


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
        for isolated in (False, True):
            warm = assess_dossier(DossierTask("warm", str(dossiers[0]), f"{tmp}/out/warm-{isolated}",
                                              isolated=isolated))
            if warm["status"] != "ok":
                raise SystemExit(f"bench_vehicle: {warm['error']}")
        runs: dict[bool, tuple[list[float], list[float]]] = {False: ([], []), True: ([], [])}
        splits = []
        for k, path in enumerate(dossiers[1:]):
            for isolated in (False, True) if k % 2 == 0 else (True, False):
                timers.totals.clear()
                start, cpu_start = time.perf_counter(), _tree_cpu_s()
                report = assess_dossier(DossierTask(path.stem, str(path), f"{tmp}/out/{path.stem}-{isolated}",
                                                    isolated=isolated))
                runs[isolated][0].append(time.perf_counter() - start)
                runs[isolated][1].append(_tree_cpu_s() - cpu_start)
                if report["status"] != "ok":
                    raise SystemExit(f"bench_vehicle: {report['error']}")
                if not isolated:
                    split = dict(timers.totals)
                    split["other"] = runs[False][0][-1] - sum(split.values())
                    splits.append(split)
    steps = {key: round(statistics.median(s.get(key, 0.0) for s in splits), 4) for key in splits[0]}
    isolated = _summary(*runs[True])
    isolated["overhead_s"] = round(statistics.median(b - a for a, b in zip(*(runs[x][0] for x in (False, True)))), 4)
    isolated["overhead_cpu_s"] = round(statistics.median(b - a for a, b in zip(*(runs[x][1] for x in (False, True)))),
                                       4)
    cores = os.cpu_count() or 1
    per_core_hour = 3600.0 / isolated["median_s"]
    emit({"bench": "vehicle", "vehicles": len(runs[False][0]), **_summary(*runs[False]), "isolated": isolated,
          "steps_s": dict(sorted(steps.items(), key=lambda kv: -kv[1])),
          "estimate": {"variants": EU_VARIANTS, "vehicles_per_core_hour": round(per_core_hour),
                       "cores_needed_for_one_hour": round(EU_VARIANTS / per_core_hour, 1),
                       "machines_of_this_size": round(EU_VARIANTS / per_core_hour / cores, 1)},
          "code": code_version()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
