"""Unit tests of single GTR 15 Annex 2 rules, and bad-input handling.

Rule ids (R-…) refer to ``shared/reference/gtr15-annex2-gearshift.md``. The
correction tests run one correction on given gears over a synthetic trace
(``_Calc.from_gears``); the test vectors are those of the regulation text.
"""

from __future__ import annotations

import argparse
import dataclasses
import io
import shutil
from pathlib import Path

import numpy as np
import pytest

from gsi_assess.errors import UserError
from gsi_assess.gtr15 import (
    DOWNSCALE_WINDOWS,
    Gtr15Settings,
    Gtr15Vehicle,
    apply_cycle_modifications,
    calculate_gears,
    downscaling_factor,
    load_cases,
    n95_high,
    round_half_up,
    vehicle_limits,
)
from gsi_assess.gtr15.algorithm import ACC, CONST, DEC, STOP, UNDEF, _Calc, _label_phases, available_power_curve
from gsi_assess.gtr15.cli import register_cli, run


# vehicle 1 of the reference set (RRT vehicle 1)
CURVE_N = [800, 1000, 1250, 1500, 1750, 2000, 2250, 2500, 2750, 3000, 3250, 3500, 3750, 4000, 4200, 4400,
           4600, 4800, 5000, 5200]
CURVE_P = [9.425, 19.897, 35.343, 50.265, 58.643, 67.021, 75.398, 83.776, 92.153, 100.531, 104.824, 108.123,
           109.563, 110.0, 107.757, 104.133, 97.306, 75.398, 54.978, 27.227]


def vehicle(**changes) -> Gtr15Vehicle:
    base = dict(p_rated_kw=110.0, n_rated_rpm=4000.0, n_idle_rpm=800.0,
                ndv=(107.52, 56.64, 37.08, 26.87, 20.96, 17.95),
                full_load_n_rpm=CURVE_N, full_load_p_kw=CURVE_P, test_mass_kg=1700.0,
                f0_n=200.0, f1_n_per_kmh=0.35, f2_n_per_kmh2=0.032)
    base.update(changes)
    return Gtr15Vehicle(**base)


def ramp(*pieces: tuple[int, float]) -> list[float]:
    """A speed trace from (samples, km/h per second) pieces, starting at 20 km/h."""
    v = [20.0]
    for n, dv in pieces:
        for _ in range(n):
            v.append(round(v[-1] + dv, 6))
    return v


def gears(text: str) -> list[int]:
    return [int(x) for x in text.split()]


# --- rounding, pre-calculations --------------------------------------------------------------------

def test_round_half_up_r_pit_1():
    assert round_half_up(1212.5) == 1213  # Python's round() gives 1212
    assert round_half_up(0.5) == 1
    assert round_half_up(2.25, 1) == 2.3
    assert round_half_up(-2.5) == -3  # half away from zero, like MATLAB's round
    # the binary double of 1.15·850 is 977.4999…: the reference outputs show 977 (case 4)
    assert round_half_up(1.15 * 850) == 977


def test_n_min_drive_set_rounds_half_up_r_2_8():
    v = vehicle(n_idle_rpm=800.0, n_rated_rpm=4500.0)  # 800 + 0.125·3700 = 1262.5
    assert v.n_min_drive_set == 1263


def test_n_idle_rounded_to_10_rpm_r_2_1():
    assert vehicle(n_idle_rpm=745.0).n_idle_rounded_rpm == 750
    assert vehicle(n_idle_rpm=744.9).n_idle_rounded_rpm == 740


def test_n95_high_interpolates_last_crossing_r_2_4():
    assert n95_high(vehicle()) == pytest.approx(4379.75, abs=0.005)


def test_n95_high_is_last_curve_speed_when_still_above_95_percent_r_2_4():
    p = list(CURVE_P[:14]) + [109.0, 108.0]
    v = vehicle(full_load_n_rpm=CURVE_N[:16], full_load_p_kw=p)
    assert n95_high(v) == 4400


