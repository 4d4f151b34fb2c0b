"""The cold Type 1 test simulated on the measured engine: fuel, penalty, temperatures, fit and refusals."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from conftest import CADDY

from gsi_assess.cli import main

pytest.importorskip("gsi_assess_caddy_tdi")

STUDY_WORDS = "may not be used to predict the absolute fuel consumption for a cold test"
STUDY_COLD = {"part1": 229.8, "part2": 264.3, "total": 494.1}  # study Table 7, STD cold start [g]
STUDY_HOT = {"part1": 195.7, "part2": 249.8, "total": 445.5}  # study Tables 4 and 5, STD hot start [g]


def _dossier(cycles: list[dict], schedules=("STD", "C")) -> dict:
    d = yaml.safe_load(CADDY.read_text(encoding="utf-8"))
    for key in ("search", "compare_models"):
        d.pop(key, None)
    d["schedules"] = [s for s in d["schedules"] if s["name"] in schedules]
    d["cycles"] = cycles
    d["outputs"] = {"writers": ["json"]}
    return d


def _write(tmp_path, d: dict, name: str = "dossier.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(d, sort_keys=False), encoding="utf-8")
    return path


def _run(tmp_path, registry, cycles, name="dossier.yaml"):
    from gsi_assess.pipeline import run_assessment

    return run_assessment(_write(tmp_path, _dossier(cycles), name), registry=registry, write=False).result


HOT = {"name": "nedc_automatic", "hz": 10, "start": "hot"}


def _cold(label: str, soak: float, **extra) -> dict:
    return {"name": "nedc_automatic", "hz": 10, "start": "cold", "label": label, "soak_temperature_C": soak, **extra}


# ------------------------------------------------------------------ the example
def test_cold_nedc_costs_more_and_its_penalty_is_reported_per_part(caddy_outcome):
    cycles = caddy_outcome.result.cycles
    hot, cold = cycles["nedc_automatic"], cycles["nedc_cold"]
    assert cold.start == "cold" and cold.cold_start.soak_temperature_C == 25.0
    for name, s in cold.schedules.items():
        block = cold.cold_start.schedules[name]
        # Independent: the hot-start figures are those of the hot cycle's run of the same schedule.
        assert block.hot_fuel_g == pytest.approx(hot.schedules[name].fuel_g, rel=1e-12)
        assert block.hot_saving_pct == pytest.approx(hot.schedules[name].saving_pct, rel=1e-9, abs=1e-12)
        for key in ("part1", "part2", "total"):
            assert block.cold_start_penalty_g[key] == pytest.approx(s.fuel_g[key] - block.hot_fuel_g[key], abs=1e-9)
            assert block.cold_start_penalty_pct[key] == pytest.approx(
                (s.fuel_g[key] / block.hot_fuel_g[key] - 1) * 100, rel=1e-9)
        # Colder is dearer; the penalty sits where the engine is cold (Part 1), and an engine that never
        # warmed up would cost more still.
        assert s.fuel_g["total"] > block.hot_fuel_g["total"]
        assert block.cold_start_penalty_pct["part1"] > block.cold_start_penalty_pct["part2"]
        assert block.never_warm_fuel_g["total"] > s.fuel_g["total"]


def test_temperature_trace_starts_at_the_soak_and_the_thermostat_caps_it(caddy_outcome):
    cold = caddy_outcome.result.cycles["nedc_cold"].cold_start
    trace = cold.temperature_trace
    assert trace["time_s"][:3] == [0.0, 5.0, 10.0] and trace["time_s"][-1] == 1180.0
    for name, temps in trace["temperature_C"].items():
        assert temps[0] == 25.0 and max(temps) <= 99.0
        block = cold.schedules[name]
        # It warms: past the hot map's temperature before the end, at the thermostat by the end of the EUDC.
        assert block.time_to_hot_map_s is not None and block.end_temperature_C["part2"] == 99.0
        assert np.interp(block.time_to_hot_map_s, trace["time_s"], temps) == pytest.approx(90.0, abs=1.0)


def test_energy_balance_of_every_cold_run_holds(caddy_outcome):
    for key in ("nedc_cold", "nedc_cold_fitted"):
        for name, block in caddy_outcome.result.cycles[key].cold_start.schedules.items():
            e = block.energy_balance
            # Heat in = heat stored + heat rejected (surroundings and radiator), to rounding.
            assert abs(e["residual_J"]) < 1e-9 * e["heat_in_J"], (key, name)
            assert e["heat_stored_J"] == pytest.approx(90255.0 * (99.0 - 25.0), rel=1e-9)


def test_measured_ratios_are_reported_beside_the_modelled_ones(caddy_outcome):
    measured = caddy_outcome.result.cycles["nedc_cold"].cold_start.measured
    assert measured["ratio"]["total"] == pytest.approx(494.1 / 445.5)
    assert measured["ratio"]["part1"] == pytest.approx(229.8 / 195.7)
    cold = caddy_outcome.result.cycles["nedc_cold"]
    std = cold.cold_start.schedules["STD"]
    assert measured["modelled_ratio"]["total"] == pytest.approx(
        cold.schedules["STD"].fuel_g["total"] / std.hot_fuel_g["total"], rel=1e-12)
    assert caddy_outcome.result.cycles["nedc_cold"].cold_start.warmup_fit is None


def test_a_cold_excess_fit_makes_the_baseline_match_the_measured_ratio(caddy_outcome):
    fitted = caddy_outcome.result.cycles["nedc_cold_fitted"]
    fit = fitted.cold_start.warmup_fit
    assert fit["method"] == "cold_excess" and fit["schedule"] == "STD"
    std = fitted.cold_start.schedules["STD"]
    assert fitted.schedules["STD"].fuel_g["total"] / std.hot_fuel_g["total"] == pytest.approx(494.1 / 445.5, rel=1e-9)
    assert fit["fitted"]["heat_capacity_J_K"] == fit["prior"]["heat_capacity_J_K"] == 90255.0
    assert fit["fitted"]["cold_excess_scale"] > 1.0 == fit["prior"]["cold_excess_scale"]
    # The finding: with this cold map no heat capacity reaches the study's ratio (an engine that never
    # warms gives the upper end), which is why the size of the penalty was fitted instead.
    assert fit["heat_capacity_only_range"][1] < 494.1 / 445.5
    assert fitted.cold_start.model["cold_excess_scale"] == fit["fitted"]["cold_excess_scale"]


# ------------------------------------------------------------------ physics through the pipeline
def test_a_fully_warm_start_is_the_hot_run_exactly(tmp_path, registry):
    result = _run(tmp_path, registry, [HOT, _cold("warm", 99.0)])
    for name in ("STD", "C"):
        assert result.cycles["warm"].schedules[name].fuel_g == result.cycles["nedc_automatic"].schedules[name].fuel_g
    assert any("outside R83" in n for n in result.cycles["warm"].cold_start.notes)


def test_a_colder_soak_costs_more_fuel(tmp_path, registry):
    result = _run(tmp_path, registry, [_cold(f"soak{t}", float(t)) for t in (30, 25, 20)])
    fuel = [result.cycles[f"soak{t}"].schedules["STD"].fuel_g["total"] for t in (30, 25, 20)]
    assert fuel[0] < fuel[1] < fuel[2]


# ------------------------------------------------------------------ refusals
def test_start_cold_without_cold_start_data_is_refused_quoting_the_study(tmp_path, capsys, registry):
    import shutil

    from gsi_assess_caddy_tdi.plugin import load_caddy, resource

    d = _dossier([_cold("cold", 25.0)])
    model = load_caddy()["model"]
    model.pop("cold_start")  # the measured hot map alone: a warm engine
    for key in ("file", "full_load_file"):  # the plugin's resources, copied beside the dossier
        shutil.copy(resource(model[key]), tmp_path)
        model[key] = resource(model[key]).name
    d["model"] = model
    assert main(["validate", str(_write(tmp_path, d))]) == 2
    err = capsys.readouterr().err
    assert STUDY_WORDS in err and "cycles[0].start" in err and "Traceback" not in err


@pytest.mark.parametrize("soak,fragment", [(5.0, "below the cold map"), (105.0, "above the thermostat")])
def test_a_soak_the_model_cannot_simulate_is_refused_at_validate(soak, fragment, tmp_path, capsys):
    assert main(["validate", str(_write(tmp_path, _dossier([_cold("cold", soak)])))]) == 2
    err = capsys.readouterr().err
    assert fragment in err and "cycles[0].soak_temperature_C" in err


def test_cold_start_settings_on_a_hot_cycle_are_refused(tmp_path, capsys):
    assert main(["validate", str(_write(tmp_path, _dossier([{**HOT, "soak_temperature_C": 25.0}])))]) == 2
    assert "applies to a cold start" in capsys.readouterr().err


def test_a_measured_phase_the_cycle_lacks_is_refused(tmp_path, capsys):
    fit = {"fit": "none", "measured_cold_fuel_g": {"urban": 1.0}, "measured_hot_fuel_g": {"urban": 1.0}}
    assert main(["validate", str(_write(tmp_path, _dossier([_cold("cold", 25.0, warmup_fit=fit)])))]) == 2
    err = capsys.readouterr().err
    assert "'urban' is not a phase" in err and "cycles[0].warmup_fit" in err


def test_a_heat_capacity_fit_out_of_reach_is_refused_with_what_it_can_reach(tmp_path, capsys):
    fit = {"fit": "heat_capacity", "measured_cold_fuel_g": STUDY_COLD, "measured_hot_fuel_g": STUDY_HOT}
    path = _write(tmp_path, _dossier([_cold("cold", 25.0, warmup_fit=fit)]))
    assert main([str(path), "-o", str(tmp_path / "OUT")]) == 2
    err = capsys.readouterr().err
    assert "out of reach of the heat capacity alone" in err and "cycles[0].warmup_fit" in err
    assert not (tmp_path / "OUT").exists()


# ------------------------------------------------------------------ the report
@pytest.fixture(scope="module")
def caddy_html(caddy_outcome):
    from gsi_assess.report.html_report import render_html

    return render_html(caddy_outcome.report)


def test_report_has_the_cold_start_sections_with_hot_and_cold_savings(caddy_outcome, caddy_html):
    from gsi_assess.report.html_report import fmt

    for key in ("nedc_cold", "nedc_cold_fitted"):
        cold = caddy_outcome.result.cycles[key]
        c, std = cold.cold_start.schedules["C"], cold.cold_start.schedules["STD"]
        assert f"Cold start: {key}" in caddy_html
        assert f"{fmt(std.cold_start_penalty_pct['total'], 1, signed=True)} %" in caddy_html
        assert f"{fmt(c.hot_saving_pct['total'], 2)} %</strong> with a warm engine and <strong>" \
               f"{fmt(cold.schedules['C'].saving_pct['total'], 2)} %</strong> from cold" in caddy_html
    assert caddy_html.count('alt="engine temperature"') == 2
    assert "Measured (study Tables 4, 5 and 7" in caddy_html and "A heat capacity alone reaches" in caddy_html


def test_report_has_the_model_comparison(caddy_outcome, caddy_html):
    from gsi_assess.report.html_report import fmt

    compared = caddy_outcome.result.model_comparison[0].cycles["nedc_automatic"].schedules
    assert "Model comparison: quadratic, calibrated from ramp tests" in caddy_html
    assert f"{fmt(compared['C'].saving_difference_pct['total'], 2, signed=True)} percentage points" in caddy_html
