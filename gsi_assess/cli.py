"""The ``gsi-assess`` command line. Thin: parse, call the pipeline, report.

Exit codes: 0 success; 2 user error (bad dossier, missing file, unknown
plugin name) with one message and no traceback; 1 internal fault.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import traceback
import warnings
from functools import partial
from pathlib import Path

from . import __version__
from .errors import UserError, clean_text

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_USER = 2

def _registry():
    from .plugins import build_registry

    return build_registry()


# ------------------------------------------------------------------ commands
def cmd_run(args) -> int:
    from .pipeline import run_assessment
    from .settings_cli import from_args

    outcome = run_assessment(args.dossier, outdir=args.output, registry=_registry(), settings=from_args(args),
                             progress=args.progress)
    result = outcome.result
    safe = clean_text  # names come from the dossier: no control or bidi character reaches the terminal
    for key, cycle in result.cycles.items():
        named = cycle.name if key == cycle.name else f"{key} ({cycle.name})"
        print(safe(f"{named} ({cycle.hz:g} Hz, {cycle.start} start), baseline {cycle.baseline}:"))
        for s in cycle.schedules.values():
            flag = "" if s.meets_constraints else "   [" + "; ".join(s.constraint_violations) + "]"
            print(safe(f"  {s.name:>8}  {s.fuel_g['total']:8.1f} g  {s.fuel_l_per_100km['total']:5.2f} l/100 km  "
                       f"{s.co2_g_km['total']:6.1f} g CO2/km  saving {s.saving_pct['total']:+6.2f} %{flag}"))
    if result.gsi_schedule:
        print(safe(f"GSI schedule: {result.gsi_schedule} ({result.gsi_schedule_rule})"))
    print(safe(f"wrote {len(outcome.files)} file(s) to {outcome.outdir}:"))
    for path in outcome.files:
        print(safe(f"  {path}"))
    _print_warnings(result.warnings)
    return EXIT_OK


def _print_warnings(found) -> None:
    """The assessment's caveats (results.json ``warnings``), one line each on stderr."""
    for w in found:
        print(clean_text(f"gsi-assess: warning: [{w.code}] {w.message}"), file=sys.stderr)


def cmd_validate(args) -> int:
    from .dossier import load_dossier
    from .pipeline import resolve
    from .settings import applied
    from .settings_cli import from_args

    with applied(from_args(args)), args.progress.step("resolve dossier"):
        loaded = load_dossier(args.dossier)
        plan = resolve(loaded, _registry(), progress=args.progress)
    files = [source.path for source in plan.context.inputs]
    print(clean_text(f"{loaded.path}: valid dossier (format version {loaded.dossier.format_version}); "
          f"{len(plan.schedules)} schedules, {len(plan.cycles)} cycle(s), {len(files)} further input file(s) checked"))
    print("estimated work (limits of this run):")
    for line in plan.workload.lines():
        print(f"  {line}")
    _print_warnings(plan.warnings)
    if "pdf" in loaded.dossier.outputs.writers:
        print("report.pdf will be signed with the key of the authority that runs the assessment "
              "(--settings FILE or --test-pki DIR), not one named in the dossier")
    return EXIT_OK


def cmd_plugins(args) -> int:
    from .contract import KINDS

    registry = _registry()
    records = registry.as_records()
    clashes = [{"kind": k, "name": n, "qualified_names": [e.qualified_name for e in found],
                "distributions": [f"{e.provider.distribution} {e.provider.version}" for e in found]}
               for k, n, found in registry.clashes()]
    broken = [{"plugin": b.provider.plugin, "distribution": b.provider.distribution, "version": b.provider.version,
               "reasons": list(b.reasons)} for b in registry.broken]
    if args.json:
        print(json.dumps({"items": records, "clashes": clashes, "broken": broken}, indent=2))
        return EXIT_OK
    for kind in KINDS:
        rows = [r for r in records if r["kind"] == kind.key]
        print(f"{kind.plural} ({len(rows)}):")
        for r in rows:
            mark = "  [clash: use " + r["qualified_name"] + "]" if r["clash"] else ""
            print(f"  {r['name']:<20} {r['distribution']} {r['version']}  — {r['description']}{mark}")
    if clashes:
        print(f"name clashes ({len(clashes)}): a dossier must qualify these names")
        for c in clashes:
            print(f"  {c['kind']} {c['name']!r}: {' and '.join(c['distributions'])} "
                  f"(write {' or '.join(c['qualified_names'])})")
    if broken:
        print(f"skipped plugins ({len(broken)}):")
        for b in broken:
            print(f"  {b['plugin']} ({b['distribution']} {b['version']}): {'; '.join(b['reasons'])}")
    return EXIT_OK


