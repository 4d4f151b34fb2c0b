"""Bad input: exit code 2, one message naming the field or file, no traceback, nothing written."""

from __future__ import annotations

import re


from gsi_assess.cli import main


def _edit(path, old, new):
    text = path.read_text()
    assert old in text, f"example dossier no longer contains {old!r}"
    path.write_text(text.replace(old, new, 1))


def _run_bad(path, capsys):
    out_dir = path.parent / "OUT"
    code = main([str(path), "-o", str(out_dir)])
    err = capsys.readouterr().err
    assert code == 2
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("gsi-assess: error: ")
    assert not out_dir.exists()
    return lines[0]


def test_malformed_yaml_names_file_and_line(example_copy, capsys):
    _edit(example_copy, "baseline: STD", "baseline: [STD")
    message = _run_bad(example_copy, capsys)
    assert "dossier.yaml:" in message and re.search(r"dossier\.yaml:\d+", message) and "malformed YAML" in message


def test_missing_field_is_named(example_copy, capsys):
    _edit(example_copy, "  report_number: GSI-EX-2026-001\n", "")
    message = _run_bad(example_copy, capsys)
    assert "assessment.report_number" in message and "Field required" in message


def test_mistyped_field_is_named_with_its_line(example_copy, capsys):
    _edit(example_copy, "gsi_schedule: C", "gsi_shedule: C")
    message = _run_bad(example_copy, capsys)
    assert "gsi_shedule" in message and "Extra inputs are not permitted" in message


def test_negative_mass_in_inline_vehicle_is_named(tmp_path, capsys, registry):
    import yaml

    supplied = registry.get("vehicle", "berlingo").load()
    supplied["vehicle"]["test_mass_kg"] = -1454
    from conftest import EXAMPLE

    dossier = yaml.safe_load(EXAMPLE.read_text())
    dossier["vehicle"] = supplied["vehicle"]
    dossier["model"] = supplied["model"]
    path = tmp_path / "inline.yaml"
    path.write_text(yaml.safe_dump(dossier, sort_keys=False))
    message = _run_bad(path, capsys)
    assert "vehicle.test_mass_kg" in message and "greater than 0" in message and "-1454" in message


def test_wrong_gear_ratio_order_points_at_the_gear(tmp_path, capsys, registry):
    import yaml
    from conftest import EXAMPLE

    supplied = registry.get("vehicle", "berlingo").load()
    supplied["vehicle"]["gears"][2]["ratio"] = 2.5
    dossier = yaml.safe_load(EXAMPLE.read_text())
    dossier["vehicle"], dossier["model"] = supplied["vehicle"], supplied["model"]
    path = tmp_path / "inline.yaml"
    path.write_text(yaml.safe_dump(dossier, sort_keys=False))
    message = _run_bad(path, capsys)
    assert "vehicle.gears" in message and "gear 3" in message


def test_unknown_cycle_lists_installed_cycles(example_copy, capsys):
    _edit(example_copy, "name: nedc_automatic", "name: nedc_automatik")
    message = _run_bad(example_copy, capsys)
    assert "cycles[0].name" in message and "unknown cycle 'nedc_automatik'" in message and "nedc_manual" in message


def test_unknown_vehicle_plugin_lists_installed_vehicles(example_copy, capsys):
    _edit(example_copy, "vehicle: berlingo", "vehicle: berlingoo")
    message = _run_bad(example_copy, capsys)
    assert "unknown vehicle 'berlingoo'" in message and "installed: berlingo" in message


def test_unknown_strategy_lists_installed_strategies(example_copy, capsys):
    _edit(example_copy, "strategy: r83", "strategy: r84")
    message = _run_bad(example_copy, capsys)
    assert "schedules[0].strategy" in message and "r83" in message and "speed_thresholds" in message


def test_unknown_writer_is_named(example_copy, capsys):
    _edit(example_copy, "writers: [json, html, pdf]", "writers: [json, htm, pdf]")
    message = _run_bad(example_copy, capsys)
    assert "outputs.writers[1]" in message and "unknown report writer 'htm'" in message


def test_falling_upshift_speeds_point_at_the_gear(example_copy, capsys):
    _edit(example_copy, "upshift_kmh: [21.5, 32.0, 46.9, 65.3]", "upshift_kmh: [21.5, 32.0, 30.0, 65.3]")
    message = _run_bad(example_copy, capsys)
    assert "schedules[1].upshift_kmh[2]" in message and "must rise" in message
    assert re.search(r"dossier\.yaml:\d+", message)


