"""The ARTEMIS CADC and WLTC cycles kept as data in cycles/.

Expected figures are written out here from the reference document ``shared/reference/drive-cycles.md`` and
tests/data/cycles/SOURCES.md, independently of the YAML files they check; the traces are
compared with the independent copies in tests/data/cycles.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

import numpy as np
import pytest

from gsi_assess.cli import main
from gsi_assess.cycle_data import PHASE_KINDS, CycleDataError, load_csv_cycle, read_cycle_metadata
from gsi_assess.resources import data_dir

MODULE = "gsi_assess.builtins.cadc_wltc_cycles"

CADC = ("cadc_urban", "cadc_rural_road", "cadc_motorway_130", "cadc_motorway_150")
WLTC = ("wltc_class1", "wltc_class2", "wltc_class3a", "wltc_class3b")
ALL = CADC + WLTC

DURATION_S = {
    # CADC: the commonly quoted durations (drive-cycles.md: unverified against a publication).
    "cadc_urban": 993, "cadc_rural_road": 1082, "cadc_motorway_130": 1068, "cadc_motorway_150": 1068,
    # WLTC: GTR 15 Annex 1 compositions of the 589 / 433 / 455 / 323 s phases.
    "wltc_class1": 1611, "wltc_class2": 1800, "wltc_class3a": 1800, "wltc_class3b": 1800,
}
CHECK_SUMS_KMH = {
    # GTR 15 sums of the 1-Hz speeds per phase, boundary samples counted in both phases.
    "wltc_class1": (11988.4, 17162.8, 11988.4, 41139.6),
    "wltc_class2": (11162.2, 17054.3, 24450.6, 28869.8, 81536.9),
    "wltc_class3a": (11140.3, 16995.7, 25646.0, 29714.9, 83496.9),
    "wltc_class3b": (11140.3, 17121.2, 25782.2, 29714.9, 83758.6),
}
DISTANCE_KM = {
    # SOURCES.md table: the independent copies' trapezoidal distances (no publication gives CADC
    # distances; WLTC per-phase values below are the same copies' figures, drive-cycles.md "ours").
    "cadc_urban": 4.8698, "cadc_rural_road": 17.2725, "cadc_motorway_130": 28.7358, "cadc_motorway_150": 29.5450,
    "wltc_class1": 11.4277, "wltc_class2": 22.6491, "wltc_class3a": 23.1936, "wltc_class3b": 23.2663,
}
WLTC_PHASE_KM = {
    "wltc_class1": (3.330, 4.767, 3.330),
    "wltc_class2": (3.101, 4.737, 6.792, 8.019),
    "wltc_class3a": (3.095, 4.721, 7.124, 8.254),
    "wltc_class3b": (3.095, 4.756, 7.162, 8.254),
}
CLASS3_PHASE_MAX_KMH = (56.5, 76.6, 97.4, 131.3)
"""Class 3 phase maxima (Wikipedia WLTP article, drive-cycles.md)."""


@pytest.fixture
def registered(monkeypatch):
    """The cycles registered for the CLI, whether or not the module is wired into BUILTIN_PLUGINS yet."""
    from gsi_assess.plugins import BUILTIN_PLUGINS, ENV_PLUGINS

    if MODULE not in BUILTIN_PLUGINS:
        monkeypatch.setenv(ENV_PLUGINS, ",".join(filter(None, (os.environ.get(ENV_PLUGINS), MODULE))))


def _read(path: Path) -> tuple[np.ndarray, np.ndarray]:
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(line for line in handle if not line.startswith("#")))
    return np.array([float(r["time_s"]) for r in rows]), np.array([float(r["speed_kmh"]) for r in rows])


def _cli_csv(capsys, *args) -> tuple[np.ndarray, np.ndarray]:
    assert main(["cycle", *args, "--csv"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert list(rows[0]) == ["time_s", "speed_kmh"]
    return np.array([float(r["time_s"]) for r in rows]), np.array([float(r["speed_kmh"]) for r in rows])


def _check_sums(cycle) -> list[float]:
    speed = cycle.speed_kmh
    sums = [float(speed[int(p.start_s):int(p.end_s) + 1].sum()) for p in cycle.phases]
    return [round(s, 1) for s in sums] + [round(float(speed.sum()), 1)]


@pytest.mark.parametrize("name", ALL)
def test_cli_trace_matches_reference_within_0_01_kmh(name, reference_cycles, registered, capsys):
    time, speed = _cli_csv(capsys, name)
    ref_time, ref_speed = _read(reference_cycles / f"{name}.csv")
    assert np.array_equal(time, ref_time)
    assert np.max(np.abs(speed - ref_speed)) < 0.01


@pytest.mark.parametrize("name", ALL)
def test_cycle_listed_and_printable_at_10_hz(name, registered, capsys):
    assert main(["cycle", "--list"]) == 0
    assert name in capsys.readouterr().out.split()
    time, speed = _cli_csv(capsys, name, "--hz", "10")
    assert len(time) == DURATION_S[name] * 10 + 1
    assert time[-1] == DURATION_S[name]


@pytest.mark.parametrize("name", ALL)
def test_published_duration_and_reference_distance(name):
    cycle = load_csv_cycle(name)
    assert cycle.hz == 1.0
    assert cycle.duration_s == DURATION_S[name]
    assert cycle.distance_m / 1000 == pytest.approx(DISTANCE_KM[name], abs=1e-4)


@pytest.mark.parametrize("name", WLTC)
def test_wltc_gtr_check_sums_per_phase(name):
    assert _check_sums(load_csv_cycle(name)) == list(CHECK_SUMS_KMH[name])


@pytest.mark.parametrize("name", WLTC)
def test_wltc_phase_boundaries_and_distances(name):
    cycle = load_csv_cycle(name)
    bounds = [0, 589, 1022, 1611] if name == "wltc_class1" else [0, 589, 1022, 1477, 1800]
    assert [p.start_s for p in cycle.phases] + [cycle.phases[-1].end_s] == bounds
    km = [cycle.phase_distance_m(p) / 1000 for p in cycle.phases]
    assert km == pytest.approx(WLTC_PHASE_KM[name], abs=0.0006)


@pytest.mark.parametrize("name", ("wltc_class3a", "wltc_class3b"))
def test_class3_phase_maxima(name):
    cycle = load_csv_cycle(name)
    maxima = [float(cycle.speed_kmh[int(p.start_s):int(p.end_s) + 1].max()) for p in cycle.phases]
    assert maxima == pytest.approx(CLASS3_PHASE_MAX_KMH, abs=1e-9)


def test_class3b_published_totals():
    # mercedes-benz.com: 1800 s, max 131.3 km/h, mean 46.5 km/h; elbilgrossisten.no: 23.25 km (rounded).
    cycle = load_csv_cycle("wltc_class3b")
    km = cycle.distance_m / 1000
    assert km == pytest.approx(23.25, abs=0.05)
    assert km / cycle.duration_s * 3600 == pytest.approx(46.5, abs=0.05)
    assert cycle.speed_kmh.max() == pytest.approx(131.3)


def test_class3b_is_the_final_version_not_the_older_high_phase():
    # The older class 3 trace (carculator's 'WLTC' column) has a High-phase sum of 25768.2.
    assert _check_sums(load_csv_cycle("wltc_class3b"))[2] == 25782.2


def test_class1_repeats_its_low_phase():
    speed = load_csv_cycle("wltc_class1").speed_kmh
    assert np.array_equal(speed[1022:1612], speed[0:590])


def test_motorway_130_equals_150_outside_its_capped_section():
    m130 = load_csv_cycle("cadc_motorway_130").speed_kmh
    m150 = load_csv_cycle("cadc_motorway_150").speed_kmh
    differs = np.flatnonzero(np.abs(m130 - m150) > 1e-9)
    assert (differs.min(), differs.max()) == (713, 891)
    assert m150.max() == pytest.approx(150.4) and m130.max() == pytest.approx(131.8)
    assert m130[713:892].max() == pytest.approx(130.2)


@pytest.mark.parametrize("name", ALL)
def test_phases_cover_the_trace(name):
    cycle = load_csv_cycle(name)
    phases = cycle.phases
    assert phases[0].start_s == 0 and phases[-1].end_s == cycle.duration_s
    assert all(a.end_s == b.start_s for a, b in zip(phases, phases[1:]))
    assert all(p.kind in PHASE_KINDS and p.label for p in phases)
    assert len({p.name for p in phases}) == len(phases)
    counts = np.bincount(cycle.interval_phase_index(), minlength=len(phases))
    assert counts.tolist() == [int(p.end_s - p.start_s) for p in phases]
    assert sum(cycle.phase_distance_m(p) for p in phases) == pytest.approx(cycle.distance_m)


def test_phase_kinds():
    # The gsi-assess convention (documented in the YAML files): Low, Medium urban; High rural; Extra High motorway.
    assert [p.kind for p in load_csv_cycle("wltc_class3b").phases] == ["urban", "urban", "rural", "motorway"]
    assert [p.kind for p in load_csv_cycle("wltc_class1").phases] == ["urban"] * 3
    assert [(p.name, p.kind) for c in CADC for p in load_csv_cycle(c).phases] == [
        ("urban", "urban"), ("rural_road", "rural"), ("motorway", "motorway"), ("motorway", "motorway")]


@pytest.mark.parametrize("name", ALL)
def test_metadata_matches_the_published_figures_here(name):
    meta = read_cycle_metadata(name)
    assert meta["published"]["duration_s"] == DURATION_S[name]
    if name in CHECK_SUMS_KMH:
        assert tuple(meta["published"]["check_sums_kmh"].values()) == CHECK_SUMS_KMH[name]
    cycle = load_csv_cycle(name)
    assert cycle.metadata["published"] == meta["published"]
    assert cycle.provenance and cycle.description


@pytest.mark.parametrize("name", ALL)
def test_csv_carries_its_provenance_note(name):
    note = load_csv_cycle(name).metadata["provenance_note"]
    if name.startswith("cadc"):
        source = ("carculator-utils 1.3.5", "carculator_utils/data/driving_cycles/car.csv", "column '", "BSD-3-Clause")
    else:
        source = ("wltp 0.1.2a0", "wltp/cycles/class", "key 'cycle'", "EUPL")
    for needle in source + ("Source:", "Licence", "Processing:", "sha256", "Check"):
        assert needle in note, needle


# ---- the loader refuses malformed data files ----------------------------------------------------
def _fixture_dir(tmp_path, yaml_text, csv_text) -> Path:
    (tmp_path / "demo.yaml").write_text(yaml_text)
    (tmp_path / "demo.csv").write_text(csv_text)
    return tmp_path


GOOD_YAML = """name: demo
data: demo.csv
description: a test cycle
provenance: made up
phases:
  - {name: a, kind: urban, start_s: 0, end_s: 2}
  - {name: b, kind: rural, start_s: 2, end_s: 4}
