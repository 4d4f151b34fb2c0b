"""Run a benchmark against several versions of the code, interleaved, and summarise the medians.

The machine is shared, so one version measured after another would also measure the load in
between. This runs ``SCRIPT ARGS`` once per version per round, alternating the order every round,
with ``PYTHONPATH`` set to the version's source tree (an export of another commit, e.g.
``git archive COMMIT | tar -x -C /tmp/before``, or this checkout) and, after a ``:``, the example
plugin of the same tree, and prints one JSON line per version and output line of the script: the
median and the min–max spread of every number.

Usage: python benchmarks/interleave.py --runs 5 \\
           --tree before=/tmp/before:/tmp/before/plugins/gsi-assess-berlingo \\
           --tree after=.:plugins/gsi-assess-berlingo -- benchmarks/bench_dp.py --repeat 1
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from _common import machine


def _flatten(line: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in line.items():
        if isinstance(value, dict):
            out.update(_flatten(value, f"{prefix}{key}."))
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            out[f"{prefix}{key}"] = value
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--tree", action="append", required=True, metavar="NAME=PATH")
    parser.add_argument("command", nargs=argparse.REMAINDER)
    args = parser.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    trees = [(name, os.pathsep.join(str(Path(p).resolve()) for p in path.split(os.pathsep)))
             for name, path in (t.split("=", 1) for t in args.tree)]
    lines: dict[str, list[list[dict]]] = {name: [] for name, _ in trees}
    for r in range(args.runs):
        order = trees if r % 2 == 0 else trees[::-1]
        for name, path in order:
            env = {**os.environ, "PYTHONPATH": path}
            out = subprocess.run([sys.executable, *command], env=env, capture_output=True, text=True, check=False)
            if out.returncode != 0:
                raise SystemExit(f"{name}: {' '.join(command)} failed:\n{out.stderr[-3000:]}")
            lines[name].append([json.loads(x) for x in out.stdout.splitlines() if x.startswith("{")])
    for name, runs in lines.items():
        for k in range(min(len(r) for r in runs)):
            values: dict[str, list] = {}
            for run in runs:
                for key, value in _flatten(run[k]).items():
                    values.setdefault(key, []).append(value)
            summary = {key: {"median": statistics.median(v), "min": min(v), "max": max(v)}
                       for key, v in values.items() if key not in ("cores",)}
            label = {key: runs[0][k][key] for key in ("bench", "per_gear") if key in runs[0][k]}
            print(json.dumps({"version": name, "runs": len(runs), **label, "summary": summary,
                              "machine": machine()}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
