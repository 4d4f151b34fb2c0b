"""Beyond the NEDC: trips, typical-driver and GTR 15 baselines, GSI logic, savings across cycles."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml

from gsi_assess.pipeline import run_assessment

REPO_EXAMPLES = None


def _dossier(tmp_path, cycles, schedules, baseline="TYP", **extra):
    from conftest import EXAMPLE

    d = yaml.safe_load(EXAMPLE.read_text())
    d["cycles"] = cycles
    d["schedules"] = schedules
    d["baseline"] = baseline
    d.pop("gsi_schedule", None)
    for section in ("search", "measurements", "model"):
        d.pop(section, None)
    d["outputs"] = {"writers": ["json"]}
    d.update(extra)
    path = tmp_path / "dossier.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    return path


TYP = {"name": "TYP", "strategy": "typical_driver"}
C = {"name": "C", "strategy": "speed_thresholds", "upshift_kmh": [19.3, 30.0, 36.9, 50.0]}


def test_trip_at_1_hz_and_at_10_hz_give_the_same_fuel_within_half_a_percent(tmp_path, registry):
    from conftest import REPO

    trips = REPO / "examples" / "trips"
    fuel = {}
    for name in ("trip_1hz", "trip_10hz"):
        shutil.copy(trips / f"{name}.csv", tmp_path)  # a dossier names files in its own folder
        path = _dossier(tmp_path, [{"name": "csv", "file": f"{name}.csv", "hz": 10,
                                    "grade_column": "grade_pct"}], [TYP, C])
        r = run_assessment(path, registry=registry, write=False).result
        fuel[name] = {s: v.fuel_g["total"] for s, v in r.cycles[name].schedules.items()}
    for schedule in ("TYP", "C"):
        # Issue 7: the same trip recorded at 1 Hz and at 10 Hz gives the same fuel within 0.5 %.
        assert fuel["trip_1hz"][schedule] == pytest.approx(fuel["trip_10hz"][schedule], rel=0.005)


def test_trip_file_is_hashed_into_the_inputs(tmp_path, registry):
    from conftest import REPO

    shutil.copy(REPO / "examples" / "trips" / "trip_1hz.csv", tmp_path)
    path = _dossier(tmp_path, [{"name": "csv", "file": "trip_1hz.csv", "hz": 10}], [TYP])
    r = run_assessment(path, registry=registry, write=False).result
    assert any(i.role == "cycles[0].file" for i in r.inputs)


def test_r83_schedule_is_left_out_where_no_gear_times_are_prescribed(tmp_path, registry):
    path = _dossier(tmp_path, [{"name": "nedc_automatic"}, {"name": "cadc_urban", "baseline": "TYP"}],
                    [{"name": "STD", "strategy": "r83"}, TYP, C], baseline="STD")
    r = run_assessment(path, registry=registry, write=False).result
    assert "STD" in r.cycles["nedc_automatic"].schedules
    assert "STD" not in r.cycles["cadc_urban"].schedules
    assert "prescribes no gear-change times" in r.cycles["cadc_urban"].not_applicable["STD"]
    assert r.cycles["cadc_urban"].baseline == "TYP"


def test_r83_baseline_on_a_cycle_without_gear_times_is_a_clear_error(tmp_path, registry):
    from gsi_assess.errors import UserError

    path = _dossier(tmp_path, [{"name": "cadc_urban"}], [{"name": "STD", "strategy": "r83"}], baseline="STD")
    with pytest.raises(UserError, match="cycles\\[0\\].baseline|cannot be used on cadc_urban"):
        run_assessment(path, registry=registry, write=False)


def test_typical_driver_speeds_are_raised_to_the_lowest_drivable_speed(registry):
    from gsi_assess.builtins.threshold_schedules import typical_upshift_kmh
    from gsi_assess.dossier import VehicleSection

    vehicle = VehicleSection.model_validate(registry.get("vehicle", "berlingo").load()["vehicle"]).to_vehicle()
    speeds = typical_upshift_kmh(vehicle, 0.5)
    # Lowest drivable speed of 2nd gear at 900 rpm: 900 / (8.016 / 0.314 × 60/2π / 3.6) ≈ 13.3 km/h < 15.
    assert speeds[0] == 15.0
    assert speeds[1:] == [35.0, 50.0, 70.0] or all(s >= t for s, t in zip(speeds, [15, 35, 50, 70]))
    assert all(b > a + 0.5 for a, b in zip(speeds, speeds[1:]))


def test_gtr15_baseline_uses_the_annex_2_gears_second_by_second(tmp_path, registry):
    from gsi_assess.builtins.gtr15_schedule import gtr15_vehicle
    from gsi_assess.cycle_data import load_csv_cycle
    from gsi_assess.dossier import VehicleSection
    from gsi_assess.gtr15.algorithm import calculate_gears

    path = _dossier(tmp_path, [{"name": "wltc_class3b", "hz": 1, "baseline": "WLTP"}],
                    [{"name": "WLTP", "strategy": "gtr15"}], baseline="WLTP")
    out = run_assessment(path, registry=registry, write=False)
    gears = out.artefacts["wltc_class3b"].traces["WLTP"]["gear"]
    section = VehicleSection.model_validate(registry.get("vehicle", "berlingo").load()["vehicle"])
    cycle = load_csv_cycle("wltc_class3b")
    ref = calculate_gears(gtr15_vehicle(section), list(cycle.speed_kmh), [589, 433, 455, 323])
    expected = np.where(np.asarray(ref.clutch_disengaged), 0, np.asarray(ref.gears))[:-1]
    moving = cycle.interval_mean_speed_m_s() > 1e-6
    assert np.array_equal(gears[moving], expected[moving])


def test_gsi_logic_keeps_its_dwell_time_and_limits(tmp_path, registry):
    from gsi_assess.simulate import shift_events

    gsi = {"name": "GSI", "strategy": "gsi_logic", "min_reserve_Nm": 20, "min_upshift_rpm": 1100, "dwell_s": 2}
    path = _dossier(tmp_path, [{"name": "nedc_automatic"}], [{"name": "STD", "strategy": "r83"}, gsi],
                    baseline="STD")
    out = run_assessment(path, registry=registry, write=False)
    fields = out.artefacts["nedc_automatic"].fields
    gears = out.artefacts["nedc_automatic"].traces["GSI"]["gear"]
    up, down = shift_events(gears[None, :], fields.standstill)
    changes = np.flatnonzero((up | down)[0])
    assert out.result.cycles["nedc_automatic"].schedules["GSI"].feasible
    assert out.result.cycles["nedc_automatic"].schedules["GSI"].min_post_upshift_rpm >= 1100 - 1e-6
    # Changes closer than the dwell time are only the forced ones (engaged gear impossible).
    close = changes[1:][np.diff(changes) < 20]
    assert len(close) <= 0.1 * len(changes)


def test_nedc_optimised_schedule_is_applied_unchanged_on_every_cycle(tmp_path, registry):
    path = _dossier(tmp_path, [{"name": "nedc_automatic"}, {"name": "cadc_urban", "baseline": "TYP"}],
                    [{"name": "STD", "strategy": "r83"}, TYP], baseline="STD",
                    search=[{"strategy": "grid", "cycle": "nedc_automatic", "center_kmh": [15.1, 32.7, 50.1, 68.5],
                             "fine_step_kmh": None}])
    r = run_assessment(path, registry=registry, write=False).result
    opt = [c.schedules["OPT"].parameters["upshift_kmh"] for c in r.cycles.values()]
    assert opt[0] == opt[1] == r.search[0].best["upshift_kmh"]
    assert set(r.cycles["cadc_urban"].schedules["OPT"].saving_by_kind_pct) == {"urban"}


def test_cross_cycle_example_runs_and_reports_every_cycle(tmp_path, registry):
    from conftest import REPO

    from gsi_assess.cli import main

    out = tmp_path / "OUT"
    assert main([str(REPO / "examples" / "berlingo" / "cross-cycle.yaml"), "-o", str(out)]) == 0
    import json

    r = json.loads((out / "results.json").read_text())
    assert list(r["cycles"]) == ["nedc_automatic", "cadc_urban", "cadc_rural_road", "cadc_motorway_130",
                                 "wltc_class3b"]
    assert [c["baseline"] for c in r["cycles"].values()] == ["STD", "TYP", "TYP", "TYP", "WLTP"]
    for c in r["cycles"].values():
        assert {"OPT", "GSI", "GSI-OPT"} <= set(c["schedules"]) and c["dp_bound_g"] is not None
    html = (out / "report.html").read_text()
    assert "Cross-cycle assessment" in html and "The NEDC-optimised schedule OPT, applied unchanged" in html
    # The verdict covers every cycle; each baseline that fails its own limits is named with its figures.
    import html as markup

    verdict = r["verdict"]
    assert list(verdict["cycles"]) == list(r["cycles"])
    for key, cv in verdict["cycles"].items():
        base = r["cycles"][key]["schedules"][cv["baseline"]["name"]]
        assert cv["baseline"]["meets_constraints"] == base["meets_constraints"]
        if not base["meets_constraints"]:
            caveat = next(c for c in cv["caveats"] if "fails its own limits" in c)
            assert f"the baseline {cv['baseline']['name']} " in caveat and key in caveat
            if base["infeasible_samples"]["total"]:
                assert f"{base['infeasible_samples']['total']} samples" in caveat
            assert caveat in verdict["caveats"] and caveat in markup.unescape(html)
    # The typical driver (below 1100 rpm on every cycle) and the WLTP baseline on WLTC 3b (428 infeasible samples).
    assert not any(cv["baseline"]["meets_constraints"] for cv in verdict["cycles"].values())
    assert verdict["cycles"]["wltc_class3b"]["baseline"]["infeasible_samples"] == 428