def test_v_max_and_ng_vmax_r_2_5():
    lim = vehicle_limits(vehicle())
    assert lim.ng_vmax == 6 and lim.v_max_vehicle_kmh == pytest.approx(210.2)
    # an overdrive top gear that reaches less than the gear below: ng_vmax = ng − 1
    lim = vehicle_limits(vehicle(ndv=(107.52, 56.64, 37.08, 26.87, 20.96, 12.0)))
    assert lim.v_max_gear_kmh[5] < lim.v_max_gear_kmh[4]
    assert lim.ng_vmax == 5


def test_available_power_table_a2_1_r_3_7():
    n = [700, 1000, 1500, 1800, 1900, 2000, 3000, 4000, 5000, 5700, 5800, 6000, 6200, 6400, 6600]
    p = [6.3, 15.7, 32.3, 56.6, 59.7, 62.9, 94.3, 125.7, 157.2, 179.2, 180.1, 174.7, 169.0, 164.3, 156.4]
    asm = [0.20, 0.20, 0.15, 0.10, 0.05] + [0.0] * 10
    expected = [4.4, 11.0, 24.2, 45.3, 50.8, 56.6, 84.9, 113.2, 141.5, 161.3, 162.1, 157.3, 152.1, 147.8, 140.8]
    v = vehicle(p_rated_kw=180.1, n_rated_rpm=5800.0, full_load_n_rpm=n, full_load_p_kw=p, full_load_asm=asm)
    _, p_av = available_power_curve(v)
    # the table prints P_wot and P_available to 0.1 kW, each rounded from unprinted
    # decimals (59.7·0.85 = 50.745 is printed 50.8, 174.7·0.9 = 157.23 is printed 157.3)
    assert np.allclose(p_av, expected, rtol=0, atol=0.1)


def test_phase_labels_use_forward_difference_r_3_3():
    v = np.array([0, 0, 5, 10, 15, 20, 20, 20, 18, 16, 14, 14, 15, 16, 16, 0.5, 0], dtype=float)
    lab, acc_any = _label_phases(v)
    # t = 1 is standstill (v < 1) although the speed rises after it; the label of t is
    # set by v(t+1) − v(t); runs of ≤ 2 s of acceleration or deceleration are undefined
    assert lab.tolist() == [STOP, STOP, ACC, ACC, ACC, CONST, CONST, DEC, DEC, DEC, CONST, UNDEF, UNDEF,
                            CONST, UNDEF, STOP, STOP]
    assert acc_any[11] and acc_any[12] and not acc_any[13]


def test_gear_1_engaged_before_a_start_r_3_4():
    # creeping start as in the class 3b cycle: v(4) = 0, v(5) = 0.2, v(6) = 1.7
    trace = [0.0] * 5 + [0.2, 1.7, 5.4, 9.9, 13.1, 16.9, 21.7, 26.0] + [27.0] * 8 + [20.0, 12.0, 5.0, 0.0, 0.0]
    res = calculate_gears(vehicle(), trace)
    assert res.gears[:7].tolist() == [0, 0, 0, 1, 1, 1, 1]
    assert res.clutch_disengaged[3:6].all() and not res.clutch_disengaged[6]


def test_transition_1_to_2_needs_115_percent_idle_r_3_9():
    trace = [0.0] * 3 + [2.0, 6.0, 10.0, 13.1, 16.9, 21.7, 26.0] + [27.0] * 10 + [15.0, 5.0, 0.0, 0.0]
    res = calculate_gears(vehicle(), trace)
    n2 = 56.64 * np.asarray(trace)
    first2 = int(np.flatnonzero(res.gears == 2)[0])
    assert n2[first2] >= round_half_up(1.15 * 800) > n2[first2 - 1]


# --- §4 corrections ---------------------------------------------------------------------------------

@pytest.mark.parametrize("before, after", [
    ("3 3 4 3 3", "3 3 3 3 3"),      # (i−1, i, i−1)
    ("3 3 4 2 2", "3 3 3 2 2"),      # (i−1, i, i−2)
    ("2 2 4 3 3", "2 2 3 3 3"),      # (i−2, i, i−1)
])
def test_4a_one_second_peaks_r_4a_1(before, after):
    c = _Calc.from_gears(gears(before), [40.0] * 5)
    c.corr_4a()
    assert c.g == gears(after)