def cmd_cycle(args) -> int:
    registry = _registry()
    if args.list or not args.name:
        for entry in registry.entries("cycle"):
            print(f"{entry.name:<22} {entry.description}  [{entry.provider.distribution}]")
        return EXIT_OK
    spec = registry.get("cycle", args.name)
    cycle = spec.load()
    if args.hz is not None:
        if args.hz <= 0:
            raise UserError(f"--hz must be positive, got {args.hz:g}")
        try:
            cycle = cycle.resample(args.hz)
        except ValueError as exc:
            raise UserError(str(exc), hint="choose a rate that divides the cycle duration") from None
    if args.csv:
        writer = csv.writer(sys.stdout, lineterminator="\n")
        header = ["time_s", "speed_kmh"] + (["gear"] if cycle.gear is not None else [])
        writer.writerow(header)
        speed = cycle.speed_kmh
        for i, t in enumerate(cycle.time_s):
            row = [f"{t:.10g}", f"{speed[i]:.4f}"]
            if cycle.gear is not None:
                row.append(str(int(cycle.gear[i])))
            writer.writerow(row)
        return EXIT_OK
    summary = cycle.summary()
    print(json.dumps(summary, indent=2))
    return EXIT_OK


def cmd_schema(args) -> int:
    if args.results:
        from .results import AssessmentResult

        schema = AssessmentResult.model_json_schema()
        schema["x-search-blocks"] = {e.name: e.spec.result_model.model_json_schema()
                                     for e in _registry().entries("search_strategy")}
    elif args.settings:
        from .settings import settings_json_schema

        schema = settings_json_schema()
    else:
        from .dossier import dossier_json_schema

        schema = dossier_json_schema()
        registry = _registry()
        schema["x-plugin-sections"] = {
            "model": {e.name: e.spec.params_model.model_json_schema() for e in registry.entries("vehicle_model")},
            "schedules": {e.name: e.spec.params_model.model_json_schema() for e in registry.entries("shift_strategy")},
            "search": {e.name: e.spec.params_model.model_json_schema() for e in registry.entries("search_strategy")},
        }
        from .measurements import MeasurementsSection

        schema["x-plugin-sections"]["measurements"] = MeasurementsSection.model_json_schema()
    print(json.dumps(schema, indent=2, ensure_ascii=False))
    return EXIT_OK


# ------------------------------------------------------------------- parser
def _register_core(sub) -> None:
    """The assessment's own subcommands: run, validate, plugins, cycle, schema."""
    run = sub.add_parser("run", help="run an assessment (also: gsi-assess DOSSIER.yaml)",
                         description="Run the assessment a dossier describes and write its reports.")
    run.add_argument("dossier", type=Path, help="dossier YAML file")
    run.add_argument("-o", "--output", type=Path, default=None,
                     help="output directory (default: gsi-out/ beside the dossier)")
    from .settings_cli import add_arguments as add_settings_arguments

    add_settings_arguments(run)
    run.set_defaults(handler=cmd_run)

    val = sub.add_parser("validate", help="check a dossier and every file it names, without running",
                         description="Check a dossier and every file it names, without running.")
    val.add_argument("dossier", type=Path, help="dossier YAML file")
    add_settings_arguments(val)
    val.set_defaults(handler=cmd_validate)

    plg = sub.add_parser("plugins", help="list every discovered plugin contribution",
                         description="List cycles, vehicle-model backends, vehicles, shift and search "
                                     "strategies and report writers, with the distribution providing each.")
    plg.add_argument("--json", action="store_true", help="print JSON")
    plg.set_defaults(handler=cmd_plugins)

    cyc = sub.add_parser("cycle", help="print a drive cycle (or --list them)",
                         description="Print a drive cycle's summary, or its trace as CSV.")
    cyc.add_argument("name", nargs="?", help="cycle name (see --list)")
    cyc.add_argument("--list", action="store_true", help="list the available cycles")
    cyc.add_argument("--hz", type=float, default=None, help="resample to this rate [Hz]")
    cyc.add_argument("--csv", action="store_true",
                     help="print time_s,speed_kmh[,gear] CSV (gear 0 = neutral or clutch disengaged)")
    cyc.set_defaults(handler=cmd_cycle)

    sch = sub.add_parser("schema", help="print the JSON Schema of the dossier (or --results, --settings)",
                         description="Print the JSON Schema of the dossier format, of results.json or of the "
                                     "authority settings file.")
    which = sch.add_mutually_exclusive_group()
    which.add_argument("--results", action="store_true", help="schema of results.json instead")
    which.add_argument("--settings", action="store_true", help="schema of the authority settings file instead")
    sch.set_defaults(handler=cmd_schema)


def _rerun_from_attachments(files: dict[str, bytes], progress=None) -> tuple[bool, str]:
    """``verify --rerun``: re-run the embedded dossier (the assessment stack is imported only here)."""
    from .rerun import rerun_from_attachments

    return rerun_from_attachments(files, progress=progress)


