"""Reading pedal-ramp recordings: the format of gsi_assess/calibration/FORMAT.md and its error messages.

Every fault a user can make in a recording must stop the calibration with a UserError that names
the file, and the line and/or column at fault (issue 3, "What must be shown").
"""

from __future__ import annotations

import numpy as np
import pytest

from gsi_assess.calibration import dyno
from gsi_assess.calibration.recording import (
    STANDARD_MOLAR_VOLUME_M3_MOL,
    check_against_vehicle,
    fuel_from_co2,
    read_recording,
)
from gsi_assess.errors import UserError


@pytest.fixture(scope="module")
def berlingo(registry):
    from gsi_assess.dossier import VehicleSection

    spec = registry.get("vehicle", "berlingo")
    return VehicleSection.model_validate(spec.load()["vehicle"]).to_vehicle(), spec.truth_engine()


@pytest.fixture(scope="module")
def good_lines(berlingo, tmp_path_factory):
    """A generated CO2-tracer recording (gear 3, 50 km/h) as a list of lines, and the header's index."""
    vehicle, engine = berlingo
    path = tmp_path_factory.mktemp("rec") / "good.csv"
    dyno.simulate_test(engine, vehicle, 3, 50.0, seed=7).write_csv(path, ["test recording"])
    lines = path.read_text(encoding="utf-8").splitlines()
    header = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    return lines, header


@pytest.fixture(scope="module")
def fuel_lines(berlingo, tmp_path_factory):
    """The same test with a fuel-flow signal (fuel_g_s column) instead of CO2."""
    vehicle, engine = berlingo
    path = tmp_path_factory.mktemp("rec") / "fuel.csv"
    settings = dyno.DynoSettings(fuel_signal="fuel")
    dyno.simulate_test(engine, vehicle, 3, 50.0, settings, seed=7).write_csv(path)
    lines = path.read_text(encoding="utf-8").splitlines()
    header = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    return lines, header


