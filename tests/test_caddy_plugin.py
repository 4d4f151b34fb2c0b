"""The measured-engine example vehicle: its data are the ORNL map, its assumptions are the ones it states."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

gsi_assess_caddy_tdi = pytest.importorskip("gsi_assess_caddy_tdi")

from gsi_assess_caddy_tdi import engine  # noqa: E402
from gsi_assess_caddy_tdi.plugin import load_caddy, resource  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CADDY = REPO / "examples" / "caddy" / "dossier.yaml"
DATA_FILES = ("fuel_map_hot.csv", "fuel_map_cold.csv", "full_load.csv", "ADVISOR-COPYRIGHT.txt")


def _grid(name: str) -> dict[tuple[float, float], float]:
    """The map as {(rpm, N·m): g/s}, read with the csv module (independently of gsi-assess's reader)."""
    rows = [r for r in resource(f"data/{name}").read_text(encoding="utf-8").splitlines() if not r.startswith("#")]
    return {(float(r["speed_rpm"]), float(r["torque_Nm"])): float(r["fuel_g_s"]) for r in csv.DictReader(rows)}


def _full_load() -> tuple[np.ndarray, np.ndarray]:
    rows = [r for r in resource("data/full_load.csv").read_text(encoding="utf-8").splitlines() if not r.startswith("#")]
    data = [(float(r["speed_rpm"]), float(r["torque_Nm"])) for r in csv.DictReader(rows)]
    return np.array([d[0] for d in data]), np.array([d[1] for d in data])


# ------------------------------------------------------------------ the measured data
def test_map_peak_power_is_the_engines_67_kw():
    rpm, torque = _full_load()
    fine = np.linspace(rpm[0], rpm[-1], 100_001)
    power_kw = fine * math.pi / 30 * np.interp(fine, rpm, torque) / 1000
    # Rated 66 kW (90 PS) at 4000 rpm (VW); the measured curve peaks at its 3982 rpm point:
    # 161.47 N·m × 416.99 rad/s = 67.33 kW (hand). On the map's 100 rpm grid the highest is 67.2 kW at
    # 3900 rpm, the figure the data's provenance note checks. Tolerance: 0.05 kW.
    assert power_kw.max() == pytest.approx(67.33, abs=0.05)
    assert fine[np.argmax(power_kw)] == pytest.approx(3982, abs=1)
    grid = np.arange(800, 4401, 100)
    assert (grid * math.pi / 30 * np.interp(grid, rpm, torque) / 1000).max() == pytest.approx(67.2, abs=0.05)


def test_minimum_hot_bsfc_is_212_g_per_kwh():
    rpm, torque = _full_load()
    hot = _grid("fuel_map_hot.csv")
    bsfc = [g / (n * math.pi / 30 * t / 3.6e6) for (n, t), g in hot.items()
            if t > 0 and t <= np.interp(n, rpm, torque) + 1e-9]
    # Provenance note: minimum hot BSFC 212 g/kWh (1900 rpm, 216.9 N·m: 2.54 g/s / 43.16 kW). Tolerance 0.5 g/kWh.
    assert min(bsfc) == pytest.approx(212.0, abs=0.5)


def test_idle_fuel_is_0_15_hot_and_0_19_cold_at_800_rpm():
    # Provenance note: idle (800 rpm, 0 N·m) 0.15 g/s hot, 0.19 g/s cold; the values are printed to 0.01 g/s.
    assert _grid("fuel_map_hot.csv")[(800.0, 0.0)] == 0.15
    assert _grid("fuel_map_cold.csv")[(800.0, 0.0)] == 0.19
    # At the engine's own idle speed, 900 rpm (ORNL's note), which the vehicle idles at: 0.16 / 0.20 g/s.
    assert engine.idle_fuel_rate_kg_s() * 1000 == pytest.approx(0.16, abs=1e-12)


def test_cold_map_costs_more_at_low_load_and_less_at_high_load():
    hot, cold = _grid("fuel_map_hot.csv"), _grid("fuel_map_cold.csv")
    rpm, torque = _full_load()
    low = [cold[k] / hot[k] for k in hot if k[1] <= 7 and 1000 <= k[0] <= 3000]
    high = [cold[k] / hot[k] for k in hot if 0.8 <= k[1] / np.interp(k[0], rpm, torque) <= 1.0 and k[0] >= 1600]
    # Provenance note: "+20–35 % fuel at zero/low load, −3…−8 % at high load" (cold map at ~21 °C).
    assert 1.08 < np.mean(low) < 1.35
    assert 0.90 < np.mean(high) < 0.99


def test_shipped_data_are_the_measurements_as_copied_with_their_notice():
    import hashlib
    import re

    # data/SOURCES.md records the SHA-256 of each file as copied from the project's shared engine data.
    recorded = dict(re.findall(r"\| `([^`]+)` \| `([0-9a-f]{64})` \|", resource("data/SOURCES.md").read_text("utf-8")))
    assert set(recorded) == set(DATA_FILES)
    for name in DATA_FILES:
        assert hashlib.sha256(resource(f"data/{name}").read_bytes()).hexdigest() == recorded[name], name
    notice = resource("data/ADVISOR-COPYRIGHT.txt").read_text(encoding="utf-8")
    assert "Alliance for Sustainable Energy" in notice and "permission notice shall be" in notice


# ------------------------------------------------------------------ the assumed vehicle
def _vehicle_section() -> dict:
    return load_caddy()["vehicle"]


def test_full_load_is_the_measured_brake_curve_times_the_driveline_efficiency():
    rpm, torque = _full_load()
    fl = _vehicle_section()["engine"]["full_load"]
    assert fl["speed_rpm"] == list(rpm)
    assert fl["torque_Nm"] == pytest.approx(list(torque * engine.DRIVELINE_EFFICIENCY), rel=1e-12)
    assert load_caddy()["model"]["driveline_efficiency"] == engine.DRIVELINE_EFFICIENCY


R83_INERTIA_CLASSES = [  # R83 Annex 4a: (upper limit of the reference-mass class [kg], equivalent inertia [kg])
    (1190, 1130), (1305, 1250), (1420, 1360), (1530, 1470), (1640, 1590)]


def test_inertia_class_and_test_mass_follow_r83_from_the_kerb_mass():
    v = _vehicle_section()
    reference_mass = v["kerb_mass_kg"] + 100  # R83: reference mass = mass in running order − driver 75 kg + 100 kg
    assert v["test_mass_kg"] == reference_mass
    inertia = next(i for upper, i in R83_INERTIA_CLASSES if reference_mass <= upper)
    assert v["equivalent_inertia_kg"] == inertia == 1360


def test_road_load_follows_from_its_stated_assumptions():
    v = _vehicle_section()
    # F0 = c_rr 0.0105 × m g; F2 = ½ ρ Cd·A with ρ 1.2 kg/m³, Cd 0.34, A 2.6 m², per (km/h)²: ÷ 3.6².
    assert v["road_load"]["f0_N"] == pytest.approx(0.0105 * v["test_mass_kg"] * 9.80665, abs=0.1)
    assert v["road_load"]["f2_N_per_kmh2"] == pytest.approx(0.5 * 1.2 * 0.34 * 2.6 / 3.6**2, abs=5e-5)


def test_lookup_model_of_the_plugin_is_its_truth_engine(registry):
    from gsi_assess.builtins.lookup_backend import LookupParams, build_lookup
    from gsi_assess.calibration.truth import EngineModel
    from gsi_assess.dossier import VehicleSection

    supplied = load_caddy()
    vehicle = VehicleSection.model_validate(supplied["vehicle"]).to_vehicle()

    class Paths:  # the plugin names its package resources; gsi-assess would resolve them the same way
        field = "model"

        def resolve_path(self, value, field):
            return resource(value)

    lookup = build_lookup(LookupParams.model_validate(supplied["model"]), vehicle, Paths())
    truth = EngineModel.for_vehicle(engine, vehicle)
    speed = np.linspace(2.0, 35.0, 60)
    force = np.linspace(20.0, 3000.0, 60)
    for gear in range(1, 6):
        assert np.array_equal(lookup.fuel_rate_kg_s(gear, speed, force), truth.fuel_rate_kg_s(gear, speed, force))
    assert lookup.idle_fuel_rate_kg_s == truth.idle_fuel_rate_kg_s


# ------------------------------------------------------------------ the example dossier
def test_example_schedules_follow_the_studys_design_rule(caddy_outcome):
    import yaml

    from gsi_assess.dossier import VehicleSection

    vehicle = VehicleSection.model_validate(_vehicle_section()).to_vehicle()
    dossier = yaml.safe_load(CADDY.read_text(encoding="utf-8"))
    limits = {"A": 1300.0, "B": 1200.0, "C": 1100.0}  # study section 2.2
    schedules = caddy_outcome.result.cycles["nedc_automatic"].schedules
    for entry in dossier["schedules"]:
        if entry["name"] not in limits:
            continue
        limit = limits[entry["name"]]
        rpm_per_kmh = [vehicle.engine_speed_per_road_speed(g) / 3.6 * 60 / (2 * math.pi) for g in range(2, 6)]
        # Each upshift at the lowest 0.1 km/h step that meets the limit: limit / (rpm per km/h), rounded up.
        assert entry["upshift_kmh"] == [math.ceil(limit / k * 10 - 1e-9) / 10 for k in rpm_per_kmh]
        assert schedules[entry["name"]].min_post_upshift_rpm >= limit
        assert schedules[entry["name"]].feasible


def test_hot_nedc_consumption_is_plausible_for_a_1_9_tdi_van(caddy_outcome):
    std = caddy_outcome.result.cycles["nedc_automatic"].schedules["STD"]
    # Compared with the study's measured Berlingo 1.6 HDi 90 (same class, 1454 kg, newer common-rail
    # engine): hot STD 445.5 g over the NEDC's 11.007 km = 4.85 l/100 km, 128 g CO2/km (Table 4). This
    # older distributor-pump TDI idles on twice the fuel (0.16 g/s against ~0.08 g/s) and burns more at low
    # load and high speed; a van with it should use somewhat more, not less, and not beyond what such vans
    # were approved at from cold (about 6–7 l/100 km combined). Band: 4.85–7.0 l/100 km, 128–185 g/km.
    assert 4.85 < std.fuel_l_per_100km["total"] < 7.0
    assert 128.0 < std.co2_g_km["total"] < 185.0
    # Urban above extra-urban, as for every car on the NEDC.
    assert std.fuel_l_per_100km["part1"] > std.fuel_l_per_100km["part2"]


def test_example_runs_the_studys_procedure(caddy_outcome):
    result = caddy_outcome.result
    cycle = result.cycles["nedc_automatic"]
    assert {"STD", "A", "B", "C", "OPT"} <= set(cycle.schedules)
    grid = next(s for s in result.search if s.strategy == "grid")
    assert grid.candidates == 15 ** 4 and grid.viable > 0 and grid.pareto
    fuel = {n: s.fuel_g["total"] for n, s in cycle.schedules.items()}
    # Lowering the post-upshift limit saves fuel (study Table 4): A > B > C, and the search's optimum
    # is at least as good as C (it searches the same limit), the DP bound below everything.
    assert fuel["STD"] > fuel["A"] > fuel["B"] > fuel["C"] >= fuel["OPT"] >= cycle.dp_bound_g["total"]
    assert result.model["backend"] == "lookup" and result.model["map_torque"] == "brake"


def test_results_name_the_maps_by_package_path_and_hash_and_no_absolute_path(caddy_outcome):
    import hashlib

    from gsi_assess.report.json_report import results_json

    recorded = {(f.role, f.path): f.sha256 for f in caddy_outcome.result.inputs if f.package == "gsi_assess_caddy_tdi"}
    assert recorded == {
        (role, f"data/{name}"): hashlib.sha256(resource(f"data/{name}").read_bytes()).hexdigest()
        for role, name in (("model.file", "fuel_map_hot.csv"), ("model.full_load_file", "full_load.csv"),
                           ("model.cold_start.cold_map_file", "fuel_map_cold.csv"))}
    text = results_json(caddy_outcome.result)
    installed = str(Path(gsi_assess_caddy_tdi.__file__).resolve().parent)
    assert installed not in text and str(REPO) not in text and str(Path.home()) not in text
