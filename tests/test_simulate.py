"""The backward-facing kernel against physics and against a plain per-sample loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gsi_assess.nedc import nedc_automatic, nedc_manual
from gsi_assess.reference_sim import simulate_per_sample
from gsi_assess.shifting import standard_sequence, threshold_gears, to_m_s
from gsi_assess.simulate import evaluate, gear_fields, shift_events


@pytest.fixture(scope="module")
def berlingo(registry):
    from gsi_assess.builtins.quadratic_backend import QuadraticParams, build_quadratic
    from gsi_assess.dossier import VehicleSection

    supplied = registry.get("vehicle", "berlingo").load()
    vehicle = VehicleSection.model_validate(supplied["vehicle"]).to_vehicle()
    model = build_quadratic(QuadraticParams.model_validate(supplied["model"]), vehicle, None)
    return vehicle, model


@pytest.fixture(scope="module")
def nedc10(berlingo):
    vehicle, model = berlingo
    cycle = nedc_automatic().resample(10)
    return cycle, gear_fields(cycle, vehicle, model)


def test_tractive_force_is_road_load_plus_inertia(berlingo):
    vehicle, _ = berlingo
    # Independent hand computation: F = F0 + F2·v² + m·a with the Berlingo's 150 N, 0.0444 N/(km/h)², 1470 kg.
    v_kmh, a = 50.0, 0.5
    expected = 150.0 + 0.0444 * v_kmh**2 + 1470 * a
    assert vehicle.tractive_force_n(np.array(v_kmh / 3.6), np.array(a)) == pytest.approx(expected, rel=1e-12)


def test_grade_adds_weight_component(berlingo):
    vehicle, _ = berlingo
    flat = vehicle.tractive_force_n(np.array(10.0), np.array(0.0))
    uphill = vehicle.tractive_force_n(np.array(10.0), np.array(0.0), np.array(5.0))
    assert uphill - flat == pytest.approx(1454 * 9.80665 * math.sin(math.atan(0.05)), rel=1e-12)


def test_engine_speed_follows_gear_ratios(berlingo, nedc10):
    vehicle, _ = berlingo
    _, fields = nedc10
    # 50 km/h in 5th: 13.889 m/s / 0.314 m × 0.66 × 73/17 → 1197 rpm (hand computation).
    i = int(np.flatnonzero(np.isclose(fields.speed_m_s, 50 / 3.6))[0])
    rpm = fields.engine_speed_rad_s[5, i] * 60 / (2 * math.pi)
    assert rpm == pytest.approx(50 / 3.6 / 0.314 * 0.66 * 73 / 17 * 60 / (2 * math.pi), rel=1e-9)
    assert rpm == pytest.approx(1197.1, abs=0.1)


def test_idle_fuelling_at_standstill(berlingo, nedc10):
    _, model = berlingo
    _, fields = nedc10
    assert np.all(fields.fuel_rate_kg_s[:, fields.standstill] == model.idle_fuel_rate_kg_s)


def test_overrun_cuts_fuel_above_cutoff_speed(berlingo, nedc10):
    vehicle, _ = berlingo
    _, fields = nedc10
    overrun = (fields.force_n < 0) & ~fields.standstill
    fast = overrun & (fields.engine_speed_rad_s[3] >= vehicle.cutoff_speed_rad_s)
    slow = overrun & (fields.engine_speed_rad_s[3] < vehicle.cutoff_speed_rad_s)
    assert fast.any() and slow.any()
    assert np.all(fields.fuel_rate_kg_s[3, fast] == 0.0)
    assert np.all(fields.fuel_rate_kg_s[3, slow] > 0.0)


def test_batch_evaluation_equals_per_sample_loop(berlingo, nedc10):
    vehicle, model = berlingo
    cycle, fields = nedc10
    std = standard_sequence(cycle, nedc_manual())
    schedules = [std.gear] + [threshold_gears(fields.speed_m_s, to_m_s(u), 0.5 / 3.6, std.declutched)[0]
                              for u in ([21.5, 32.0, 46.9, 65.3], [19.3, 30.0, 36.9, 50.0], [12.0, 20.0, 30.0, 40.0])]
    batch = evaluate(fields, np.stack(schedules))
    for k, gears in enumerate(schedules):
        ref = simulate_per_sample(cycle, vehicle, model, gears)
        # Same physics, different arithmetic order: agreement to 1e-9 relative.
        assert batch.fuel_kg_by_phase[k] == pytest.approx(ref["fuel_kg_by_phase"], rel=1e-9)
        assert batch.below_min_speed[k] == ref["below_min_speed"]
        assert batch.above_full_load[k] == ref["above_full_load"]
        assert batch.over_speed[k] == ref["over_speed"]
        assert batch.reserve_min_nm[k] == pytest.approx(ref["reserve_min_nm"], rel=1e-12)
        assert batch.min_post_upshift_speed_rad_s[k] == pytest.approx(ref["min_post_upshift_speed_rad_s"], rel=1e-12)


def test_batches_give_the_same_numbers_as_one_schedule_at_a_time(nedc10):
    from gsi_assess import simulate

    _, fields = nedc10
    rng = np.random.default_rng(7)
    u = np.sort(rng.uniform(10, 80, size=(300, 4)), axis=1) + np.arange(4) * 2
    gears = threshold_gears(fields.speed_m_s, u / 3.6, 0.5 / 3.6, fields.standstill)
    whole = evaluate(fields, gears)
    one = evaluate(fields, gears[123:124])
    assert len(gears) > simulate.BATCH_SIZE
    assert whole.fuel_kg_by_phase[123] == pytest.approx(one.fuel_kg_by_phase[0], rel=1e-15)


def test_std_shift_counts_match_the_study(nedc10):
    # Study section 4: 16 gear changes in Part 1 and 6 in Part 2 for STD, not counting moving off from neutral.
    cycle, fields = nedc10
    gears = standard_sequence(cycle, nedc_manual()).gear
    up, down = shift_events(gears[None, :], fields.standstill)
    changes = (up | down)[0]
    assert int(changes[fields.phase_index == 0].sum()) == 16
    assert int(changes[fields.phase_index == 1].sum()) == 6


def test_total_fuel_is_sum_of_rate_times_dt(nedc10):
    _, fields = nedc10
    gears = np.full((1, fields.intervals), 2, dtype=np.int8)
    batch = evaluate(fields, gears)
    assert batch.fuel_kg[0] == pytest.approx(fields.fuel_rate_kg_s[2].sum() * 0.1, rel=1e-12)


def test_traction_without_gear_is_infeasible(nedc10):
    _, fields = nedc10
    gears = np.zeros((1, fields.intervals), dtype=np.int8)
    assert evaluate(fields, gears).above_full_load[0] == int(fields.traction.sum())


def test_a_traces_fuel_with_its_own_model_is_the_kernels_fuel(berlingo, nedc10):
    from gsi_assess.simulate import trace, trace_fuel_rate_kg_s

    vehicle, model = berlingo
    cycle, fields = nedc10
    std = standard_sequence(cycle, nedc_manual())
    # The rule applied to one schedule's trace (another model's fuel, e.g. a cold map's) is the rule
    # gear_fields applies: with the same model it gives the kernel's numbers bit for bit, idling,
    # de-clutched, overrun and slipping samples included.
    for gears in (std.gear, np.minimum(std.gear, 2)):
        t = trace(fields, gears)
        assert np.array_equal(trace_fuel_rate_kg_s(model, vehicle, t), t["fuel_rate_kg_s"])
