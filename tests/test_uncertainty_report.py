"""The report shows the interval on every modelled saving, the uncertainty budget and the compliance curve."""

from __future__ import annotations

import pytest
import yaml

from gsi_assess.report.html_report import fmt


@pytest.fixture(scope="module")
def example_html(example_outcome):
    from gsi_assess.report.html_report import render_html

    return render_html(example_outcome.report)


def _iv(interval, digits=2):
    return f"{fmt(interval.low, digits)}&nbsp;…&nbsp;{fmt(interval.high, digits)}"


def test_every_modelled_saving_has_its_interval_in_the_report(example_outcome, example_html):
    cycle = example_outcome.result.cycles["nedc_automatic"]
    for name, s in cycle.schedules.items():
        assert _iv(s.uncertainty.fuel_g["total"], 1) in example_html
        if name == cycle.baseline:
            continue
        for key in ("part1", "part2", "total"):
            assert _iv(s.uncertainty.saving_pct[key]) in example_html
        assert _iv(s.uncertainty.co2_saving_g_km["total"]) in example_html


def test_the_cover_and_the_verdict_give_the_gsi_savings_interval(example_outcome, example_html):
    c = example_outcome.result.cycles["nedc_automatic"].schedules["C"].uncertainty.saving_pct["total"]
    assert f"(model; 95 % interval {fmt(c.low, 1)} to {fmt(c.high, 1)} %)" in example_html
    assert f"(modelled interval {c.low:.1f} to {c.high:.1f} %)" in example_html
    assert "the model demonstrates a saving" in example_html


def test_the_budget_lists_every_source(example_outcome, example_html):
    assert "Uncertainty budget" in example_html
    for item in example_outcome.result.cycles["nedc_automatic"].schedules["C"].uncertainty.budget:
        assert f"<td>{item.source}</td>" in example_html
    assert "What the intervals cover" in example_html


def test_the_driver_response_section_states_its_assumptions_and_draws_the_curve(example_outcome, example_html):
    d = example_outcome.result.driver_response
    assert "Driver response: the real-world saving" in example_html
    assert "assumptions about drivers" in example_html
    assert "<td>compliance</td><td>0.5</td><td>stated in the dossier</td>" in example_html
    assert "against compliance (the share of advice followed" in example_html
    mean = d.cycles["nedc_automatic"].saving_pct["total"].mean
    assert f"<strong>{fmt(mean, 2)}</strong>" in example_html


def test_a_model_without_calibration_data_says_there_is_no_interval(tmp_path, registry):
    from conftest import EXAMPLE

    from gsi_assess.pipeline import run_assessment

    d = yaml.safe_load(EXAMPLE.read_text())
    for section in ("search", "measurements", "model"):
        d.pop(section, None)
    d["outputs"] = {"writers": ["html"]}
    d["driver_response"] = {"drivers": 50, "curve_drivers": 20, "curve_points": 3}
    path = tmp_path / "dossier.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    run_assessment(path, registry=registry, outdir=tmp_path / "out")
    html = (tmp_path / "out" / "report.html").read_text()
    assert "No intervals: the quadratic surfaces are given without the data" in html
    assert "The modelled saving carries no interval" in html and "the model alone demonstrates no saving" in html
