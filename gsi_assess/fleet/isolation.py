"""Each dossier of a batch in a process of its own, under a time and a memory limit, with a clean environment.

A batch runs dossiers that different submitters sent; one of them must not be able to stop the
others, nor reach what the machine holds. :func:`run_isolated` therefore runs one dossier in a
process of its own — forked from the worker's pre-imported process (:mod:`.zygote`), or where the
system cannot, a new ``python -m gsi_assess.fleet.child`` — that

* has an address-space limit (``RLIMIT_AS``, limit ``dossier_memory_mb``): beyond it allocations
  fail, the child reports that it hit the memory limit, and it ends;
* is stopped after ``dossier_seconds`` of wall-clock time (then killed), and recorded as failed
  with that limit;
* starts with an environment that holds only what Python, the numerical libraries and the plugins
  need (:data:`ENV_KEPT`): no passphrase, token or other variable of the batch's environment can be
  read from inside it (the key's passphrase, when a dossier's report must be signed, is handed over
  on the child's standard input instead);
* applies the authority's settings (resource limits, allowed folders, signing key) exactly as a
  single run does.

The child writes its report (the same dictionary :func:`~gsi_assess.fleet.tasks.assess_here`
returns) as JSON on its standard output; whatever else it prints is discarded.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from typing import Any

ENV_KEPT = ("PATH", "HOME", "LANG", "LANGUAGE", "TZ", "TMPDIR", "PYTHONPATH", "PYTHONHASHSEED", "VIRTUAL_ENV",
            "GSI_ASSESS_PLUGINS", "SOURCE_DATE_EPOCH", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
            "OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "MPLCONFIGDIR", "MPLBACKEND", "XDG_CACHE_HOME",
            "FONTCONFIG_PATH", "FONTCONFIG_FILE", "LD_LIBRARY_PATH")
"""Environment variables a dossier's process keeps (``LC_*`` too); every other one is left out."""

MEMORY_EXIT = 75
"""Exit status of a child that ran out of its address space (it reports so on stdout as well)."""


def clean_environment(environ: dict[str, str] | None = None) -> dict[str, str]:
    """The environment of a dossier's process: :data:`ENV_KEPT` and locale variables only."""
    environ = os.environ if environ is None else environ
    return {k: v for k, v in environ.items() if k in ENV_KEPT or k.startswith("LC_")}


def _limit_memory(megabytes: int):
    def apply() -> None:
        import resource

        limit = megabytes * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        os.setsid()  # its own process group: a timeout stops everything it started
    return apply


def run_isolated(task, *, seconds: int, memory_mb: int, passphrase: str | None = None) -> dict[str, Any]:
    """Assess ``task`` (a :class:`~gsi_assess.fleet.tasks.DossierTask`) in its own limited process.

    The process is forked from this worker's pre-imported process (:mod:`.zygote`) where the system
    allows, else started as ``python -m gsi_assess.fleet.child``; the guarantees are the same.
    Never raises for what the dossier does: a limit hit, a crash or a garbled answer becomes a
    failed report naming the limit or the cause.
    """
    from dataclasses import asdict

    from . import forked

    started = time.perf_counter()
    request = json.dumps({"task": asdict(task), "passphrase": passphrase})
    if forked.available():
        try:
            child = forked.shared(clean_environment()).fork(memory_mb)
        except (RuntimeError, OSError):  # the zygote did not start, or died: a process of its own instead
            child = None
        if child is not None:
            out = child.communicate(request, started + seconds, time.perf_counter)
            with _suppress():
                os.killpg(child.pid, signal.SIGKILL)  # at the time limit, or anything the child left running
            return _report(task, out, child.exit_status(), seconds, memory_mb, started)
    proc = subprocess.Popen(forked.module_command("gsi_assess.fleet.child"), stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=clean_environment(),
                            preexec_fn=_limit_memory(memory_mb), text=True)
    try:
        out, _ = proc.communicate(request, timeout=seconds)
    except subprocess.TimeoutExpired:
        with _suppress():
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        out = None
    finally:
        with _suppress():
            os.killpg(proc.pid, signal.SIGKILL)  # anything the child left running
    return _report(task, out, proc.returncode, seconds, memory_mb, started)


def _report(task, out: str | None, status: int | None, seconds: int, memory_mb: int, started: float
            ) -> dict[str, Any]:
    """The dossier's report from its process's output and exit status (``out`` None: stopped at the time limit)."""
    base = {"key": task.key, "dossier": task.dossier, "outdir": task.outdir}
    elapsed = time.perf_counter() - started
    if out is None:
        return {**base, "status": "failed", "error_kind": "limit", "seconds": elapsed,
                "error": f"stopped at the time limit dossier_seconds = {seconds:,} s (the authority can raise it: "
                         f"--limit dossier_seconds=VALUE)"}
    if status == MEMORY_EXIT:
        return {**base, "status": "failed", "error_kind": "limit", "seconds": elapsed,
                "error": f"stopped at the memory limit dossier_memory_mb = {memory_mb:,} MiB (the authority can "
                         f"raise it: --limit dossier_memory_mb=VALUE)"}
    lines = [line for line in out.splitlines() if line.startswith("{")]
    try:
        report = json.loads(lines[-1])
    except (IndexError, ValueError):
        how = ("ended without an exit status" if status is None else
               f"killed by {signal.Signals(-status).name}" if status < 0 else f"ended with status {status}")
        return {**base, "status": "failed", "error_kind": "internal", "seconds": elapsed,
                "error": f"internal error: the dossier's process {how} without a report "
                         f"(memory limit {memory_mb:,} MiB)"}
    report["seconds"] = elapsed
    return report


class _suppress:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return exc[0] is not None and issubclass(exc[0], (ProcessLookupError, PermissionError, OSError))
