"""Mutation fuzz of the example dossiers and their CSV files: never a traceback, only exit 0 or a clean exit 2.

Each example dossier (``examples/berlingo/*.yaml``, ``examples/caddy/*.yaml``) is read as plain data
with its writers set to ``[json]``, and every node of it (mapping values, list items, the containers
themselves) is a candidate for a mutation: a wrong type, NaN, ±inf, a huge number, a negative one, zero,
an empty value, the node removed, text with control and bidi characters, a path outside the dossier's
folder, a very long text. The recorded CSV files the dossiers read are mutated cell by cell and line
by line the same way (NaN, huge, negative, empty, text, control characters, a missing or extra field,
a renamed column, no rows, binary garbage). A deterministic sample of these (``--seed``) is run through
``gsi-assess validate`` and a JSON-only run, each mutation in a copy of the example's folder.

An outcome is *clean* when both commands exit 0, or exit 2 with one ``gsi-assess: error:`` line (no
traceback, no control character, at most ``MESSAGE_CHARS`` characters); anything else (exit 1, a
traceback, a time-out, validate refusing what the run accepts or the reverse) is a finding, printed
with its mutation. Prints one JSON line per finding and one summary line (counts per outcome).

Usage: python benchmarks/fuzz_dossiers.py [--seed 12] [--per-dossier 120] [--csv 80] [--timeout 300]
Needs the example plugins (gsi-assess-berlingo, gsi-assess-caddy-tdi) installed.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import REPO, emit, python

EXAMPLES = [path for folder in ("berlingo", "caddy") for path in sorted((REPO / "examples" / folder).glob("*.yaml"))
            if "format: gsi-assess-dossier" in path.read_text(encoding="utf-8")]
"""The example dossiers (a fragment such as measurements-study.yaml is not one)."""
MESSAGE_CHARS = 2000
"""Longest error message counted as clean [characters]: a message quotes excerpts, never a file."""

CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f\u200b-\u200f\u202a-\u202e\u2066-\u2069]")

NASTY_TEXT = "x\x1b[2J\x1b[31m\u202eevil\x00\x07"
OUTSIDE_PATHS = ["../../../../etc/passwd", "/proc/self/environ", "/dev/zero", "../" * 8 + "tmp"]

VALUE_MUTATIONS = ["text", "bool", "list", "mapping", "null", "nan", "inf", "-inf", "huge", "huge_int",
                   "negative", "zero", "empty", "remove", "control_text", "outside_path", "long_text",
                   "tiny"]


def mutate_value(value, kind: str, rng: random.Random):
    """The replacement of ``value`` for mutation ``kind`` (``_REMOVE`` to delete it)."""
    if kind == "text":
        return "not-a-number"
    if kind == "bool":
        return True
    if kind == "list":
        return [value, value]
    if kind == "mapping":
        return {"x": value}
    if kind == "null":
        return None
    if kind == "nan":
        return math.nan
    if kind == "inf":
        return math.inf
    if kind == "-inf":
        return -math.inf
    if kind == "huge":
        return 1e300
    if kind == "huge_int":
        return 10 ** 30
    if kind == "negative":
        return -value if isinstance(value, (int, float)) and not isinstance(value, bool) and value else -1
    if kind == "zero":
        return 0
    if kind == "empty":
        return "" if isinstance(value, str) else [] if isinstance(value, list) else {} if isinstance(value, dict) else ""
    if kind == "remove":
        return _REMOVE
    if kind == "control_text":
        return (value if isinstance(value, str) else "v") + NASTY_TEXT
    if kind == "outside_path":
        return rng.choice(OUTSIDE_PATHS)
    if kind == "long_text":
        return "A" * 200_000
    if kind == "tiny":
        return 1e-300
    raise ValueError(kind)


_REMOVE = object()


def nodes(data, path=()) -> list[tuple]:
    """Every node's path below ``data`` (keys and list indices), containers included, root excluded."""
    out = []
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else ()
    for key, child in items:
        out.append(path + (key,))
        out.extend(nodes(child, path + (key,)))
    return out


def apply(data, path: tuple, kind: str, rng: random.Random):
    """A deep copy of ``data`` with the node at ``path`` mutated by ``kind``."""
    data = copy.deepcopy(data)
    parent = data
    for key in path[:-1]:
        parent = parent[key]
    new = mutate_value(parent[path[-1]], kind, rng)
    if new is _REMOVE:
        del parent[path[-1]]
    else:
        parent[path[-1]] = new
    return data


def dotted(path: tuple) -> str:
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path).lstrip(".")


