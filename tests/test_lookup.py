"""The lookup-table backend: a fuel map in engine speed × net engine torque (issue 3)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gsi_assess.calibration.truth import EngineModel
from gsi_assess.errors import UserError
from gsi_assess.models.lookup import (
    LookupModel,
    fuel_map_from_function,
    read_fuel_map,
    read_full_load,
    write_fuel_map,
    write_full_load,
)
from gsi_assess.nedc import nedc_automatic, nedc_manual
from gsi_assess.shifting import standard_sequence
from gsi_assess.simulate import evaluate, gear_fields

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "berlingo" / "dossier.yaml"
RPM = np.arange(800.0, 4751.0, 50.0)
TORQUE = np.arange(0.0, 201.0, 5.0)


@pytest.fixture(scope="module")
def berlingo(registry):
    from gsi_assess.builtins.quadratic_backend import QuadraticParams, build_quadratic
    from gsi_assess.dossier import VehicleSection

    spec = registry.get("vehicle", "berlingo")
    supplied = spec.load()
    vehicle = VehicleSection.model_validate(supplied["vehicle"]).to_vehicle()
    quadratic = build_quadratic(QuadraticParams.model_validate(supplied["model"]), vehicle, None)
    return vehicle, spec.truth_engine(), quadratic


@pytest.fixture(scope="module")
def nedc(berlingo):
    vehicle = berlingo[0]
    cycle = nedc_automatic().resample(10)
    std = standard_sequence(cycle, nedc_manual())
    return lambda model: float(evaluate(gear_fields(cycle, vehicle, model), std.gear[None]).fuel_kg[0]) * 1000.0


@pytest.fixture(scope="module")
def truth_map(berlingo):
    _, engine, _ = berlingo
    return fuel_map_from_function(engine.fuel_rate_kg_s, RPM, TORQUE, ["truth engine of the Berlingo plugin"])


def test_quadratic_and_lookup_from_the_same_truth_agree_on_nedc_fuel(berlingo, nedc, truth_map):
    vehicle, _, quadratic = berlingo
    # The plugin's quadratic surfaces are the least-squares fit of the truth engine (generate.py); the
    # lookup map samples the same engine on a 50 rpm × 5 N·m grid. Issue 3: within 1 % (measured 0.08 %).
    lookup = LookupModel.for_vehicle(truth_map, vehicle)
    q, lk = nedc(quadratic), nedc(lookup)
    assert abs(q / lk - 1.0) < 0.01, (q, lk)


def test_lookup_on_a_fine_grid_is_the_truth(berlingo, nedc, truth_map):
    vehicle, engine, _ = berlingo
    # Linear interpolation of a smooth map on a 50 rpm × 5 N·m grid: NEDC fuel within 0.05 % (measured 0.002 %).
    assert nedc(LookupModel.for_vehicle(truth_map, vehicle)) == pytest.approx(
        nedc(EngineModel.for_vehicle(engine, vehicle)), rel=5e-4)


def test_lookup_maps_road_speed_and_force_through_the_gear_ratios(berlingo, truth_map):
    vehicle, engine, _ = berlingo
    model = LookupModel.for_vehicle(truth_map, vehicle)
    # 50 km/h in 3rd with 1000 N: ω = 13.889 / 0.314 × 1.15625 × 73/17 (hand), T = 1000 × 0.314 / (1.15625 × 73/17).
    ratio = 1.15625 * 73 / 17
    omega, torque = 50 / 3.6 / 0.314 * ratio, 1000 * 0.314 / ratio
    # At a grid node the map is exact; here (between nodes) within the interpolation error, 0.1 %.
    assert model.fuel_rate_kg_s(3, np.array([50 / 3.6]), np.array([1000.0]))[0] == pytest.approx(
        float(engine.fuel_rate_kg_s(omega, torque)), rel=1e-3)
    # Idle fuelling default: the map at idle speed, zero torque (a grid node: exact).
    assert model.idle_fuel_rate_kg_s == pytest.approx(engine.idle_fuel_rate_kg_s(), rel=1e-12)


def test_map_and_full_load_files_round_trip(truth_map, berlingo, tmp_path):
    vehicle = berlingo[0]
    path = write_fuel_map(tmp_path / "map.csv", truth_map)
    back = read_fuel_map(path)
    assert back.provenance == ("truth engine of the Berlingo plugin",)
    # Written with 6 significant digits.
    assert np.allclose(back.fuel_kg_s, truth_map.fuel_kg_s, rtol=1e-5)
    assert np.allclose(back.speed_rad_s, truth_map.speed_rad_s, rtol=1e-6)
    curve = read_full_load(write_full_load(tmp_path / "fl.csv", vehicle.full_load))
    assert np.allclose(curve.torque_nm, vehicle.full_load.torque_nm, rtol=1e-6)


@pytest.mark.parametrize("fault,edit,field,fragment", [
    ("missing column", lambda ls: [ls[0].replace("fuel_g_s", "fuel")] + ls[1:], "fuel_g_s", "missing column"),
    ("incomplete grid", lambda ls: ls[:-1], None, "incomplete grid"),
    ("duplicate point", lambda ls: ls + [ls[1]], None, "appears twice"),
    ("NaN", lambda ls: ls[:5] + [ls[5].rsplit(",", 1)[0] + ",nan"] + ls[6:], "fuel_g_s", "missing value"),
    ("g/h", lambda ls: [ls[0]] + [",".join(l.split(",")[:2] + [str(float(l.split(",")[2]) * 3600)]) for l in ls[1:]],
     "fuel_g_s", "looks like g/h"),
])
def test_bad_fuel_map_is_refused_naming_line_or_column(fault, edit, field, fragment, truth_map, tmp_path):
    lines = write_fuel_map(tmp_path / "map.csv", truth_map, provenance=[]).read_text(encoding="utf-8").splitlines()
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(edit(lines)) + "\n", encoding="utf-8")
    with pytest.raises(UserError) as info:
        read_fuel_map(bad)
    assert fragment in info.value.message and info.value.file == str(bad), fault
    if field:
        assert info.value.field == field, fault


def test_lookup_backend_in_a_dossier(registry, truth_map, berlingo, nedc, tmp_path):
    import gsi_assess.builtins.lookup_backend as backends
    from gsi_assess.dossier import load_dossier
    from gsi_assess.pipeline import resolve
    from gsi_assess.plugins import BUILTIN_PLUGINS, build_registry

    reg = build_registry([] if backends.__name__ in BUILTIN_PLUGINS else [backends])
    write_fuel_map(tmp_path / "map.csv", truth_map)
    import yaml

    dossier = yaml.safe_load(EXAMPLE.read_text(encoding="utf-8"))
    dossier["model"] = {"backend": "lookup", "file": "map.csv"}
    (tmp_path / "dossier.yaml").write_text(yaml.safe_dump(dossier, sort_keys=False), encoding="utf-8")
    plan = resolve(load_dossier(tmp_path / "dossier.yaml"), reg)
    assert plan.model.backend == "lookup"
    assert plan.model.describe()["grid"]["speed_points"] == len(RPM)
    # The file holds the map to 6 significant digits: the same NEDC fuel to 1e-6.
    assert nedc(plan.model) == pytest.approx(nedc(LookupModel.for_vehicle(truth_map, berlingo[0])), rel=1e-6)


def test_brake_torque_map_is_looked_up_at_net_torque_over_the_driveline_efficiency(berlingo, truth_map):
    vehicle = berlingo[0]
    eta = 0.9
    # The same engine on a brake-torque axis: torque values scaled by 1/η, fuel unchanged. Looked up at
    # T_net/η it must give exactly the net-torque map's fuel (linear interpolation commutes with the scaling).
    brake_map = type(truth_map)(speed_rad_s=truth_map.speed_rad_s, torque_nm=truth_map.torque_nm / eta,
                                fuel_kg_s=truth_map.fuel_kg_s)
    net = LookupModel.for_vehicle(truth_map, vehicle)
    brake = LookupModel.for_vehicle(brake_map, vehicle, driveline_efficiency=eta)
    speed = np.linspace(5.0, 30.0, 40)
    force = np.linspace(50.0, 2500.0, 40)
    for gear in (1, 3, 5):
        assert np.allclose(brake.fuel_rate_kg_s(gear, speed, force), net.fuel_rate_kg_s(gear, speed, force),
                           rtol=1e-12, atol=0.0)
    assert brake.describe()["map_torque"] == "brake" and brake.describe()["driveline_efficiency"] == eta
    assert "map_torque" not in net.describe()


def test_brake_full_load_file_is_converted_to_net_torque(berlingo, truth_map):
    vehicle = berlingo[0]
    from gsi_assess.vehicle import FullLoadCurve

    brake_curve = FullLoadCurve(np.array([100.0, 400.0]), np.array([150.0, 200.0]))
    model = LookupModel.for_vehicle(truth_map, vehicle, full_load=brake_curve, driveline_efficiency=0.92)
    assert model.describe()["full_load"]["torque_Nm"] == pytest.approx([138.0, 184.0], rel=1e-12)


@pytest.mark.parametrize("section,fragment", [
    ({"map_torque": "brake"}, "needs driveline_efficiency"),
    ({"driveline_efficiency": 0.9}, "applies only to a map in brake torque"),
    ({"map_torque": "brake", "driveline_efficiency": 1.2}, "less than or equal to 1"),
])
def test_brake_map_settings_are_checked(section, fragment):
    from pydantic import ValidationError

    from gsi_assess.builtins.lookup_backend import LookupParams

    with pytest.raises(ValidationError) as info:
        LookupParams.model_validate({"backend": "lookup", "file": "map.csv", **section})
    assert fragment in str(info.value)
