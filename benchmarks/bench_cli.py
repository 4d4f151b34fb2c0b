"""The small commands: start-up time, and which heavy libraries each one imports.

Prints one JSON line per command::

  {"bench": "cli --help", "runs": 7, "median_s": …, "min_s": …, "max_s": …, "cpu_median_s": …, "heavy_imports": [...]}

Each command runs ``--repeat`` times as a fresh ``python -m gsi_assess …`` process (interpreter
start-up included, as a user meets it), the commands interleaved so that a change of load on the
shared machine affects all of them alike; ``median_s``/``min_s``/``max_s`` are wall times of those
processes, ``cpu_median_s`` their median CPU time (user + system: less sensitive to other work).
``heavy_imports`` lists which of matplotlib, WeasyPrint, Dask, pymoo, pyHanko, scipy.stats, pandas
and pyarrow the command loaded (one extra, uncounted run). Compare two versions of the code with
``interleave.py``.

Usage: python benchmarks/bench_cli.py [--repeat N] [--dossier PATH]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import time
from pathlib import Path

from _common import EXAMPLE_DOSSIER, emit, python

HEAVY = ("matplotlib", "weasyprint", "dask", "distributed", "pymoo", "pyhanko", "scipy.stats", "pandas", "pyarrow")

PROBE = """
import atexit, sys
def _report():
    sys.__stderr__.write("HEAVY=" + ",".join(m for m in {heavy!r} if m in sys.modules) + "\\n")
atexit.register(_report)
from gsi_assess.cli import main
try:
    code = main({argv!r})
except SystemExit as exc:
    code = exc.code
sys.stdout.flush()
sys.exit(code)
"""


def commands(dossier: Path) -> dict[str, list[str]]:
    return {
        "--help": ["--help"],
        "--version": ["--version"],
        "cycle --list": ["cycle", "--list"],
        "plugins": ["plugins"],
        "schema": ["schema"],
        "validate": ["validate", str(dossier)],
    }


def wall_s(argv: list[str]) -> tuple[float, float]:
    """Wall and CPU time of one ``python -m gsi_assess ARGV`` process (its output discarded: ``schema`` prints
    more than a pipe holds)."""
    start = time.perf_counter()
    proc = subprocess.Popen([python(), "-m", "gsi_assess", *argv], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"bench_cli: gsi-assess {' '.join(argv)} failed")
    return time.perf_counter() - start, usage.ru_utime + usage.ru_stime


def heavy_imports(argv: list[str]) -> list[str]:
    out = subprocess.run([python(), "-c", PROBE.format(heavy=HEAVY, argv=argv)], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True, check=False)
    line = next((x for x in out.stderr.splitlines() if x.startswith("HEAVY=")), "HEAVY=?")
    return [m for m in line[len("HEAVY="):].split(",") if m]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="runs per command (the median is reported)")
    ap.add_argument("--dossier", type=Path, default=EXAMPLE_DOSSIER, help="dossier for `validate`")
    args = ap.parse_args(argv)
    cmds = commands(args.dossier)
    for cmd in cmds.values():  # warm the file cache once; not counted
        wall_s(cmd)
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in cmds}
    for _ in range(max(1, args.repeat)):
        for name, cmd in cmds.items():
            times[name].append(wall_s(cmd))
    for name, cmd in cmds.items():
        t = [wall for wall, _ in times[name]]
        cpu = [c for _, c in times[name]]
        emit({"bench": f"cli {name}", "runs": len(t), "median_s": round(statistics.median(t), 3),
              "min_s": round(min(t), 3), "max_s": round(max(t), 3), "cpu_median_s": round(statistics.median(cpu), 3),
              "heavy_imports": heavy_imports(cmd)})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
