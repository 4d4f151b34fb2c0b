"""Helpers the benchmark scripts share: one JSON line per measurement, with the machine's state.

The benchmarks import ``gsi_assess`` from wherever Python finds it (the installed or editable
package, or a ``PYTHONPATH`` in front of it), never from a path of their own: that is what lets
``interleave.py`` run the same script against two versions of the code.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
EXAMPLE_DOSSIER = REPO / "examples" / "berlingo" / "dossier.yaml"
STUDY_CENTER_KMH = [15.1, 32.7, 50.1, 68.5]
"""The study's Table 3 STD column: the grid centre it searched around."""


def machine() -> dict:
    """What the figures were measured on (the machine is shared: the load average says how busy it was)."""
    return {"cores": os.cpu_count(), "loadavg_1min": round(os.getloadavg()[0], 2),
            "python": platform.python_version(), "machine": platform.machine()}


def emit(line: dict) -> None:
    """Print one JSON line with the machine's state appended."""
    print(json.dumps({**line, **machine()}), flush=True)


def code_version() -> str:
    """Where the measured ``gsi_assess`` comes from (a path), for telling runs apart."""
    import gsi_assess

    return str(Path(gsi_assess.__file__).resolve().parent.parent)


def run_child(argv: list[str], *, env: dict | None = None, cwd: Path | None = None) -> dict:
    """Run ``argv`` to completion; wall time [s], CPU time [s] and peak RSS [MiB] of that process alone.

    Its output goes to temporary files, not pipes: a child that prints more than a pipe holds (64 KiB)
    would otherwise block on its write while this process waits for it to end. ``os.wait4`` gives
    the resources of that one process (``subprocess`` would reap it without them).

    It runs in the temporary folder unless told: ``python -m`` puts the working directory first on
    the path, which would shadow the code ``PYTHONPATH`` chose with a checkout's own.
    """
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=out, stderr=err, env=env,
                                cwd=cwd or tempfile.gettempdir())
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)  # reaped here: Popen must not wait for it again
        out.seek(0)
        err.seek(0)
        stdout = out.read().decode("utf-8", "replace")
        stderr = err.read().decode("utf-8", "replace")
    code = proc.returncode
    if code != 0:
        raise SystemExit(f"benchmark child failed (exit {code}): {' '.join(map(str, argv))}\n{stderr[-3000:]}")
    return {"wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime,
            "peak_rss_mib": usage.ru_maxrss / 1024.0, "stdout": stdout, "stderr": stderr}


def peak_rss_mib() -> float:
    """Peak resident set size of this process so far [MiB] (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def python() -> str:
    return sys.executable