def _command_groups() -> list:
    """Every group of subcommands, in the order ``--help`` lists them.

    Each entry is ``register(subparsers)``; the modules behind them import their heavy
    dependencies inside their handlers, so building the parser (``--help``, ``--version``)
    stays cheap. A new subcommand is one more entry here.
    """
    from .calibration.cli import register_cli as calibration_commands
    from .fleet.cli import register_cli as fleet_commands
    from .gtr15.cli import register_cli as gtr15_commands
    from .signing.cli import register_cli as signing_commands

    return [
        _register_core,
        gtr15_commands,
        partial(signing_commands, rerun=_rerun_from_attachments),
        calibration_commands,
        fleet_commands,
    ]


def _subcommand_parsers(parser: argparse.ArgumentParser):
    """Every parser below ``parser`` (subcommands, and theirs, e.g. ``dyno simulate``)."""
    for action in parser._actions:  # argparse keeps its subparsers among the actions
        if isinstance(action, argparse._SubParsersAction):
            for child in dict.fromkeys(action.choices.values()):
                yield child
                yield from _subcommand_parsers(child)


def _add_common_options(parser: argparse.ArgumentParser, *, top: bool = False) -> None:
    """Options every command and subcommand takes (``--help`` comes with argparse).

    On subcommands the defaults are suppressed, so ``gsi-assess -v run X`` and
    ``gsi-assess run -v X`` mean the same.
    """
    have = parser._option_string_actions
    if "--version" not in have:
        parser.add_argument("--version", action="version", version=f"gsi-assess {__version__}",
                            help="print the version and exit")
    default = {} if top else {"default": argparse.SUPPRESS}
    if "--quiet" not in have and "--verbose" not in have:
        group = parser.add_mutually_exclusive_group()
        group.add_argument("-q", "--quiet", action="store_true", help="no progress display on stderr", **default)
        group.add_argument("-v", "--verbose", action="store_true",
                           help="print every step with its time, and at the end the total wall time split by step",
                           **default)
    elif "--verbose" not in have:
        parser.add_argument("-v", "--verbose", action="store_true",
                            help="print every step with its time, and at the end the total wall time split by step",
                            **default)


def build_parser() -> argparse.ArgumentParser:
    """The complete command line: the top-level parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="gsi-assess",
        description="Assess the fuel and CO2 saving of a gear shift indicator. "
                    "`gsi-assess DOSSIER.yaml` runs an assessment.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for register in _command_groups():
        register(sub)
    _add_common_options(parser, top=True)
    for p in _subcommand_parsers(parser):
        _add_common_options(p)
    return parser


def _normalise(argv: list[str], parser: argparse.ArgumentParser) -> list[str]:
    """Allow ``gsi-assess DOSSIER.yaml`` as a shorthand for ``gsi-assess run DOSSIER.yaml``, also after
    the top-level flags (``gsi-assess -v DOSSIER.yaml``)."""
    commands = {name for action in parser._actions if isinstance(action, argparse._SubParsersAction)
                for name in action.choices}
    flags = {option for action in parser._actions if action.nargs == 0 for option in action.option_strings}
    first = 0
    while first < len(argv) and argv[first] in flags:
        first += 1
    if first < len(argv) and not argv[first].startswith("-") and argv[first] not in commands:
        return [*argv[:first], "run", *argv[first:]]
    return argv


def _reporter(args):
    """Progress for this command: bars on a terminal unless --quiet; step times with --verbose."""
    from .progress import ConsoleReporter

    quiet = getattr(args, "quiet", False)
    return ConsoleReporter(sys.stderr, bars=False if quiet else None, verbose=getattr(args, "verbose", False))


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"gsi-assess: warning: {clean_text(str(message))}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    from .publish import terminate_like_interrupt

    with terminate_like_interrupt():  # a terminated run cleans up like an interrupted one
        return _main(argv)


def _main(argv: list[str]) -> int:
    warnings.showwarning = _show_warning
    try:
        parser = build_parser()
        args = parser.parse_args(_normalise(argv, parser))
        if not getattr(args, "handler", None):
            parser.print_help()
            return EXIT_USER
        args.progress = _reporter(args)
        try:
            return int(args.handler(args) or 0)
        finally:
            args.progress.print_summary()
    except UserError as exc:
        from .plugins import PluginFault, tracing

        if isinstance(exc, PluginFault) and exc.__cause__ is not None and tracing():
            traceback.print_exception(exc.__cause__)
        print(f"gsi-assess: error: {exc}", file=sys.stderr)
        return EXIT_USER
    except KeyboardInterrupt:
        print("gsi-assess: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return EXIT_OK
    except Exception:
        print("gsi-assess: internal error (a bug in gsi-assess or a plugin; please report it with this "
              "traceback):", file=sys.stderr)
        traceback.print_exc()
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
