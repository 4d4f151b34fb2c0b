"""The example assessment: the study's Berlingo over the NEDC (issue 2's acceptance figures)."""

from __future__ import annotations

import pytest

from gsi_assess.cli import main


def _schedules(outcome):
    return outcome.result.cycles["nedc_automatic"].schedules


def test_std_hot_nedc_fuel_is_in_the_study_range(example_outcome):
    # Issue 2: 430–460 g (study Table 6: simulated 441.0 g, measured 445.5 g).
    assert 430.0 <= _schedules(example_outcome)["STD"].fuel_g["total"] <= 460.0


def test_fuel_falls_from_std_through_a_b_to_c(example_outcome):
    # Study Table 6 ordering (simulated 441.0 > 434.6 > 432.7 > 424.0 g).
    s = _schedules(example_outcome)
    assert s["STD"].fuel_g["total"] > s["A"].fuel_g["total"] > s["B"].fuel_g["total"] > s["C"].fuel_g["total"]


def test_savings_are_made_in_the_urban_part(example_outcome):
    # Study Table 5: the savings come from Part 1; Part 2 changes are small (|Δ| ≤ 1.2 % measured).
    for name in ("A", "B", "C"):
        s = _schedules(example_outcome)[name]
        assert s.saving_pct["part1"] > 3.0
        assert abs(s.saving_pct["part2"]) < 1.5


def test_post_upshift_engine_speed_respects_each_schedules_design_limit(example_outcome):
    # Study section 2.2: A, B and C were designed for > 1300, 1200 and 1100 rpm after upshifts.
    s = _schedules(example_outcome)
    assert s["A"].min_post_upshift_rpm > 1300
    assert s["B"].min_post_upshift_rpm > 1200
    assert s["C"].min_post_upshift_rpm > 1100


def test_candidates_are_feasible_and_std_lugging_is_reported(example_outcome):
    s = _schedules(example_outcome)
    assert all(s[n].feasible for n in ("A", "B", "C"))
    assert s["STD"].infeasible_samples.below_min_speed > 0
    assert s["STD"].infeasible_samples.total == s["STD"].infeasible_samples.below_min_speed


def test_co2_follows_from_fuel_carbon(example_outcome):
    s = _schedules(example_outcome)["STD"]
    km = example_outcome.result.cycles["nedc_automatic"].distance_km
    expected = s.fuel_g["total"] * 0.866 * 44.0095 / 12.0107 / km  # carbon balance by hand
    assert s.co2_g_km["total"] == pytest.approx(expected, rel=1e-12)


def test_litres_per_100_km_use_the_fuel_density(example_outcome):
    s = _schedules(example_outcome)["C"]
    km = example_outcome.result.cycles["nedc_automatic"].distance_km
    assert s.fuel_l_per_100km["total"] == pytest.approx(s.fuel_g["total"] / 835.0 / km * 100, rel=1e-12)


@pytest.fixture(scope="module")
def example_run(tmp_path_factory):
    """The example run through the command line once: results.json, report.html, signed report.pdf."""
    import contextlib
    import io

    from conftest import EXAMPLE

    folder = tmp_path_factory.mktemp("example")
    out = folder / "OUT"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        code = main([str(EXAMPLE), "-o", str(out), "--test-pki", str(folder / "test-pki")])
    return code, out, printed.getvalue()


def test_run_writes_results_and_reports_and_says_where(example_run):
    code, out, printed = example_run
    assert code == 0
    assert str(out / "results.json") in printed
    # The reports and the folder's output manifest (what the last publication wrote, with SHA-256).
    assert sorted(p.name for p in out.iterdir()) == [".gsi-assess-outputs.json", "report.html", "report.pdf",
                                                      "results.json"]


def test_report_has_cycle_and_gear_figures_for_every_schedule(example_run):
    _, out, _ = example_run
    html = (out / "report.html").read_text()
    assert html.count("data:image/svg+xml;base64,") >= 4
    assert "Figure 4.1.2 – Gear engaged per schedule" in html
    for name in ("STD", "A", "B", "C"):
        assert f"<td>{name}</td>" in html
    assert "SYNTHETIC" in html


def test_verdict_page_and_cover_state_the_std_caveat_with_both_readings(example_run):
    import html as markup
    import json

    _, out, _ = example_run
    html = markup.unescape((out / "report.html").read_text())
    verdict = json.loads((out / "results.json").read_text())["verdict"]
    cv = verdict["cycles"]["nedc_automatic"]
    legal, comparison = cv["references"]
    summary = html[html.index("<h2>Summary</h2>"):html.index("<h2>1. Vehicle")]
    for caveat in verdict["caveats"]:
        assert caveat in summary
    assert f"saves {comparison['saving_pct']['total']:.1f} %" in summary
    assert f"against {legal['saving_pct']['total']:.1f} %" in summary
    assert "STD (R83 speeds) (comparison)" in summary and "STD (legal baseline)" in summary
    cover = html[html.index('<section class="cover">'):html.index("</section>")]
    assert "0.0 % of every schedule's fuel computed outside it" in cover
    assert verdict["summary"][0] in cover and "baseline STD fails its limits" in verdict["summary"][0]


def test_same_dossier_twice_gives_byte_identical_results(example_copy):
    # The PDF is left out here: its signature carries the signing time, so only results and HTML are compared.
    text = example_copy.read_text().replace("writers: [json, html, pdf]", "writers: [json, html]")
    example_copy.write_text(text)
    first, second = example_copy.parent / "one", example_copy.parent / "two"
    assert main([str(example_copy), "-o", str(first)]) == 0
    assert main([str(example_copy), "-o", str(second)]) == 0
    assert (first / "results.json").read_bytes() == (second / "results.json").read_bytes()
    assert (first / "report.html").read_bytes() == (second / "report.html").read_bytes()


def test_results_name_dossier_hash_and_plugin_versions(example_outcome):
    import hashlib

    from conftest import EXAMPLE

    r = example_outcome.result
    assert r.dossier_sha256 == hashlib.sha256(EXAMPLE.read_bytes()).hexdigest()
    used = {(p.kind, p.name): p.distribution for p in r.plugins}
    assert used[("vehicle", "berlingo")] == "gsi-assess-berlingo"
    assert used[("cycle", "nedc_automatic")] == "gsi-assess"
