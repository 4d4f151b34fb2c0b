"""Hostile dossiers: each refused with exit 2 and one clear message, nothing written, memory bounded.

The corpus is generated in temporary folders at test time. Cases where memory is not the
point run in-process through the CLI's ``main()``; the cases that would have exhausted
memory or hung run in one subprocess each, whose peak resident set size is asserted below
:data:`PEAK_RSS_BOUND_MB` (the bound the README's *Limits* section documents).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from gsi_assess.cli import main

PEAK_RSS_BOUND_MB = 400
"""Documented bound on the peak resident memory of a run that refuses a hostile dossier [MB]
(README, *Untrusted dossiers*)."""

_MEASURED = """
import contextlib, io, json, sys
from gsi_assess.cli import main
results = []
for argv in json.loads(sys.argv[2]):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(argv)
    results.append({"code": code, "err": err.getvalue()})
with open("/proc/self/status") as status:
    peak_kb = next(line.split()[1] for line in status if line.startswith("VmHWM:"))
with open(sys.argv[1], "w") as handle:
    json.dump({"results": results, "peak_kb": float(peak_kb)}, handle)
"""
"""Runs each command line in turn in one fresh interpreter, then reports the exit codes, the messages
and the high-water mark of its own memory (VmHWM). Not ``ru_maxrss``: Linux carries a process's
peak over ``exec``, so a child forked from a large pytest process would report the parent's size."""


def run_isolated(commands: list[list[str]], cwd: Path) -> tuple[list[dict], float]:
    """Run ``gsi-assess ARGS`` for each of ``commands`` in one fresh interpreter: ([{code, err}], peak
    RSS [MB] over all of them). The timeout only stops a hang from stalling the suite; nothing here
    asserts on time."""
    import json

    report = cwd / ".isolated.json"
    try:
        subprocess.run([sys.executable, "-c", _MEASURED, str(report), json.dumps(commands)], cwd=cwd,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=600, check=True)
    except subprocess.TimeoutExpired:
        pytest.fail("the hostile dossiers did not finish")
    data = json.loads(report.read_text())
    report.unlink()
    return data["results"], data["peak_kb"] / 1024.0


