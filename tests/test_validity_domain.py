"""Validity domains: every backend's, the shares computed outside them, and curves that must cover their use."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from gsi_assess.cli import main
from gsi_assess.models.lookup import fuel_map_from_function, write_fuel_map
from gsi_assess.models.validity import LeverageRegion, quadratic_features

BERLINGO_RPM = np.arange(800.0, 4751.0, 50.0)
BERLINGO_TORQUE = np.arange(0.0, 201.0, 5.0)


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.fixture(scope="module")
def truth(registry):
    return registry.get("vehicle", "berlingo").truth_engine()


def _small_dossier(tmp_path, model: dict, *, vehicle=None, extra: dict | None = None) -> Path:
    """The example's assessment section, the NEDC, STD and C, no search or measurements, results.json only."""
    from conftest import EXAMPLE

    dossier = yaml.safe_load(EXAMPLE.read_text())
    dossier["model"] = model
    if vehicle is not None:
        dossier["vehicle"] = vehicle
    dossier["schedules"] = [s for s in dossier["schedules"] if s["name"] in ("STD", "C")]
    for key in ("search", "measurements", "statistics"):
        dossier.pop(key, None)
    dossier["outputs"] = {"writers": ["json"]}
    dossier.update(extra or {})
    path = tmp_path / "dossier.yaml"
    path.write_text(yaml.safe_dump(dossier, sort_keys=False))
    return path


# ------------------------------------------------------------------ the example
def test_example_is_inside_its_validity_domain_for_every_schedule(example_outcome):
    result = example_outcome.result
    assert result.validity.domain["kind"] == "data"  # calibrated: the region of the fit points
    assert result.validity.largest_fuel_pct == 0.0 and result.validity.largest is None
    for s in result.cycles["nedc_automatic"].schedules.values():
        assert s.validity.known and s.validity.fuel_pct == 0.0 and s.validity.time_pct == 0.0
    assert not [w for w in result.warnings if w.code in ("OUTSIDE_VALIDITY_DOMAIN", "VALIDITY_DOMAIN_UNKNOWN")]


def test_leverage_equals_the_hat_matrix_diagonal_of_the_raw_design():
    # Independent computation: h_ii = diag(X (XᵀX)⁻¹ Xᵀ) with X the quadratic design in raw km/h and N
    # (Montgomery, Peck & Vining, section 3.8); the region works in centred, scaled SI coordinates, and
    # leverage is invariant under that affine change. Tolerance: float noise of the raw design, 1e-6.
    rng = np.random.default_rng(4)
    v_kmh = np.repeat([15.0, 20.0, 30.0, 35.0, 45.0, 50.0], 20)
    f_n = rng.uniform(50.0, 4800.0, v_kmh.size)
    region = LeverageRegion.of_points(v_kmh / 3.6, f_n)
    x = quadratic_features(v_kmh, f_n)
    hat = np.einsum("ij,jk,ik->i", x, np.linalg.inv(x.T @ x), x)
    assert np.allclose(region.leverage(v_kmh / 3.6, f_n), hat, rtol=1e-6)
    assert region.max_leverage == pytest.approx(hat.max(), rel=1e-6)
    # Every fit point is inside; far beyond the data in speed or force is outside.
    assert not region.outside(v_kmh / 3.6, f_n).any()
    assert region.outside(np.array([90.0, 30.0]) / 3.6, np.array([2000.0, 9000.0])).all()


def test_calibrated_model_file_carries_the_domain_the_ramp_backend_uses(tmp_path):
    from gsi_assess.builtins.quadratic_backend import QuadraticParams, build_quadratic
    from gsi_assess.calibration.export import save_model

    model = _example_plan().model
    path = save_model(tmp_path / "model.yaml", model.calibration)

    class Context:
        def resolve_path(self, value, field):
            return tmp_path / value

    again = build_quadratic(QuadraticParams(file="model.yaml"), model.calibration.vehicle, Context())
    assert again.validity_domain.describe() == model.validity_domain.describe()
    rng = np.random.default_rng(1)
    v, f = rng.uniform(1.0, 45.0, 2000), rng.uniform(0.0, 6000.0, 2000)
    for gear in range(1, 6):
        assert np.array_equal(again.validity_domain.outside(gear, v, f), model.validity_domain.outside(gear, v, f))
    assert "validity" in yaml.safe_load(path.read_text())


def _example_plan():
    from conftest import EXAMPLE

    from gsi_assess.dossier import load_dossier
    from gsi_assess.pipeline import resolve
    from gsi_assess.plugins import build_registry

    return resolve(load_dossier(EXAMPLE), build_registry())