def test_missing_dossier_file_is_named(tmp_path, capsys):
    message = _run_bad(tmp_path / "nope.yaml", capsys)
    assert "nope.yaml" in message and "not found" in message


def test_missing_model_file_is_named(example_copy, capsys):
    _edit(example_copy, "  backend: ramp_calibration\n  recordings:\n    - dyno/*.csv\n  extrapolate: [1, 5]\n",
          "  backend: quadratic\n  file: no-such-map.yaml\n")
    message = _run_bad(example_copy, capsys)
    assert "model.file" in message and "no-such-map.yaml" in message


def test_baseline_must_be_a_schedule(example_copy, capsys):
    _edit(example_copy, "baseline: STD", "baseline: XYZ")
    message = _run_bad(example_copy, capsys)
    assert "baseline 'XYZ' is not one of the schedules" in message


def test_wrong_number_of_upshift_speeds(example_copy, capsys):
    _edit(example_copy, "upshift_kmh: [21.5, 30.0, 41.9, 65.3]", "upshift_kmh: [21.5, 30.0, 41.9]")
    message = _run_bad(example_copy, capsys)
    assert "schedules[2].upshift_kmh" in message and "needs 4 upshift speeds" in message


def test_top_level_must_be_a_mapping(tmp_path, capsys):
    path = tmp_path / "list.yaml"
    path.write_text("- just\n- a list\n")
    assert "YAML mapping" in _run_bad(path, capsys)


def test_validate_command_accepts_the_example(capsys):
    from conftest import EXAMPLE

    assert main(["validate", str(EXAMPLE)]) == 0
    assert "valid dossier" in capsys.readouterr().out


def test_validate_command_rejects_bad_dossier_with_exit_2(example_copy, capsys):
    _edit(example_copy, "strategy: r83", "strategy: nope")
    assert main(["validate", str(example_copy)]) == 2
    assert "schedules[0].strategy" in capsys.readouterr().err


def test_duplicate_keys_are_refused(example_copy, capsys):
    _edit(example_copy, "baseline: STD", "baseline: STD\nbaseline: C")
    message = _run_bad(example_copy, capsys)
    assert "duplicate key 'baseline'" in message and re.search(r"dossier\.yaml:\d+", message)


def test_missing_recordings_are_named(example_copy, capsys):
    _edit(example_copy, "    - dyno/*.csv", "    - nowhere/*.csv")
    message = _run_bad(example_copy, capsys)
    assert "model.recordings[0]" in message and "matches no file" in message


def test_unknown_cycle_baseline_points_at_the_cycle(example_copy, capsys):
    _edit(example_copy, "    start: hot", "    start: hot\n    baseline: ZZZ")
    message = _run_bad(example_copy, capsys)
    assert "cycles[0].baseline" in message and "'ZZZ' is not one of the schedules" in message


def test_missing_trip_file_is_caught_by_validate(example_copy, capsys):
    _edit(example_copy, "  - name: nedc_automatic   # the study drives the automatic-transmission trace",
          "  - name: nedc_automatic\n  - name: csv\n    file: nope.csv")
    assert main(["validate", str(example_copy)]) == 2
    err = capsys.readouterr().err
    assert "cycles[1].file" in err and "nope.csv" in err


def test_a_measurement_of_a_schedule_nobody_defines_is_refused_by_validate(example_copy, capsys):
    # Once only the run found it, after the searches; the names a search proposes (OPT) count as defined.
    text = example_copy.read_text().replace("- {schedule: A,   start: hot, phase: total", "- {schedule: Q, start: hot, "
                                            "phase: total", 1)
    example_copy.write_text(text)
    assert main(["validate", str(example_copy)]) == 2
    err = capsys.readouterr().err
    assert "measurements.summaries[1].schedule" in err and "'Q' is not defined" in err and "OPT" in err


def test_measurements_without_the_baselines_are_refused_by_validate(example_copy, capsys):
    import yaml

    data = yaml.safe_load(example_copy.read_text())
    del data["measurements"]["summaries"][0]  # the baseline's hot-start total
    example_copy.write_text(yaml.safe_dump(data, sort_keys=False))
    assert main(["validate", str(example_copy)]) == 2
    err = capsys.readouterr().err
    assert "measurements.summaries[0]" in err and "the baseline 'STD' has none" in err
