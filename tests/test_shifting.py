"""Shift schedules: the R83 standard and speed thresholds."""

from __future__ import annotations

import numpy as np
import pytest

from gsi_assess.cycle import Clutch
from gsi_assess.nedc import nedc_automatic, nedc_manual
from gsi_assess.shifting import check_thresholds, resolve_prescription, standard_sequence, threshold_gears


def _sequential_thresholds(speed_kmh, upshift_kmh, hysteresis_kmh, declutched):
    """Independent reference: a gear-by-gear up/down state machine, one sample at a time."""
    gear = 1
    out = []
    for v, forced in zip(speed_kmh, declutched):
        while gear < len(upshift_kmh) + 1 and v >= upshift_kmh[gear - 1] - 1e-9:
            gear += 1
        while gear > 1 and v < upshift_kmh[gear - 2] - hysteresis_kmh - 1e-9:
            gear -= 1
        out.append(0 if forced else gear)
    return np.array(out)


@pytest.mark.parametrize("upshift", [[21.5, 32.0, 46.9, 65.3], [19.3, 30.0, 36.9, 50.0], [15.0, 35.0, 50.0, 70.0]])
def test_switch_sum_equals_sequential_shift_logic(upshift):
    cycle = nedc_automatic().resample(10)
    v = cycle.interval_mean_speed_m_s() * 3.6
    declutched = v <= 1e-6
    ours = threshold_gears(v / 3.6, np.array(upshift) / 3.6, 0.5 / 3.6, declutched)[0]
    assert np.array_equal(ours, _sequential_thresholds(v, upshift, 0.5, declutched))


def test_upshift_happens_at_exactly_the_threshold_speed():
    # Schedule C engages 5th at 50.0 km/h, i.e. on the ECE's steady 50 km/h (study Figure 5: C uses gear 5).
    speed = np.array([40.0, 49.0, 50.0, 50.0]) / 3.6
    gears = threshold_gears(speed, np.array([19.3, 30.0, 36.9, 50.0]) / 3.6, 0.5 / 3.6, np.zeros(4, bool))[0]
    assert gears.tolist() == [4, 4, 5, 5]


def test_downshift_waits_for_the_hysteresis():
    speed = np.array([51.0, 49.8, 49.4, 49.6]) / 3.6
    gears = threshold_gears(speed, np.array([19.3, 30.0, 36.9, 50.0]) / 3.6, 0.5 / 3.6, np.zeros(4, bool))[0]
    assert gears.tolist() == [5, 5, 4, 4]


def test_prescribed_gear_change_shifts_at_its_middle():
    gear = np.array([1, 1, 0, 0, 2, 2], dtype=np.int8)
    clutch = np.array([0, 0, Clutch.SHIFTING, Clutch.SHIFTING, 0, 0], dtype=np.int8)
    assert resolve_prescription(gear, clutch).gear.tolist() == [1, 1, 1, 2, 2, 2]


def test_std_keeps_r83_declutch_points_as_no_gear():
    cycle = nedc_automatic()
    seq = standard_sequence(cycle, nedc_manual())
    clutch = nedc_manual().clutch[:-1]
    out = (clutch == Clutch.NEUTRAL) | (clutch == Clutch.DISENGAGED)
    assert np.all(seq.gear[out] == 0) and np.all(seq.gear[~out] > 0)


def test_std_on_automatic_trace_upshifts_into_third_at_study_speed():
    # Study Table 3: STD engages gear 3 at 32.7 km/h on the automatic trace (ECE microtrip 3).
    cycle = nedc_automatic()
    seq = standard_sequence(cycle, nedc_manual())
    first_third = int(np.flatnonzero(seq.gear == 3)[0])
    # Speed at the shift instant (the middle of R83's 2-s gear change), rounded as the study prints it.
    assert cycle.speed_kmh[first_third] == pytest.approx(32.7, abs=0.05)


@pytest.mark.parametrize(("speeds", "index"), [([21.5, 20.0, 46.9, 65.3], 1), ([21.5, 21.8, 46.9, 65.3], 1),
                                               ([0.0, 30.0, 40.0, 50.0], 0)])
def test_invalid_threshold_schedules_name_the_offending_speed(speeds, index):
    problem = check_thresholds(speeds, 0.5, 5)
    assert problem is not None and problem[0] == index


def test_threshold_count_must_match_the_gearbox():
    problem = check_thresholds([20.0, 30.0, 40.0], 0.5, 5)
    assert problem is not None and "needs 4 upshift speeds" in problem[1]