@pytest.mark.parametrize("before, after", [
    ("1 1 2 3 3 3 3 3", "1 1 1 2 2 3 3 3"),
    ("1 1 2 3 4 5 5 6 6 6 6 6", "1 1 1 2 2 3 3 4 4 5 5 6"),
])
def test_4a_at_least_two_seconds_in_upshifts_r_4a_2(before, after):
    g = gears(before)
    v = [0.0] + ramp((len(g) - 2, 2.0))  # standstill, then an acceleration from t = 1
    c = _Calc.from_gears(g, v)
    c.corr_4a()
    assert c.g == gears(after)


def test_4a_first_seconds_of_an_acceleration_r_4a_3():
    v = [30.9, 25.5, 21.4, 20.2, 22.9, 26.6, 30.2, 30.2]
    c = _Calc.from_gears(gears("3 3 2 2 3 3 3 3"), v)
    c.corr_4a()
    assert c.g == gears("3 3 2 2 2 3 3 3")


def test_4a_no_skipping_in_accelerations_r_4a_4():
    c = _Calc.from_gears(gears("2 2 2 4 4 4 4"), ramp((6, 2.0)))
    c.corr_4a()
    assert c.g == gears("2 2 2 3 3 4 4")
    # into a constant-speed phase of more than 5 s a 2-step upshift is allowed
    v = ramp((4, 2.0), (8, 0.0))
    c = _Calc.from_gears(gears("3 3 3 3 5 5 5 5 5 5 5 5 5"), v)
    c.corr_4a()
    assert c.g[4] == 5


@pytest.mark.parametrize("table, before, after", [
    ("A2/2", "2 2 3 3 4 4 4 4 3 4 4 4 4 4 4 3 4 4 4", "2 2 3 3 3 3 3 3 3 3 3 3 3 3 3 3 4 4 4"),
    ("A2/3", "2 2 3 3 4 4 3 4 4 4 4 4 4 4 4 4 4 3 4", "2 2 3 3 3 3 3 4 4 4 4 4 4 4 4 4 4 4 4"),
    ("A2/4", "4 4 4 3 4 4 4 4 4 4 4 4 4 4 3 4 4 5 5", "4 4 4 4 4 4 4 4 4 4 4 4 4 4 4 4 4 5 5"),
    ("A2/5", "6 6 6 5 5 4 4 4 4 4 5 6 6 6 6 6 6 6 5 5", "4 4 4 4 4 4 4 4 4 4 5 5 5 5 5 5 5 5 5 5"),
    ("A2/6", "4 3 3 4 5 5 4 5 5 6 6 6 6 5 5 6 6 6 6", "3 3 3 4 4 4 4 5 5 5 5 5 5 5 5 6 6 6 6"),
])
def test_4b_downshifts_in_accelerations_tables_a2_2_to_6_r_4b_3(table, before, after):
    g = gears(before)
    n = len(g)
    v = ramp((n - 1, 0.5), (2, 0.0))
    c = _Calc.from_gears(g + [g[-1]] * 2, v)
    c.corr_4b()
    c.corr_4s()  # R-4b.2 step 3: the flagged 1-s dips are removed after 4(a)
    assert c.g[:n] == gears(after), table


@pytest.mark.parametrize("length", [2, 3, 4, 5])
@pytest.mark.parametrize("pattern, result", [
    ((3, 4, 3), (3, 3, 3)),   # (i−1, i×L, i−1) → all i−1
    ((3, 4, 2), (3, 3, 2)),   # (i−1, i×L, i−2) → (i−1, (i−1)×L, i−2)
    ((2, 4, 3), (2, 3, 3)),   # (i−2, i×L, i−1) → (i−2, (i−1)×L, i−1)
])
def test_4c_short_higher_gear_sequences_r_4c(length, pattern, result):
    b, i, a = pattern
    c = _Calc.from_gears([b, b] + [i] * length + [a, a], [50.0] * (length + 4))
    c.corr_4c()
    assert c.g == [result[0]] * 2 + [result[1]] * length + [result[2]] * 2


