"""``gsi-assess batch``: many dossiers, one task each on Dask distributed, and the fleet outputs.

Output folder layout (``OUTDIR``)::

    OUTDIR/
      dossiers/KEY/results.json, report.html, …   each dossier's usual outputs (run_assessment)
      dossiers/KEY/fleet-manifest.json            what they were made from (skip on re-run)
      fleet-summary.csv, fleet-summary.parquet    one row per dossier and cycle
      fleet-report.html                           the fleet report
      fleet-batch.json                            this run: per dossier ran/skipped/failed, errors, times

The fleet files are written into a staging folder inside ``OUTDIR`` and moved into place only
when all of them are complete.
"""

from __future__ import annotations

import datetime as dt
import json
import os
import sys
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import UserError
from . import manifest as mf
from .fleetfile import BatchInput, BatchItem, collect_inputs
from .report import write_fleet_html
from .summary import FleetSummary, cycle_stats, write_tables
from .tasks import SUMMARY_FIELDS, DossierTask, assess_dossier

DOSSIERS_DIR = "dossiers"
BATCH_FILE = "fleet-batch.json"
DEFAULT_OUTDIR = "fleet-out"

STATUS_RAN = "ran"
STATUS_SKIPPED = "skipped"
STATUS_FAILED = "failed"


@dataclass
class DossierOutcome:
    """What happened to one dossier of the batch."""

    item: BatchItem
    status: str
    """``ran``, ``skipped`` (up to date) or ``failed``."""
    outdir: Path
    rows: list[dict] = field(default_factory=list)
    identity: dict = field(default_factory=dict)
    error: str | None = None
    error_kind: str | None = None
    traceback: str | None = None
    seconds: float | None = None
    reason: str | None = None
    """Why it ran: the reason its earlier outputs were stale."""


@dataclass
class BatchOutcome:
    """What a batch produced."""

    outdir: Path
    dossiers: list[DossierOutcome]
    summary: FleetSummary
    files: list[Path]
    cluster: str
    seconds: float

    @property
    def failed(self) -> list[DossierOutcome]:
        return [d for d in self.dossiers if d.status == STATUS_FAILED]

    @property
    def ok(self) -> bool:
        return not self.failed

    def count(self, status: str) -> int:
        return sum(d.status == status for d in self.dossiers)


def check_dependencies() -> None:
    """Fail before any work if what the batch needs (Dask distributed, pyarrow for Parquet) is missing."""
    import importlib.util

    missing = [name for name, module in (("dask[distributed]", "distributed"), ("pyarrow", "pyarrow"))
               if importlib.util.find_spec(module) is None]
    if missing:
        raise UserError(f"gsi-assess batch needs {' and '.join(missing)}, which is not installed",
                        hint="pip install " + " ".join(repr(m) for m in missing))


def default_outdir(batch: BatchInput) -> Path:
    """``fleet-out/`` beside the fleet file, or in the current directory."""
    return (batch.source.parent if batch.source is not None else Path.cwd()) / DEFAULT_OUTDIR


def _reporter(progress):
    """A :class:`~gsi_assess.progress.Reporter` for ``run_batch``'s ``progress`` argument."""
    from ..progress import SILENT, ConsoleReporter

    if progress is None:
        return SILENT
    if hasattr(progress, "step"):
        return progress
    return ConsoleReporter(progress, bars=False, verbose=True)  # a plain stream: one line per dossier


class Progress:
    """The batch's progress: a bar over the dossiers, and with ``--verbose`` one line per finished dossier."""

    def __init__(self, reporter, total: int) -> None:
        from ..progress import NO_TASK

        self.reporter = reporter
        self.task = NO_TASK  # the bar's task while the batch runs
        self.total = total
        self.done = 0
        self.width = len(str(total))

    def say(self, text: str) -> None:
        self.reporter.log(f"batch: {text}")

    def finished(self, d: DossierOutcome) -> None:
        self.done += 1
        self.task.advance()
        self.task.note(f"{d.item.key} {d.status}")
        if d.status == STATUS_FAILED:
            detail = d.error or ""
        elif d.status == STATUS_SKIPPED:
            detail = "up to date"
        else:
            detail = f"{d.seconds:.1f} s" if d.seconds is not None else ""
        self.say(f"[{self.done:>{self.width}}/{self.total}] {d.status:<7} {d.item.key}  {detail}")


def _given(item: BatchItem, batch: BatchInput) -> str:
    base = batch.source.parent if batch.source is not None else Path.cwd()
    try:
        return os.path.relpath(item.dossier, base)
    except ValueError:  # another drive (Windows)
        return str(item.dossier)


