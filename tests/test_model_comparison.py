"""Comparison models: the same gear sequences simulated with another fuel model (compare_models)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from conftest import CADDY, EXAMPLE

from gsi_assess.cli import main

pytest.importorskip("gsi_assess_caddy_tdi")


@pytest.fixture(scope="module")
def calibrated_quadratic(registry):
    """The quadratic calibrated from the example's recordings, built here without the pipeline."""
    from gsi_assess.calibration.fit import calibrate
    from gsi_assess.calibration.recording import all_tests, read_recording
    from gsi_assess.dossier import VehicleSection

    vehicle = VehicleSection.model_validate(registry.get("vehicle", "caddy-tdi").load()["vehicle"]).to_vehicle()
    tests = []
    for path in sorted((CADDY.parent / "dyno").glob("*.csv")):
        tests.extend(all_tests([read_recording(path, carbon_mass_fraction=vehicle.fuel.carbon_mass_fraction)]))
    return vehicle, calibrate(tests, vehicle, extrapolate=[1, 5]).model("independent")


def test_comparison_model_evaluates_the_assessments_gear_sequences(caddy_outcome, calibrated_quadratic):
    from gsi_assess.simulate import evaluate, gear_fields

    vehicle, quadratic = calibrated_quadratic
    art = caddy_outcome.artefacts["nedc_automatic"]
    comparison = caddy_outcome.result.model_comparison[0]
    assert comparison.label == "quadratic, calibrated from ramp tests" and comparison.backend == "ramp_calibration"
    names = list(caddy_outcome.result.cycles["nedc_automatic"].schedules)
    batch = evaluate(gear_fields(art.cycle, vehicle, quadratic), np.stack([art.traces[n]["gear"] for n in names]))
    for k, name in enumerate(names):
        # Independent: the same recordings calibrated here, the same gear sequence, the kernel's evaluate.
        assert comparison.cycles["nedc_automatic"].schedules[name].fuel_g["total"] == pytest.approx(
            batch.fuel_kg[k] * 1000, rel=1e-12), name


def test_fuel_and_saving_differences_follow_from_the_two_runs(caddy_outcome):
    cycle = caddy_outcome.result.cycles["nedc_automatic"]
    compared = caddy_outcome.result.model_comparison[0].cycles["nedc_automatic"]
    base = compared.schedules[compared.baseline].fuel_g
    for name, s in compared.schedules.items():
        own = cycle.schedules[name]
        for key in ("part1", "part2", "total"):
            assert s.fuel_difference_pct[key] == pytest.approx((s.fuel_g[key] / own.fuel_g[key] - 1) * 100, rel=1e-9)
            assert s.saving_pct[key] == pytest.approx((base[key] - s.fuel_g[key]) / base[key] * 100, abs=1e-9)
            assert s.saving_difference_pct[key] == pytest.approx(s.saving_pct[key] - own.saving_pct[key], abs=1e-9)


def test_calibrated_quadratic_predicts_the_real_engines_nedc_like_the_studys_model(caddy_outcome):
    compared = caddy_outcome.result.model_comparison[0].cycles["nedc_automatic"].schedules
    # The study's model was within 0.6–1.3 % of its measured NEDC fuel (Table 6); the quadratic calibrated
    # from ramp tests of this real engine should do about as well on the baseline: within 2 %.
    assert abs(compared["STD"].fuel_difference_pct["total"]) < 2.0
    # The savings are the finding (results.json, report): each within 3 percentage points of the map's.
    for name in ("A", "B", "C", "OPT"):
        assert abs(compared[name].saving_difference_pct["total"]) < 3.0, name


def test_comparison_without_a_model_section_is_the_vehicle_plugins_model(caddy_outcome, registry):
    from gsi_assess.pipeline import run_assessment

    reverse = run_assessment(CADDY.parent / "calibrated.yaml", registry=registry, write=False)
    assert reverse.result.model["backend"] == "ramp_calibration" and reverse.result.model_comparison[0].backend == "lookup"
    measured = reverse.result.model_comparison[0].cycles["nedc_automatic"].schedules
    lookup_run = caddy_outcome.result.cycles["nedc_automatic"].schedules
    # Same vehicle, same map, same gear sequences (the dossiers' STD, A, B, C): identical fuel.
    for name in ("STD", "A", "B", "C"):
        assert measured[name].fuel_g == pytest.approx(lookup_run[name].fuel_g, rel=1e-12), name


def test_berlingo_example_has_no_comparison(example_outcome):
    assert example_outcome.result.model_comparison == []


def _write(tmp_path, dossier) -> str:
    path = tmp_path / "dossier.yaml"
    path.write_text(yaml.safe_dump(dossier, sort_keys=False), encoding="utf-8")
    return str(path)


def _small(base: dict) -> dict:
    d = {k: v for k, v in base.items() if k not in ("search", "measurements", "statistics", "compare_models")}
    d["outputs"] = {"writers": ["json"]}
    return d


@pytest.mark.parametrize("entry,field,fragment", [
    ({"label": "x", "model": {"backend": "no_such_backend"}}, "compare_models[0].model.backend", "no_such_backend"),
    ({"label": "x", "model": {"backend": "lookup"}}, "compare_models[0].model.file", "file"),
])
def test_bad_comparison_model_is_refused_at_validate(entry, field, fragment, tmp_path, capsys):
    dossier = _small(yaml.safe_load(CADDY.read_text(encoding="utf-8")))
    dossier["compare_models"] = [entry]
    assert main(["validate", _write(tmp_path, dossier)]) == 2
    err = capsys.readouterr().err
    assert field in err and fragment in err and "Traceback" not in err


def test_comparison_without_a_model_needs_a_vehicle_plugin_model(tmp_path, capsys, registry):
    dossier = _small(yaml.safe_load(EXAMPLE.read_text(encoding="utf-8")))
    dossier["vehicle"] = registry.get("vehicle", "berlingo").load()["vehicle"]
    dossier["model"] = registry.get("vehicle", "berlingo").load()["model"]
    dossier["compare_models"] = [{"label": "the plugin's"}]
    assert main(["validate", _write(tmp_path, dossier)]) == 2
    err = capsys.readouterr().err
    assert "compare_models[0]" in err and "vehicle plugin's own model" in err


def test_two_comparison_models_need_two_labels(tmp_path, capsys):
    dossier = _small(yaml.safe_load(CADDY.read_text(encoding="utf-8")))
    dossier["compare_models"] = [{"label": "same"}, {"label": "same"}]
    assert main(["validate", _write(tmp_path, dossier)]) == 2
    assert "its own label" in capsys.readouterr().err
