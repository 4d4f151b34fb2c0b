"""Progress of long work: bars on a terminal, silence elsewhere, step times with --verbose, and a protocol
that the pipeline, searches and plugins report through without importing the display library."""

from __future__ import annotations

import io
import re
import subprocess
import sys
from contextlib import contextmanager

import pytest

from gsi_assess.cli import main
from gsi_assess.progress import SILENT, ConsoleReporter

from test_cli import SMALL_DOSSIER


class Recorder:
    """A reporter that remembers every step: label, total, units advanced, nesting depth."""

    def __init__(self):
        self.steps: list[dict] = []
        self.lines: list[str] = []
        self._depth = 0

    @contextmanager
    def step(self, label, total=None, unit=""):
        record = {"label": label, "total": total, "done": 0, "depth": self._depth, "notes": []}
        self.steps.append(record)

        class Task:
            def advance(self, amount=1):
                record["done"] += amount

            def set_total(self, n):
                record["total"] = n

            def note(self, text):
                record["notes"].append(text)

        self._depth += 1
        try:
            yield Task()
        finally:
            self._depth -= 1

    def log(self, text):
        self.lines.append(text)

    def labels(self):
        return [s["label"] for s in self.steps]


class FakeTerminal(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture
def small_dossier(tmp_path):
    path = tmp_path / "dossier.yaml"
    path.write_text(SMALL_DOSSIER.replace("search:\n  - strategy: dp\n",
                                          "search:\n  - strategy: grid\n    step_rpm: 100\n    chosen_name: OPT\n"
                                          "  - strategy: dp\n"), encoding="utf-8")
    return path


def test_the_pipeline_reports_every_long_step(small_dossier, registry):
    from gsi_assess.pipeline import run_assessment

    recorder = Recorder()
    run_assessment(small_dossier, registry=registry, outdir=small_dossier.parent / "out", progress=recorder)
    labels = recorder.labels()
    for expected in ("resolve dossier", "vehicle model (quadratic)", "prepare nedc_automatic (per-gear physics, baseline)",
                     "search grid on nedc_automatic", "grid", "search dp on nedc_automatic", "simulate nedc_automatic",
                     "write json"):
        assert expected in labels
    grid = next(s for s in recorder.steps if s["label"] == "grid")
    assert grid["total"] > 0 and grid["done"] == grid["total"]  # every schedule counted once
    assert grid["depth"] == 1  # inside "search grid on …"


def test_library_use_is_silent_by_default(small_dossier, registry, capsys):
    from gsi_assess.pipeline import run_assessment

    run_assessment(small_dossier, registry=registry, write=False)
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""
    assert SILENT.step("anything").__enter__() is not None


def test_bars_are_drawn_only_on_a_terminal():
    assert ConsoleReporter(io.StringIO()).bars is False
    terminal = FakeTerminal()
    reporter = ConsoleReporter(terminal)
    assert reporter.bars is True
    with reporter.step("render PDF"):
        pass
    with reporter.step("grid", total=10, unit="schedules") as task:
        task.advance(10)
    drawn = terminal.getvalue()
    assert "render PDF: 00:00" in drawn and "grid:   0%" in drawn and "0/10" in drawn


def test_verbose_prints_each_step_and_the_split_of_the_total():
    out = io.StringIO()
    reporter = ConsoleReporter(out, verbose=True)
    with reporter.step("resolve dossier"):
        with reporter.step("calibration"):
            pass
    with reporter.step("write pdf"):
        pass
    reporter.print_summary()
    text = out.getvalue()
    assert "gsi-assess:   calibration: " in text and "gsi-assess: resolve dossier: " in text
    summary = text[text.index("total wall time"):]
    rows = [re.match(r"gsi-assess:   ( *)(\S.*?) +\d+\.\d\d s +\d+\.\d %$", line) for line in summary.splitlines()[1:]]
    assert all(rows), summary
    assert [(len(r.group(1)), r.group(2)) for r in rows] == [
        (0, "resolve dossier"), (2, "calibration"), (0, "write pdf"), (0, "other")]  # nested steps indented


def test_cli_verbose_prints_where_the_time_went(small_dossier, capsys, registry):
    assert main([str(small_dossier), "-o", str(small_dossier.parent / "out"), "--verbose"]) == 0
    err = capsys.readouterr().err
    for label in ("resolve dossier: ", "search grid on nedc_automatic: ", "simulate nedc_automatic: ", "write json: "):
        assert f"gsi-assess: {label}" in err or f"gsi-assess:   {label}" in err
    assert "total wall time" in err and "other" in err


@pytest.mark.parametrize("flags", [[], ["--quiet"], ["-q"]])
def test_nothing_on_stderr_when_not_a_terminal_or_quiet(small_dossier, capsys, registry, flags):
    assert main([str(small_dossier), "-o", str(small_dossier.parent / "out"), *flags]) == 0
    assert capsys.readouterr().err == ""


def test_quiet_and_verbose_exclude_each_other(small_dossier, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["validate", str(small_dossier), "-q", "-v"])
    assert exc.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_options_before_or_after_the_subcommand_mean_the_same(small_dossier, capsys, registry):
    assert main(["-v", "validate", str(small_dossier)]) == 0
    before = capsys.readouterr().err
    assert main(["validate", "-v", str(small_dossier)]) == 0
    after = capsys.readouterr().err
    assert "resolve dossier: " in before and "resolve dossier: " in after


def test_a_plugin_reports_through_its_run_context(small_dossier, registry):
    import numpy as np
    from pydantic import BaseModel, ConfigDict

    from gsi_assess import hookimpl
    from gsi_assess.pipeline import run_assessment
    from gsi_assess.plugins import build_registry
    from gsi_assess.shifting import GearSequence
    from gsi_assess.contract import ShiftStrategySpec

    class Params(BaseModel):
        model_config = ConfigDict(extra="forbid")
        name: str
        strategy: str
        gear: int

    class Slow:
        def gears(self, cycle, ctx):
            with ctx.progress.step("slow plugin", total=2, unit="passes") as task:
                task.advance()
                task.advance()
            declutched = ctx.fields.standstill
            return GearSequence(gear=np.where(declutched, 0, 2).astype(np.int8), declutched=declutched)

        def describe(self):
            return {"strategy": "slow"}

    class Plugin:
        @hookimpl
        def gsi_assess_shift_strategies(self):
            return [ShiftStrategySpec("slow", Params, lambda params, ctx: Slow(), "test: reports progress")]

    text = small_dossier.read_text().replace("  - name: C\n    strategy: speed_thresholds\n"
                                             "    upshift_kmh: [19.3, 30.0, 36.9, 50.0]\n",
                                             "  - name: SLOW\n    strategy: slow\n    gear: 2\n")
    small_dossier.write_text(text)
    recorder = Recorder()
    run_assessment(small_dossier, registry=build_registry([Plugin()]), write=False, progress=recorder)
    slow = next(s for s in recorder.steps if s["label"] == "slow plugin")
    assert slow["done"] == 2 and slow["depth"] == 1  # inside "simulate nedc_automatic"


def test_a_silent_run_does_not_import_the_display_library(small_dossier):
    code = ("import sys; from gsi_assess.pipeline import run_assessment; "
            f"run_assessment({str(small_dossier)!r}, write=False); print('tqdm' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"
