"""The example dossier end to end (results.json, report.html, signed report.pdf), with a per-step split.

Prints one JSON line per run::

  {"bench": "example", "wall_s": …, "cpu_s": …, "peak_rss_mib": …, "steps_s": {"resolve": …, …}, …}

``wall_s``, ``cpu_s`` and ``peak_rss_mib`` are those of one ``gsi-assess DOSSIER -o OUT`` process
(interpreter start-up included). ``steps_s`` comes from a second, instrumented process
(``--split``): the time of each step *exclusive* of the steps nested in it, so the steps add up
to the run (``other`` is what no step covers). ``import:X`` is the first import of package X
wherever it happens; ``pdf_layout`` and ``pdf_write`` are WeasyPrint's ``render()`` and
``write_pdf()``; ``pdf_sign`` is pyHanko's signature with its stamp. The instrumented run does all
its work in one process (the report's helper processes, :mod:`gsi_assess.report.background`, are
not forked there, so that every step is timed where it runs); the measured run forks them as usual.

Usage: python benchmarks/bench_example.py [--dossier PATH] [--repeat N] [--no-split]
Needs the example plugin (gsi-assess-berlingo) installed.
"""

from __future__ import annotations

import argparse
import functools
import importlib.abc
import importlib.util
import json
import sys
import tempfile
import time
from pathlib import Path

from _common import code_version, emit, peak_rss_mib, python, run_child

PKI = Path(tempfile.gettempdir()) / "bench-example-test-pki"
"""TEST PKI the runs sign with where the code takes it from the command line (created once, not timed)."""


def example_dossier() -> Path:
    """The example dossier of the code being measured (its format follows the code)."""
    return Path(code_version()) / "examples" / "berlingo" / "dossier.yaml"


def signing_args() -> list[str]:
    """``--test-pki DIR`` where the code signs with the authority's key from the command line (older code
    took a TEST PKI from the dossier)."""
    return ["--test-pki", str(PKI)] if importlib.util.find_spec("gsi_assess.settings_cli") else []


def signing_settings():
    if not signing_args():
        return {}
    from gsi_assess.settings import from_command_line

    return {"settings": from_command_line(None, PKI)}

HEAVY = ("numpy", "scipy", "scipy.stats", "scipy.interpolate", "scipy.optimize", "matplotlib", "matplotlib.pyplot",
         "weasyprint", "pyhanko.sign", "pyhanko.pdf_utils", "cryptography.x509", "pandas", "pyarrow", "pyarrow.csv",
         "pymoo", "dask", "distributed", "fontTools", "PIL", "pydantic", "jinja2", "yaml")
"""Modules whose first import is timed as a step of its own (exclusive of those nested in it)."""


class Timers:
    """Exclusive time per label: a nested step pauses the one it runs in."""

    def __init__(self) -> None:
        self.totals: dict[str, float] = {}
        self.stack: list[list] = []  # [label, start of the running slice]

    def __enter_label(self, label: str) -> None:
        now = time.perf_counter()
        if self.stack:
            outer = self.stack[-1]
            self.totals[outer[0]] = self.totals.get(outer[0], 0.0) + now - outer[1]
        self.stack.append([label, now])

    def __exit_label(self) -> None:
        now = time.perf_counter()
        label, start = self.stack.pop()
        self.totals[label] = self.totals.get(label, 0.0) + now - start
        if self.stack:
            self.stack[-1][1] = now

    def wrap(self, label: str, func):
        @functools.wraps(func)
        def timed(*args, **kwargs):
            self.__enter_label(label)
            try:
                return func(*args, **kwargs)
            finally:
                self.__exit_label()

        return timed

    def patch(self, owner, name: str, label: str) -> None:
        setattr(owner, name, self.wrap(label, getattr(owner, name)))


class _TimedLoader(importlib.abc.Loader):
    def __init__(self, loader, timers: Timers, label: str, after) -> None:
        self.loader, self.timers, self.label, self.after = loader, timers, label, after

    def create_module(self, spec):
        return self.loader.create_module(spec)

    def exec_module(self, module):
        self.timers.wrap(self.label, self.loader.exec_module)(module)
        if self.after:
            self.after(module)


class _ImportTimer(importlib.abc.MetaPathFinder):
    """Times the first import of each top-level package in :data:`HEAVY` (and runs a hook after it)."""

    def __init__(self, timers: Timers, hooks: dict) -> None:
        self.timers, self.hooks, self.busy = timers, hooks, False

    def find_spec(self, name, path=None, target=None):
        if self.busy or name not in HEAVY and name not in self.hooks:
            return None
        self.busy = True
        try:
            spec = importlib.util.find_spec(name)
        finally:
            self.busy = False
        if spec is None or spec.loader is None:
            return None
        spec.loader = _TimedLoader(spec.loader, self.timers, f"import:{name}", self.hooks.get(name))
        return spec