"""
GOOD_CSV = "# made up\ntime_s,speed_kmh\n0,0\n1,10\n2,20\n3,10\n4,0\n"


def test_loader_reads_a_well_formed_pair(tmp_path):
    cycle = load_csv_cycle("demo", directory=_fixture_dir(tmp_path, GOOD_YAML, GOOD_CSV))
    assert [p.name for p in cycle.phases] == ["a", "b"]
    assert cycle.metadata["provenance_note"] == "made up"
    assert cycle.speed_kmh.tolist() == pytest.approx([0, 10, 20, 10, 0])


@pytest.mark.parametrize("yaml_text, csv_text, message", [
    (GOOD_YAML.replace("end_s: 4", "end_s: 3"), GOOD_CSV, "the phases end at 3 s, the trace at 4 s"),
    (GOOD_YAML.replace("start_s: 2", "start_s: 1"), GOOD_CSV, "phases[1] must start at 2 s"),
    (GOOD_YAML.replace("kind: rural", "kind: suburban"), GOOD_CSV, "is not one of urban, rural"),
    (GOOD_YAML.replace("name: b", "name: a"), GOOD_CSV, "phase names must be unique"),
    (GOOD_YAML.replace("name: demo", "name: other"), GOOD_CSV, "expected 'demo'"),
    (GOOD_YAML.replace("provenance: made up\n", ""), GOOD_CSV, "missing provenance"),
    (GOOD_YAML, GOOD_CSV.replace("time_s,speed_kmh", "t,v"), "header must be time_s,speed_kmh"),
    (GOOD_YAML, GOOD_CSV.replace("3,10", "3.5,10"), "equal steps"),
    (GOOD_YAML, GOOD_CSV.replace("3,10", "3,x"), "expected two numbers"),
    (GOOD_YAML, GOOD_CSV.replace("3,10", "3,-1"), "not negative"),
])
def test_loader_refuses_malformed_data(tmp_path, yaml_text, csv_text, message):
    with pytest.raises(CycleDataError, match=message.replace("[", r"\[").replace("]", r"\]")):
        load_csv_cycle("demo", directory=_fixture_dir(tmp_path, yaml_text, csv_text))


def test_every_yaml_in_cycles_names_an_existing_csv():
    directory = data_dir("cycles")
    for meta_path in sorted(directory.glob("*.yaml")):
        meta = read_cycle_metadata(meta_path.stem)
        assert (directory / meta["data"]).is_file()
