"""The grid search at 15⁴ (the study's), 30⁴ and 56⁴ schedules: fixed cost, cost per schedule, memory.

The example vehicle on the NEDC automatic trace at 10 Hz (as bench_search.py), the fine grid off.
Grids around the study's centre: 50 rpm steps 500 below to 200 above (15 per gear), 25 rpm steps
500 below to 225 above (30) and 20 rpm steps 700 below to 400 above (56). Prints one JSON line per
size with the best of ``--repeat`` runs and the peak of memory numpy and Python allocated during a
run (tracemalloc), then a line fitting ``seconds = fixed + per_schedule × candidates`` over the sizes;
``best_fuel_g`` carries every digit so that two versions can be compared exactly.

Usage: python benchmarks/bench_grid.py [--repeat 3] [--sizes 15 30 56]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import sys
import time
import tracemalloc

import numpy as np

from _common import code_version, emit
from bench_search import STUDY_CENTER_KMH, setting

SIZES = {15: (50.0, 500.0, 200.0), 30: (25.0, 500.0, 225.0), 56: (20.0, 700.0, 400.0)}
"""Candidates per gear → (step_rpm, below_rpm, above_rpm)."""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", type=int, nargs="+", default=sorted(SIZES), choices=sorted(SIZES))
    args = parser.parse_args()
    from gsi_assess.search.grid import GridParams, run_grid

    s = setting()
    points = []
    for size in args.sizes:
        step, below, above = SIZES[size]
        params = GridParams(center_kmh=STUDY_CENTER_KMH, step_rpm=step, below_rpm=below, above_rpm=above,
                            fine_step_kmh=None)
        times = []
        for _ in range(args.repeat):
            start = time.perf_counter()
            r = run_grid(s, params)
            times.append(time.perf_counter() - start)
        tracemalloc.start()
        run_grid(s, params)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        points.append((r.candidates, min(times)))
        emit({"bench": "grid", "per_gear": size, "candidates": r.candidates, "viable": r.viable,
              "seconds": round(min(times), 4), "seconds_max": round(max(times), 4),
              "peak_alloc_mb": round(peak / 1e6, 1), "best_fuel_g": r.best.fuel_g["total"],
              "best_upshift_kmh": r.best.upshift_kmh, "pareto": len(r.pareto), "code": code_version()})
    if len(points) >= 2:
        n, t = np.array(points, dtype=float).T
        per, fixed = np.polyfit(n, t, 1)
        emit({"bench": "grid_fit", "fixed_s": round(float(fixed), 4), "per_schedule_us": round(float(per) * 1e6, 4),
              "code": code_version()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
