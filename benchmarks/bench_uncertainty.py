"""Benchmark: what the intervals on modelled results cost.

Usage: ``python benchmarks/bench_uncertainty.py [--repeat 7] [--replicates 200 1000] [--example]
[--compare PATH]``

* ``step`` lines: the example dossier resolved and computed once; then, interleaved ``--repeat``
  times, the uncertainty step alone (replicates drawn and refitted, cross-validation, every
  schedule of every cycle evaluated under every replicate, intervals and budgets built) for each
  ``--replicates``. Median, min and max [s].
* ``drivers`` lines: the driver-response Monte Carlo on the example's NEDC (advice C, fallback STD, the
  default driver model) for 1 000, 10 000 and 100 000 drivers, and the whole driver-response step as the
  pipeline runs it (2 000 drivers plus an 11-point compliance curve of 500 drivers each, and the mean's
  interval). Median, min and max [s], and drivers per second.
* ``example`` lines (``--example``): the whole example run (``gsi-assess examples/berlingo/dossier.yaml``,
  every writer, signed PDF) as a fresh process, with the intervals and the driver response on, and both
  switched off (``enabled: false`` in a copy: the run as it was before them), interleaved; with ``--compare PATH`` also the code
  tree at PATH (e.g. a checkout of main before the intervals), run with ``PYTHONPATH=PATH``.
  Median, min and max wall and CPU time [s].

The machine is shared: the load average is printed with each line; compare medians of interleaved runs.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "berlingo" / "dossier.yaml"


def emit(line: dict) -> None:
    print(json.dumps({**line, "loadavg_1min": round(os.getloadavg()[0], 2), "cores": os.cpu_count()}), flush=True)


def stats(values: list[float]) -> dict:
    v = sorted(values)
    return {"median": round(v[len(v) // 2], 4), "min": round(v[0], 4), "max": round(v[-1], 4), "runs": len(v)}


def bench_step(repeat: int, replicates: list[int]) -> None:
    sys.path.insert(0, str(REPO))
    from gsi_assess.dossier import load_dossier
    from gsi_assess.pipeline import compute, resolve
    from gsi_assess.plugins import build_registry
    from gsi_assess.uncertainty.assess import assess_uncertainty

    registry = build_registry()
    plan = resolve(load_dossier(EXAMPLE), registry)
    computation = compute(plan)
    result, artefacts = computation.result, computation.cycles
    cycles = result.cycles
    times: dict[int, list[float]] = {r: [] for r in replicates}
    d = plan.loaded.dossier
    for _ in range(repeat):
        for r in replicates:
            object.__setattr__(d, "uncertainty", d.uncertainty.model_copy(update={"replicates": r}))
            start = time.perf_counter()
            assess_uncertainty(plan, cycles, artefacts)
            times[r].append(time.perf_counter() - start)
    for r in replicates:
        emit({"bench": "uncertainty_step", "dossier": "examples/berlingo/dossier.yaml", "replicates": r,
              "schedules": sum(len(c.schedules) for c in cycles.values()), "cycles": len(cycles),
              "seconds": stats(times[r])})


def bench_drivers(repeat: int) -> None:
    sys.path.insert(0, str(REPO))
    import numpy as np

    from gsi_assess.driver.assess import DriverSimulation, assess_driver_response
    from gsi_assess.driver.situation import advice_situation
    from gsi_assess.dossier import load_dossier
    from gsi_assess.pipeline import compute, resolve
    from gsi_assess.plugins import build_registry
    from gsi_assess.uncertainty.assess import assess_uncertainty

    plan = resolve(load_dossier(EXAMPLE), build_registry())
    result, artefacts = compute(plan)
    art = artefacts["nedc_automatic"]
    fields, seq = art.fields, art.sequences
    situation = advice_situation(np.arange(fields.intervals) * fields.dt_s, fields.dt_s, fields.speed_m_s,
                                 seq["C"], seq["STD"])
    sim = DriverSimulation(fields, situation)
    counts = (1000, 10000, 100000)
    times: dict[int, list[float]] = {n: [] for n in counts}
    step: list[float] = []
    _, mu = assess_uncertainty(plan, result.cycles, artefacts)
    for _ in range(repeat):
        for n in counts:
            start = time.perf_counter()
            sim.run(plan.driver_model, np.random.default_rng(1), n, "driver_response")
            times[n].append(time.perf_counter() - start)
        start = time.perf_counter()
        assess_driver_response(plan, result.cycles, artefacts, result.gsi_schedule, mu)
        step.append(time.perf_counter() - start)
    for n in counts:
        emit({"bench": "driver_monte_carlo", "cycle": "nedc_automatic", "intervals": fields.intervals,
              "advice_segments": situation.segments, "drivers": n, "seconds": stats(times[n]),
              "drivers_per_second": round(n / stats(times[n])["median"])})
    emit({"bench": "driver_response_step", "dossier": "examples/berlingo/dossier.yaml",
          "drivers": plan.loaded.dossier.driver_response.drivers,
          "curve": [plan.loaded.dossier.driver_response.curve_points, plan.loaded.dossier.driver_response.curve_drivers],
          "seconds": stats(step)})


def _run(argv, env, cwd) -> tuple[float, float]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(argv, env=env, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _signing_args(tree: Path, work: Path) -> list[str]:
    """``--test-pki DIR`` where the tree's command line has it (the signing key is the authority's, not the
    dossier's); older trees sign with the dossier's test_pki."""
    cli = (tree / "gsi_assess" / "cli.py").read_text(encoding="utf-8")
    return ["--test-pki", str(work / "test-pki")] if "--test-pki" in cli else []


def bench_example(repeat: int, compare: str | None) -> None:
    work = Path(tempfile.mkdtemp(prefix="bench-uncertainty-"))
    try:
        shutil.copytree(EXAMPLE.parent, work / "berlingo", ignore=shutil.ignore_patterns("gsi-out", "OUT*"))
        on = work / "berlingo" / "dossier.yaml"
        off = work / "berlingo" / "dossier-off.yaml"
        d = yaml.safe_load(on.read_text())
        d["uncertainty"] = {"enabled": False}
        d["driver_response"] = {"enabled": False}
        off.write_text(yaml.safe_dump(d, sort_keys=False))
        variants = {"intervals and drivers on": (on, REPO), "both off": (off, REPO)}
        if compare:
            # The other tree runs its own example dossier (an older one may not know the new sections).
            tree = Path(compare).resolve()
            shutil.copytree(tree / "examples" / "berlingo", work / "compare",
                            ignore=shutil.ignore_patterns("gsi-out", "OUT*", "keys"))
            variants["compare tree (its own example)"] = (work / "compare" / "dossier.yaml", tree)
        exe = [sys.executable, "-m", "gsi_assess"]
        results = {k: ([], []) for k in variants}
        for i in range(repeat):
            for k, (name, (dossier, tree)) in enumerate(variants.items()):
                env = dict(os.environ)
                env["PYTHONPATH"] = str(tree)
                argv = exe + [str(dossier), "-o", str(work / f"out-{i}-{k}")] + _signing_args(Path(tree), work)
                wall, cpu = _run(argv, env, work)
                results[name][0].append(wall)
                results[name][1].append(cpu)
        for name, (wall, cpu) in results.items():
            emit({"bench": "example_run", "variant": name, "tree": str(variants[name][1]),
                  "wall_s": stats(wall), "cpu_s": stats(cpu)})
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--replicates", type=int, nargs="+", default=[200, 1000])
    ap.add_argument("--example", action="store_true", help="also time whole example runs (slow: ~20 s each)")
    ap.add_argument("--compare", help="code tree to compare the example run with (PYTHONPATH)")
    args = ap.parse_args(argv)
    bench_step(args.repeat, args.replicates)
    bench_drivers(args.repeat)
    if args.example:
        bench_example(args.repeat, args.compare)
    return 0


if __name__ == "__main__":
    sys.exit(main())
