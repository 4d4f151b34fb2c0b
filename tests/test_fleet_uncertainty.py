"""The fleet carries each dossier's saving interval and real-world saving into its summary and report."""

from __future__ import annotations

from pathlib import Path

import pytest

from gsi_assess.fleet.summary import fleet_interval
from gsi_assess.fleet.tasks import UNCERTAINTY_FIELDS, summary_rows


def _row(saving, gsi="C", low=None, high=None, real=None, real_low=None, real_high=None):
    return {"cycle": "nedc_automatic", "baseline": "STD", "gsi_schedule": gsi, "co2_saving_g_km": saving,
            "co2_saving_low_g_km": low, "co2_saving_high_g_km": high, "real_world_co2_saving_g_km": real,
            "real_world_co2_saving_low_g_km": real_low, "real_world_co2_saving_high_g_km": real_high}


def test_rows_carry_the_interval_and_the_real_world_saving(example_outcome):
    result = example_outcome.result.model_dump(mode="json")
    row = summary_rows(result)[0]
    c = example_outcome.result.cycles["nedc_automatic"].schedules["C"]
    d = example_outcome.result.driver_response.cycles["nedc_automatic"]
    assert row["gsi_schedule"] == "C"
    assert (row["saving_low_pct"], row["saving_high_pct"]) == (c.uncertainty.saving_pct["total"].low,
                                                               c.uncertainty.saving_pct["total"].high)
    assert row["co2_saving_low_g_km"] < row["co2_saving_g_km"] < row["co2_saving_high_g_km"]
    assert row["real_world_co2_saving_g_km"] == d.co2_saving_g_km.mean
    assert row["real_world_co2_p5_g_km"] < row["real_world_co2_saving_g_km"] < row["real_world_co2_p95_g_km"]
    assert row["real_world_co2_saving_low_g_km"] == d.mean_co2_saving_interval_g_km.low


def test_rows_of_results_without_intervals_or_drivers_have_empty_columns(example_outcome):
    result = example_outcome.result.model_dump(mode="json")
    for schedule in result["cycles"]["nedc_automatic"]["schedules"].values():
        schedule["uncertainty"] = None
    result["driver_response"] = None
    row = summary_rows(result)[0]
    assert all(row[name] is None for name in UNCERTAINTY_FIELDS)


def test_weighted_interval_ends_and_real_world_mean():
    rows = [_row(4.0, low=3.0, high=5.0, real=2.0, real_low=1.5, real_high=2.5),
            _row(2.0, low=1.0, high=2.5, real=1.0, real_low=0.8, real_high=1.2)]
    out = fleet_interval(rows, [3.0, 1.0], 10.0)
    # Variants' interval ends weighted like their values (errors taken as fully correlated).
    assert out["weighted_co2_saving_low_g_km"] == pytest.approx((3 * 3.0 + 1 * 1.0) / 4)
    assert out["weighted_co2_saving_high_g_km"] == pytest.approx((3 * 5.0 + 1 * 2.5) / 4)
    assert out["real_world_co2_saving_g_km"] == pytest.approx((3 * 2.0 + 1 * 1.0) / 4)
    assert out["real_world_co2_saving_low_g_km"] == pytest.approx((3 * 1.5 + 0.8) / 4)
    assert out["real_world_share_of_target_pct"] == pytest.approx(100.0 * 1.75 / 10.0)
    assert out["without_interval"] == 0 and out["without_real_world"] == 0


def test_variants_without_interval_without_drivers_or_without_gsi_are_counted():
    rows = [_row(4.0, real=2.0),                # model without calibration data: no interval
            _row(3.0, low=2.0, high=4.0),       # no driver-response result
            _row(None, gsi=None)]               # no GSI schedule: counts 0 everywhere
    out = fleet_interval(rows, [1.0, 1.0, 1.0], 10.0)
    assert out["without_interval"] == 1 and out["without_real_world"] == 1 and out["real_world_variants"] == 2
    assert out["weighted_co2_saving_low_g_km"] == pytest.approx((4.0 + 2.0 + 0.0) / 3)
    assert out["real_world_co2_saving_g_km"] == pytest.approx((2.0 + 0.0) / 2)


def test_fleet_report_shows_the_real_world_saving_beside_the_modelled_one(tmp_path):
    from gsi_assess.fleet import render_fleet_html
    from gsi_assess.fleet.batch import DossierOutcome, build_summary
    from gsi_assess.fleet.fleetfile import BatchInput, BatchItem, FleetFile

    fleet = FleetFile.model_validate({"format": "gsi-assess-fleet", "format_version": 1,
                                      "dossiers": [{"dossier": "a.yaml", "registrations": 3}]})
    item = BatchItem(key="a", dossier=tmp_path / "a.yaml", registrations=3)
    row = {"cycle": "nedc_automatic", "baseline": "STD", "gsi_schedule": "C", "baseline_fuel_g": 440.0,
           "gsi_fuel_g": 424.0, "baseline_l_per_100km": 4.8, "gsi_l_per_100km": 4.65, "baseline_co2_g_km": 128.0,
           "gsi_co2_g_km": 123.2, "saving_pct": 3.75, "co2_saving_g_km": 4.8, "gsi_meets_constraints": True,
           "measured_saving_pct": None, "measured_p_value": None, "measured_significant": None,
           **{name: None for name in UNCERTAINTY_FIELDS}}
    row.update(co2_saving_low_g_km=4.5, co2_saving_high_g_km=5.1, real_world_co2_saving_g_km=2.5,
               real_world_co2_saving_low_g_km=2.4, real_world_co2_saving_high_g_km=2.6)
    outcome = DossierOutcome(item=item, status="ran", outdir=Path("/nowhere"), rows=[row], error=None,
                             identity={"vehicle": "Van", "variant": "", "report_number": "R"})
    summary = build_summary(BatchInput(items=[item], fleet=fleet, source=tmp_path / "fleet.yaml", ignored=[]),
                            [outcome])
    html = render_fleet_html(summary)
    assert "Interval of the modelled saving: 4.50 to 5.10 g CO<sub>2</sub>/km" in html
    assert "<strong>2.50 g CO<sub>2</sub>/km</strong> (interval 2.40 to 2.60): 25.0 % of the target" in html
    assert "Figure 3" in html