def test_4c_keeps_runs_longer_than_5_s_r_4c():
    g = [3, 3] + [4] * 6 + [3, 3]
    c = _Calc.from_gears(g, [50.0] * len(g))
    c.corr_4c()
    assert c.g == g


@pytest.mark.parametrize("after_gear, expected", [(4, "4 4 4 4 4 4"), (3, "4 4 4 4 4 3"), (5, "4 5 5 5 5 5")])
def test_4d_no_upshift_into_a_deceleration_r_4d_2(after_gear, expected):
    # v_i ≤ v_{i+1}, then decelerating; gears 4, 5, 5 …
    v = [50.0, 50.5, 49.0, 47.5, 46.0, 46.0, 46.0, 46.0]
    g = [4, 5, 5, 5, 5] + [after_gear] * 3
    c = _Calc.from_gears(g, v)
    c.corr_4d()
    assert c.g[:6] == gears(expected)


@pytest.mark.parametrize("before, after", [
    ("5 5 5 4 4 3 3 3", "5 5 5 0 3 3 3 3"),   # i,i,i,i−1,i−1,i−2 → i,i,i,0,i−2,i−2
    ("5 5 5 4 3 3 3 3", "5 5 5 0 3 3 3 3"),   # i,i,i,i−1,i−2,i−2 (R-4f.4: 1-s sequence)
    ("5 5 5 4 4 2 2 2", "5 5 5 0 2 2 2 2"),   # R-4f.5: 2-s sequence, 5,4,4,2 → 5,0,2,2
    ("6 6 6 5 2 2 2 2", "6 6 6 0 2 2 2 2"),   # [REF] vehicle 32: the last ≥ 3 below i
    ("5 5 5 4 4 4 4 4", "5 5 5 4 4 4 4 4"),   # an ordinary one-step downshift stays
])
def test_4f_short_sequences_in_decelerations_r_4f_4_to_6(before, after):
    g = gears(before)
    v = [60.0 - 2.0 * k for k in range(len(g) - 1)] + [60.0 - 2.0 * (len(g) - 2)]
    c = _Calc.from_gears(g, v)
    c.corr_4f()
    assert c.g == gears(after)


def test_4f_suppress_gear_0_r_4f_8():
    g = gears("5 5 5 4 3 3 3 3")
    v = [60.0 - 2.0 * k for k in range(len(g))]
    c = _Calc.from_gears(g, v, suppress_gear0=True)
    c.corr_4f()
    assert c.g == gears("5 5 5 3 3 3 3 3")


def test_4f_last_gear_before_a_stop_r_4f_1():
    # 4,3,3,0 → 4,0,0,0: the last gear before the stop was used for only 2 s
    v = [30.0, 29.0, 28.0, 27.0, 26.0, 25.0, 24.0, 0.5, 0.0]
    c = _Calc.from_gears(gears("4 4 4 4 4 3 3 0 0"), v)
    c.corr_4f()
    assert c.g == gears("4 4 4 4 4 0 0 0 0")


def test_5b_multi_step_downshift_into_an_acceleration_gets_gear_0_r_5b():
    v = [50.0] * 5 + ramp((6, 1.0))[1:]
    g = [5] * 5 + [3] * 6
    c = _Calc.from_gears(g, v)
    c.corr_4b()
    c.corr_5b(second_round=False)
    assert c.g[3:6] == [5, 0, 3]
    c = _Calc.from_gears(g, v, suppress_gear0=True)
    c.corr_4b()
    c.corr_5b(second_round=False)
    assert c.g[3:6] == [5, 3, 3]


# --- §5 and Annex 1 -----------------------------------------------------------------------------------

def test_average_gear_counts_gear_0_and_skips_standstill_r_5c():
    trace = [0.0] * 3 + [2.0, 6.0, 10.0, 15.0, 20.0, 25.0] + [25.0] * 6 + [18.0, 10.0, 4.0, 0.0, 0.0]
    res = calculate_gears(vehicle(), trace)
    moving = np.asarray(trace) >= 1.0
    assert res.average_gear == round_half_up(res.gears[moving].sum() / moving.sum(), 4)


