"""The verdict: the judged saving with every caveat, both readings of R83's standard schedule."""

from __future__ import annotations

import pytest
import yaml

from gsi_assess.pipeline import run_assessment


def _verdict(outcome):
    return outcome.result.verdict


def test_r83_gear_change_speeds_are_those_of_the_r83_tables():
    from gsi_assess.nedc import nedc_manual
    from gsi_assess.shifting import r83_gear_change_speeds_kmh

    # UN/ECE R83 Annex 4a (drive-cycles.md Tables 1 and 2): 1→2 at 15 km/h (ECE op. 8), 2→3 at 35 (op. 17),
    # 3→4 at 50 (EUDC op. 7), 4→5 at 70 km/h (EUDC op. 9 follows the 50–70 km/h acceleration in 4th). Exact.
    assert r83_gear_change_speeds_kmh(nedc_manual().resample(10)) == [15.0, 35.0, 50.0, 70.0]


def test_example_verdict_states_the_std_caveat_with_both_readings(example_outcome):
    v = _verdict(example_outcome)
    cv = v.cycles["nedc_automatic"]
    schedules = example_outcome.result.cycles["nedc_automatic"].schedules
    std, c = schedules["STD"], schedules["C"]
    assert v.schedule == "C" and cv.saving_pct == c.saving_pct["total"]
    assert not cv.baseline.feasible and cv.baseline.infeasible_samples == std.infeasible_samples.total == 54
    legal, comparison = cv.references
    assert (legal.role, legal.reading, comparison.role, comparison.reading) == (
        "legal baseline", "times", "comparison", "speeds")
    assert legal.fuel_g == std.fuel_g and legal.saving_pct["total"] == c.saving_pct["total"]
    assert comparison.upshift_kmh == [15.0, 35.0, 50.0, 70.0] and comparison.feasible
    # Independent: the saving against the speeds reading from the two fuels.
    assert comparison.saving_pct["total"] == pytest.approx(
        (comparison.fuel_g["total"] - c.fuel_g["total"]) / comparison.fuel_g["total"] * 100, rel=1e-12)
    # 15 km/h in 2nd: 15/3.6 × 1.8667 × 4.2941 / 0.314 rad/s = 1015.7 rpm (hand), below the 1100 rpm limit.
    assert comparison.min_post_upshift_rpm == pytest.approx(15 / 3.6 * 1.8666666666666667 * 4.294117647058823
                                                            / 0.314 * 30 / 3.141592653589793, rel=1e-9)
    assert not comparison.meets_constraints
    baseline_caveat = next(s for s in cv.caveats if "fails its own limits" in s)
    assert "54 samples (5.4 s) cannot be driven" in baseline_caveat and "699 rpm, below the 1100 rpm" in baseline_caveat
    reference_caveat = next(s for s in cv.caveats if s.startswith("Read as R83's gear-change speeds"))
    assert f"saves {comparison.saving_pct['total']:.1f} %" in reference_caveat
    assert f"against {legal.saving_pct['total']:.1f} %" in reference_caveat
    assert cv.outside_domain_fuel_pct == {"schedule": 0.0, "baseline": 0.0}


def test_example_verdict_flags_the_parts_the_model_misses_and_keeps_the_total(example_outcome):
    v = _verdict(example_outcome)
    errors = example_outcome.result.validation["errors"]["hot"]
    by_phase = {p.phase: p for p in v.model_validation.phases}
    for phase in ("part1", "part2", "total"):
        worst = max(abs(e[phase]["error_pct"]) for e in errors.values())
        assert by_phase[phase].max_abs_error_pct == worst
    # The synthetic map predicts Part 1 ≈ 9.5–10.4 % low and Part 2 ≈ 4.5–6.2 % high (validation table); the total
    # within 1.5 % (the study's model: within 1.3 %, its Table 6).
    assert by_phase["part1"].flagged and by_phase["part2"].flagged and not by_phase["total"].flagged
    assert any("In Part 2 the model gives C a saving of +1.0 % where −0.7 % was measured" in s for s in v.caveats)
    assert [m.start for m in v.measured] == ["hot", "cold"]
    hot = v.measured[0]
    assert (hot.n_baseline, hot.n_schedule) == (6, 5) and hot.significant  # study Table 4: 3.6 %, p < 0.001
    assert hot.saving_pct == pytest.approx(3.6, abs=0.05)


def test_the_speeds_reading_can_be_the_legal_baseline(example_outcome, example_copy, registry):
    text = example_copy.read_text().replace("    strategy: r83\n", "    strategy: r83\n    reading: speeds\n", 1)
    d = yaml.safe_load(text)
    for key in ("search", "measurements", "statistics"):
        d.pop(key, None)
    d["outputs"] = {"writers": ["json"]}
    example_copy.write_text(yaml.safe_dump(d, sort_keys=False))
    outcome = run_assessment(example_copy, registry=registry, write=False)
    cv = outcome.result.verdict.cycles["nedc_automatic"]
    first = example_outcome.result.verdict.cycles["nedc_automatic"]
    legal, comparison = cv.references
    assert (legal.reading, comparison.reading) == ("speeds", "times")
    # The same two simulations, their roles swapped.
    assert legal.fuel_g == pytest.approx(first.references[1].fuel_g, rel=1e-12)
    assert comparison.fuel_g == pytest.approx(first.references[0].fuel_g, rel=1e-12)
    std = outcome.result.cycles["nedc_automatic"].schedules["STD"]
    assert std.parameters["reading"] == "speeds" and std.parameters["upshift_kmh"] == [15.0, 35.0, 50.0, 70.0]
    assert cv.baseline.feasible


def test_a_feasible_baseline_has_no_baseline_caveat(registry, example_copy):
    d = yaml.safe_load(example_copy.read_text())
    d["schedules"] = [{"name": "A", "strategy": "speed_thresholds", "upshift_kmh": [21.5, 32.0, 46.9, 65.3]},
                      {"name": "C", "strategy": "speed_thresholds", "upshift_kmh": [19.3, 30.0, 36.9, 50.0]},
                      {"name": "STD", "strategy": "r83"}]
    d["baseline"] = "A"
    for key in ("search", "measurements", "statistics"):
        d.pop(key, None)
    d["outputs"] = {"writers": ["json"]}
    example_copy.write_text(yaml.safe_dump(d, sort_keys=False))
    v = run_assessment(example_copy, registry=registry, write=False).result.verdict
    cv = v.cycles["nedc_automatic"]
    assert cv.baseline.meets_constraints and cv.references == []
    assert not any("fails its own limits" in s for s in cv.caveats)
    assert "No measured Type 1 tests" in v.statement
