"""Hostile dossiers: each refused with exit 2 and one clear message, nothing written, memory bounded.

The corpus is generated in temporary folders at test time. Cases where memory is not the
point run in-process through the CLI's ``main()``; the cases that would have exhausted
memory or hung run in one subprocess each, whose peak resident set size is asserted below
:data:`PEAK_RSS_BOUND_MB` (the bound the README's *Limits* section documents).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from gsi_assess.cli import main

PEAK_RSS_BOUND_MB = 400
"""Documented bound on the peak resident memory of a run that refuses a hostile dossier [MB]."""


_MEASURED = """
import sys
from gsi_assess.cli import main
try:
    code = main(sys.argv[2:])
finally:
    with open("/proc/self/status") as status:
        peak_kb = next(line.split()[1] for line in status if line.startswith("VmHWM:"))
    with open(sys.argv[1], "w") as handle:
        handle.write(peak_kb)
sys.exit(code)
"""
"""The child reports the high-water mark of its own memory (VmHWM). Not ``ru_maxrss``: Linux carries
a process's peak over ``exec``, so a child forked from a large pytest process would report the
parent's size, not its own."""


def run_isolated(args: list[str], cwd: Path) -> tuple[int, str, float]:
    """Run ``gsi-assess ARGS`` in a fresh interpreter: (exit code, stderr, peak RSS [MB]).

    The child reports its own peak resident set size when it ends (:data:`_MEASURED`). The timeout only stops a
    hang from stalling the suite; nothing here asserts on time."""
    rss_file = cwd / ".peak-rss"
    try:
        proc = subprocess.run([sys.executable, "-c", _MEASURED, str(rss_file), *args], cwd=cwd,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=300)
    except subprocess.TimeoutExpired:
        pytest.fail(f"gsi-assess {' '.join(args)} did not finish")
    peak_kb = float(rss_file.read_text())
    rss_file.unlink()
    return proc.returncode, proc.stderr.decode("utf-8", errors="replace"), peak_kb / 1024.0


def _single_error(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert "Traceback" not in err, err
    assert len(lines) == 1 and lines[0].startswith("gsi-assess: error: "), err
    return lines[0]


def test_a_fifo_given_as_the_dossier_is_refused_without_hanging(tmp_path):
    os.mkfifo(tmp_path / "dossier.yaml")
    code, err, peak_mb = run_isolated(["validate", "dossier.yaml"], tmp_path)
    assert code == 2
    assert "FIFO" in _single_error(err)
    assert peak_mb < PEAK_RSS_BOUND_MB


def _run_bad(path: Path, capsys, *extra: str) -> str:
    out_dir = path.parent / "OUT"
    code = main([str(path), "-o", str(out_dir), *extra])
    err = capsys.readouterr().err
    assert code == 2, err
    assert not out_dir.exists()
    return _single_error(err)


def test_a_huge_header_line_in_a_trip_is_not_echoed(example_copy, capsys):
    trip = example_copy.parent / "trip.csv"
    secret = "GSI_ASSESS_KEY_PASSPHRASE=hunter2 " * 30_000
    trip.write_text(secret + "\n0,0\n1,1\n", encoding="utf-8")
    text = example_copy.read_text()
    example_copy.write_text(text.replace("  - name: nedc_automatic", "  - name: csv\n    file: trip.csv\n"
                                         "  - name: nedc_automatic", 1))
    message = _run_bad(example_copy, capsys)
    assert "trip.csv" in message and len(message) < 1000 and message.count("hunter2") <= 1
