"""Speed of the search strategies on the example vehicle, NEDC automatic trace at 10 Hz.

Prints one JSON line per run, e.g.
  {"strategy": "grid", "samples": 11800, "candidates": 50625, "viable": ..., "seconds": ..., ...}

Usage: python benchmarks/bench_search.py [--strategy grid|genetic|dp|simulate] [--repeat N]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from gsi_assess.builtins.quadratic_backend import QuadraticParams, build_quadratic
from gsi_assess.dossier import VehicleSection
from gsi_assess.nedc import nedc_automatic, nedc_manual
from gsi_assess.plugins import build_registry
from gsi_assess.search.common import SearchSetting
from gsi_assess.search.dp import DpParams, run_dp
from gsi_assess.search.genetic import GeneticParams, run_genetic
from gsi_assess.search.grid import GridParams, run_grid
from gsi_assess.shifting import standard_sequence, threshold_gears
from gsi_assess.simulate import evaluate, gear_fields

STUDY_CENTER_KMH = [15.1, 32.7, 50.1, 68.5]
"""The study's Table 3 STD column: the grid centre it searched around."""


def setting():
    registry = build_registry()
    supplied = registry.get("vehicle", "berlingo").load()
    vehicle = VehicleSection.model_validate(supplied["vehicle"]).to_vehicle()
    model = build_quadratic(QuadraticParams.model_validate(supplied["model"]), vehicle, None)
    cycle = nedc_automatic().resample(10)
    fields = gear_fields(cycle, vehicle, model)
    baseline = standard_sequence(cycle, nedc_manual())
    return SearchSetting(cycle, fields, vehicle, baseline, STUDY_CENTER_KMH, 1100.0, None, ["part1", "part2"])


def best_of(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return min(times), out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strategy", choices=["grid", "fine", "genetic", "dp", "simulate"], default="grid")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    s = setting()
    samples = s.fields.intervals
    if args.strategy in ("grid", "fine"):
        params = GridParams(center_kmh=STUDY_CENTER_KMH, fine_step_kmh=0.1 if args.strategy == "fine" else None)
        seconds, r = best_of(lambda: run_grid(s, params), args.repeat)
        line = {"strategy": args.strategy, "samples": samples, "candidates": r.candidates, "viable": r.viable,
                "seconds": round(seconds, 4), "schedules_per_second": round(r.candidates / seconds),
                "best_fuel_g": round(r.best.fuel_g["total"], 3)}
        if r.fine is not None:
            line.update({"fine_combinations": r.fine.combinations,
                         "fine_best_fuel_g": round(r.fine.best.fuel_g["total"], 3),
                         "fine_verified_fuel_g": round(r.fine.verified_fuel_g, 3)})
    elif args.strategy == "genetic":
        grid = run_grid(s, GridParams(center_kmh=STUDY_CENTER_KMH, fine_step_kmh=None))
        params = GeneticParams(center_kmh=STUDY_CENTER_KMH)
        seconds, r = best_of(lambda: run_genetic(s, params), args.repeat)
        line = {"strategy": "genetic", "samples": samples, "evaluations": r.evaluations,
                "grid_candidates": grid.candidates, "seconds": round(seconds, 4),
                "schedules_per_second": round(r.evaluations / seconds), "best_fuel_g": round(r.best.fuel_g["total"], 3),
                "grid_best_fuel_g": round(grid.best.fuel_g["total"], 3),
                "vs_grid_pct": round((r.best.fuel_g["total"] / grid.best.fuel_g["total"] - 1) * 100, 4)}
    elif args.strategy == "dp":
        seconds, (r, _) = best_of(lambda: run_dp(s, DpParams()), args.repeat)
        line = {"strategy": "dp", "samples": samples, "seconds": round(seconds, 4),
                "best_fuel_g": round(r.fuel_g["total"], 3), "verified_fuel_g": round(r.verified_fuel_g, 3)}
    else:
        gears = threshold_gears(s.fields.speed_m_s, np.array([19.3, 30.0, 36.9, 50.0]) / 3.6, 0.5 / 3.6,
                                s.baseline_sequence.declutched)
        seconds, r = best_of(lambda: evaluate(s.fields, gears), max(args.repeat, 20))
        physics, _ = best_of(lambda: gear_fields(s.cycle, s.vehicle, build_quadratic(
            QuadraticParams.model_validate(build_registry().get("vehicle", "berlingo").load()["model"]), s.vehicle,
            None)), 3)
        line = {"strategy": "simulate", "samples": samples, "seconds": round(seconds, 6),
                "per_gear_physics_seconds": round(physics, 4), "fuel_g": round(float(r.fuel_kg[0]) * 1000, 3)}
    print(json.dumps(line))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