CSV_MUTATIONS = ["cell_nan", "cell_inf", "cell_huge", "cell_negative", "cell_empty", "cell_text", "cell_control",
                 "row_short", "row_long", "header_renamed", "header_dropped_column", "header_only", "empty_file",
                 "binary", "utf16", "duplicate_header", "long_line", "row_duplicated"]


def mutate_csv(text: str, kind: str, rng: random.Random) -> bytes:
    """``text`` (a CSV file with comment lines ``#``) mutated by ``kind``."""
    lines = text.splitlines()
    header_at = next(i for i, line in enumerate(lines) if line and not line.startswith("#"))
    rows = list(range(header_at + 1, len(lines)))
    row = rng.choice(rows) if rows else header_at
    fields = lines[row].split(",")
    col = rng.randrange(len(fields))
    cells = {"cell_nan": "nan", "cell_inf": "inf", "cell_huge": "1e308", "cell_empty": "", "cell_text": "abc",
             "cell_control": "1\x1b[2J\u202e"}
    if kind in cells:
        fields[col] = cells[kind]
    elif kind == "cell_negative":
        fields[col] = "-" + fields[col].lstrip("-")
    elif kind == "row_short":
        fields = fields[:-1]
    elif kind == "row_long":
        fields = fields + ["7"]
    elif kind == "header_renamed":
        row = header_at
        fields = lines[row].split(",")
        fields[col] = "renamed\x1b[0m"
    elif kind == "header_dropped_column":
        lines = [",".join(f for j, f in enumerate(line.split(",")) if j != col) if i >= header_at else line
                 for i, line in enumerate(lines)]
        return ("\n".join(lines) + "\n").encode()
    elif kind == "header_only":
        return ("\n".join(lines[:header_at + 1]) + "\n").encode()
    elif kind == "empty_file":
        return b""
    elif kind == "binary":
        return bytes(rng.randrange(256) for _ in range(4096))
    elif kind == "utf16":
        return text.encode("utf-16")
    elif kind == "duplicate_header":
        lines.insert(header_at + 1, lines[header_at])
        return ("\n".join(lines) + "\n").encode()
    elif kind == "long_line":
        fields[col] = "9" * 300_000
    elif kind == "row_duplicated":
        lines.insert(row, lines[row])
        return ("\n".join(lines) + "\n").encode()
    else:
        raise ValueError(kind)
    lines[row] = ",".join(fields)
    return ("\n".join(lines) + "\n").encode("utf-8")


WORKER = r"""
import contextlib, io, json, resource, sys, traceback
resource.setrlimit(resource.RLIMIT_AS, (int(sys.argv[1]) << 20, int(sys.argv[1]) << 20))
from gsi_assess.cli import main
for line in sys.stdin:
    argv = json.loads(line)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 2
        except BaseException:
            traceback.print_exc()
            code = -1
    sys.__stdout__.write(json.dumps({"code": code, "err": err.getvalue()[-20000:]}) + "\n")
    sys.__stdout__.flush()
"""
"""Runs command lines from stdin one after another in one interpreter (imports paid once), under an
address-space limit, and answers each with its exit code and stderr."""


class Worker:
    def __init__(self, memory_mb: int, timeout: float):
        self.memory_mb, self.timeout, self.proc = memory_mb, timeout, None

    def _start(self) -> None:
        self.proc = subprocess.Popen([python(), "-c", WORKER, str(self.memory_mb)], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                                     cwd=tempfile.gettempdir())

    def run(self, argv: list[str]) -> dict:
        import select

        if self.proc is None or self.proc.poll() is not None:
            self._start()
        self.proc.stdin.write(json.dumps(argv) + "\n")
        self.proc.stdin.flush()
        ready, _, _ = select.select([self.proc.stdout], [], [], self.timeout)
        line = self.proc.stdout.readline() if ready else ""
        if not line:
            self.proc.kill()
            self.proc.wait()
            self.proc = None
            return {"code": "timeout" if not ready else "died", "err": ""}
        return json.loads(line)

    def close(self) -> None:
        if self.proc is not None:
            self.proc.stdin.close()
            self.proc.wait(timeout=60)


def clean_refusal(result: dict) -> str | None:
    """Why an exit-2 outcome is not clean, or None."""
    err = result["err"]
    if "Traceback" in err:
        return "traceback"
    errors = [line for line in err.splitlines() if line.startswith("gsi-assess: error: ")]
    others = [line for line in err.splitlines() if line.strip() and not line.startswith("gsi-assess: ")]
    if len(errors) != 1 or others:
        return "not one error line"
    if len(errors[0]) > MESSAGE_CHARS:
        return f"message of {len(errors[0])} characters"
    if CONTROL.search(err):
        return "control character in the message"
    return None


