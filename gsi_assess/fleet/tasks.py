"""The unit of work of a batch: one dossier, assessed on a Dask worker.

:func:`assess_dossier` runs :func:`gsi_assess.pipeline.run_assessment` into the dossier's own
output folder, writes the folder's manifest and returns a small, picklable report. It never
raises for a problem with the dossier: a :class:`~gsi_assess.errors.UserError` is reported with
its message, anything else as an internal error with the exception's type and message (and the
traceback for the batch log), so one broken dossier never stops the others.
"""

from __future__ import annotations

import functools
import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import UserError
from . import manifest as mf

UNCERTAINTY_FIELDS = (
    "saving_low_pct", "saving_high_pct", "co2_saving_low_g_km", "co2_saving_high_g_km",
    "real_world_saving_pct", "real_world_co2_saving_g_km",
    "real_world_co2_saving_low_g_km", "real_world_co2_saving_high_g_km",
    "real_world_co2_p5_g_km", "real_world_co2_p95_g_km",
)
"""The GSI schedule's modelled-saving interval and the driver-response (real-world) saving, per cycle."""

SUMMARY_FIELDS = (
    "cycle", "baseline", "gsi_schedule",
    "baseline_fuel_g", "gsi_fuel_g",
    "baseline_l_per_100km", "gsi_l_per_100km",
    "baseline_co2_g_km", "gsi_co2_g_km",
    "saving_pct", "co2_saving_g_km", "gsi_meets_constraints",
    "measured_saving_pct", "measured_p_value", "measured_significant",
    *UNCERTAINTY_FIELDS,
)
"""Per-cycle quantities of one dossier in the fleet summary (see :func:`summary_rows`)."""

_RUN_LOCK = threading.Lock()
"""One assessment at a time per worker process: the report figures use pyplot, which is not
thread-safe, so a worker with several threads still runs assessments one after the other."""


@dataclass(frozen=True)
class DossierTask:
    """What a worker needs: which dossier, and where its outputs go (absolute paths on a file system
    every worker sees)."""

    key: str
    dossier: str
    outdir: str
    settings: dict | None = None
    """The authority's settings (:class:`~gsi_assess.settings.AuthoritySettings` as JSON data, absolute
    paths): resource limits, allowed folders, and the signing key for dossiers that ask for a signed report."""
    isolated: bool = True
    """Run the dossier in a process of its own under the batch limits (:mod:`.isolation`)."""
    seconds: int | None = None
    """Time limit of the dossier [s] (default: the settings' ``dossier_seconds``)."""
    memory_mb: int | None = None
    """Address-space limit of the dossier's process [MiB] (default: the settings' ``dossier_memory_mb``)."""


@functools.lru_cache(maxsize=1)
def _registry():
    from ..plugins import build_registry

    return build_registry()


def _measured(result: dict, start: str, schedule: str | None) -> dict | None:
    """The measured efficacy of ``schedule`` over the whole cycle, if the results have measurements.

    Accepts ``measurements[start]["total"][schedule]`` (the shape
    :func:`gsi_assess.measurements.assess_measurements` returns) and the same under an
    ``efficacy`` key; anything else counts as not measured.
    """
    section = result.get("measurements")
    if not isinstance(section, dict) or schedule is None:
        return None
    for root in (section, section.get("efficacy")):
        by_phase = root.get(start) if isinstance(root, dict) else None
        total = by_phase.get("total") if isinstance(by_phase, dict) else None
        entry = total.get(schedule) if isinstance(total, dict) else None
        if isinstance(entry, dict):
            return entry
    return None


def _total(mapping: dict | None, key: str = "total") -> float | None:
    if not isinstance(mapping, dict) or mapping.get(key) is None:
        return None
    return float(mapping[key])


def _uncertainty_columns(result: dict, key: str, schedule: dict | None) -> dict[str, float | None]:
    """The GSI schedule's modelled-saving interval and the driver-response saving of one cycle (None where absent:
    a model without calibration data has no interval; a dossier without driver response no real-world figure)."""
    out: dict[str, float | None] = {name: None for name in UNCERTAINTY_FIELDS}
    u = (schedule or {}).get("uncertainty")
    if isinstance(u, dict):
        for name, field in (("saving", "saving_pct"), ("co2_saving", "co2_saving_g_km")):
            iv = (u.get(field) or {}).get("total") or {}
            unit = field[len(name) + 1:]
            out[f"{name}_low_{unit}"], out[f"{name}_high_{unit}"] = iv.get("low"), iv.get("high")
    d = ((result.get("driver_response") or {}).get("cycles") or {}).get(key)
    if schedule is not None and isinstance(d, dict):
        co2 = d.get("co2_saving_g_km") or {}
        interval = d.get("mean_co2_saving_interval_g_km") or {}
        out.update(real_world_saving_pct=((d.get("saving_pct") or {}).get("total") or {}).get("mean"),
                   real_world_co2_saving_g_km=co2.get("mean"), real_world_co2_p5_g_km=co2.get("p5"),
                   real_world_co2_p95_g_km=co2.get("p95"), real_world_co2_saving_low_g_km=interval.get("low"),
                   real_world_co2_saving_high_g_km=interval.get("high"))
    return {k: None if v is None else float(v) for k, v in out.items()}


