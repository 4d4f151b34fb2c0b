"""Pedal-ramp calibration against a known truth (issue 3, "What must be shown").

The truth is the Berlingo plugin's engine (gsi_assess_berlingo.engine); the virtual dynamometer
generates ramp tests from it; the calibrated model's hot NEDC fuel with the STD schedule is compared
with the truth engine's, evaluated exactly through the same backward simulation.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from gsi_assess.calibration import CalibrationRefused, SelectionSettings, calibrate, dyno
from gsi_assess.calibration.export import (
    constant_speed_table,
    eu_table_speeds_kmh,
    model_document,
    save_model,
    write_constant_speed_csv,
)
from gsi_assess.calibration.truth import EngineModel
from gsi_assess.errors import UserError
from gsi_assess.nedc import nedc_automatic, nedc_manual
from gsi_assess.shifting import standard_sequence
from gsi_assess.simulate import evaluate, gear_fields

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "berlingo"


@pytest.fixture(scope="module")
def berlingo(registry):
    from gsi_assess.dossier import VehicleSection

    spec = registry.get("vehicle", "berlingo")
    return VehicleSection.model_validate(spec.load()["vehicle"]).to_vehicle(), spec.truth_engine()


@pytest.fixture(scope="module")
def nedc(berlingo):
    """fuel(model) -> hot NEDC fuel [g] with the STD schedule (R83 shift times on the automatic trace, 10 Hz)."""
    vehicle, _ = berlingo
    cycle = nedc_automatic().resample(10)
    std = standard_sequence(cycle, nedc_manual())

    def fuel(model) -> float:
        return float(evaluate(gear_fields(cycle, vehicle, model), std.gear[None]).fuel_kg[0]) * 1000.0

    return fuel


@pytest.fixture(scope="module")
def truth_fuel(berlingo, nedc):
    vehicle, engine = berlingo
    return nedc(EngineModel.for_vehicle(engine, vehicle))


def _campaign(berlingo, gears, seed=1, **settings):
    vehicle, engine = berlingo
    sims = dyno.simulate_campaign(engine, vehicle, gears, seed=seed, settings=dyno.DynoSettings(**settings))
    return [s.to_ramp_test() for s in sims]


@pytest.fixture(scope="module")
def cal_2to4(berlingo):
    vehicle, _ = berlingo
    return calibrate(_campaign(berlingo, [2, 3, 4]), vehicle, extrapolate=[1, 5])


# ----------------------------------------------------------------------------- known truth
def test_truth_nedc_fuel_is_in_the_studys_range(truth_fuel):
    # The truth engine was tuned so that the hot STD NEDC falls within the study's 441-446 g
    # (Table 6 simulated 441.0 g, Table 4 measured 445.5 g); engine.py docstring.
    assert 438.0 < truth_fuel < 446.0


def test_all_five_gears_mapped_recover_the_truth_within_1_pct(berlingo, nedc, truth_fuel):
    vehicle, _ = berlingo
    cal = calibrate(_campaign(berlingo, [1, 2, 3, 4, 5]), vehicle)
    error = nedc(cal.model()) / truth_fuel - 1.0
    # Issue 3: within 1 % of the truth model's hot NEDC fuel (measured: +0.34 %).
    assert abs(error) < 0.01, f"{error:+.3%}"


def test_gears_2_to_4_mapped_and_1_5_extrapolated_recover_the_truth_within_2_pct(cal_2to4, nedc, truth_fuel):
    error = nedc(cal_2to4.model()) / truth_fuel - 1.0
    # Issue 3: within 2 % when only gears 2-4 are mapped (measured: +0.34 %).
    assert abs(error) < 0.02, f"{error:+.3%}"
    assert cal_2to4.mapped_gears == [2, 3, 4] and cal_2to4.extrapolated_gears == [1, 5]


def test_fuel_flow_signal_instead_of_co2_also_recovers_the_truth(berlingo, nedc, truth_fuel):
    vehicle, _ = berlingo
    cal = calibrate(_campaign(berlingo, [2, 3, 4], fuel_signal="fuel"), vehicle, extrapolate=[1, 5])
    error = nedc(cal.model()) / truth_fuel - 1.0
    assert abs(error) < 0.02, f"{error:+.3%}"  # same 2 % criterion (measured: +0.73 %)


def test_fit_is_insensitive_to_the_noise_seed(berlingo, nedc, truth_fuel):
    vehicle, _ = berlingo
    errors = []
    for seed in (1, 2, 3, 4, 5):
        cal = calibrate(_campaign(berlingo, [2, 3, 4], seed=seed), vehicle, extrapolate=[1, 5])
        errors.append(nedc(cal.model()) / truth_fuel - 1.0)
    spread = max(errors) - min(errors)
    # Spread of the NEDC fuel over five noise seeds below 0.3 % of the truth (measured: 0.05 %),
    # far below the recovery error allowed and the study's test-to-test CV of about 1 % (section 4).
    assert spread < 0.003, [f"{e:+.3%}" for e in errors]


def test_per_gear_fit_quality(cal_2to4):
    # R² over the raw usable samples (noise, tracer lag and hysteresis included); measured 0.993.
    for g in (2, 3, 4):
        d = cal_2to4.gears[g].diagnostics
        assert d["r2"] > 0.98, (g, d["r2"])
        assert abs(d["residual_g_s"]["mean"]) < 0.01  # average mode: centred on the data [g/s]


def test_averaging_the_ramps_cancels_the_tracer_lag(berlingo, nedc, truth_fuel):
    # One ramp alone is biased by the CO2 tracer's 1.5 s dead time + 1 s lag (and the hysteresis):
    # rising reads low, falling high (measured -8.0 % / +8.6 %); the average does not.
    vehicle, _ = berlingo
    tests = _campaign(berlingo, [2, 3, 4])
    errors = {d: nedc(calibrate(tests, vehicle, extrapolate=[1, 5],
                                selection=SelectionSettings(direction=d)).model()) / truth_fuel - 1.0
              for d in ("rising", "falling", "average", "both")}
    assert errors["rising"] < -0.03 and errors["falling"] > 0.03
    assert abs(errors["average"]) < 0.01 and abs(errors["both"]) < 0.01


def test_rising_minus_falling_difference_is_reported(cal_2to4):
    # The lag makes the rising ramp read lower than the falling one; every mapped gear reports it.
    for g in (2, 3, 4):
        diff = cal_2to4.gears[g].diagnostics["direction_difference"]
        assert diff["mean_pct"] < -1.0 and diff["max_abs_pct"] > abs(diff["mean_pct"])


def test_share_of_ramp_time_used_is_the_studys_45_pct(cal_2to4):
    # Study 2.1: positive force above ~25 % pedal, saturation at ~70 % -> "only about 45 %" of the 4 minutes
    # of ramps is useful. With the study's thresholds as defaults the selection keeps 44.6 % (ramp-end
    # transients and non-positive force samples dropped); of the whole 270-s recording 39.8 %.
    d = cal_2to4.diagnostics()["data"]
    assert 43.0 < d["share_of_ramps_pct"] < 46.0
    assert 38.0 < d["share_used_pct"] < 42.0
    assert d["used"] + sum(d["dropped"].values()) == d["samples"]  # every sample accounted for


def test_full_load_curve_found_in_the_saturated_data(cal_2to4, berlingo):
    vehicle, engine = berlingo
    pts = cal_2to4.full_load
    assert len(pts.speed_rad_s) >= 12  # 18 tests, some at the same engine speed merged
    truth = engine.full_load_net_torque_nm(pts.speed_rad_s)
    # Median of ~150 saturated samples per test, force noise 8 N + 0.5 %: within 1 % of the truth.
    assert np.allclose(pts.torque_nm, truth, rtol=0.01)


def test_extrapolated_gear_carries_its_validity_range(cal_2to4, berlingo):
    vehicle, _ = berlingo
    d = cal_2to4.gears[5].diagnostics
    assert d["kind"] == "extrapolated" and d["from_gears"] == [2, 3, 4]
    lo, hi = d["valid_speed_range_kmh"]
    rpm_lo, rpm_hi = d["engine_speed_range_rpm"]
    k = vehicle.engine_speed_per_road_speed(5) * 60 / (2 * np.pi) / 3.6  # rpm per km/h in 5th
    assert lo * k == pytest.approx(rpm_lo, rel=1e-4) and hi * k == pytest.approx(rpm_hi, rel=1e-4)
    assert "engine speed and net engine torque alone" in cal_2to4.diagnostics()["assumption"]


# ----------------------------------------------------------------------------- refusals
def test_gear_with_too_little_usable_data_is_refused_with_the_reason(berlingo):
    vehicle, engine = berlingo
    # Gear 3 ramps at three speeds whose pedal never passes 26 %: only 25-26 % is usable, about 4.6 s per
    # ramp direction, so well under the 300 usable samples a gear needs (fit.min_samples).
    weak = [dyno.simulate_test(engine, vehicle, 3, v).to_ramp_test() for v in (35.0, 50.0, 70.0)]
    for t in weak:
        t.pedal_frac[:] = t.pedal_frac * 0.26
    tests = _campaign(berlingo, [2, 4]) + weak
    with pytest.raises(CalibrationRefused) as info:
        calibrate(tests, vehicle, extrapolate=[1, 5])
    msg = info.value.message
    assert "gear 3 cannot be calibrated" in msg and "fewer than the 300 needed" in msg
    assert "pedal at or below pedal_min_pct" in msg  # the per-recording breakdown says why
    assert info.value.field == "recordings"


def test_gear_with_too_few_speed_setpoints_is_refused(berlingo):
    vehicle, engine = berlingo
    two = [dyno.simulate_test(engine, vehicle, 3, v).to_ramp_test() for v in (40.0, 60.0)]
    tests = _campaign(berlingo, [2, 4]) + two
    with pytest.raises(CalibrationRefused) as info:
        calibrate(tests, vehicle, extrapolate=[1, 5])
    assert "only 2 speed set-point(s)" in info.value.message and "40, 60 km/h" in info.value.message


def test_unmapped_gear_not_listed_for_extrapolation_is_refused(berlingo):
    vehicle, _ = berlingo
    with pytest.raises(CalibrationRefused) as info:
        calibrate(_campaign(berlingo, [2, 3, 4]), vehicle, extrapolate=[1])
    assert "gear(s) 5 have no recordings" in info.value.message and info.value.field == "extrapolate"


def test_no_idle_recording_and_no_idle_value_is_refused(berlingo):
    vehicle, _ = berlingo
    tests = [t for t in _campaign(berlingo, [2, 3, 4]) if not t.is_idle]
    with pytest.raises(CalibrationRefused) as info:
        calibrate(tests, vehicle, extrapolate=[1, 5])
    assert "idle fuelling is unknown" in info.value.message
    assert calibrate(tests, vehicle, extrapolate=[1, 5], idle_fuel_kg_s=8e-5).idle_fuel_kg_s == 8e-5


# ----------------------------------------------------------------------------- files
def test_model_file_is_the_quadratic_backends_format(cal_2to4, berlingo, nedc, tmp_path):
    from gsi_assess.builtins.quadratic_backend import QuadraticParams, QuadraticSurfaces, build_quadratic

    vehicle, _ = berlingo
    path = save_model(tmp_path / "model.yaml", cal_2to4)
    doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert set(doc) == {"source", "idle_fuel_g_s", "surfaces", "validity", "calibration"}
    doc.pop("calibration")  # the diagnostics block (see the next test)
    surfaces = QuadraticSurfaces.model_validate(doc)
    model = build_quadratic(QuadraticParams(idle_fuel_g_s=surfaces.idle_fuel_g_s, surfaces=surfaces.surfaces),
                            vehicle, None)
    # Coefficients written with 10 significant digits: the same NEDC fuel to 1e-7.
    assert nedc(model) == pytest.approx(nedc(cal_2to4.model()), rel=1e-7)


def test_quadratic_backend_reads_the_model_file_with_its_calibration_block(cal_2to4, berlingo, tmp_path):
    from gsi_assess.builtins.quadratic_backend import QuadraticSurfaces

    doc = yaml.safe_load(save_model(tmp_path / "model.yaml", cal_2to4).read_text(encoding="utf-8"))
    assert len(QuadraticSurfaces.model_validate(doc).surfaces) == 5


def test_constant_speed_table_is_the_models_fuel_at_road_load(cal_2to4, berlingo, tmp_path):
    vehicle, _ = berlingo
    model = cal_2to4.model()
    table = constant_speed_table(model, vehicle)
    assert table.speed_kmh[:3].tolist() == [2.5, 7.5, 12.5]  # the EU GSI procedure's speeds
    # 52.5 km/h in 4th by hand: F = 150 + 0.0444 * 52.5² = 272.4 N; fuel from the gear-4 coefficients.
    c = model_document(cal_2to4)["surfaces"][3]
    v, f = 52.5, 150.0 + 0.0444 * 52.5**2
    g_s = c["c0"] + c["c_v"] * v + c["c_f"] * f + c["c_vv"] * v * v + c["c_vf"] * v * f + c["c_ff"] * f * f
    row = int(np.flatnonzero(table.speed_kmh == 52.5)[0])
    assert table.fuel_kg_h[row, 3] == pytest.approx(g_s * 3.6, rel=1e-6)
    # 2.5 km/h: no gear can drive it (1st gives 313 rpm, below the 900 rpm minimum drive speed).
    assert np.isnan(table.fuel_kg_h[0]).all()
    text = write_constant_speed_csv(tmp_path / "t.csv", table, ["test"]).read_text(encoding="utf-8")
    assert "speed_kmh,gear_1_kg_h,gear_2_kg_h,gear_3_kg_h,gear_4_kg_h,gear_5_kg_h" in text
    assert eu_table_speeds_kmh(20.0).tolist() == [2.5, 7.5, 12.5, 17.5]


def test_calibration_is_deterministic(berlingo, cal_2to4):
    vehicle, _ = berlingo
    again = calibrate(_campaign(berlingo, [2, 3, 4]), vehicle, extrapolate=[1, 5])
    assert again.diagnostics() == cal_2to4.diagnostics()


# ----------------------------------------------------------------------------- backend in a dossier
@pytest.fixture(scope="module")
def cal_registry():
    """The registry with the calibration backends (registered here until they are built-ins)."""
    import gsi_assess.builtins.ramp_calibration_backend as backends
    from gsi_assess.plugins import BUILTIN_PLUGINS, build_registry

    return build_registry([] if backends.__name__ in BUILTIN_PLUGINS else [backends])


def test_example_dossier_calibrates_from_gears_2_to_4(cal_registry, truth_fuel):
    from gsi_assess.pipeline import run_assessment

    outcome = run_assessment(EXAMPLE / "dossier.yaml", registry=cal_registry, write=False)
    model = outcome.result.model
    assert model["backend"] == "ramp_calibration"
    assert model["calibration"]["mapped_gears"] == [2, 3, 4]
    assert model["calibration"]["extrapolated_gears"] == [1, 5]
    std = outcome.result.cycles["nedc_automatic"].schedules["STD"].fuel_g["total"]
    assert std == pytest.approx(truth_fuel, rel=0.02)  # the 2-4 recovery criterion, on the shipped recordings
    roles = [i.role for i in outcome.result.inputs]
    assert roles.count("model.recordings[0]") == 19  # 18 ramp tests + idle, each hashed as an input


def test_example_recordings_are_what_the_generator_writes(berlingo, tmp_path):
    vehicle, engine = berlingo
    shipped = EXAMPLE / "dyno" / "gear3_050kmh.csv"
    header = dyno.provenance_lines(vehicle.name, engine.__name__, dyno.DynoSettings(), 1)
    fresh = dyno.simulate_test(engine, vehicle, 3, 50.0, seed=1).write_csv(tmp_path / "x.csv", header)
    assert fresh.read_text(encoding="utf-8") == shipped.read_text(encoding="utf-8"), \
        "regenerate: gsi-assess dyno simulate --vehicle berlingo --gears 2 3 4 --seed 1 -o examples/berlingo/dyno"


def test_dossier_recording_pattern_matching_nothing_names_the_field(cal_registry, tmp_path):
    from gsi_assess.dossier import load_dossier
    from gsi_assess.pipeline import resolve

    text = (EXAMPLE / "dossier.yaml").read_text(encoding="utf-8").replace("dyno/*.csv", "none/*.csv")
    (tmp_path / "d.yaml").write_text(text, encoding="utf-8")
    with pytest.raises(UserError) as info:
        resolve(load_dossier(tmp_path / "d.yaml"), cal_registry)
    assert info.value.field == "model.recordings[0]" and "matches no file" in info.value.message
    assert info.value.line == next(i for i, l in enumerate(text.splitlines(), 1) if "none/*.csv" in l)


def test_dossier_refusal_names_the_model_field(cal_registry, tmp_path):
    from gsi_assess.dossier import load_dossier
    from gsi_assess.pipeline import resolve

    shutil.copytree(EXAMPLE / "dyno", tmp_path / "dyno")
    text = (EXAMPLE / "dossier.yaml").read_text(encoding="utf-8").replace("extrapolate: [1, 5]",
                                                                                      "extrapolate: [1]")
    (tmp_path / "d.yaml").write_text(text, encoding="utf-8")
    with pytest.raises(UserError) as info:
        resolve(load_dossier(tmp_path / "d.yaml"), cal_registry)
    assert info.value.field == "model.extrapolate" and "gear(s) 5" in info.value.message
    assert info.value.file == str(tmp_path / "d.yaml")


def test_report_partial_renders_with_the_calibration_figures(cal_2to4, berlingo):
    import json
    import types

    from gsi_assess.report.calibration_figures import figure_set
    from gsi_assess.report.html_report import environment

    vehicle, _ = berlingo
    model = cal_2to4.model()
    figures = figure_set(model, vehicle)
    assert sorted(figures) == ["bsfc", "constant_speed", "fuel_vs_force_g2", "fuel_vs_force_g3", "fuel_vs_force_g4"]
    assert all(str(img).startswith('<img class="figure"') and "data:image/svg+xml;base64," in str(img)
               for img in figures.values())
    r = types.SimpleNamespace(model=json.loads(json.dumps(model.describe())))  # as results.json holds it
    html = environment().get_template("calibration.html.j2").render(r=r, calibration_figures=figures)
    assert "Calibration from pedal-ramp tests" in html and "study Figure 2" in html and "study Figure 4" in html
    assert html.count("data:image/svg+xml;base64,") == 5
