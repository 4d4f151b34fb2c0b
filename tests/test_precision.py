"""results.json writes each number to the resolution of its unit; the computation keeps full precision."""

from __future__ import annotations

import json

import pytest

from gsi_assess.precision import DEFAULT_SIGNIFICANT, round_floats, unit_of
from gsi_assess.report.json_report import results_json


@pytest.mark.parametrize("name, unit", [
    ("fuel_g", "g"), ("co2_g_km", "g_km"), ("co2_saving_g_km", "g_km"), ("fuel_l_per_100km", "l_per_100km"),
    ("min_post_upshift_rpm", "rpm"), ("mean_Nm", "Nm"), ("idle_fuel_g_s", "g_s"), ("saving_ci_pct", "pct"),
    ("f0_N", "N"), ("f1_N_per_kmh", "N_per_kmh"), ("f2_N_per_kmh2", "N_per_kmh2"), ("wheel_radius_m", "m"),
    ("distance_km", "km"), ("max_speed_kmh", "kmh"), ("gear_time_s", "s"), ("seconds", "seconds"),
    ("p_value", "p_value"), ("rated_power_kW", "kW"), ("min_ramp_rate_pct_s", "pct_s"),
])
def test_unit_is_read_from_the_end_of_the_field_name(name, unit):
    assert unit_of(name).unit == unit


@pytest.mark.parametrize("name", ["ratio", "c_vv", "r2", "hz", "average_gear", "fuel_kg_s", "a"])
def test_a_name_without_a_known_unit_has_none(name):
    # fuel_kg_s: an unknown compound must not be taken for seconds (3 decimals would zero it)
    assert unit_of(name) is None


def test_float_noise_is_removed_and_units_set_the_resolution():
    data = {"max_speed_kmh": 120.00000000000001, "fuel_g": {"part1": 177.12770856930788, "total": 442.46017678062003},
            "upshift_kmh": [16.57679446442036], "min_post_upshift_rpm": 1100.356237208546,
            "p_value": 3.3598589352935634e-05, "c_ff": 1.4915014176367133e-09, "saving_pct": -1e-15,
            "count": 3, "feasible": True}
    assert round_floats(data) == {
        "max_speed_kmh": 120.0, "fuel_g": {"part1": 177.128, "total": 442.46},
        "upshift_kmh": [16.577], "min_post_upshift_rpm": 1100.36,
        "p_value": 3.36e-05, "c_ff": 1.491501418e-09, "saving_pct": 0.0,
        "count": 3, "feasible": True}
    assert json.dumps(round_floats({"saving_pct": -1e-9})) == '{"saving_pct": 0.0}'  # no "-0.0"


def test_a_nested_field_naming_its_own_unit_overrides_the_enclosing_one():
    assert round_floats({"validation_rpm": {"error_pct": 1.23456, "x": 1.23456}}) == {
        "validation_rpm": {"error_pct": 1.235, "x": 1.23}}
    assert round_floats({"residual_g_s": {"mean": -1.01238e-05}}) == {"residual_g_s": {"mean": -1e-05}}


def test_results_json_is_rounded_while_the_result_keeps_full_precision(example_outcome):
    result = example_outcome.result
    written = json.loads(results_json(result))
    cycle = result.cycles["nedc_automatic"]
    std = cycle.schedules["STD"]
    # the trace's 120 km/h comes out of the m/s arithmetic as 120.00000000000001
    assert cycle.max_speed_kmh != 120.0
    assert written["cycles"]["nedc_automatic"]["max_speed_kmh"] == round(cycle.max_speed_kmh, 3) == 120.0
    total = written["cycles"]["nedc_automatic"]["schedules"]["STD"]["fuel_g"]["total"]
    assert total == round(std.fuel_g["total"], 3)
    assert total != std.fuel_g["total"]  # the typed result is not rounded
    assert abs(total - std.fuel_g["total"]) <= 0.0005


def test_every_float_in_results_json_is_at_most_its_units_resolution(example_outcome):
    written = json.loads(results_json(example_outcome.result))
    assert round_floats(written) == written  # rounding twice changes nothing
    longest = max(len(repr(v)) for v in _floats(written))
    assert longest <= DEFAULT_SIGNIFICANT + 7  # e.g. "-1.491501418e-09": no 17-digit noise left


def _floats(data):
    if isinstance(data, dict):
        for v in data.values():
            yield from _floats(v)
    elif isinstance(data, list):
        for v in data:
            yield from _floats(v)
    elif isinstance(data, float):
        yield data