def _write(tmp_path, lines, name="bad.csv"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _set_column(lines, header, column, fn):
    """Lines with ``fn(value)`` applied to one column of every data row."""
    names = lines[header].split(",")
    j = names.index(column)
    out = lines[:header + 1]
    for line in lines[header + 1:]:
        cells = line.split(",")
        cells[j] = fn(cells[j])
        out.append(",".join(cells))
    return out


def _set_cell(lines, header, row, column, value):
    """Lines with data row ``row`` (0-based) of ``column`` replaced; returns (lines, 1-based file line)."""
    out = list(lines)
    j = lines[header].split(",").index(column)
    cells = out[header + 1 + row].split(",")
    cells[j] = value
    out[header + 1 + row] = ",".join(cells)
    return out, header + 2 + row


def test_good_recording_reads_in_si_units(good_lines, tmp_path):
    lines, header = good_lines
    rec = read_recording(_write(tmp_path, lines, "good.csv"))
    (test,) = rec.tests
    # Header lines '# gear: 3' and '# speed_setpoint_kmh: 50' (written by the generator).
    assert test.gear == 3
    assert test.setpoint_m_s == pytest.approx(50 / 3.6, rel=1e-12)
    # 270 s at 10 Hz (the study's 2-min ramps, hold and settling), every row read.
    assert test.samples == 2700
    assert test.line[0] == header + 2  # first data row is the line after the header (1-based)
    assert test.pedal_frac.max() == pytest.approx(1.0)
    assert "carbon balance" in test.fuel_source


def test_carbon_balance_formula():
    # Hand computation: 10 % CO2 in 0.05 m³/s at 0 °C, 101.325 kPa -> 0.005 m³/s CO2 = 0.22308 mol/s
    # -> 2.6794 g/s of carbon -> / 0.866 = 3.0940 g/s of diesel.
    moles = 0.10 * 0.05 / 22.414e-3
    expected = moles * 12.0107 / 0.866 / 1000.0
    assert STANDARD_MOLAR_VOLUME_M3_MOL == 22.414e-3
    assert fuel_from_co2(10.0, 0.05, 0.866) == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(3.0940e-3, rel=1e-4)


def test_fuel_from_co2_matches_the_generators_fuel(berlingo, good_lines, tmp_path):
    # The generator writes CO2 from the engine's fuel flow; reading it back by carbon balance must give
    # that fuel flow where the signal is steady (the hold at 100 % pedal), within the rounding of the
    # CSV (CO2 to 0.001 %, flow to 0.01 l/s) and the noise (CO2 0.01 %, flow 1 %): 2 %.
    vehicle, engine = berlingo
    lines, _ = good_lines
    test = read_recording(_write(tmp_path, lines)).tests[0]
    sim = dyno.simulate_test(engine, vehicle, 3, 50.0, seed=7)
    hold = (sim.time_s > 136) & (sim.time_s < 140)
    assert np.mean(test.fuel_kg_s[hold]) * 1000 == pytest.approx(np.mean(sim.truth_fuel_g_s[hold]), rel=0.02)


# ----------------------------------------------------------------------------- faults
# Each case: how to break the CO2 recording, then the field (column) the error must name, a fragment
# of the message, and whether it must name a line.
def _drop_column(column):
    def apply(lines, header):
        names = lines[header].split(",")
        j = names.index(column)
        return lines[:header] + [",".join(c for k, c in enumerate(line.split(",")) if k != j)
                                 for line in lines[header:]], header + 1
    return apply


def _rename(old, new):
    def apply(lines, header):
        out = list(lines)
        out[header] = out[header].replace(old, new)
        return out, header + 1
    return apply


def _cell(row, column, value):
    def apply(lines, header):
        return _set_cell(lines, header, row, column, value)
    return apply


def _scale(column, factor, fmt="{:.6g}"):
    def apply(lines, header):
        return _set_column(lines, header, column, lambda v: fmt.format(float(v) * factor)), None
    return apply


def _time_backwards(lines, header):
    # Data row 500 gets the time of row 498: time runs backwards there.
    out = list(lines)
    prev = out[header + 1 + 498].split(",")[0]
    cells = out[header + 1 + 500].split(",")
    cells[0] = prev
    out[header + 1 + 500] = ",".join(cells)
    return out, header + 2 + 500


def _gap(lines, header):
    # Rows 1000-1049 (5 s at 10 Hz) removed: the row after the gap is data row 1050.
    out = lines[:header + 1 + 1000] + lines[header + 1 + 1050:]
    return out, header + 2 + 1000


def _short_row(lines, header):
    out = list(lines)
    out[header + 1 + 30] = ",".join(out[header + 1 + 30].split(",")[:-1])
    return out, header + 2 + 30


def _gear_header(value):
    def apply(lines, header):
        out = [line if not line.startswith("# gear:") else f"# gear: {value}" for line in lines]
        return out, next(i for i, line in enumerate(out) if line.startswith("# gear:")) + 1
    return apply


FAULTS = {
    "missing force column": (_drop_column("force_N"), "force_N", "missing column"),
    "speed column in m/s by name": (_rename("speed_kmh", "speed_m_s"), "speed_m_s", "not in a unit"),
    "no fuel signal": (_drop_column("co2_pct"), "fuel_g_s", "no fuel signal"),
    "CO2 without exhaust flow": (_drop_column("exhaust_flow_l_s"), "co2_pct", "without the exhaust volume flow"),
    "not a number": (_cell(120, "force_N", "12,5x"), None, "cells"),  # an extra comma: wrong cell count
    "text in a cell": (_cell(120, "force_N", "abc"), "force_N", "not a number"),
    "empty cell": (_cell(121, "pedal_pct", ""), "pedal_pct", "empty cell"),
    "NaN": (_cell(122, "co2_pct", "nan"), "co2_pct", "NaN"),
    "time backwards": (_time_backwards, "time_s", "does not increase"),
    "gap": (_gap, "time_s", "gap of 5.1 s"),
    "row too short": (_short_row, None, "row has"),
    "speed values in m/s": (_scale("speed_kmh", 1 / 3.6), "speed_kmh", "looks like m/s"),
    "pedal as fraction": (_scale("pedal_pct", 0.01), "pedal_pct", "0–1 fraction"),
    "force in kN": (_scale("force_N", 0.001), "force_N", "looks like kN"),
    "CO2 as fraction": (_scale("co2_pct", 0.01), "co2_pct", "volume fraction"),
    "exhaust flow in m3/s under the l/s name": (_scale("exhaust_flow_l_s", 0.001), "exhaust_flow_l_s",
                                                "looks like m³/s"),
    "time in milliseconds": (_scale("time_s", 1000.0, "{:.0f}"), "time_s", "milliseconds"),
    "gear not a whole number": (_gear_header("2.5"), "gear", "whole number"),
}


@pytest.mark.parametrize("fault", list(FAULTS))
def test_bad_recording_names_file_line_and_column(fault, good_lines, tmp_path):
    lines, header = good_lines
    breaker, column, fragment = FAULTS[fault]
    bad, line = breaker(lines, header)
    path = _write(tmp_path, bad)
    with pytest.raises(UserError) as info:
        read_recording(path)
    err = info.value
    assert err.file == str(path), fault
    assert fragment in err.message, (fault, err.message)
    if column is not None:
        assert err.field == column, (fault, err.field)
    if line is not None:
        assert err.line == line, (fault, err.line, line)
    assert err.line is not None or err.field is not None, fault


@pytest.mark.parametrize("fault,factor,fragment", [
    ("fuel in g/h", 3600.0, "looks like g/h"),
    ("fuel in kg/s", 0.001, "looks like kg/s"),
])
def test_fuel_column_in_wrong_unit_is_named(fault, factor, fragment, fuel_lines, tmp_path):
    lines, header = fuel_lines
    bad = _set_column(lines, header, "fuel_g_s", lambda v: f"{float(v) * factor:.6g}")
    with pytest.raises(UserError) as info:
        read_recording(_write(tmp_path, bad))
    assert info.value.field == "fuel_g_s" and fragment in info.value.message, fault
    assert info.value.line is not None


def test_gear_beyond_the_vehicle_is_named(berlingo, good_lines, tmp_path):
    vehicle, _ = berlingo
    lines, header = good_lines
    bad, _ = _gear_header("6")(lines, header)
    test = read_recording(_write(tmp_path, bad)).tests[0]
    with pytest.raises(UserError) as info:
        check_against_vehicle(test, vehicle)
    assert "vehicle has 5 gears" in info.value.message and info.value.field == "gear"
    assert info.value.line == header + 2


def test_long_file_with_gear_and_setpoint_columns_splits_into_tests(berlingo, tmp_path):
    # Two tests in one file, gear and set-point as columns, time continuing: two RampTests.
    vehicle, engine = berlingo
    a = dyno.simulate_test(engine, vehicle, 2, 30.0, seed=3)
    b = dyno.simulate_test(engine, vehicle, 4, 60.0, seed=3)
    rows = ["time_s,speed_kmh,force_N,pedal_pct,co2_pct,exhaust_flow_l_s,gear,speed_setpoint_kmh"]
    offset = 0.0
    for sim in (a, b):
        for i in range(len(sim.time_s)):
            rows.append(f"{sim.time_s[i] + offset:.1f},{sim.speed_kmh[i]:.2f},{sim.force_n[i]:.1f},"
                        f"{sim.pedal_pct[i]:.1f},{sim.co2_pct[i]:.3f},{sim.exhaust_flow_l_s[i]:.2f},"
                        f"{sim.gear},{sim.setpoint_kmh:g}")
        offset += 300.0  # a pause between the tests is not a gap: the gear and set-point change there
    rec = read_recording(_write(tmp_path, rows, "long.csv"))
    assert [(t.gear, round(t.setpoint_m_s * 3.6, 6)) for t in rec.tests] == [(2, 30.0), (4, 60.0)]
    assert rec.tests[1].line[0] == 2 + len(a.time_s)  # header on line 1
