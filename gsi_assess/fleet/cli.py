"""Subcommand ``batch``: assess a fleet of dossiers on Dask distributed.

Exit codes: 0 every dossier assessed (or up to date); :data:`EXIT_SOME_FAILED` (4) when at least
one dossier failed — its error is printed and recorded, the others complete and the fleet outputs
are written; 2 for bad batch input (missing path, bad fleet file, unreachable scheduler), with
nothing written. A dossier file that a fleet file lists and that is refused for what it is (too
large, not a regular file, unreadable) is a failed dossier (4), not bad batch input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["EXIT_OK", "EXIT_SOME_FAILED", "cmd_batch", "register_cli"]

EXIT_OK = 0
EXIT_SOME_FAILED = 4


def register_cli(subparsers) -> None:
    """Add the ``batch`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "batch",
        help="assess many dossiers (files, folders or a fleet file) on Dask and summarise the fleet",
        description=(
            "Assess every dossier given — dossier files, folders of dossiers, or one fleet file listing "
            "dossiers with registrations — each as one task on Dask distributed: a local cluster with one "
            "worker process per core by default, or the cluster at --scheduler. Each dossier's results and "
            "reports go to OUTDIR/dossiers/KEY/; the fleet summary (fleet-summary.csv, .parquet) and the "
            "fleet report (fleet-report.html) to OUTDIR. Dossiers whose inputs and gsi-assess version are "
            "unchanged since their outputs were made are skipped. Exit status 0 if every dossier succeeded, "
            "4 if any failed (the others complete; a listed dossier file that is too large or not a regular "
            "file counts as failed), 2 for bad batch input."),
    )
    p.add_argument("inputs", nargs="+", type=Path, metavar="PATH",
                   help="dossier files, folders of dossiers, or one fleet file (format: gsi-assess-fleet)")
    p.add_argument("-o", "--output", type=Path, default=None, metavar="OUTDIR",
                   help="output folder (default: fleet-out/ beside the fleet file, or in the current folder)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="address of a running Dask scheduler, e.g. tcp://scheduler-host:8786 (default: start a local "
                        "cluster); its workers need gsi-assess and the plugins, and the same paths")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: one per core); ignored with --scheduler")
    p.add_argument("--force", action="store_true", help="re-run every dossier, even those up to date")
    p.add_argument("--dashboard", metavar="ADDRESS", default=None,
                   help="start the local cluster's Dask dashboard at ADDRESS, e.g. :8787 (default: none)")
    from ..settings_cli import add_arguments as add_settings_arguments

    add_settings_arguments(p)
    p.set_defaults(handler=cmd_batch)


def cmd_batch(args: argparse.Namespace) -> int:
    from ..errors import UserError
    from ..settings import applied
    from ..settings_cli import from_args
    from .batch import run_batch

    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers must be at least 1, got {args.workers}")
    settings = from_args(args)
    with applied(settings):  # the fleet file and dossiers read here obey the authority's limits too
        outcome = run_batch(args.inputs, outdir=args.output, scheduler=args.scheduler, workers=args.workers,
                            force=args.force, dashboard=args.dashboard, progress=args.progress, settings=settings)
    s = outcome.summary
    for st in s.stats:
        weighted = "registration-weighted" if s.weighted else "mean (unweighted)"
        saving = "–" if st.weighted_co2_saving_g_km is None else f"{st.weighted_co2_saving_g_km:.2f}"
        share = "–" if st.share_of_target_pct is None else f"{st.share_of_target_pct:.1f}"
        real = st.real_world_co2_saving_g_km
        real_text = "" if real is None else f"; real-world (assumed drivers) {real:.2f} g CO2/km"
        print(f"{st.cycle}: {st.variants} variant(s), {weighted} GSI saving {saving} g CO2/km = {share} % of the "
              f"{s.target_g_co2_km:g} g/km target{real_text}")
    for d in outcome.failed:
        print(f"FAILED {d.item.key} ({d.item.dossier}): {d.error}", file=sys.stderr)
    print(f"{outcome.count('ran')} ran, {outcome.count('skipped')} up to date, {len(outcome.failed)} failed; "
          f"wrote {outcome.outdir}:")
    for path in outcome.files:
        print(f"  {path}")
    return EXIT_OK if outcome.ok else EXIT_SOME_FAILED