# ------------------------------------------------------------------ lookup maps
def test_a_map_covering_a_fraction_of_the_cycle_is_refused_naming_schedule_gear_and_share(truth, tmp_path, capsys):
    # 750–1500 rpm × 0–20 N·m: it covers idle, so it passes validate, but most NEDC traction lies outside.
    write_fuel_map(tmp_path / "small.csv", fuel_map_from_function(truth.fuel_rate_kg_s, np.arange(750.0, 1501, 50),
                                                                  np.arange(0.0, 21, 5), ["small"]))
    path = _small_dossier(tmp_path, {"backend": "lookup", "file": "small.csv"})
    assert main(["validate", str(path)]) == 0
    capsys.readouterr()
    assert main([str(path), "-o", str(tmp_path / "OUT")]) == 2
    message = _one_line_error(capsys)
    assert "dossier.yaml:" in message and "schedules[0]" in message  # STD, the first schedule
    assert "schedule STD computes" in message and "% of its fuel" in message and "most in gear" in message
    assert "outside the model's validity domain" in message and "750–1500 rpm × 0–20 N·m" in message
    assert "validity.outside_domain_limit_pct" in message
    assert not (tmp_path / "OUT").exists()


def test_warn_runs_and_states_the_share_computed_outside_the_map(truth, tmp_path, registry):
    from gsi_assess.pipeline import run_assessment

    write_fuel_map(tmp_path / "small.csv", fuel_map_from_function(truth.fuel_rate_kg_s, np.arange(750.0, 1501, 50),
                                                                  np.arange(0.0, 21, 5), ["small"]))
    path = _small_dossier(tmp_path, {"backend": "lookup", "file": "small.csv"},
                          extra={"validity": {"outside_domain": "warn"}})
    outcome = run_assessment(path, registry=registry, write=False)
    std = outcome.result.cycles["nedc_automatic"].schedules["STD"]
    fields = outcome.artefacts["nedc_automatic"].fields
    trace = outcome.artefacts["nedc_automatic"].traces["STD"]
    # Independent computation: traction samples the gear can drive, at engine speed above 1500 rpm or net
    # torque above 20 N·m (the grid), as a share of STD's fuel.
    cols = np.arange(fields.intervals)
    gear = trace["gear"]
    drivable = fields.traction & (gear > 0) & ~fields.infeasible[gear, cols]
    rpm = trace["engine_speed_rad_s"] * 60 / (2 * np.pi)
    beyond = drivable & ((rpm > 1500 * (1 + 1e-9)) | (trace["torque_nm"] > 20 * (1 + 1e-9)))
    expected = trace["fuel_rate_kg_s"][beyond].sum() / trace["fuel_rate_kg_s"].sum() * 100
    assert std.validity.fuel_pct == pytest.approx(expected, rel=1e-9)
    assert std.validity.fuel_pct > 50  # most of the NEDC's fuel: the map is a small corner of the engine
    assert sum(g.fuel_pct for g in std.validity.by_gear.values()) == pytest.approx(std.validity.fuel_pct)
    warning = next(w for w in outcome.result.warnings if w.code == "OUTSIDE_VALIDITY_DOMAIN" and "STD" in w.field)
    assert warning.value == pytest.approx(std.validity.fuel_pct) and f"{std.validity.fuel_pct:.1f} %" in warning.message
    assert outcome.result.validity.largest_fuel_pct >= std.validity.fuel_pct


def test_a_full_map_gives_zero_outside(truth, tmp_path, registry):
    from gsi_assess.pipeline import run_assessment

    write_fuel_map(tmp_path / "map.csv", fuel_map_from_function(truth.fuel_rate_kg_s, BERLINGO_RPM, BERLINGO_TORQUE))
    outcome = run_assessment(_small_dossier(tmp_path, {"backend": "lookup", "file": "map.csv"}), registry=registry,
                             write=False)
    assert outcome.result.validity.domain["kind"] == "grid"
    assert all(s.validity.fuel_pct == 0.0 for s in outcome.result.cycles["nedc_automatic"].schedules.values())


def test_a_map_starting_above_idle_is_refused_by_validate_with_file_line_and_gap(truth, tmp_path, capsys):
    # The map from 1500 rpm: its idle fuelling would be extrapolated (31 % low in the reported case).
    write_fuel_map(tmp_path / "map.csv", fuel_map_from_function(truth.fuel_rate_kg_s, np.arange(1500.0, 4751, 50),
                                                                BERLINGO_TORQUE, ["from 1500 rpm"]))
    path = _small_dossier(tmp_path, {"backend": "lookup", "file": "map.csv"})
    assert main(["validate", str(path)]) == 2
    message = _one_line_error(capsys)
    assert "map.csv:3:" in message and "speed_rpm" in message  # line 3: the first data row, at 1500 rpm
    assert "does not cover the idle speed 800 rpm" in message and "800–1500 rpm would be extrapolated" in message


def test_a_map_from_the_minimum_drive_speed_is_enough_with_a_given_idle_fuelling(truth, tmp_path, capsys):
    write_fuel_map(tmp_path / "map.csv", fuel_map_from_function(truth.fuel_rate_kg_s, np.arange(900.0, 4751, 50),
                                                                BERLINGO_TORQUE))
    path = _small_dossier(tmp_path, {"backend": "lookup", "file": "map.csv", "idle_fuel_g_s": 0.0815})
    assert main(["validate", str(path)]) == 0