def test_downscaling_threshold_r_7_2():
    trace = np.array([0.0] * 651 + list(np.linspace(0, 60, 200)) + [60.0] * 100 + [0.0] * 10)
    w = DOWNSCALE_WINDOWS["class 1"]
    assert not apply_cycle_modifications(trace, [len(trace)], f_dsc=0.010, window=w).downscaled
    t = apply_cycle_modifications(trace, [len(trace)], f_dsc=0.011, window=w)
    assert t.downscaled and t.v_kmh[848] < trace[848]
    assert np.allclose(t.v_kmh * 10, np.round(t.v_kmh * 10))  # rounded to 0.1 km/h


def test_downscaling_factor_r_7_2():
    low = vehicle(p_rated_kw=40.0, full_load_p_kw=[p * 40 / 110 for p in CURVE_P])
    assert downscaling_factor(low, DOWNSCALE_WINDOWS["class 3b"]) > 0.01
    assert downscaling_factor(vehicle(), DOWNSCALE_WINDOWS["class 3b"]) == 0.0


def test_speed_cap_and_distance_compensation_r_7_3():
    trace = [0.0] * 5 + [10.0 * k for k in range(1, 11)] + [100.0] * 5 + [50.0, 0.0, 0.0]
    t = apply_cycle_modifications(trace, [len(trace) - 1], v_cap_kmh=80.0)
    lost = sum(max(0.0, x - 80.0) for x in trace)
    assert t.v_kmh.max() == 80.0
    assert t.n_add == (round_half_up(lost / 80.0),)
    assert len(t.v_kmh) == len(trace) + t.n_add[0]
    assert abs(t.v_kmh.sum() - sum(trace)) <= 40.0


# --- bad input ---------------------------------------------------------------------------------------

def test_non_decreasing_ndv_is_rejected_r_2_2():
    with pytest.raises(UserError) as exc:
        vehicle(ndv=(107.5, 56.6, 56.6, 26.9))
    assert exc.value.field == "ndv[2]" and "decrease" in exc.value.message
    with pytest.raises(UserError):
        vehicle(ndv=(50.0, 60.0))


def test_power_curve_not_reaching_rated_power_is_rejected():
    with pytest.raises(UserError) as exc:
        vehicle(p_rated_kw=120.0)
    assert exc.value.field == "full_load_p_kw" and "rated power" in exc.value.message


def test_missing_idle_speed_is_rejected():
    with pytest.raises(UserError) as exc:
        vehicle(n_idle_rpm=None)
    assert exc.value.field == "n_idle_rpm" and "idle" in exc.value.message
    assert exc.value.hint


@pytest.mark.parametrize("changes, field", [
    (dict(full_load_n_rpm=[800, 1000, 1000] + CURVE_N[3:]), "full_load_n_rpm[2]"),
    (dict(full_load_p_kw=CURVE_P[:5]), "full_load_p_kw"),
    (dict(full_load_n_rpm=[1300] + CURVE_N[1:]), "full_load_n_rpm[1]"),
    (dict(n_min_drive_up_rpm=5000.0), "n_min_drive_up_rpm"),
    (dict(test_mass_kg=0.0), "test_mass_kg"),
    (dict(safety_margin=1.5), "safety_margin"),
    (dict(ndv=()), "ndv"),
    (dict(n_rated_rpm=6000.0), "n_rated_rpm"),
])
def test_other_bad_vehicle_data(changes, field):
    with pytest.raises(UserError) as exc:
        vehicle(**changes)
    assert exc.value.field == field


def test_curve_must_reach_n_max_r_2_7():
    v = vehicle(full_load_n_rpm=CURVE_N[:15], full_load_p_kw=CURVE_P[:15])  # ends at 4200 < n95_high
    with pytest.raises(UserError, match="n_max"):
        calculate_gears(v, [0.0, 100.0, 250.0, 100.0, 0.0])  # n_max2 = 17.95·250 > 4200


def test_bad_trace_is_rejected():
    with pytest.raises(UserError):
        calculate_gears(vehicle(), [0.0, -1.0, 0.0])
    with pytest.raises(UserError):
        calculate_gears(vehicle(), [0.0, float("nan"), 0.0])
    with pytest.raises(UserError):
        Gtr15Settings(f_dsc=1.5)


# --- case files and CLI --------------------------------------------------------------------------------