def _rows(d: DossierOutcome, batch: BatchInput) -> list[dict[str, Any]]:
    """Summary rows of one dossier with its labels and registrations; one row with the error if it failed."""
    ident = d.identity or {}
    common = {
        "dossier": d.item.key,
        "vehicle": d.item.vehicle if d.item.vehicle is not None else (ident.get("vehicle") or None),
        "variant": d.item.variant if d.item.variant is not None else (ident.get("variant") or None),
        "registrations": d.item.registrations,
        "report_number": ident.get("report_number") or None,
        "dossier_path": _given(d.item, batch),
    }
    if d.status == STATUS_FAILED:
        return [{**common, "status": "failed", "error": d.error, **{k: None for k in SUMMARY_FIELDS}}]
    return [{**common, "status": "ok", "error": None, **{k: r.get(k) for k in SUMMARY_FIELDS}} for r in d.rows]


def build_summary(batch: BatchInput, dossiers: list[DossierOutcome]) -> FleetSummary:
    """The fleet summary of the batch's dossiers (in input order)."""
    rows = [row for d in dossiers for row in _rows(d, batch)]
    fleet = batch.fleet
    if fleet is not None:
        target = fleet.target_g_co2_km
        info = dict(title=fleet.title, report_number=fleet.report_number,
                    report_date=None if fleet.report_date is None else fleet.report_date.isoformat(),
                    prepared_by=fleet.prepared_by, remarks=list(fleet.remarks), source=batch.source.name)
    else:
        from .fleetfile import DEFAULT_TARGET_G_CO2_KM

        target = DEFAULT_TARGET_G_CO2_KM
        info = dict(title="GSI fleet assessment", report_number="", report_date=None, prepared_by="",
                    remarks=[], source=f"{len(dossiers)} dossier file(s) given on the command line")
    failures = [{"dossier": d.item.key, "dossier_path": _given(d.item, batch),
                 "registrations": d.item.registrations, "error": d.error or ""}
                for d in dossiers if d.status == STATUS_FAILED]
    weighted = batch.weighted
    return FleetSummary(**info, target_g_co2_km=target, weighted=weighted, rows=rows,
                        stats=cycle_stats(rows, target, weighted=weighted), failures=failures,
                        tool_version=__version__)


def _batch_record(outcome_dossiers: list[DossierOutcome], summary: FleetSummary, cluster: str,
                  seconds: float) -> dict:
    return {
        "format": "gsi-assess-fleet-batch",
        "format_version": 1,
        "tool_version": __version__,
        "finished_utc": dt.datetime.now(dt.timezone.utc).replace(microsecond=0).isoformat(),
        "cluster": cluster,
        "seconds": round(seconds, 3),
        "counts": {s: sum(d.status == s for d in outcome_dossiers) for s in (STATUS_RAN, STATUS_SKIPPED,
                                                                             STATUS_FAILED)},
        "dossiers": [{
            "key": d.item.key, "dossier": str(d.item.dossier), "outdir": str(d.outdir), "status": d.status,
            "reason": d.reason, "seconds": None if d.seconds is None else round(d.seconds, 3),
            "error_kind": d.error_kind, "error": d.error, "traceback": d.traceback,
        } for d in outcome_dossiers],
        "stats": [s.__dict__ for s in summary.stats],
    }


def write_fleet_outputs(summary: FleetSummary, outdir: Path, record: dict | None = None,
                        batch: BatchInput | None = None, signer=None, signing=None) -> list[Path]:
    """Write the fleet summary (CSV, Parquet), the fleet report and the batch record atomically.

    Everything is written into a staging folder and published only when all files are complete
    (:func:`gsi_assess.publish.publishing`); on failure nothing is replaced. ``signer`` and
    ``signing`` (the authority's loaded key and its settings) sign a fleet-report.pdf when the fleet
    file asks for one.
    """
    from ..publish import publishing

    with publishing(outdir, what="fleet outputs") as stage:
        stage.order = write_fleet_files(summary, stage.path, record, batch, signer, signing)
    return stage.published


def write_fleet_files(summary: FleetSummary, staging: Path, record: dict | None, batch: BatchInput | None,
                      signer, signing) -> list[str]:
    """Write the fleet files into ``staging``; return their names."""
    from ..publish import io_errors_as_user_errors

    with io_errors_as_user_errors("fleet outputs", staging.parent):
        names = write_tables(summary, staging)
        names += write_fleet_html(summary, staging)
        if batch is not None and batch.fleet is not None and batch.fleet.signed_pdf:
            names += write_fleet_pdf(summary, staging, batch, names, signer, signing)
        if record is not None:
            (staging / BATCH_FILE).write_text(json.dumps(record, indent=2, ensure_ascii=False) + "\n",
                                              encoding="utf-8")
            names.append(BATCH_FILE)
    return names