# ------------------------------------------------------------------ full-load curves
def test_a_full_load_curve_from_1000_rpm_is_refused_naming_field_line_and_gap(registry, tmp_path, capsys):
    supplied = registry.get("vehicle", "berlingo").load()
    curve = supplied["vehicle"]["engine"]["full_load"]
    curve["speed_rpm"], curve["torque_Nm"] = curve["speed_rpm"][1:], curve["torque_Nm"][1:]  # from 1000 rpm
    path = _small_dossier(tmp_path, supplied["model"], vehicle=supplied["vehicle"])
    assert main(["validate", str(path)]) == 2
    message = _one_line_error(capsys)
    assert "dossier.yaml:" in message and "vehicle.engine.full_load.speed_rpm" in message
    assert "starts at 1000 rpm, above the minimum drive speed 900 rpm (gap 900–1000 rpm" in message


def test_a_full_load_file_short_of_the_maximum_speed_is_refused_naming_its_line(truth, registry, tmp_path, capsys):
    write_fuel_map(tmp_path / "map.csv", fuel_map_from_function(truth.fuel_rate_kg_s, BERLINGO_RPM, BERLINGO_TORQUE))
    (tmp_path / "fl.csv").write_text("speed_rpm,torque_Nm\n800,87.4\n1750,197.8\n4000,145.0\n")
    path = _small_dossier(tmp_path, {"backend": "lookup", "file": "map.csv", "full_load_file": "fl.csv"})
    assert main(["validate", str(path)]) == 2
    message = _one_line_error(capsys)
    assert "fl.csv:4:" in message and "ends at 4000 rpm, below the maximum engine speed 4750 rpm" in message


# ------------------------------------------------------------------ quadratic surfaces
def test_declared_ranges_of_hand_entered_coefficients_give_the_share_outside(registry, tmp_path):
    from gsi_assess.pipeline import run_assessment

    model = registry.get("vehicle", "berlingo").load()["model"]
    # Declare 5th gear valid only up to 100 km/h: the EUDC's 100–120 km/h in 5th is outside.
    declared = {"source": "test", "gears": [{"gear": g, "speed_kmh": [0.0, 100.0 if g == 5 else 200.0],
                                            "force_N": [0.0, 20000.0]} for g in range(1, 6)]}
    path = _small_dossier(tmp_path, {**model, "validity": declared}, extra={"validity": {"outside_domain": "warn"}})
    outcome = run_assessment(path, registry=registry, write=False)
    std = outcome.result.cycles["nedc_automatic"].schedules["STD"]
    trace = outcome.artefacts["nedc_automatic"].traces["STD"]
    fields = outcome.artefacts["nedc_automatic"].fields
    beyond = fields.traction & (trace["gear"] == 5) & (trace["speed_m_s"] * 3.6 > 100 * (1 + 1e-9))
    assert beyond.any()
    assert std.validity.fuel_pct == pytest.approx(
        trace["fuel_rate_kg_s"][beyond].sum() / trace["fuel_rate_kg_s"].sum() * 100, rel=1e-9)
    assert list(std.validity.by_gear) == ["5"]
    assert std.validity.time_pct == pytest.approx(beyond.sum() * 0.1 / 1180 * 100, rel=1e-9)


def test_coefficients_without_a_range_have_an_unknown_domain_and_say_so(registry, tmp_path):
    from gsi_assess.pipeline import run_assessment

    model = registry.get("vehicle", "berlingo").load()["model"]
    model.pop("validity")
    outcome = run_assessment(_small_dossier(tmp_path, model), registry=registry, write=False)
    assert outcome.result.validity.domain["kind"] == "unknown"
    std = outcome.result.cycles["nedc_automatic"].schedules["STD"]
    assert not std.validity.known and std.validity.unknown_gears == [1, 2, 3, 4, 5]
    assert std.validity.unknown_fuel_pct > 90
    assert [w.code for w in outcome.result.warnings] == ["VALIDITY_DOMAIN_UNKNOWN"]


def test_the_plugins_generated_model_declares_its_fit_region(registry):
    validity = registry.get("vehicle", "berlingo").load()["model"]["validity"]
    first = validity["gears"][0]
    # Gear 1: 900 rpm (minimum drive) to 4750 rpm at 47.24 (rad/s)/(m/s): 7.18–37.90 km/h (hand: v = ω·r/i).
    ratio = 3.4545454545454546 * 4.294117647058823
    assert first["speed_kmh"] == pytest.approx([900 * np.pi / 30 * 0.314 / ratio * 3.6,
                                                4750 * np.pi / 30 * 0.314 / ratio * 3.6], rel=1e-9)