def classify(validate: dict, run: dict) -> str:
    codes = (validate["code"], run["code"])
    for result in (validate, run):
        if result["code"] not in (0, 2):
            return f"exit {result['code']}"
        if result["code"] == 2 and clean_refusal(result):
            return clean_refusal(result)
    if codes == (0, 0):
        return "accepted"
    if codes == (2, 2):
        return "refused"
    if codes == (0, 2):
        return "refused by the run only"
    return "validate refuses what the run accepts"


CLEAN = {"accepted", "refused", "refused by the run only"}


def plain_dossier(path: Path) -> dict:
    import yaml

    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    data["outputs"] = {**data.get("outputs", {}), "writers": ["json"]}
    return data


def csv_inputs(folder: Path) -> list[Path]:
    return sorted(folder.glob("dyno/*.csv"))


def main() -> None:
    import yaml

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=12)
    parser.add_argument("--per-dossier", type=int, default=120, help="dossier mutations per example dossier")
    parser.add_argument("--csv", type=int, default=80, help="CSV mutations in all")
    parser.add_argument("--timeout", type=float, default=300.0, help="per command [s] (a hang is a finding)")
    parser.add_argument("--all", action="store_true", help="print every outcome, not only the findings")
    parser.add_argument("--memory-mb", type=int, default=4096, help="address-space limit of the worker [MiB]")
    args = parser.parse_args()
    rng = random.Random(args.seed)
    worker = Worker(args.memory_mb, args.timeout)
    counts: dict[str, int] = {}
    findings = 0
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="gsi-fuzz-") as tmp:
        root = Path(tmp)
        jobs = []  # (example dossier, folder copy, description, dossier data, csv file, csv bytes)
        for example in EXAMPLES:
            base = plain_dossier(example)
            space = [(p, k) for p in nodes(base) for k in VALUE_MUTATIONS]
            for path, kind in rng.sample(space, min(args.per_dossier, len(space))):
                jobs.append((example, f"{example.parent.name}/{example.name} {dotted(path)} <- {kind}",
                             apply(base, path, kind, rng), None, None))
        with_csv = [e for e in EXAMPLES if "recordings" in json.dumps(plain_dossier(e).get("model", {}))]
        for _ in range(args.csv):
            example = rng.choice(with_csv)
            target = rng.choice(csv_inputs(example.parent))
            kind = rng.choice(CSV_MUTATIONS)
            data = mutate_csv(target.read_text(encoding="utf-8"), kind, rng)
            jobs.append((example, f"{example.parent.name}/{target.relative_to(example.parent)} <- {kind} "
                                  f"(read by {example.name})", plain_dossier(example), target, data))
        copies = {}
        for n, (example, what, data, csv_file, csv_bytes) in enumerate(jobs):
            folder = copies.get(example.parent)
            if folder is None:
                folder = copies[example.parent] = root / example.parent.name
                shutil.copytree(example.parent, folder)
            dossier = folder / f"fuzz-{n}.yaml"
            dossier.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=False), encoding="utf-8")
            original = None
            if csv_file is not None:
                target = folder / csv_file.relative_to(example.parent)
                original = target.read_bytes()
                target.write_bytes(csv_bytes)
            out = root / f"out-{n}"
            validate = worker.run(["validate", str(dossier)])
            run = worker.run([str(dossier), "-o", str(out), "--quiet"])
            if original is not None:
                target.write_bytes(original)
            dossier.unlink()
            shutil.rmtree(out, ignore_errors=True)
            outcome = classify(validate, run)
            counts[outcome] = counts.get(outcome, 0) + 1
            if outcome in CLEAN and (args.all or outcome == "refused by the run only"):
                emit({"outcome": outcome, "mutation": what, "validate": validate["code"], "run": run["code"],
                      "err": (validate["err"] or run["err"])[-300:]})
            if outcome not in CLEAN:
                findings += 1
                bad = validate if validate["code"] != 0 and classify(validate, validate) not in CLEAN else run
                emit({"finding": outcome, "mutation": what, "validate": validate["code"], "run": run["code"],
                      "err": bad["err"][-3000:]})
    worker.close()
    emit({"benchmark": "fuzz_dossiers", "seed": args.seed, "mutations": len(jobs), "outcomes": counts,
          "findings": findings, "wall_s": round(time.perf_counter() - start, 1)})


if __name__ == "__main__":
    main()
