"""Recorded trips as cycles (issue 7): reading, validation, repairs, resampling."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gsi_assess.errors import UserError
from gsi_assess.trips import DEFAULT_HZ, load_trip

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "trips"
TRIP_1HZ = EXAMPLES / "trip_1hz.csv"
TRIP_10HZ = EXAMPLES / "trip_10hz.csv"


def _example(path: Path) -> np.ndarray:
    """(time, speed, grade) rows of an example file."""
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    return np.array([[float(x) for x in line.split(",")] for line in lines[1:]])


BASE = _example(TRIP_1HZ)
"""The 1-Hz example: 1023 rows (time, speed, grade), t = 0 ... 1022 s."""


def _write(tmp_path, rows, header="time_s,speed_kmh", name="trip.csv") -> Path:
    """A trip file: three comment lines, the header on line 4, row k on line k + 5."""
    path = tmp_path / name
    path.write_text("# test trip\n# made from examples/trips/trip_1hz.csv\n#\n" + header + "\n"
                    + "\n".join(rows) + "\n", encoding="utf-8")
    return path


def _rows(time=None, speed=None) -> list[str]:
    time = BASE[:, 0] if time is None else time
    speed = BASE[:, 1] if speed is None else speed
    return [f"{t:g},{v:.2f}" for t, v in zip(time, speed)]


# ---- the examples --------------------------------------------------------------------------
def test_examples_load_cleanly_at_the_default_rate():
    for path in (TRIP_1HZ, TRIP_10HZ):
        cycle, repairs = load_trip(path, grade_column="grade_pct")
        assert repairs == []
        assert cycle.hz == DEFAULT_HZ == 10
        assert cycle.duration_s == 1022 and len(cycle.time_s) == 10221
        assert cycle.name == "trip"
        assert [(p.name, p.kind, p.start_s, p.end_s) for p in cycle.phases] == [("trip", "mixed", 0, 1022)]
        assert cycle.grade_pct is not None and len(cycle.grade_pct) == len(cycle.time_s)


def test_1hz_and_10hz_recordings_give_the_same_trace_within_interpolation_tolerance():
    one, _ = load_trip(TRIP_1HZ, hz=10, grade_column="grade_pct")
    ten, _ = load_trip(TRIP_10HZ, hz=10, grade_column="grade_pct")
    assert np.array_equal(one.time_s, ten.time_s)
    diff_kmh = np.abs(one.speed_kmh - ten.speed_kmh)
    assert diff_kmh.max() < 0.5                          # measured 0.32 km/h
    assert np.sqrt(np.mean(diff_kmh ** 2)) < 0.05        # measured 0.016 km/h
    assert one.distance_m == pytest.approx(ten.distance_m, rel=1e-4)
    assert np.abs(one.grade_pct - ten.grade_pct).max() < 0.05


def test_samples_already_at_the_target_rate_are_kept_exactly():
    ten, _ = load_trip(TRIP_10HZ, grade_column="grade_pct")
    assert np.max(np.abs(ten.speed_kmh - _example(TRIP_10HZ)[:, 1])) < 1e-9


def test_resampled_trace_passes_through_every_recorded_sample():
    for interpolation in ("pchip", "linear"):
        cycle, _ = load_trip(TRIP_1HZ, interpolation=interpolation)
        assert np.max(np.abs(cycle.speed_kmh[::10] - BASE[:, 1])) < 1e-9
        assert cycle.speed_m_s.min() >= 0


def test_grade_is_taken_at_the_middle_of_each_interval(tmp_path):
    path = _write(tmp_path, ["0,0,0", "1,10,1", "2,20,2", "3,20,4"], header="time_s,speed_kmh,grade_pct")
    cycle, _ = load_trip(path, hz=2, grade_column="grade_pct")
    assert cycle.grade_pct.tolist() == pytest.approx([0.25, 0.75, 1.25, 1.75, 2.5, 3.5, 4.0])


def test_other_rates_and_time_offsets(tmp_path):
    time = BASE[:, 0] + 1000.25
    path = _write(tmp_path, _rows(time=time))
    cycle, repairs = load_trip(path, hz=1)
    assert repairs == []
    assert cycle.hz == 1 and cycle.time_s[0] == 0 and cycle.duration_s == 1022
    assert any("time shifted by -1000.25 s" in note for note in cycle.metadata["trip"]["notes"])


def test_a_final_fraction_of_a_sample_is_dropped_and_noted(tmp_path):
    path = _write(tmp_path, ["0,0", "1,5", "2,9", "2.55,10"])
    cycle, repairs = load_trip(path, hz=10, check_unit=False)
    assert repairs == [] and cycle.duration_s == pytest.approx(2.5)
    assert any("last 0.05 s dropped" in note for note in cycle.metadata["trip"]["notes"])


def test_50hz_logger_with_1kmh_resolution_is_not_mistaken_for_impossible_accelerations(tmp_path):
    time = np.arange(0, 1022, 0.02)
    speed = np.round(np.interp(time, BASE[:, 0], BASE[:, 1]))
    path = _write(tmp_path, [f"{t:.2f},{v:.0f}" for t, v in zip(time, speed)])
    cycle, repairs = load_trip(path)
    assert repairs == []
    assert cycle.distance_m == pytest.approx(load_trip(TRIP_1HZ)[0].distance_m, rel=2e-3)


def test_units_are_converted(tmp_path):
    ref, _ = load_trip(TRIP_1HZ)
    for unit, factor, column in (("m/s", 3.6, "speed_m_s"), ("mph", 1.609344, "speed_mph"), ("m/s", 3.6, "speed")):
        path = _write(tmp_path, [f"{t:g},{v / factor:.6f}" for t, v in BASE[:, :2]], header=f"time_s,{column}")
        cycle, repairs = load_trip(path, speed_unit=unit)
        assert repairs == []
        assert np.max(np.abs(cycle.speed_kmh - ref.speed_kmh)) < 1e-4
        assert cycle.metadata["trip"]["speed_unit"] == unit


def test_columns_can_be_named_and_others_are_recorded_as_ignored(tmp_path):
    path = _write(tmp_path, [f"{t:g};x;{v:.2f}" for t, v in BASE[:, :2]], header="t [s];note;v")
    cycle, _ = load_trip(path, time_column="t [s]", speed_column="v")
    assert cycle.metadata["trip"]["ignored_columns"] == ["note"]
    assert cycle.metadata["trip"]["columns"]["speed"] == "v"


def test_comments_bom_and_trailing_empty_cells_are_accepted(tmp_path):
    path = tmp_path / "trip.csv"
    path.write_text("\ufeff# exported by a logger\ntime_s,speed_kmh,\n" + "\n".join(r + "," for r in _rows()) + "\n",
                    encoding="utf-8")
    cycle, repairs = load_trip(path)
    assert repairs == [] and cycle.duration_s == 1022


def test_phase_column_makes_phases(tmp_path):
    def label(t):
        return "urban" if t < 300 or t >= 700 else "Rural road"
    rows = [f"{t:g},{v:.2f},{label(t)}" for t, v in BASE[:, :2]]
    cycle, _ = load_trip(_write(tmp_path, rows, header="time_s,speed_kmh,phase"))
    assert [(p.name, p.label, p.kind, p.start_s, p.end_s) for p in cycle.phases] == [
        ("urban", "urban", "urban", 0, 300), ("rural_road", "Rural road", "mixed", 300, 700),
        ("urban_2", "urban", "urban", 700, 1022)]
    counts = np.bincount(cycle.interval_phase_index(), minlength=3)
    assert counts.tolist() == [3000, 4000, 3220]


def test_provenance_names_file_hash_and_repairs(tmp_path):
    cycle, _ = load_trip(TRIP_1HZ)
    assert "trip_1hz.csv" in cycle.provenance and "0 repair(s)" in cycle.provenance
    assert len(cycle.metadata["trip"]["sha256"]) == 64


# ---- faults: each gives a clear error or a reported repair -----------------------------------
def _edit(rows: list[str], index: int, text: str | None) -> list[str]:
    rows = list(rows)
    if text is None:
        del rows[index]
    else:
        rows[index] = text
    return rows


REPAIRS = {
    # fault: (rows, text the repair report must contain, line it names)
    "duplicated row": (_rows()[:100] + [_rows()[99]] + _rows()[100:],
                       "1 duplicated row(s) dropped (line 105)", 105),
    "short gap": (_rows()[:200] + _rows()[203:], "1 gap(s) in the recording bridged by pchip interpolation "
                                                 "(4 s after line 204", 205),
    "missing speeds": (_edit(_edit(_rows(), 300, "300,"), 301, "301,NaN"),
                       "speed missing (empty or NaN) on 2 row(s) (lines 305-306): rows dropped", 305),
    "speed missing at the end": (_rows()[:-1] + ["1022,"], "1 row(s) without speed at the start or end dropped "
                                                           "(line 1027)", 1027),
    "tiny negative speeds": (_edit(_edit(_rows(), 5, "5,-0.3"), 6, "6,-0.2"),
                             "2 small negative speed(s) down to -0.30 km/h set to 0 (lines 10-11", 10),
    "speed spike": (_edit(_rows(), 400, f"400,{BASE[400, 1] + 40:.2f}"), "1 speed spike(s) removed (line 405)", 405),
}


@pytest.mark.parametrize("fault", list(REPAIRS))
def test_fault_is_repaired_and_reported(fault, tmp_path):
    rows, text, line = REPAIRS[fault]
    path = _write(tmp_path, rows)
    cycle, repairs = load_trip(path)
    assert len(repairs) == 1 and text in repairs[0], repairs
    assert repairs[0].startswith("trip.csv: ")
    assert cycle.metadata["trip"]["repairs"] == repairs
    assert "1 repair(s)" in cycle.provenance
    with pytest.raises(UserError) as err:
        load_trip(path, repairs="strict")
    assert "repairs='strict' refuses it" in err.value.message and text in err.value.message
    assert err.value.line == line and err.value.file == str(path)


def test_repairs_change_only_what_they_report(tmp_path):
    clean, _ = load_trip(TRIP_1HZ, interpolation="linear")
    spiked, repairs = load_trip(_write(tmp_path, REPAIRS["speed spike"][0]), interpolation="linear")
    changed = np.flatnonzero(np.abs(spiked.speed_kmh - clean.speed_kmh) > 0.01)
    assert changed.min() > 3990 and changed.max() < 4010     # only around t = 400 s


def test_despiked_value_is_interpolated_between_its_neighbours(tmp_path):
    cycle, _ = load_trip(_write(tmp_path, REPAIRS["speed spike"][0]), hz=1)
    assert cycle.speed_kmh[400] == pytest.approx(0.5 * (BASE[399, 1] + BASE[401, 1]), abs=1e-6)


ERRORS = {
    # fault: (rows, header, load_trip keywords, message fragment, line, field, hint fragment)
    "conflicting duplicate": (_edit(_rows(), 100, f"99,{BASE[99, 1] + 1:.2f}"), None, {},
                              "time 99 s appears twice (lines 104 and 105) with different values", 105, "time_s",
                              "remove one of the two rows"),
    "time backwards": (_rows()[:100] + [_rows()[101], _rows()[100]] + _rows()[102:], None, {},
                       "time goes backwards: t = 100 s follows t = 101 s", 106, "time_s", "sort the rows by time"),
    "long gap": (_rows()[:200] + _rows()[210:], None, {}, "gap of 11 s in the recording", 205, "time_s",
                 "split the trip at the gap"),
    "long hole in speed": (_rows()[:200] + [f"{t},nan" for t in range(200, 210)] + _rows()[210:], None, {},
                           "speed missing for 11 s (lines 205-214)", 205, "speed_kmh", "split the trip"),
    "large negative speed": (_edit(_rows(), 5, "5,-5"), None, {}, "negative speed -5 km/h", 10, "speed_kmh",
                             "speeds must be magnitudes"),
    "speed in m/s declared km/h": (_rows(speed=BASE[:, 1] / 3.6), None, {}, "the speeds do not look like km/h",
                                   None, "speed_kmh", "pass speed_unit='m/s'"),
    "speed in km/h declared m/s": (_rows(), "time_s,speed", {"speed_unit": "m/s"},
                                   "the speeds do not look like m/s", None, "speed", "speed_unit='km/h'"),
    "column named for another unit": (_rows(), "time_s,speed_mph", {"speed_column": "speed_mph"},
                                      "column 'speed_mph' is named for mph but speed_unit is 'km/h'", 4,
                                      "speed_mph", "pass speed_unit='mph'"),
    "only a column for another unit": (_rows(), "time_s,speed_m_s", {}, "no speed column", 4, None,
                                       "pass speed_unit='m/s'"),
    "impossible acceleration": (_rows(speed=np.where(BASE[:, 0] >= 500, BASE[:, 1] + 30, BASE[:, 1])), None, {},
                                "acceleration of +8.3 m/s² between t = 499 s (line 504) and t = 500 s",
                                504, "speed_kmh", "check the speed unit"),
    "missing time column": (_rows(), "t,speed_kmh", {}, "no time column 'time_s'", 4, "time_s",
                            "columns found: 't', 'speed_kmh'"),
    "missing speed column": (_rows(), "time_s,v", {}, "no speed column (looked for speed_kmh and speed)", 4, None,
                             "speed_column="),
    "missing grade column": (_rows(), None, {"grade_column": "grade_pct"}, "no grade column 'grade_pct'", 4,
                             "grade_pct", "grade_column="),
    "non-numeric cell": (_edit(_rows(), 50, "50,fast"), None, {}, "'fast' is not a number", 55, "speed_kmh",
                         "plain number"),
    "decimal comma": ([r.replace(",", ";").replace(".", ",") for r in _rows()], "time_s;speed_kmh", {},
                      "'0,00' is not a number", 5, "speed_kmh", "use '.' as the decimal separator"),
    "infinite speed": (_edit(_rows(), 50, "50,inf"), None, {}, "'inf' is not a finite number", 55, "speed_kmh", None),
    "missing time": (_edit(_rows(), 50, ",12"), None, {}, "value is missing", 55, "time_s", "every row needs a time"),
    "NaN time": (_edit(_rows(), 50, "nan,12"), None, {}, "value is missing", 55, "time_s", None),
    "short row": (_edit(_rows(), 50, "50"), None, {}, "row has 1 cells, the header has 2", 55, None, None),
    "time in milliseconds": ([f"{t * 1000:g},{v:.2f}" for t, v in BASE[:, :2]], None, {},
                             "samples are 1000 s apart", None, "time_s", "milliseconds"),
    "standing still": (_rows(speed=0 * BASE[:, 1]), None, {}, "the vehicle never moves", None, "speed_kmh", None),
    "grade not in percent": ([f"{t:g},{v:.2f},{g * 20:.2f}" for t, v, g in BASE], "time_s,speed_kmh,grade_pct",
                             {"grade_column": "grade_pct"}, "is steeper than ±30 %", None, "grade_pct",
                             "grade must be in percent"),
    "empty phase": ([r + ("," if k == 7 else ",a") for k, r in enumerate(_rows())], "time_s,speed_kmh,phase", {},
                    "phase is empty", 12, "phase", None),
    "one sample": (_rows()[:1], None, {}, "fewer than two samples", None, None, None),
}


@pytest.mark.parametrize("fault", list(ERRORS))
def test_fault_is_refused_with_a_clear_error(fault, tmp_path):
    rows, header, kwargs, message, line, field, hint = ERRORS[fault]
    path = _write(tmp_path, rows, header=header or "time_s,speed_kmh")
    for mode in ("report", "strict"):
        with pytest.raises(UserError) as err:
            load_trip(path, repairs=mode, **kwargs)
        e = err.value
        assert message in e.message, e.message
        assert e.file == str(path)
        if line is not None:
            assert e.line == line
        assert e.field == field
        if hint is not None:
            assert hint in (e.hint or ""), e.hint


def test_a_real_slow_trip_can_skip_the_unit_check(tmp_path):
    path = _write(tmp_path, _rows(speed=BASE[:, 1] / 3.6))
    cycle, repairs = load_trip(path, check_unit=False)
    assert repairs == [] and cycle.speed_kmh.max() < 25


def test_missing_file_and_bad_arguments():
    with pytest.raises(UserError, match="trip file not found"):
        load_trip(EXAMPLES / "no_such_trip.csv")
    for kwargs, field in (({"repairs": "fix"}, "repairs"), ({"speed_unit": "knots"}, "speed_unit"),
                          ({"hz": 0}, "hz"), ({"hz": 500}, "hz"), ({"interpolation": "cubic"}, "interpolation"),
                          ({"max_gap_s": 0}, "max_gap_s"), ({"max_accel_m_s2": -1}, "max_accel_m_s2"),
                          ({"negative_tolerance_kmh": -1}, "negative_tolerance_kmh")):
        with pytest.raises(UserError) as err:
            load_trip(TRIP_1HZ, **kwargs)
        assert err.value.field == field


def test_empty_file_is_refused(tmp_path):
    path = tmp_path / "empty.csv"
    path.write_text("# nothing\n")
    with pytest.raises(UserError, match="no header and no data"):
        load_trip(path)


def test_limits_are_adjustable(tmp_path):
    rows = _rows()[:200] + _rows()[210:]
    cycle, repairs = load_trip(_write(tmp_path, rows), max_gap_s=15)
    assert "1 gap(s)" in repairs[0] and cycle.duration_s == 1022
    stepped = _rows(speed=np.where(BASE[:, 0] >= 500, BASE[:, 1] + 30, BASE[:, 1]))
    assert load_trip(_write(tmp_path, stepped, name="s.csv"), max_accel_m_s2=9)[1] == []