@pytest.fixture
def cases_src(gtr15_reference) -> Path:
    """The reference cases' input folder (matlab/src layout), read-only for the tests."""
    return gtr15_reference / "matlab" / "src"


@pytest.fixture
def case_dir(tmp_path, cases_src):
    """A private, editable copy of the reference cases' inputs."""
    d = tmp_path / "src"
    shutil.copytree(cases_src, d)
    for f in d.iterdir():
        f.chmod(0o644)
    return d


def _replace_line(path: Path, line_no: int, fn) -> None:
    lines = path.read_text().splitlines()
    lines[line_no - 1] = fn(lines[line_no - 1])
    path.write_text("\n".join(lines) + "\n")


def test_cases_report_file_and_line_for_a_bad_number(case_dir):
    _replace_line(case_dir / "gearbox.txt", 3, lambda s: s.replace("56.640", "abc"))
    with pytest.raises(UserError) as exc:
        load_cases(case_dir)
    assert exc.value.file.endswith("gearbox.txt") and exc.value.line == 3


def test_cases_report_non_decreasing_ndv_with_its_line(case_dir):
    _replace_line(case_dir / "gearbox.txt", 3, lambda s: s.replace("56.640", "200.000"))
    with pytest.raises(UserError) as exc:
        load_cases(case_dir, only=[1])
    assert exc.value.file.endswith("gearbox.txt") and exc.value.line == 3


def test_cases_report_missing_idle_speed(case_dir):
    _replace_line(case_dir / "vehicle.txt", 2, lambda s: s.replace(" 800.00,", "       ,", 1))
    with pytest.raises(UserError) as exc:
        load_cases(case_dir, only=[1])
    assert "idle" in exc.value.message and exc.value.file.endswith("vehicle.txt") and exc.value.line == 2


def test_cases_report_curve_below_rated_power(case_dir):
    _replace_line(case_dir / "engine.txt", 15, lambda s: s.replace("110.000", "100.000"))
    with pytest.raises(UserError) as exc:
        load_cases(case_dir, only=[1])
    assert "rated power" in exc.value.message and exc.value.file.endswith("engine.txt")


def test_cases_report_wrong_field_count(case_dir):
    _replace_line(case_dir / "case.txt", 4, lambda s: s + ", 7")
    with pytest.raises(UserError) as exc:
        load_cases(case_dir)
    assert exc.value.file.endswith("case.txt") and exc.value.line == 4


def test_cases_report_missing_file(case_dir):
    (case_dir / "scale.txt").unlink()
    with pytest.raises(UserError, match="missing"):
        load_cases(case_dir)


def _cli_args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="gsi-assess")
    sub = parser.add_subparsers(dest="command", required=True)
    register_cli(sub)
    return parser.parse_args(list(argv))


def test_cli_csv_prints_every_second(cases_src):
    args = _cli_args("gtr15", "--cases", str(cases_src), "--case", "1", "--case", "117", "--csv")
    assert args.handler is run
    out = io.StringIO()
    assert run(args, out) == 0
    lines = out.getvalue().splitlines()
    assert lines[0] == "case,time_s,gear"
    assert lines[1] == "1,0,0" and lines[11] == "1,10,1"   # gear 1 engaged at t = 10 s
    assert sum(1 for x in lines if x.startswith("1,")) == 1801
    assert sum(1 for x in lines if x.startswith("117,")) == 1620


def test_cli_unknown_case_is_a_user_error(cases_src):
    with pytest.raises(UserError, match="no case 999"):
        run(_cli_args("gtr15", "--cases", str(cases_src), "--case", "999", "--csv"), io.StringIO())


def test_cli_missing_directory_is_a_user_error(tmp_path):
    with pytest.raises(UserError, match="does not exist"):
        run(_cli_args("gtr15", "--cases", str(tmp_path / "nope"), "--csv"), io.StringIO())


def test_vehicle_is_frozen_and_normalised():
    v = vehicle(ndv=[107.52, 56.64, 37.08, 26.87, 20.96, 17.95])
    assert isinstance(v.ndv, tuple)
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.p_rated_kw = 1.0  # type: ignore[misc]
