"""The example vehicle plugin: its data is what its own engine model says."""

from __future__ import annotations

import numpy as np
import pytest

from gsi_assess_berlingo import engine, generate  # installed by the README's test command


def test_shipped_model_file_is_the_fit_of_the_engine():
    shipped = (generate.HERE / "model.yaml").read_text(encoding="utf-8")
    assert shipped == generate.render(), "model.yaml is stale: run python -m gsi_assess_berlingo.generate"


def test_full_load_curve_in_vehicle_file_is_the_engines_net_curve():
    section = generate.load_vehicle_section()
    rpm = np.array(section["engine"]["full_load"]["speed_rpm"], dtype=float)
    expected = engine.full_load_net_torque_nm(rpm * 2 * np.pi / 60)
    assert np.allclose(section["engine"]["full_load"]["torque_Nm"], expected, atol=1e-9)


def test_gear_ratios_are_the_studys_teeth_counts():
    # Study Table 2 gives output/input teeth ratios: 11/38, 15/28, 32/37, 45/37, 50/33; final drive 17/73.
    section = generate.load_vehicle_section()
    ratios = [g["ratio"] for g in section["gears"]]
    assert ratios == pytest.approx([38 / 11, 28 / 15, 37 / 32, 37 / 45, 33 / 50], rel=1e-15)
    assert section["final_drive_ratio"] == pytest.approx(73 / 17, rel=1e-15)
    assert section["kerb_mass_kg"] == 1354


def test_engine_meets_published_torque_and_power():
    # Published DV6 90 hp data: 215 N·m at 1750 rpm, 66 kW at 4000 rpm (brake).
    brake = engine.full_load_net_torque_nm(np.array([1750, 4000]) * 2 * np.pi / 60) / engine.DRIVELINE_EFFICIENCY
    assert brake[0] == pytest.approx(215.0)
    assert brake[1] * 4000 * 2 * np.pi / 60 == pytest.approx(66_000, rel=1e-3)


def test_engine_is_most_efficient_at_low_speed_and_high_load():
    # Study Figure 3 / section 3.1: the diesel is more efficient at low speed and high load.
    def bsfc(rpm, torque):
        omega = rpm * 2 * np.pi / 60
        return engine.fuel_rate_kg_s(omega, torque) / (omega * torque) * 3.6e9  # g/kWh

    assert bsfc(1500, 150) < bsfc(3000, 150) < bsfc(3000, 40)


def test_quadratic_fit_reproduces_the_engine_within_a_few_percent(registry):
    from gsi_assess.builtins.quadratic_backend import QuadraticParams, build_quadratic
    from gsi_assess.dossier import VehicleSection

    supplied = registry.get("vehicle", "berlingo").load()
    vehicle = VehicleSection.model_validate(supplied["vehicle"]).to_vehicle()
    model = build_quadratic(QuadraticParams.model_validate(supplied["model"]), vehicle, None)
    omega = np.linspace(vehicle.min_drive_speed_rad_s, 3000 * 2 * np.pi / 60, 20)
    torque = 0.5 * engine.full_load_net_torque_nm(omega)
    for gear in range(1, 6):
        v = omega / vehicle.engine_speed_per_road_speed(gear)
        force = torque * vehicle.overall_ratio(gear) / vehicle.wheel_radius_m
        fitted = model.fuel_rate_kg_s(gear, v, force)
        truth = engine.fuel_rate_kg_s(omega, torque)
        assert np.max(np.abs(fitted / truth - 1)) < 0.03, gear


def test_gtr15_power_curve_is_the_engines_brake_power():
    section = generate.load_vehicle_section()
    g = section["gtr15"]
    rpm = np.array(g["full_load"]["speed_rpm"], dtype=float)
    assert rpm.tolist() == list(engine.FULL_LOAD_RPM)
    expected_kw = np.array(engine.FULL_LOAD_BRAKE_NM) * rpm * 2 * np.pi / 60 / 1000
    assert np.allclose(g["full_load"]["power_kW"], expected_kw, atol=5e-4)  # printed to 3 decimals
