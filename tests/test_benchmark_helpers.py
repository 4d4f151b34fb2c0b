"""The benchmarks' shared helpers (benchmarks/_common.py): measuring a child process."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from _common import run_child  # noqa: E402


def test_a_child_printing_more_than_a_pipe_holds_is_measured_to_its_end():
    # 1 MiB on stdout and on stderr: 16 times what a pipe buffers (64 KiB); waiting for the process
    # before reading its output would hang here.
    code = "import sys; sys.stdout.write('o' * 2**20); sys.stderr.write('e' * 2**20)"
    run = run_child([sys.executable, "-c", code])
    assert run["stdout"] == "o" * 2**20 and run["stderr"] == "e" * 2**20
    assert run["wall_s"] > 0 and run["cpu_s"] > 0 and run["peak_rss_mib"] > 0


def test_a_failing_child_stops_the_benchmark_with_its_error_output():
    with pytest.raises(SystemExit, match="exit 3.*boom"):
        run_child([sys.executable, "-c", "import sys; sys.stderr.write('boom'); sys.exit(3)"])