def _after_weasyprint(timers: Timers):
    def hook(module):
        import weasyprint.document as document

        timers.patch(module.HTML, "render", "pdf_layout")
        timers.patch(document.Document, "write_pdf", "pdf_write")

    return hook


def _after_matplotlib(timers: Timers):
    def hook(module):
        import matplotlib.figure as figure

        timers.patch(figure.Figure, "savefig", "figures_savefig")

    return hook


def instrument(timers: Timers) -> None:
    """Time the pipeline's steps, the searches, the writers and the figures (by module attribute)."""
    from gsi_assess import pipeline
    try:  # the built-in modules' names since the typed plugin contract; before it, search and writers
        from gsi_assess.builtins import report_writers as writers
        from gsi_assess.builtins import searches as search
    except ImportError:
        from gsi_assess.builtins import search, writers
    from gsi_assess.report import html_report

    for name, label in (("load_dossier", "load_dossier"), ("build_registry", "plugins"), ("resolve", "resolve"),
                        ("prepare_cycle", "prepare_cycles"), ("run_cycle", "simulate_cycles"),
                        ("_environment", "environment")):
        timers.patch(pipeline, name, label)
    for name in ("_grid", "_genetic", "_dp", "_gsi"):
        if hasattr(search, name):
            timers.patch(search, name, f"search_{name[1:]}")
    for name in ("_write_json", "_write_html", "_write_pdf"):
        timers.patch(writers, name, f"writer_{name[len('_write_'):]}")
    if hasattr(writers, "_start_pdf"):  # the signed report's document, built before the other writers write
        timers.patch(writers, "_start_pdf", "writer_pdf_start")
    timers.patch(html_report, "figure_set", "figures")
    timers.patch(html_report, "_calibration_figures", "figures_calibration")
    timers.patch(html_report, "render_html", "html_template")
    try:
        from gsi_assess.signing import pdf as signing_pdf

        timers.patch(signing_pdf, "sign_pdf", "pdf_sign")
    except ImportError:  # pragma: no cover - a version without signing
        pass


def split(dossier: Path, outdir: Path) -> dict:
    """One instrumented run in this process; exclusive seconds per step."""
    timers = Timers()
    sys.meta_path.insert(0, _ImportTimer(timers, {"weasyprint": _after_weasyprint(timers),
                                                  "matplotlib": _after_matplotlib(timers)}))
    start = time.perf_counter()
    run = timers.wrap("gsi_assess_import", lambda: __import__("gsi_assess.pipeline"))
    run()
    from gsi_assess import pipeline

    try:  # every step in this process (versions without helper processes have nothing to turn off)
        from gsi_assess.report import background

        background.second_core_free = lambda: False
    except ImportError:
        pass

    instrument(timers)
    outcome = timers.wrap("run", pipeline.run_assessment)(dossier, outdir=outdir, **signing_settings())
    total = time.perf_counter() - start
    steps = {k: round(v, 3) for k, v in sorted(timers.totals.items(), key=lambda kv: -kv[1])}
    steps["other"] = round(total - sum(timers.totals.values()), 3)
    return {"total_s": round(total, 3), "steps_s": steps, "files": [p.name for p in outcome.files],
            "peak_rss_mib": round(peak_rss_mib(), 1)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dossier", type=Path, default=None, help="default: the example of the measured code")
    parser.add_argument("--repeat", type=int, default=1, help="runs (each printed; default 1)")
    parser.add_argument("--no-split", action="store_true", help="skip the instrumented run")
    parser.add_argument("--split-child", type=Path, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    args.dossier = args.dossier or example_dossier()
    if args.split_child is not None:
        print(json.dumps(split(args.dossier.resolve(), args.split_child)))
        return 0
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory(prefix="bench-example-") as tmp:
            run_child([python(), "-m", "gsi_assess.cli", str(args.dossier.resolve()), "-o", f"{tmp}/warm",
                       *signing_args()]) if not PKI.exists() and signing_args() else None  # create the PKI
            run = run_child([python(), "-m", "gsi_assess.cli", str(args.dossier.resolve()), "-o", f"{tmp}/out",
                             *signing_args()])
            line = {"bench": "example", "dossier": args.dossier.name, "wall_s": round(run["wall_s"], 3),
                    "cpu_s": round(run["cpu_s"], 3), "peak_rss_mib": round(run["peak_rss_mib"], 1)}
            if not args.no_split:
                child = run_child([python(), __file__, "--dossier", str(args.dossier.resolve()),
                                   "--split-child", f"{tmp}/split"])
                line.update(json.loads(child["stdout"].strip().splitlines()[-1]))
            line["code"] = code_version()
            emit(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
