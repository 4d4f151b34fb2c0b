"""``gsi-assess dyno simulate``, ``dyno map`` and ``calibrate`` end to end, and the truth-engine hook."""

from __future__ import annotations

import types

import numpy as np
import pytest
import yaml

import gsi_assess.cli as cli
from gsi_assess.calibration.truth import TRUTH_ENGINE_METHODS, truth_engine_of
from gsi_assess.errors import UserError


@pytest.fixture
def run(capsys):
    """Run the command line; (exit code, stdout, stderr)."""

    def go(*argv):
        code = cli.main([str(a) for a in argv])
        out = capsys.readouterr()
        return code, out.out, out.err

    return go


def test_berlingo_plugin_offers_its_truth_engine(registry):
    spec = registry.get("vehicle", "berlingo")
    engine = spec.truth_engine()
    assert all(callable(getattr(engine, m)) for m in TRUTH_ENGINE_METHODS)
    # Its idle fuelling is the plugin's model idle_fuel_g_s (model.yaml, generated from the same engine).
    assert engine.idle_fuel_rate_kg_s() * 1000 == pytest.approx(spec.load()["model"]["idle_fuel_g_s"], rel=1e-9)


def test_vehicle_without_truth_engine_is_a_user_error():
    registry = types.SimpleNamespace(get=lambda kind, name, **kw: types.SimpleNamespace(truth_engine=None))
    with pytest.raises(UserError) as info:
        truth_engine_of(registry, "anon")
    assert "offers no truth engine" in info.value.message and info.value.field == "--vehicle"


def test_simulate_then_calibrate(run, tmp_path):
    dyno_dir, model = tmp_path / "dyno", tmp_path / "out" / "model.yaml"
    code, out, err = run("dyno", "simulate", "--vehicle", "berlingo", "--gears", "3", "4",
                         "--speeds-kmh", "10", "40", "60", "80", "--seed", "3", "-o", dyno_dir)
    assert code == 0, err
    # 10 km/h is 419 rpm in 3rd and 298 rpm in 4th: skipped and said so; 3 speeds x 2 gears + idle written.
    assert out.count("skipped") == 2
    assert sorted(p.name for p in dyno_dir.iterdir()) == [
        ".gsi-assess-outputs.json",  # the folder's output manifest: this set of recordings
        "gear3_040kmh.csv", "gear3_060kmh.csv", "gear3_080kmh.csv",
        "gear4_040kmh.csv", "gear4_060kmh.csv", "gear4_080kmh.csv", "idle.csv"]
    code, out, err = run("calibrate", dyno_dir, "--vehicle", "berlingo", "-o", model)
    assert code == 0, err
    assert "gears 1, 2, 5 had no recordings and were extrapolated" in out
    doc = yaml.safe_load(model.read_text(encoding="utf-8"))
    assert [s["gear"] for s in doc["surfaces"]] == [1, 2, 3, 4, 5]
    assert doc["calibration"]["mapped_gears"] == [3, 4]
    table = (tmp_path / "out" / "model-constant-speed.csv").read_text(encoding="utf-8").splitlines()
    header = next(line for line in table if not line.startswith("#"))
    assert header == "speed_kmh,gear_1_kg_h,gear_2_kg_h,gear_3_kg_h,gear_4_kg_h,gear_5_kg_h"
    assert table[table.index(header) + 1].startswith("2.5,")


def test_calibrate_reports_a_bad_recording_with_file_and_line(run, tmp_path):
    code, _, err = run("dyno", "simulate", "--vehicle", "berlingo", "--gears", "3", "--speeds-kmh", "50",
                       "--no-idle", "-o", tmp_path)
    assert code == 0, err
    path = tmp_path / "gear3_050kmh.csv"
    lines = path.read_text(encoding="utf-8").splitlines()
    header = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    cells = lines[header + 11].split(",")
    cells[2] = "nan"  # force_N of data row 11
    lines[header + 11] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    code, out, err = run("calibrate", path, "--vehicle", "berlingo", "-o", tmp_path / "m.yaml")
    assert code == 2  # user error: one message, no traceback
    assert f"{path}:{header + 12}: force_N: missing value (NaN)" in err and "Traceback" not in err
    assert not (tmp_path / "m.yaml").exists()


def test_calibrate_refusal_names_the_option(run, tmp_path):
    code, _, err = run("dyno", "simulate", "--vehicle", "berlingo", "--gears", "3", "--speeds-kmh", "40", "60",
                       "-o", tmp_path)
    assert code == 0, err
    code, _, err = run("calibrate", tmp_path, "--vehicle", "berlingo", "-o", tmp_path / "m.yaml")
    assert code == 2
    assert "RECORDING: gear 3 cannot be calibrated: only 2 speed set-point(s)" in err


def test_dyno_map_writes_a_lookup_map_of_the_truth(run, tmp_path, registry):
    from gsi_assess.models.lookup import read_fuel_map, read_full_load

    code, out, err = run("dyno", "map", "--vehicle", "berlingo", "--rpm-step", "250", "--torque-step", "20",
                         "-o", tmp_path / "map.csv")
    assert code == 0, err
    fuel_map = read_fuel_map(tmp_path / "map.csv")
    engine = registry.get("vehicle", "berlingo").truth_engine()
    om, tq = np.meshgrid(fuel_map.speed_rad_s, fuel_map.torque_nm, indexing="ij")
    assert np.allclose(fuel_map.fuel_kg_s, engine.fuel_rate_kg_s(om, tq), rtol=1e-5)  # 6 significant digits
    assert fuel_map.speed_rad_s[-1] * 60 / (2 * np.pi) == pytest.approx(4750)  # up to the maximum engine speed
    assert read_full_load(tmp_path / "map-full-load.csv").torque_nm.max() == pytest.approx(215 * 0.92, rel=1e-5)


def test_dyno_without_subcommand_is_a_user_error(run):
    code, _, err = run("dyno")
    assert code == 2 and "needs a subcommand" in err
