"""The Python API: the README's example runs as written, and its tables hold exactly the figures of
results.json (at results.json's precision) — from a run and from the file."""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
from pathlib import Path

import pytest

import gsi_assess
from gsi_assess.errors import UserError
from gsi_assess.precision import unit_of

REPO = Path(__file__).resolve().parents[1]


def _readme_block(marker: str, language: str) -> str:
    text = (REPO / "README.md").read_text(encoding="utf-8")
    after = text[text.index(f"<!-- {marker} -->"):]
    return re.search(rf"```{language}\n(.*?)```", after, flags=re.S).group(1)


@pytest.fixture(scope="module")
def readme_example():
    """The README's API example, executed from the repository root; (its namespace, what it printed)."""
    code = _readme_block("api-example", "python")
    namespace: dict = {}
    printed = io.StringIO()
    cwd = os.getcwd()
    os.chdir(REPO)
    try:
        with contextlib.redirect_stdout(printed):
            exec(compile(code, "README.md (api-example)", "exec"), namespace)
    finally:
        os.chdir(cwd)
    return namespace, printed.getvalue()


def test_readme_example_prints_what_the_readme_shows(readme_example):
    _, printed = readme_example
    shown = _readme_block("api-example-output", "text")
    assert [line.rstrip() for line in printed.splitlines()] == [line.rstrip() for line in shown.splitlines()], (
        "the README's API example output is stale; paste what it prints now:\n" + printed)


def _rounded(column: str, value):
    """``value`` as results.json writes a number of this column's unit."""
    if isinstance(value, float) and not math.isnan(value):
        return unit_of(column).round(value) + 0.0
    return value


def test_schedule_table_equals_results_json(readme_example):
    namespace, _ = readme_example
    results, table = namespace["results"], namespace["table"]
    written = json.loads(results.to_json())
    assert len(table) == sum(len(c["schedules"]) * (len(c["phases"]) + 1) for c in written["cycles"].values())
    for row in table.itertuples(index=False):
        s = written["cycles"][row.cycle]["schedules"][row.schedule]
        for column in ("fuel_g", "fuel_l_per_100km", "co2_g_km", "saving_pct", "co2_saving_g_km"):
            assert _rounded(column, getattr(row, column)) == s[column][row.phase], (row.cycle, row.schedule, column)
        assert row.meets_constraints == s["meets_constraints"] and row.feasible == s["feasible"]
        u = s.get("uncertainty")
        if u is not None:
            assert _rounded("fuel_low_g", row.fuel_low_g) == u["fuel_g"][row.phase]["low"]
            assert _rounded("saving_high_pct", row.saving_high_pct) == u["saving_pct"][row.phase]["high"]


def test_tables_read_from_results_json_equal_the_file_exactly(readme_example, tmp_path):
    namespace, _ = readme_example
    results = namespace["results"]
    path = tmp_path / "results.json"
    path.write_text(results.to_json(), encoding="utf-8")
    again = gsi_assess.read_results(path)
    written = json.loads(path.read_text(encoding="utf-8"))
    table = again.schedules()
    total = table[(table.phase == "total")].set_index(["cycle", "schedule"])
    for (cycle, name), row in total.iterrows():
        assert row.fuel_g == written["cycles"][cycle]["schedules"][name]["fuel_g"]["total"]
        assert row.co2_g_km == written["cycles"][cycle]["schedules"][name]["co2_g_km"]["total"]
    assert again.to_json() == path.read_text(encoding="utf-8")  # read back and written again: the same bytes


def test_measured_table_equals_results_json(readme_example):
    namespace, _ = readme_example
    results, measured = namespace["results"], namespace["measured"]
    written = json.loads(results.to_json())["measurements"]
    assert len(measured) == sum(len(s) for phases in written.values() for s in phases.values())
    for row in measured.itertuples(index=False):
        stats = written[row.start][row.phase][row.schedule]
        assert _rounded("mean_g", row.mean_g) == stats["mean_g"] and row.n == stats["n"]
        assert _rounded("saving_pct", row.saving_pct) == stats["saving_pct"]
        if stats["p_value"] is not None:
            assert _rounded("p_value", row.p_value) == stats["p_value"]


def test_pareto_table_is_the_grid_searchs_front(readme_example):
    namespace, _ = readme_example
    results, front = namespace["results"], namespace["front"]
    written = json.loads(results.to_json())
    grid = next(s for s in written["search"] if s["strategy"] == "grid")
    assert len(front) == len(grid["pareto"])
    first = front.iloc[0]
    assert _rounded("fuel_g", first.fuel_g) == grid["pareto"][0]["fuel_g"]["total"]
    assert [_rounded("upshift_kmh", v) for v in first.upshift_kmh] == grid["pareto"][0]["upshift_kmh"]


def test_traces_add_up_to_the_schedules_fuel(readme_example):
    namespace, _ = readme_example
    results, trace = namespace["results"], namespace["trace"]
    dt_s = 1.0 / results.result.cycles["nedc_automatic"].hz
    for name in ("STD", "C"):
        fuel_g = float((trace[trace.schedule == name]["fuel_rate_g_s"] * dt_s).sum())
        # the per-interval fuel summed is the schedule's total (same arithmetic, summed in another order)
        assert fuel_g == pytest.approx(results.result.cycles["nedc_automatic"].schedules[name].fuel_g["total"],
                                       rel=1e-9)


def test_traces_need_a_run(tmp_path, readme_example):
    namespace, _ = readme_example
    path = tmp_path / "results.json"
    path.write_text(namespace["results"].to_json(), encoding="utf-8")
    with pytest.raises(UserError, match="only for a run"):
        gsi_assess.read_results(path).traces()


def test_load_validates_without_computing(registry):
    assessment = gsi_assess.load(REPO / "examples" / "berlingo" / "dossier.yaml", registry=registry)
    assert assessment.dossier.gsi_schedule == "C"


def test_a_file_that_is_not_results_is_refused(tmp_path):
    path = tmp_path / "other.json"
    path.write_text('{"format": "something-else"}', encoding="utf-8")
    with pytest.raises(UserError, match="not a gsi-assess results.json"):
        gsi_assess.read_results(path)


def test_the_package_exports_the_api_without_importing_it_eagerly():
    import subprocess
    import sys

    code = "import sys, gsi_assess; print(sorted(m for m in ('pandas', 'numpy') if m in sys.modules))"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "[]"
    assert {"run", "load", "read_results", "Results"} <= set(gsi_assess.__all__)
