"""What a hostile dossier costs now that it is refused before the computation.

Builds, from the example dossier, the requests that once exhausted a machine (a 50 MB dossier, an
alias bomb in a plugin section, an inline full-load curve of 10⁶ points, a 10⁷-row trip, a grid
with a 10⁻⁹ rpm step, a fine grid of 10⁻⁶ km/h) and runs ``gsi-assess validate`` on each in a
fresh process, the cases interleaved, ``--repeat`` rounds. Prints one JSON line per case: the exit
code, the medians and ranges of wall time [s], CPU time [s] and peak resident memory [MiB] (the
child's own high-water mark, VmHWM: ``ru_maxrss`` would carry a forking parent's peak over exec).

Usage: python benchmarks/bench_hostile.py [--repeat 5]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import EXAMPLE_DOSSIER, code_version, emit, python

CHILD = """
import contextlib, io, sys
from gsi_assess.cli import main
err = io.StringIO()
with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
    code = main(sys.argv[1:])
with open("/proc/self/status") as status:
    peak_kb = next(line.split()[1] for line in status if line.startswith("VmHWM:"))
print(code, peak_kb, err.getvalue().strip().splitlines()[-1][:160] if err.getvalue().strip() else "")
"""


def build(root: Path) -> dict[str, Path]:
    """The hostile dossiers (name → path), each in its own folder."""
    text = EXAMPLE_DOSSIER.read_text(encoding="utf-8")
    cases: dict[str, str] = {}
    cases["50 MB dossier"] = text + ("# " + "x" * 1000 + "\n") * 50_000
    bomb = ["  a0: &a0 [x, x, x, x, x, x, x, x, x, x]"] + [
        f"  a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 10)}]" for k in range(1, 9)]
    cases["alias bomb in model"] = text.replace("model:\n", "model:\n" + "\n".join(bomb) + "\n", 1)
    points = 10**6
    curve = ("vehicle:\n  name: x\n  test_mass_kg: 1454\n  engine:\n    full_load:\n      speed_rpm: ["
             + ", ".join(str(800 + k) for k in range(points)) + "]\n")
    cases["full-load curve of 10^6 points"] = text.replace("vehicle: berlingo", curve, 1)
    cases["grid step_rpm 1e-9"] = text.replace("step_rpm: 50", "step_rpm: 1.0e-9", 1)
    cases["fine_step_kmh 1e-6"] = text.replace("fine_step_kmh: 0.1", "fine_step_kmh: 1.0e-6", 1)
    cases["10^7-row trip"] = text.replace("  - name: nedc_automatic", "  - name: csv\n    file: trip.csv\n"
                                          "    baseline: STD\n  - name: nedc_automatic", 1)
    paths = {}
    for name, body in cases.items():
        folder = root / name.replace(" ", "_").replace("^", "")
        folder.mkdir()
        (folder / "dossier.yaml").write_text(body, encoding="utf-8")
        shutil.copytree(EXAMPLE_DOSSIER.parent / "dyno", folder / "dyno")  # a link out would be refused
        paths[name] = folder / "dossier.yaml"
    (paths["10^7-row trip"].parent / "trip.csv").write_bytes(b"time_s,speed_kmh\n" + b"0,0\n" * 10**7)
    return paths


def run(path: Path) -> dict:
    start = time.perf_counter()
    proc = subprocess.run([python(), "-c", CHILD, "validate", str(path)], capture_output=True, text=True,
                          cwd=path.parent, timeout=600)
    wall = time.perf_counter() - start
    code, peak_kb, message = proc.stdout.strip().split(" ", 2) + [""] * max(0, 3 - len(proc.stdout.split(" ", 2)))
    return {"exit": int(code), "wall_s": wall, "peak_rss_mib": float(peak_kb) / 1024.0, "message": message}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-hostile-") as tmp:
        cases = build(Path(tmp))
        runs: dict[str, list[dict]] = {name: [] for name in cases}
        for _ in range(args.repeat):
            for name, path in cases.items():  # interleaved: every round runs each case once
                runs[name].append(run(path))
        for name, results in runs.items():
            wall = [r["wall_s"] for r in results]
            rss = [r["peak_rss_mib"] for r in results]
            emit({"bench": "hostile", "case": name, "exit": sorted({r["exit"] for r in results}),
                  "wall_s_median": round(statistics.median(wall), 3), "wall_s_range": [round(min(wall), 3),
                                                                                    round(max(wall), 3)],
                  "peak_rss_mib_median": round(statistics.median(rss), 1),
                  "peak_rss_mib_range": [round(min(rss), 1), round(max(rss), 1)],
                  "message": results[0]["message"], "runs": len(results), "code": code_version()})


if __name__ == "__main__":
    sys.exit(main())
