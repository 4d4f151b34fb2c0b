"""The NEDC traces built from the R83 Annex 4a operation tables."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest

from gsi_assess.cli import main
from gsi_assess.cycle import Clutch
from gsi_assess.nedc import nedc_automatic, nedc_manual


def _read_reference(path):
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return rows


def _cli_csv(capsys, *args):
    assert main(["cycle", *args, "--csv"]) == 0
    return list(csv.DictReader(io.StringIO(capsys.readouterr().out)))


@pytest.mark.parametrize("name", ["nedc_manual", "nedc_automatic"])
def test_cli_trace_matches_reference_within_0_01_kmh(name, reference_cycles, capsys):
    # Reference: tests/data/cycles/<name>.csv (JRC V_nedc.txt, SOURCES.md there); tolerance 0.01 km/h.
    ours = _cli_csv(capsys, name)
    ref = _read_reference(reference_cycles / f"{name}.csv")
    assert [float(r["time_s"]) for r in ours] == [float(r["time_s"]) for r in ref]
    diff = max(abs(float(a["speed_kmh"]) - float(b["speed_kmh"])) for a, b in zip(ours, ref))
    assert diff < 0.01


def test_cli_manual_gears_equal_reference(reference_cycles, capsys):
    ours = _cli_csv(capsys, "nedc_manual")
    ref = _read_reference(reference_cycles / "nedc_manual.csv")
    assert [int(r["gear"]) for r in ours] == [int(r["gear"]) for r in ref]


def test_automatic_trace_prescribes_no_gears(capsys):
    rows = _cli_csv(capsys, "nedc_automatic")
    assert list(rows[0]) == ["time_s", "speed_kmh"]


def test_published_duration_and_part_distances():
    # R83 / TransportPolicy: 1180 s; Part 1 780 s, 4.052 km; Part 2 400 s, 6.955 km. The integrated
    # trace gives 4.0583 km for Part 1 (R83's own rounding, drive-cycles.md), so 0.01 km tolerance.
    cycle = nedc_manual()
    part1, part2 = cycle.phases
    assert cycle.duration_s == 1180
    assert (part1.start_s, part1.end_s, part2.end_s) == (0, 780, 1180)
    assert cycle.phase_distance_m(part1) / 1000 == pytest.approx(4.05, abs=0.01)
    assert cycle.phase_distance_m(part2) / 1000 == pytest.approx(6.955, abs=0.001)


def test_manual_gear_breakdown_per_elementary_cycle_matches_r83():
    # R83 "breakdown by use of gears" per ECE: 1st 24 s, 2nd 53 s, 3rd 41 s, the rest 77 s.
    gear = nedc_manual().gear[:195]
    assert [int((gear == g).sum()) for g in range(4)] == [77, 24, 53, 41]


def test_manual_clutch_states_match_r83_phase_breakdown():
    # R83 per ECE: idling 60 s, decelerations with clutch disengaged 9 s, gear changing 8 s.
    clutch = nedc_manual().clutch[:195]
    speed = nedc_manual().speed_kmh[:196]
    idle = (clutch != Clutch.DRIVE) & (speed[:-1] == 0) & (speed[1:] == 0)
    assert int(idle.sum()) == 60
    assert int(((clutch == Clutch.DISENGAGED) & ~idle).sum()) == 9
    assert int((clutch == Clutch.SHIFTING).sum()) == 8


def test_nedc_has_thirteen_microtrips():
    # Study footnote to Figure 5: three microtrips per ECE, 13 in the NEDC.
    assert len(nedc_automatic().microtrips()) == 13


def test_automatic_differs_from_manual_only_in_multi_operation_accelerations():
    # drive-cycles.md section 3: changed samples per ECE 50–60 s and 118–142 s; EUDC 801–840 s.
    m, a = nedc_manual().speed_kmh, nedc_automatic().speed_kmh
    changed = set(np.flatnonzero(np.abs(m - a) > 1e-9).tolist())
    expected = set()
    for k in range(4):
        expected |= set(range(195 * k + 50, 195 * k + 61)) | set(range(195 * k + 118, 195 * k + 143))
    expected |= set(range(801, 841))
    assert changed <= expected and len(changed) > 0.8 * len(expected)


def test_automatic_distance_matches_reference_figure():
    # SOURCES.md: automatic trace 10.9217 km (trapezoidal).
    assert nedc_automatic().distance_m / 1000 == pytest.approx(10.9217, abs=1e-4)


def test_resampling_to_10_hz_keeps_the_trace_and_distance():
    cycle = nedc_automatic()
    fine = cycle.resample(10)
    assert len(fine.time_s) == 11801
    assert fine.distance_m == pytest.approx(cycle.distance_m, rel=1e-12)
    assert np.allclose(fine.speed_m_s[::10], cycle.speed_m_s)


def test_resampling_holds_gears_forward():
    fine = nedc_manual().resample(10)
    assert np.array_equal(fine.gear[::10], nedc_manual().gear)
    assert np.array_equal(fine.gear[5::10], nedc_manual().gear[:-1])


def test_cycle_list_names_both_nedc_traces(capsys):
    assert main(["cycle", "--list"]) == 0
    out = capsys.readouterr().out
    assert "nedc_manual" in out and "nedc_automatic" in out


def test_cycle_csv_at_10_hz_has_tenth_second_times(capsys):
    rows = _cli_csv(capsys, "nedc_automatic", "--hz", "10")
    assert len(rows) == 11801 and rows[1]["time_s"] == "0.1"


def test_unknown_cycle_name_lists_installed_ones(capsys):
    assert main(["cycle", "nedc_typo", "--csv"]) == 2
    err = capsys.readouterr().err
    assert "unknown cycle 'nedc_typo'" in err and "nedc_automatic" in err