def write_fleet_pdf(summary: FleetSummary, staging: Path, batch: BatchInput, written: list[str], signer,
                    signing) -> list[str]:
    """``fleet-report.pdf``: the fleet report, the fleet file and the summary tables embedded, signed."""

    from ..report.pdf_report import render_and_sign
    from .report import render_fleet_html

    fleet, source = batch.fleet, batch.source
    if signer is None or signing is None:
        raise UserError("the fleet file asks for a signed fleet report (signed_pdf), but no signing key is "
                        "configured", file=source, field="signed_pdf", hint=NO_KEY_HINT)
    attachments = [(source.name, source.read_bytes(), "fleet file")]
    attachments += [(name, (staging / name).read_bytes(), "fleet summary") for name in written
                    if name.endswith((".csv", ".parquet"))]
    day = fleet.report_date or dt.date(2000, 1, 1)
    signed = render_and_sign(render_fleet_html(summary, for_pdf=True), attachments, signer, signing,
                             fixed_time=dt.datetime.combine(day, dt.time(12, 0), tzinfo=dt.timezone.utc),
                             location=None)
    (staging / FLEET_PDF).write_bytes(signed)
    return [FLEET_PDF]


NO_KEY_HINT = "give the authority's key with batch --settings FILE (a `signing` section) or a TEST key with --test-pki DIR"


def authority_signer(batch: BatchInput, settings):
    """The authority's signer, loaded before any dossier runs (None when no key is configured).

    :raises UserError: the fleet file asks for a signed fleet report and no key is configured, or
        the key cannot be loaded (wrong or missing passphrase, expired certificate, ...).
    """
    signing = None if settings is None else settings.signing
    if signing is None:
        if batch.fleet is not None and batch.fleet.signed_pdf:
            raise UserError("the fleet file asks for a signed fleet report (signed_pdf), but no signing key is "
                            "configured", file=batch.source, field="signed_pdf", hint=NO_KEY_HINT)
        return None
    from ..signing.authority import load_authority_signer

    return load_authority_signer(signing)


FLEET_PDF = "fleet-report.pdf"


def _from_report(item: BatchItem, outdir: Path, report: dict, reason: str | None) -> DossierOutcome:
    if report.get("status") == "ok":
        return DossierOutcome(item=item, status=STATUS_RAN, outdir=outdir, rows=report.get("rows", []),
                              identity=report.get("identity", {}), seconds=report.get("seconds"), reason=reason)
    return DossierOutcome(item=item, status=STATUS_FAILED, outdir=outdir, error=report.get("error"),
                          error_kind=report.get("error_kind"), traceback=report.get("traceback"),
                          seconds=report.get("seconds"), reason=reason)


def run_batch(inputs: list[str | Path] | BatchInput, *, outdir: str | Path | None = None, client=None,
              scheduler: str | None = None, workers: int | None = None, force: bool = False,
              dashboard: str | None = None,
              progress: Any = sys.stderr, settings=None) -> BatchOutcome:
    """Assess many dossiers on Dask and write the fleet outputs.

    :param inputs: dossier files, folders of dossiers, or one fleet file (see
        :func:`~gsi_assess.fleet.fleetfile.collect_inputs`), or an already collected :class:`BatchInput`.
    :param outdir: output folder (default: ``fleet-out/`` beside the fleet file, or here).
    :param client: a ``distributed.Client`` to use; otherwise one is made for ``scheduler``
        (an existing cluster) or for a new ``LocalCluster`` of ``workers`` processes (default:
        one per core).
    :param force: run every dossier, even those whose outputs are up to date.
    :param dashboard: address for the local cluster's Dask dashboard (none by default).
    :param progress: a :class:`~gsi_assess.progress.Reporter` (a bar over the dossiers), a stream for one
        line per dossier, or None (quiet).
    :param settings: the authority's :class:`~gsi_assess.settings.AuthoritySettings` (signing key for
        each dossier's report.pdf and the fleet's fleet-report.pdf).
    :raises UserError: for bad batch input (no partial outputs are written then).
    """
    started = time.perf_counter()
    check_dependencies()
    batch = inputs if isinstance(inputs, BatchInput) else collect_inputs(list(inputs))
    signer = authority_signer(batch, settings)
    settings_data = None if settings is None else settings.model_dump(mode="json")
    out = Path(outdir).resolve() if outdir is not None else default_outdir(batch).resolve()
    from ..publish import publishing

    # The batch holds its output folder for the whole run (each dossier's folder is held by its own run).
    with publishing(out, what="fleet outputs") as stage:
        reporter = _reporter(progress)
        meter = Progress(reporter, len(batch.items))
        for path in batch.ignored:
            meter.say(f"ignored {path} (not a dossier)")
        with reporter.step("assess dossiers", total=len(batch.items), unit="dossiers") as task:
            meter.task = task
            outcomes, cluster = _assess_all(batch, out, force, client, scheduler, workers, meter, settings_data,
                                            dashboard)

        ordered = [outcomes[item.key] for item in batch.items]
        summary = build_summary(batch, ordered)
        seconds = time.perf_counter() - started
        with reporter.step("fleet summary and report"):
            stage.order = write_fleet_files(summary, stage.path, _batch_record(ordered, summary, cluster, seconds),
                                            batch, signer, None if settings is None else settings.signing)
    outcome = BatchOutcome(outdir=out, dossiers=ordered, summary=summary, files=stage.published, cluster=cluster,
                           seconds=seconds)
    meter.say(f"{outcome.count(STATUS_RAN)} ran, {outcome.count(STATUS_SKIPPED)} up to date, "
              f"{outcome.count(STATUS_FAILED)} failed in {seconds:.1f} s; fleet outputs in {out}")
    return outcome


