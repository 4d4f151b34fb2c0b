"""The example fleet generator (examples/fleet/make_fleet.py): ≥ 50 valid, deterministic, documented variants."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def make_fleet():
    spec = importlib.util.spec_from_file_location("make_fleet_for_example_test",
                                                  REPO / "examples" / "fleet" / "make_fleet.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def generated(make_fleet, tmp_path_factory):
    folder = tmp_path_factory.mktemp("example-fleet")
    return make_fleet.write_fleet(folder)


def test_default_fleet_has_at_least_50_valid_dossiers(generated, registry):
    from gsi_assess.dossier import load_dossier
    from gsi_assess.fleet.fleetfile import collect_inputs
    from gsi_assess.pipeline import resolve

    batch = collect_inputs([generated])
    assert len(batch.items) >= 50
    assert all(item.registrations >= 10 for item in batch.items)
    for item in batch.items:
        plan = resolve(load_dossier(item.dossier), registry)
        assert [s[0].name for s in plan.schedules] == ["STD", "C"]
        assert [s[0].name for s in plan.searches] == ["grid"]


def test_generator_is_deterministic(make_fleet, generated, tmp_path):
    again = make_fleet.write_fleet(tmp_path / "again")
    assert again.read_bytes() == generated.read_bytes()
    for path in sorted((generated.parent / "dossiers").glob("*.yaml")):
        assert (tmp_path / "again" / "dossiers" / path.name).read_bytes() == path.read_bytes()


def test_variations_stay_in_their_documented_ranges(make_fleet, generated):
    base = make_fleet.base_sections()["vehicle"]
    ratios = {a / b for a, b in make_fleet.FINAL_DRIVES}
    seen_ratios = set()
    for path in sorted((generated.parent / "dossiers").glob("*.yaml")):
        v = yaml.safe_load(path.read_text(encoding="utf-8"))["vehicle"]
        dm = v["test_mass_kg"] - base["test_mass_kg"]
        assert make_fleet.MASS_DELTA_KG[0] - 2.5 <= dm <= make_fleet.MASS_DELTA_KG[1] + 2.5
        assert v["kerb_mass_kg"] - base["kerb_mass_kg"] == pytest.approx(dm)
        assert v["equivalent_inertia_kg"] == pytest.approx(v["test_mass_kg"] + make_fleet.INERTIA_OFFSET_KG)
        tyre = v["road_load"]["f0_N"] / (make_fleet.ROLLING_RESISTANCE * v["test_mass_kg"] * make_fleet.G_M_S2)
        assert make_fleet.TYRE_FACTOR[0] - 1e-3 <= tyre <= make_fleet.TYRE_FACTOR[1] + 1e-3
        aero = v["road_load"]["f2_N_per_kmh2"] / base["road_load"]["f2_N_per_kmh2"]
        assert make_fleet.AERO_FACTOR[0] - 1e-3 <= aero <= make_fleet.AERO_FACTOR[1] + 1e-3
        assert min(abs(v["final_drive_ratio"] - r) for r in ratios) < 1e-12
        seen_ratios.add(round(v["final_drive_ratio"], 9))
    assert len(seen_ratios) == len(ratios)  # every final drive occurs in the default fleet


def test_rescaled_surfaces_equal_a_refit_of_the_engine(make_fleet):
    from gsi_assess_berlingo import generate
    base = make_fleet.base_sections()
    variant = {"id": "t", "mass_delta_kg": 40.0, "tyre_factor": 1.0, "aero_factor": 1.0,
               "final_drive_teeth": (77, 17)}
    vehicle, model = make_fleet.variant_sections(base, variant)
    refit = generate.fit_surfaces(vehicle)
    for got, want in zip(model["surfaces"], refit):
        assert got["gear"] == want["gear"]
        for key in ("c0", "c_v", "c_f", "c_vv", "c_vf", "c_ff"):
            assert got[key] == pytest.approx(want[key], rel=1e-6, abs=1e-15), key


def test_rescaled_validity_ranges_equal_the_generators_fit_region_of_the_variant(make_fleet):
    from gsi_assess_berlingo import generate
    base = make_fleet.base_sections()
    variant = {"id": "t", "mass_delta_kg": 40.0, "tyre_factor": 1.0, "aero_factor": 1.0,
               "final_drive_teeth": (77, 17)}
    vehicle, model = make_fleet.variant_sections(base, variant)
    for got, want in zip(model["validity"]["gears"], generate.fit_region(vehicle)["gears"]):
        assert got["speed_kmh"] == pytest.approx(want["speed_kmh"], rel=1e-9)
        assert got["force_N"] == pytest.approx(want["force_N"], rel=1e-9)


def test_rescaling_keeps_the_engine_operating_point(make_fleet):
    """Same engine speed and torque → same fuel rate, whatever the final drive."""
    surfaces = make_fleet.base_sections()["model"]["surfaces"]
    s = (65 / 17) / (73 / 17)
    scaled = make_fleet.scale_surfaces(surfaces, s)

    def rate(c, v, f):
        return c["c0"] + c["c_v"] * v + c["c_f"] * f + c["c_vv"] * v * v + c["c_vf"] * v * f + c["c_ff"] * f * f

    for c_old, c_new in zip(surfaces, scaled):
        for v_old, f_old in ((20.0, 500.0), (70.0, 1200.0), (100.0, 300.0)):
            v_new, f_new = v_old / s, f_old * s  # same engine speed and torque with the new ratio
            assert rate(c_new, v_new, f_new) == pytest.approx(rate(c_old, v_old, f_old), rel=1e-12)
    assert np.isfinite([c["c_ff"] for c in scaled]).all()
