"""The DP bound over gear sequences on the example (NEDC automatic at 10 Hz, 1 s dwell, 1100 rpm).

Prints one JSON line: best of ``--repeat`` runs, and the bound with every digit (``fuel_g``) plus a
checksum of the gear sequence, so that two versions can be compared exactly.

Usage: python benchmarks/bench_dp.py [--repeat 3] [--dwell 1.0]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import time

from _common import code_version, emit
from bench_search import setting


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--dwell", type=float, default=1.0)
    args = parser.parse_args()
    from gsi_assess.search.dp import DpParams, run_dp

    s = setting()
    times = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        result, gears = run_dp(s, DpParams(min_dwell_s=args.dwell))
        times.append(time.perf_counter() - start)
    emit({"bench": "dp", "samples": s.fields.intervals, "dwell_s": args.dwell, "seconds": round(min(times), 4),
          "seconds_max": round(max(times), 4), "fuel_g": result.fuel_g["total"],
          "verified_fuel_g": result.verified_fuel_g, "shifts": result.shifts,
          "gears_sha256": hashlib.sha256(gears.astype("int8").tobytes()).hexdigest()[:16], "code": code_version()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