def summary_rows(result: dict) -> list[dict[str, Any]]:
    """One row per cycle of an assessment (results.json as a mapping): baseline and GSI-schedule figures.

    The GSI schedule is the verdict's (``gsi_schedule``); where there is none (no candidate meets
    the constraints) or a cycle does not have it, its columns are None. Significance comes from a
    ``measurements`` section where the results have one; the saving's interval from the schedule's
    ``uncertainty`` and the real-world saving from ``driver_response``, where the results have them.
    """
    rows = []
    baseline = result.get("baseline")
    gsi = result.get("gsi_schedule")
    for key, cycle in result.get("cycles", {}).items():
        schedules = cycle.get("schedules", {})
        base = schedules.get(cycle.get("baseline", baseline)) or {}
        s = schedules.get(gsi) if gsi else None
        measured = _measured(result, cycle.get("start", "hot"), gsi)
        rows.append({
            "cycle": key,
            "baseline": cycle.get("baseline", baseline),
            "gsi_schedule": gsi if s is not None else None,
            "baseline_fuel_g": _total(base.get("fuel_g")),
            "gsi_fuel_g": None if s is None else _total(s.get("fuel_g")),
            "baseline_l_per_100km": _total(base.get("fuel_l_per_100km")),
            "gsi_l_per_100km": None if s is None else _total(s.get("fuel_l_per_100km")),
            "baseline_co2_g_km": _total(base.get("co2_g_km")),
            "gsi_co2_g_km": None if s is None else _total(s.get("co2_g_km")),
            "saving_pct": None if s is None else _total(s.get("saving_pct")),
            "co2_saving_g_km": None if s is None else _total(s.get("co2_saving_g_km")),
            "gsi_meets_constraints": None if s is None else bool(s.get("meets_constraints")),
            "measured_saving_pct": None if measured is None or measured.get("saving_pct") is None
            else float(measured["saving_pct"]),
            "measured_p_value": None if measured is None or measured.get("p_value") is None
            else float(measured["p_value"]),
            "measured_significant": None if measured is None or measured.get("significant") is None
            else bool(measured["significant"]),
            **_uncertainty_columns(result, key, s),
        })
    return rows


def identity(result: dict) -> dict[str, str]:
    """Default labels of a dossier: vehicle = make and type, variant = variant and version."""
    v = (result.get("assessment") or {}).get("vehicle") or {}
    vehicle = " ".join(x for x in (v.get("make", ""), v.get("type", "")) if x)
    variant = ", ".join(x for x in (v.get("variant", ""), v.get("version", "")) if x)
    return {"vehicle": vehicle, "variant": variant,
            "report_number": (result.get("assessment") or {}).get("report_number", "")}


def error_text(exc: BaseException) -> tuple[str, str]:
    """(kind, message) of a failure: ``("user", str(UserError))`` or ``("internal", "internal error: …")``."""
    if isinstance(exc, UserError):
        return "user", str(exc)
    message = str(exc).strip()
    return "internal", f"internal error: {type(exc).__name__}" + (f": {message}" if message else "")


def assess_dossier(task: DossierTask) -> dict[str, Any]:
    """The Dask task: assess one dossier, in its own limited process unless ``task.isolated`` is false.

    The report (see :func:`assess_here`) is redacted of this worker's environment values
    (:mod:`.redact`) before it leaves the worker.
    """
    from .redact import redact, secret_values

    passphrase = None
    signing = (task.settings or {}).get("signing") or {}
    if signing.get("passphrase_env") and not signing.get("test_pki"):
        import os

        passphrase = os.environ.get(signing["passphrase_env"])
    if task.isolated:
        from ..limits import DEFAULT
        from .isolation import run_isolated

        limits = DEFAULT.replace((task.settings or {}).get("limits") or {})
        report = run_isolated(task, seconds=task.seconds or limits.dossier_seconds,
                              memory_mb=task.memory_mb or limits.dossier_memory_mb, passphrase=passphrase)
    else:
        report = assess_here(task)
    return redact(report, secret_values(extra=(passphrase,) if passphrase else ()))


def assess_here(task: DossierTask) -> dict[str, Any]:
    """Assess one dossier into its output folder in this process; return ``{key, status, error, …}``, never raise.

    ``status`` is ``"ok"`` or ``"failed"``; a successful report carries ``identity``, ``rows``
    (:func:`summary_rows`), ``files`` and ``seconds``; a failed one ``error_kind`` (``user`` or
    ``internal``), ``error`` and, for internal errors, ``traceback``.
    """
    from ..pipeline import run_assessment

    started = time.perf_counter()
    dossier = Path(task.dossier)
    outdir = Path(task.outdir)
    report: dict[str, Any] = {"key": task.key, "dossier": task.dossier, "outdir": task.outdir}
    with _RUN_LOCK:
        try:
            if outdir.is_dir():
                mf.remove_manifest(outdir)
            settings = None
            if task.settings is not None:
                from ..settings import AuthoritySettings

                settings = AuthoritySettings.model_validate(task.settings)
            outcome = run_assessment(dossier, outdir=outdir, registry=_registry(), settings=settings)
            result = outcome.result.model_dump(mode="json")
            rows = summary_rows(result)
            ident = identity(result)
            manifest = mf.build_manifest(dossier=dossier, result=result, outdir=outdir, files=outcome.files,
                                         identity=ident, rows=rows)
            mf.write_manifest(outdir, manifest)
            report.update(status="ok", identity=ident, rows=rows,
                          files=[str(f) for f in outcome.files])
        except Exception as exc:  # noqa: BLE001 - every failure is recorded, none stops the batch
            kind, message = error_text(exc)
            report.update(status="failed", error_kind=kind, error=message)
            if kind == "internal":
                report["traceback"] = traceback.format_exc()
    report["seconds"] = time.perf_counter() - started
    return report
