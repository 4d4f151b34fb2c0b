"""Benchmark: the GTR 15 Annex 2 gear calculation on all 125 reference cases.

Usage: ``python benchmarks/bench_gtr15.py [--cases DIR] [--repeat N]``; without ``--cases`` the
reference cases in ``tests/data/gtr15/reference-cases.tar.xz`` are extracted to a temporary folder.

Prints one JSON line: ``cases``, ``seconds`` (wall time of reading and computing
all cases, best of ``--repeat`` runs), ``cases_per_second``, and for information
``trace_seconds`` (1 Hz samples computed) and ``load_seconds``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tarfile
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gsi_assess.gtr15 import calculate_gears, load_cases  # noqa: E402

ARCHIVE = Path(__file__).resolve().parents[1] / "tests" / "data" / "gtr15" / "reference-cases.tar.xz"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=Path, default=None,
                    help="case directory (matlab/src layout); default: the reference cases in tests/data")
    ap.add_argument("--repeat", type=int, default=3, help="runs; the best is reported")
    args = ap.parse_args(argv)
    if args.cases is None:
        with tempfile.TemporaryDirectory() as tmp:
            with tarfile.open(ARCHIVE, "r:xz") as archive:
                archive.extractall(tmp, filter="data")
            args.cases = Path(tmp) / "matlab" / "src"
            return _bench(args)
    return _bench(args)


def _bench(args) -> int:
    best = None
    for _ in range(max(1, args.repeat)):
        t0 = time.perf_counter()
        cases = load_cases(args.cases)
        t1 = time.perf_counter()
        samples = 0
        for c in cases.values():
            samples += len(calculate_gears(c.vehicle, c.trace_kmh, c.phase_lengths_s, c.settings).gears)
        t2 = time.perf_counter()
        if best is None or t2 - t0 < best[0]:
            best = (t2 - t0, t1 - t0, samples, len(cases))
    total, load, samples, n = best
    print(json.dumps({"cases": n, "seconds": round(total, 3), "cases_per_second": round(n / total, 1),
                      "trace_seconds": samples, "load_seconds": round(load, 3)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