def _assess_all(batch: BatchInput, out: Path, force: bool, client, scheduler, workers, meter: Progress,
                settings_data: dict | None, dashboard: str | None = None) -> tuple[dict[str, "DossierOutcome"], str]:
    """Record the refused dossiers as failed, skip those up to date, run the others on Dask; their
    outcomes and the cluster used."""
    outcomes: dict[str, DossierOutcome] = {}
    todo: list[tuple[BatchItem, Path, str | None]] = []
    refused = 0
    for item in batch.items:
        target = out / DOSSIERS_DIR / item.key
        if item.refused is not None:
            outcomes[item.key] = _refused(item, target)
            meter.finished(outcomes[item.key])
            refused += 1
            continue
        reason = "forced (--force)" if force else mf.why_stale(item.dossier, target)
        m = mf.read_manifest(target) if reason is None else None
        if m is not None:
            outcomes[item.key] = DossierOutcome(item=item, status=STATUS_SKIPPED, outdir=target, rows=m["rows"],
                                                identity=m.get("identity", {}))
            meter.finished(outcomes[item.key])
        else:
            todo.append((item, target, reason or "no manifest from an earlier run"))

    skipped = len(batch.items) - len(todo) - refused
    cluster = "none (every dossier up to date)" if not refused else "none (no dossier to run)"
    if todo:
        from .cluster import dask_client, describe

        if client is not None:
            cluster = describe(client)
            _run_on(client, todo, outcomes, meter, skipped, settings_data)
        else:
            with dask_client(scheduler, workers=workers, dashboard=dashboard) as own:
                cluster = describe(own)
                _run_on(own, todo, outcomes, meter, skipped, settings_data)
    elif refused:
        meter.say(f"{len(batch.items)} dossier(s): {refused} refused, {skipped} up to date")
    else:
        meter.say(f"{len(batch.items)} dossier(s), all up to date")
    return outcomes, cluster


def _refused(item: BatchItem, target: Path) -> DossierOutcome:
    """The failure of a dossier whose file was refused when the fleet file was resolved (never run).

    Like a dossier failing on a worker, it leaves no manifest behind, so earlier outputs in its
    folder are never taken as up to date for it; its message is redacted as a worker's report is.
    """
    from .redact import redact, secret_values

    if target.is_dir():
        mf.remove_manifest(target)
    report = {"status": STATUS_FAILED, "error_kind": "user", "error": item.refused}
    return _from_report(item, target, redact(report, secret_values()), None)


def _run_on(client, todo, outcomes: dict, meter: Progress, skipped: int, settings: dict | None,
            isolated: bool = True) -> None:
    from .redact import redact, secret_values

    secrets = secret_values()
    from distributed import as_completed

    from .cluster import describe

    meter.say(f"{len(todo)} dossier(s) to assess, {skipped} up to date; on {describe(client)}")
    futures = {}
    for item, target, reason in todo:
        target.parent.mkdir(parents=True, exist_ok=True)
        task = DossierTask(key=item.key, dossier=str(item.dossier), outdir=str(target), settings=settings,
                           isolated=isolated)
        future = client.submit(assess_dossier, task, pure=False, key=f"gsi-assess-{item.key}-{uuid.uuid4().hex}")
        futures[future] = (item, target, reason)
    for future in as_completed(list(futures), loop=client.loop):
        item, target, reason = futures[future]
        try:
            report = future.result()
        except Exception as exc:  # noqa: BLE001 - a worker died or could not run the task
            from .tasks import error_text

            kind, message = error_text(exc)
            report = {"status": "failed", "error_kind": kind, "error": message}
        finally:
            future.release()
        d = _from_report(item, target, redact(report, secrets), reason)
        outcomes[item.key] = d
        meter.finished(d)
