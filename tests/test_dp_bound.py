"""The DP bound over gear sequences: the vectorised recursion against a plain loop over its states."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gsi_assess.search.dp import INFEASIBLE_PENALTY_KG, DpParams, optimal_gears, run_dp
from gsi_assess.simulate import evaluate


def reference_optimal_gears(setting, min_dwell_s: float) -> np.ndarray:
    """The DP over (gear, dwell counter) as a plain loop over the states: the reference."""
    f = setting.fields
    n, gears = f.intervals, f.gear_count
    dwell = max(1, int(round(min_dwell_s / f.dt_s)))
    forced = setting.baseline_sequence.declutched
    cost = f.fuel_rate_kg_s[1:] * f.dt_s
    allowed = ~f.infeasible[1:]
    if setting.min_torque_reserve_nm is not None:
        allowed &= ~(f.traction[None, :] & (np.nan_to_num(f.reserve_nm[1:], nan=np.inf) < setting.min_torque_reserve_nm))
    # Intervals no gear can drive within the limits (the trace asks more than the vehicle has) must still be
    # crossed: they cost a penalty far above any fuel, so the DP first minimises their number, then fuel.
    cost = np.where(allowed, cost, cost + INFEASIBLE_PENALTY_KG)
    post_ok = f.geared_speed_rad_s[1:] >= setting.min_post_upshift_rad_s - 1e-9
    up = np.triu(np.ones((gears, gears), bool), k=1)  # up[a, b]: b > a
    same = np.eye(gears, dtype=bool)

    value = np.zeros((gears, dwell))
    pred_g = np.full((n, gears, dwell), -1, dtype=np.int16)
    pred_c = np.full((n, gears, dwell), -1, dtype=np.int16)
    restart = True
    free = dwell - 1
    for t in range(n):
        if forced[t]:
            restart = True
            continue
        c = cost[:, t]
        new = np.full((gears, dwell), np.inf)
        if restart:
            flat = int(np.argmin(value))
            base = value.flat[flat]
            new[:, free] = base + c
            pred_g[t, :, free] = flat // dwell
            pred_c[t, :, free] = flat % dwell
            restart = False
        else:
            # Stay in the gear: the counter advances, capped at "free".
            for k in range(dwell):
                target = min(k + 1, free)
                better = value[:, k] < new[:, target]
                new[better, target] = value[better, k]
                pred_g[t, better, target] = np.flatnonzero(better)
                pred_c[t, better, target] = k
            # Change gear, only from a free state; upshifts need the post-upshift speed.
            m = value[:, free][:, None] + np.where(same | (up & ~post_ok[None, :, t]), np.inf, 0.0)
            src = np.argmin(m, axis=0)
            best = m[src, np.arange(gears)]
            better = best < new[:, 0]
            new[better, 0] = best[better]
            pred_g[t, better, 0] = src[better]
            pred_c[t, better, 0] = free
            new += c[:, None]
        if not np.isfinite(new).any():
            time = f.cycle.time_s[t]
            raise AssertionError(f"blocked at t = {time:g} s")
        value = new

    sequence = np.zeros(n, dtype=np.int8)
    flat = int(np.argmin(value))
    g, k = flat // dwell, flat % dwell
    for t in range(n - 1, -1, -1):
        if forced[t]:
            continue
        sequence[t] = g + 1
        g, k = int(pred_g[t, g, k]), int(pred_c[t, g, k])
        if g < 0:
            # Start of the cycle: nothing before.
            g, k = 0, 0
    return sequence


@pytest.fixture(scope="module")
def setting(nedc_search_setting):
    return nedc_search_setting


@pytest.mark.parametrize("dwell_s", [1.0, 0.0, 0.1, 0.3, 2.5])
@pytest.mark.parametrize("reserve_nm", [None, 25.0])
def test_vectorised_dp_chooses_the_reference_loops_gear_sequence(setting, dwell_s, reserve_nm):
    s = dataclasses.replace(setting, min_torque_reserve_nm=reserve_nm)
    fast, reference = optimal_gears(s, dwell_s), reference_optimal_gears(s, dwell_s)
    assert np.array_equal(fast, reference)


def test_vectorised_dp_bound_equals_the_reference_bound_to_1e_9_g(setting):
    # The bound is the re-simulated fuel of the sequence: equal sequences give equal bounds; checked on the
    # fuel itself, tolerance 1e-9 g (the requirement).
    result, gears = run_dp(setting, DpParams(min_dwell_s=1.0))
    reference = evaluate(setting.fields, reference_optimal_gears(setting, 1.0)[None, :]).fuel_kg[0] * 1000.0
    assert abs(result.fuel_g["total"] - reference) < 1e-9


def test_vectorised_dp_matches_the_reference_on_a_cycle_without_the_r83_baseline(registry):
    from gsi_assess.builtins.quadratic_backend import QuadraticParams, build_quadratic
    from gsi_assess.cycle_data import load_csv_cycle
    from gsi_assess.dossier import VehicleSection
    from gsi_assess.search.common import SearchSetting
    from gsi_assess.shifting import GearSequence
    from gsi_assess.simulate import gear_fields

    supplied = registry.get("vehicle", "berlingo").load()
    vehicle = VehicleSection.model_validate(supplied["vehicle"]).to_vehicle()
    model = build_quadratic(QuadraticParams.model_validate(supplied["model"]), vehicle, None)
    cycle = load_csv_cycle("cadc_urban").resample(10)
    fields = gear_fields(cycle, vehicle, model)
    declutched = fields.standstill.copy()
    baseline = GearSequence(np.zeros(fields.intervals, np.int8), declutched)
    s = SearchSetting(cycle, fields, vehicle, baseline, None, 1100.0, None, [p.name for p in cycle.phases])
    assert np.array_equal(optimal_gears(s, 1.0), reference_optimal_gears(s, 1.0))