def _single_error(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert "Traceback" not in err, err
    assert len(lines) == 1 and lines[0].startswith("gsi-assess: error: "), err
    return lines[0]


_PKI: list[Path] = []


@pytest.fixture(scope="module", autouse=True)
def authority_pki(tmp_path_factory):
    """The authority's TEST key, made once: a run checks the key before computing, so a dossier asking
    for report.pdf needs one to reach the errors found later; made beforehand, so that the only line
    on stderr is the error."""
    from gsi_assess.signing.keys import create_test_pki

    _PKI[:] = [create_test_pki(tmp_path_factory.mktemp("authority") / "test-pki").outdir]
    yield _PKI[0]


def _run_bad(path: Path, capsys, *extra: str) -> str:
    out_dir = path.parent / "OUT"
    code = main([str(path), "-o", str(out_dir), "--test-pki", str(_PKI[0]), *extra])
    err = capsys.readouterr().err
    assert code == 2, err
    assert not out_dir.exists()
    return _single_error(err)


def test_a_huge_header_line_in_a_trip_is_not_echoed(example_copy, capsys):
    trip = example_copy.parent / "trip.csv"
    secret = "GSI_ASSESS_KEY_PASSPHRASE=hunter2 " * 30_000
    trip.write_text(secret + "\n0,0\n1,1\n", encoding="utf-8")
    text = example_copy.read_text()
    example_copy.write_text(text.replace("  - name: nedc_automatic", "  - name: csv\n    file: trip.csv\n"
                                         "  - name: nedc_automatic", 1))
    message = _run_bad(example_copy, capsys)
    assert "trip.csv" in message and len(message) < 1000 and message.count("hunter2") <= 1


# --------------------------------------------------------------- dossier content
@pytest.fixture(scope="module")
def inline_dossier(registry) -> dict:
    """The example dossier with the Berlingo's vehicle and quadratic model inline, as plain data."""
    import yaml
    from conftest import EXAMPLE

    supplied = registry.get("vehicle", "berlingo").load()
    dossier = yaml.safe_load(EXAMPLE.read_text())
    dossier["vehicle"], dossier["model"] = supplied["vehicle"], supplied["model"]
    dossier["outputs"] = {"writers": ["json"]}
    return dossier


def _write(tmp_path: Path, data: dict) -> Path:
    import yaml

    path = tmp_path / "hostile.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True), encoding="utf-8")
    return path


def _set(data: dict, dotted: str, value) -> dict:
    """A deep copy of ``data`` with the value at ``a.b[2].c`` replaced."""
    import copy
    import re

    data = copy.deepcopy(data)
    parts = [int(p) if p.isdigit() else p for p in re.split(r"\.|\[|\]\.?", dotted) if p != ""]
    target = data
    for part in parts[:-1]:
        target = target[part]
    target[parts[-1]] = value
    return data


NAN, INF = float("nan"), float("inf")

FIELD_CASES = [
    # (field, value, text the message must contain)
    ("format_version", True, "format_version"),
    ("cycles[0].hz", True, "cycles[0].hz"),
    ("cycles[0].hz", 0.001, "greater than or equal to 1"),
    ("cycles[0].hz", "10", "cycles[0].hz"),
    ("vehicle.test_mass_kg", NAN, "finite number"),
    ("vehicle.equivalent_inertia_kg", INF, "finite number"),
    ("vehicle.road_load.f2_N_per_kmh2", -INF, "vehicle.road_load.f2_N_per_kmh2"),
    ("vehicle.engine.full_load.speed_rpm[3]", NAN, "vehicle.engine.full_load.speed_rpm[3]"),
    ("vehicle.engine.full_load.speed_rpm", list(range(1000, 1000 + 10**4)), "curve_points"),
    ("vehicle.engine.min_drive_rpm", 700, "min_drive_rpm"),
    ("vehicle.engine.cutoff_rpm", 5000, "cutoff_rpm"),
    ("vehicle.gears[2].ratio", True, "vehicle.gears[2].ratio"),
    ("constraints.min_torque_reserve_Nm", NAN, "constraints.min_torque_reserve_Nm"),
    ("constraints.min_post_upshift_rpm", INF, "constraints.min_post_upshift_rpm"),
    ("measurements.summaries[0].mean_fuel_g", NAN, "measurements.summaries[0].mean_fuel_g"),
    ("measurements.summaries[0].n", 6.0, "measurements.summaries[0].n"),
    ("assessment.report_date", "2026-13-45", "assessment.report_date"),
    ("assessment.report_number", 2026, "assessment.report_number"),
    ("outputs.writers", ["json", "json"], "listed twice"),
    ("model.surfaces[2].c0", -5.0, "model: the fuel model gives -"),
    ("model.surfaces[2].c_ff", NAN, "model.surfaces[2].c_ff"),
    ("model.idle_fuel_g_s", 1e308, "model.idle_fuel_g_s"),
    ("model.surfaces[0].gear", 1.0, "model.surfaces[0].gear"),
    ("schedules[1].upshift_kmh[2]", NAN, "schedules[1].upshift_kmh[2]"),
    ("schedules[1].hysteresis_kmh", INF, "schedules[1].hysteresis_kmh"),
    ("search[0].step_rpm", True, "search[0].step_rpm"),
    ("search[0].center_kmh[3]", -68.5, "search[0].center_kmh[3]"),
    ("search[0].chosen_name", "OPT\x1b[0m", "search[0].chosen_name"),
    ("search[1].min_dwell_s", NAN, "search[1].min_dwell_s"),
    ("schedules[1].name", "\x1b[2J\x1b[31mA", "control or formatting"),
    ("schedules[1].name", "A\u202eDTS", "control or formatting"),
    ("cycles[0].label", "NEDC\x1b[1A\x1b[2K", "cycles[0].label"),
    ("schedules[1].name", "A" * 500, "name_chars"),
    ("schedules[1].name", "A ", "spaces"),
    ("schedules[1].name", "A" * 20_000, "text_chars"),
    ("schedules", [{"name": f"S{i}", "strategy": "r83"} for i in range(5000)], "the number of schedules"),
    ("cycles", [{"name": "nedc_automatic", "label": f"c{i}"} for i in range(300)], "the number of cycles"),
]


YAML_CASES = [
    # (name, lines put before the dossier's YAML, text the message must contain)
    ("a set", "tags: !!set {a, b}\n", "!!set"),
    ("a non-text key", "? [a, b]\n: 1\n", "is not text"),
    ("an object tag", "x: !!python/object/apply:os.system [id]\n", "is not allowed"),
    ("a key given twice", "assessment: {}\n", "duplicate key 'assessment'"),
]


@pytest.fixture(scope="module")
def field_corpus(inline_dossier, authority_pki, tmp_path_factory) -> tuple[dict[str, tuple[dict, Path]], float]:
    """Every case of FIELD_CASES and YAML_CASES refused by one fresh interpreter, each dossier in its own folder:
    case id → ({code, err}, its output folder), and the interpreter's peak RSS [MB]."""
    import yaml

    root = tmp_path_factory.mktemp("fields")
    texts = {_field_id(n): yaml.safe_dump(_set(inline_dossier, f, v), sort_keys=False, allow_unicode=True)
             for n, (f, v, _) in enumerate(FIELD_CASES)}
    base = yaml.safe_dump(inline_dossier, sort_keys=False)
    texts.update({name: lines + base for name, lines, _ in YAML_CASES})
    commands, outs = [], []
    for n, text in enumerate(texts.values()):
        (root / str(n)).mkdir()
        (root / str(n) / "hostile.yaml").write_text(text, encoding="utf-8")
        outs.append(root / str(n) / "OUT")
        commands.append([str(root / str(n) / "hostile.yaml"), "-o", str(outs[-1]), "--test-pki", str(authority_pki)])
    results, peak_mb = run_isolated(commands, root)
    return {key: (result, out) for key, result, out in zip(texts, results, outs)}, peak_mb


def _field_id(n: int) -> str:
    return f"field case {n}"


def _refused_in_corpus(field_corpus, key: str) -> str:
    (result, out), _ = field_corpus[0][key], field_corpus[1]
    assert result["code"] == 2, result["err"][-2000:]
    assert not out.exists()
    return _single_error(result["err"])


@pytest.mark.parametrize("n, expected", [(n, e) for n, (_, _, e) in enumerate(FIELD_CASES)],
                         ids=[f"{f}={str(v)[:20]}" for f, v, _ in FIELD_CASES])
def test_bad_field_is_refused_with_its_name(field_corpus, n, expected):
    assert expected in _refused_in_corpus(field_corpus, _field_id(n))


@pytest.mark.parametrize("name, text, expected", YAML_CASES, ids=[name for name, _, _ in YAML_CASES])
def test_yaml_beyond_plain_data_is_refused_with_its_line(field_corpus, name, text, expected):
    message = _refused_in_corpus(field_corpus, name)
    assert expected in message and "hostile.yaml:" in message


def test_refusing_bad_fields_stays_within_the_memory_bound(field_corpus):
    assert field_corpus[1] < PEAK_RSS_BOUND_MB, f"peak RSS {field_corpus[1]:.0f} MB"


# ------------------------------------------------------------- confined files
TRIP = Path(__file__).resolve().parents[1] / "examples" / "trips" / "trip_1hz.csv"


@pytest.fixture
def nested_example(tmp_path) -> Path:
    """A copy of the example dossier in ``tmp_path/dossier/``, so ``tmp_path`` is outside its folder."""
    from conftest import copy_example

    return copy_example(tmp_path / "dossier")


def _with_trip(example_copy: Path, file: str) -> Path:
    text = example_copy.read_text()
    example_copy.write_text(text.replace("  - name: nedc_automatic", f"  - name: csv\n    file: '{file}'\n"
                                         "  - name: nedc_automatic", 1))
    return example_copy


def _validate_bad(path: Path, capsys) -> str:
    code = main(["validate", str(path)])
    err = capsys.readouterr().err
    assert code == 2, err
    return _single_error(err)


@pytest.mark.parametrize("name", ["/etc/passwd", "../outside.csv", "/proc/self/environ", "sub/../../outside.csv"])
def test_a_file_outside_the_dossier_folder_is_refused_naming_field_and_resolved_path(nested_example, capsys, name):
    (nested_example.parent.parent / "outside.csv").write_text("time_s,speed_kmh\n0,0\n1,1\n")
    message = _validate_bad(_with_trip(nested_example, name), capsys)
    resolved = os.path.realpath(nested_example.parent / name)
    assert "cycles[0].file" in message and "outside the dossier's folder" in message and resolved in message


def test_a_symlink_leading_out_of_the_folder_is_refused(nested_example, capsys):
    (nested_example.parent.parent / "outside.csv").write_text("time_s,speed_kmh\n0,0\n1,1\n")
    (nested_example.parent / "trip.csv").symlink_to(nested_example.parent.parent / "outside.csv")
    message = _validate_bad(_with_trip(nested_example, "trip.csv"), capsys)
    assert "outside the dossier's folder" in message and "outside.csv" in message


def test_a_symlink_inside_the_folder_is_followed(example_copy, capsys):
    (example_copy.parent / "data").mkdir()
    shutil.copy(TRIP, example_copy.parent / "data" / "trip.csv")
    (example_copy.parent / "trip.csv").symlink_to(example_copy.parent / "data" / "trip.csv")
    assert main(["validate", str(_with_trip(example_copy, "trip.csv"))]) == 0


def test_a_fifo_named_as_a_trip_is_refused(example_copy, capsys):
    os.mkfifo(example_copy.parent / "trip.csv")
    message = _validate_bad(_with_trip(example_copy, "trip.csv"), capsys)
    assert "cycles[0].file" in message and "FIFO" in message


@pytest.mark.parametrize("pattern", ["../*.csv", "/etc/pass*", "dyno/../../*.csv"])
def test_every_glob_match_is_confined(nested_example, capsys, pattern):
    (nested_example.parent.parent / "outside.csv").write_text("# nothing\n")
    text = nested_example.read_text().replace("    - dyno/*.csv", f"    - '{pattern}'")
    nested_example.write_text(text)
    message = _validate_bad(nested_example, capsys)
    assert "model.recordings[0]" in message and ("outside the dossier's folder" in message or "matches no" in message)


def test_a_folder_the_authority_allows_may_hold_inputs(nested_example, capsys):
    from gsi_assess.inputfiles import allowing

    shared = nested_example.parent.parent / "shared-trips"
    shared.mkdir()
    shutil.copy(TRIP, shared / "trip.csv")
    path = _with_trip(nested_example, str(shared / "trip.csv"))
    assert main(["validate", str(path)]) == 2
    capsys.readouterr()
    with allowing([shared]):
        assert main(["validate", str(path)]) == 0


# ---------------------------------------------------------------- size of work
SEARCH_CASES = [
    # (search entry, limit the refusal names, field it names)
    ({"strategy": "grid", "center_kmh": [15.1, 32.7, 50.1, 68.5], "fine_step_kmh": 1e-6}, "grid_thresholds",
     "search[0].fine_step_kmh"),
    ({"strategy": "grid", "center_kmh": [15.1, 32.7, 50.1, 68.5], "step_rpm": 1e-9}, "grid_schedules",
     "search[0].step_rpm"),
    ({"strategy": "dp", "min_dwell_s": 1e6}, "dp_states", "search[0].min_dwell_s"),
    ({"strategy": "genetic", "population": 400, "generations": 10000}, "search_evaluations",
     "search[0].generations"),
    ({"strategy": "gsi_logic", "min_reserve_Nm": list(range(100)), "min_upshift_rpm": list(range(1000, 1100)),
      "dwell_s": [1.0, 2.0]}, "schedule_samples", "search[0]"),
]


@pytest.mark.parametrize("search, limit, field", SEARCH_CASES, ids=[f"{s['strategy']}-{lim}" for s, lim, _ in
                                                                   SEARCH_CASES])
def test_search_too_large_is_refused_before_it_runs(inline_dossier, tmp_path, capsys, search, limit, field):
    message = _run_bad(_write(tmp_path, _set(inline_dossier, "search", [search])), capsys)
    assert limit in message and field in message and "estimated work" in message and "above the limit" in message


def test_long_trip_is_refused_before_it_is_resampled(example_copy, capsys):
    import math

    rows = "\n".join(f"{t},{40 + 30 * math.sin(2 * math.pi * t / 120):.2f}" for t in range(60_000))
    (example_copy.parent / "trip.csv").write_text("time_s,speed_kmh\n" + rows + "\n")
    text = _with_trip(example_copy, "trip.csv").read_text()
    example_copy.write_text(text.replace("    file: 'trip.csv'\n", "    file: 'trip.csv'\n    hz: 100\n", 1))
    message = _validate_bad(example_copy, capsys)
    assert "trip.csv" in message and "cycle_samples" in message


def test_validate_prints_the_estimated_work(capsys):
    from conftest import EXAMPLE

    assert main(["validate", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    assert "estimated work" in out and "grid_schedules: 50,625 of" in out and "dp_states:" in out


def test_only_the_authority_raises_a_limit(inline_dossier, tmp_path, capsys):
    path = _write(tmp_path, _set(inline_dossier, "search", [{"strategy": "dp", "min_dwell_s": 50.0}]))
    assert main(["validate", str(path)]) == 2
    assert "dp_states" in capsys.readouterr().err
    assert main(["validate", str(path), "--limit", "dp_states=100000000"]) == 0
    settings = tmp_path / "authority.yaml"
    settings.write_text("format: gsi-assess-authority-settings\nformat_version: 1\nlimits:\n  dp_states: 100000000\n")
    capsys.readouterr()
    assert main(["validate", str(path), "--settings", str(settings)]) == 0


def test_an_unknown_limit_on_the_command_line_is_a_clear_error(capsys):
    from conftest import EXAMPLE

    assert main(["validate", str(EXAMPLE), "--limit", "nodes=5"]) == 2
    assert "unknown limit 'nodes'" in _single_error(capsys.readouterr().err)


def test_allow_dir_on_the_command_line(nested_example, capsys):
    shared = nested_example.parent.parent / "shared-trips"
    shared.mkdir()
    shutil.copy(TRIP, shared / "trip.csv")
    path = _with_trip(nested_example, str(shared / "trip.csv"))
    assert main(["validate", str(path)]) == 2
    assert "outside the dossier's folder" in capsys.readouterr().err
    assert main(["validate", str(path), "--allow-dir", str(shared)]) == 0


# ------------------------------------------------ what would exhaust or hang a run
BOMB_LINES = (["model:", "  backend: quadratic", "  a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
              + [f"  a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 10)}]" for k in range(1, 9)])
"""A billion-laughs alias bomb in a plugin section's extra fields (10⁹ strings expanded)."""


def _heavy_corpus(root: Path, inline: dict, pki: Path) -> dict[str, tuple[list[str], str]]:
    """Hostile dossiers that once took gigabytes, minutes or forever: name → (command, expected text)."""
    import yaml

    def dossier(name: str, data: dict | str) -> str:
        folder = root / name
        folder.mkdir()
        text = data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False)
        (folder / "dossier.yaml").write_text(text, encoding="utf-8")
        return str(folder / "dossier.yaml")

    def run(path: str) -> list[str]:
        return [path, "-o", str(Path(path).parent / "OUT"), "--test-pki", str(pki)]

    base = yaml.safe_dump(inline, sort_keys=False)
    cases = {}
    fifo = root / "fifo" / "dossier.yaml"
    fifo.parent.mkdir()
    os.mkfifo(fifo)
    cases["a FIFO as the dossier"] = (run(str(fifo)), "FIFO")
    big = dossier("50 MB dossier", base)
    with open(big, "a", encoding="utf-8") as handle:
        handle.write(("# " + "x" * 1000 + "\n") * 50_000)
    cases["a 50 MB dossier"] = (run(big), "yaml_file_bytes")
    cases["an alias bomb in a plugin section"] = (
        run(dossier("bomb", base.replace("model:\n", "\n".join(BOMB_LINES) + "\n", 1).replace(
            "  backend: quadratic\n", "", 1))), "yaml_nodes")
    points = 10**6
    curve = base.replace("  engine:\n", "  engine:\n    full_load:\n      speed_rpm: [" + ", ".join(
        str(800 + k) for k in range(points)) + "]\n      torque_Nm: [" + ", ".join(["200"] * points) + "]\n", 1)
    curve = curve.replace("    full_load:\n      speed_rpm:", "    full_load_given:\n      speed_rpm:", 2).replace(
        "    full_load_given:\n", "    full_load:\n", 1)  # the inline curve replaces the plugin's
    cases["an inline full-load curve of 10⁶ points"] = (run(dossier("curve", curve)), "yaml_file_bytes")
    deep = dossier("deep", base + "remarks_deep: " + "[" * 5000 + "]" * 5000 + "\n")
    cases["nesting 5000 deep"] = (run(deep), "nesting")
    cases["a 1 MB schedule name"] = (run(dossier("long name", _set(inline, "schedules[1].name", "A" * 1_000_000))),
                                     "text_chars")
    cases["5 000 schedules"] = (run(dossier("schedules", _set(inline, "schedules", [
        {"name": f"S{i}", "strategy": "r83"} for i in range(5000)]))), "the number of schedules")
    cases["300 cycles"] = (run(dossier("cycles", _set(inline, "cycles", [
        {"name": "nedc_automatic", "label": f"c{i}"} for i in range(300)]))), "the number of cycles")
    cases["grid step_rpm 1e-9"] = (run(dossier("step", _set(inline, "search[0].step_rpm", 1e-9))), "grid_schedules")
    cases["fine_step_kmh 1e-6"] = (run(dossier("fine", _set(inline, "search[0].fine_step_kmh", 1e-6))),
                                   "grid_thresholds")
    trip_dossier = _set(inline, "cycles", inline["cycles"] + [{"name": "csv", "file": "trip.csv", "baseline": "STD"}])
    path = dossier("10⁷-row trip", trip_dossier)
    (Path(path).parent / "trip.csv").write_bytes(b"time_s,speed_kmh\n" + b"0,0\n" * 10**7)
    cases["a 10⁷-row trip"] = (run(path), "data_file_lines")
    recording = _set(inline, "model", {"backend": "ramp_calibration", "recordings": ["dyno/*.csv"]})
    path = dossier("10⁷-row recording", recording)
    (Path(path).parent / "dyno").mkdir()
    with open(Path(path).parent / "dyno" / "ramp.csv", "wb") as handle:  # 10⁷ rows of 13 bytes, as its size
        handle.write(b"time_s,gear,speed_kmh,force_N,fuel_g_s\n")
        handle.truncate(13 * 10**7)
    cases["a 10⁷-row recording"] = (run(path), "data_file_bytes")
    return cases


def test_dossiers_that_would_exhaust_memory_or_hang_are_refused_within_the_memory_bound(
        tmp_path, inline_dossier, authority_pki):
    cases = _heavy_corpus(tmp_path, inline_dossier, authority_pki)
    results, peak_mb = run_isolated([command for command, _ in cases.values()], tmp_path)
    for (name, (command, expected)), result in zip(cases.items(), results):
        assert result["code"] == 2, (name, result["err"][-2000:])
        message = _single_error(result["err"])
        assert expected in message, (name, message)
        assert len(message) < 1500, (name, message[:200])
        assert not (Path(command[0]).parent / "OUT").exists(), name
    assert peak_mb < PEAK_RSS_BOUND_MB, f"peak RSS {peak_mb:.0f} MB"


def test_a_file_name_the_signed_report_cannot_embed_is_refused_before_computing(example_copy, capsys):
    shutil.copy(TRIP, example_copy.parent / "x<y>.csv")
    message = _validate_bad(_with_trip(example_copy, "x<y>.csv"), capsys)
    assert "cycles[0].file" in message and "cannot be embedded" in message


def test_allowed_folders_from_the_settings_file_resolve_against_it(nested_example, capsys):
    shared = nested_example.parent.parent / "shared-trips"
    shared.mkdir()
    shutil.copy(TRIP, shared / "trip.csv")
    settings = nested_example.parent.parent / "authority.yaml"
    settings.write_text("format: gsi-assess-authority-settings\nformat_version: 1\nallowed_dirs: [shared-trips]\n")
    path = _with_trip(nested_example, str(shared / "trip.csv"))
    assert main(["validate", str(path), "--settings", str(settings)]) == 0


# ------------------------------------------------------------------ fleet files
def _fleet(folder: Path, dossier: str, extra: str = "") -> Path:
    path = folder / "fleet.yaml"
    path.write_text(f"format: gsi-assess-fleet\nformat_version: 1\n{extra}dossiers:\n"
                    f"  - {{dossier: '{dossier}', registrations: 10}}\n", encoding="utf-8")
    return path


def test_a_fleet_file_names_dossiers_only_inside_its_folder(nested_example):
    from gsi_assess.errors import UserError
    from gsi_assess.fleet.fleetfile import load_fleet_file

    outside = nested_example.parent.parent / "elsewhere.yaml"
    shutil.copy(nested_example, outside)
    with pytest.raises(UserError) as caught:
        load_fleet_file(_fleet(nested_example.parent, "../elsewhere.yaml"))
    assert caught.value.field == "dossiers[0].dossier" and "outside" in caught.value.message
    assert str(outside) in caught.value.message
    fleet, _, refused = load_fleet_file(_fleet(nested_example.parent, "dossier.yaml"))
    assert fleet.dossiers[0].dossier == "dossier.yaml" and refused == {}


def test_a_fleet_file_is_as_strict_as_a_dossier(nested_example):
    from gsi_assess.errors import UserError
    from gsi_assess.fleet.fleetfile import load_fleet_file

    path = _fleet(nested_example.parent, "dossier.yaml")
    path.write_text(path.read_text().replace("format_version: 1", "format_version: true"))
    with pytest.raises(UserError) as caught:
        load_fleet_file(path)
    assert caught.value.field == "format_version"
    path = _fleet(nested_example.parent, "dossier.yaml", "target_g_co2_km: .nan\n")
    with pytest.raises(UserError) as caught:
        load_fleet_file(path)
    assert caught.value.field == "target_g_co2_km"


def test_two_allowed_files_of_one_name_are_both_embedded_under_distinct_names(tmp_path, monkeypatch):
    # Once both went in as external/trip.csv and the second was silently missing from the report.
    from types import SimpleNamespace

    import gsi_assess.report.pdf_report as pdf_report
    from gsi_assess.contract import InputSource

    monkeypatch.setattr(pdf_report, "results_json", lambda result: "{}")
    dossier = tmp_path / "dossier" / "dossier.yaml"
    dossier.parent.mkdir()
    dossier.write_text("format: gsi-assess-dossier\n")
    trips = []
    for folder in ("lab-a", "lab-b"):
        (tmp_path / folder).mkdir()
        trips.append(tmp_path / folder / "trip.csv")
        trips[-1].write_text(f"time_s,speed_kmh\n0,0\n# {folder}\n")
    report = SimpleNamespace(dossier=SimpleNamespace(path=dossier, base_dir=dossier.parent), result=None,
                             inputs=[InputSource(f"cycles[{i}].file", str(p), p) for i, p in enumerate(trips)],
                             error=lambda message, **where: AssertionError(message))
    names = {name: data for name, data, _ in pdf_report.attachments_for(report)}
    external = sorted(n for n in names if n.startswith("external/"))
    assert len(external) == 2 and all(n.endswith("/trip.csv") for n in external)
    assert {names[n] for n in external} == {p.read_bytes() for p in trips}
    assert not any(str(tmp_path) in n for n in names)  # where the authority keeps its files is not published
