"""The lumped engine thermal model: closed form against the plain loop, energy balance, warm starts, fits."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gsi_assess.thermal import (
    FitOutOfReach,
    MapBlend,
    ThermalParameters,
    fit_warm_up,
    heat_inputs,
    phase_ratios,
    warm_up,
    warm_up_reference,
)

DT = 0.1
LHV = 42.937e6  # J/kg, the ORNL test fuel
PARAMS = ThermalParameters(heat_capacity_j_k=90e3, ambient_conductance_w_k=10.0, exhaust_heat_fraction=0.4,
                           thermostat_c=99.0, lower_heating_value_j_kg=LHV)
BLEND = MapBlend(cold_map_c=21.1, hot_map_c=90.0)


def _run_inputs(n: int = 11800, seed: int = 3, idle_tail_s: float = 0.0):
    """A test-cycle-like run: idling, load pulses, overrun cut-offs; the cold map costs more at low load."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * DT
    load = np.clip(np.sin(t / 23.0) + 0.4 * rng.standard_normal(n).cumsum() / np.sqrt(n), 0.0, None)
    power = 25e3 * load  # brake power [W]
    hot = 0.15e-3 + power / (0.33 * LHV)  # kg/s: idle plus ~33 % efficiency
    hot = np.where((np.arange(n) // 300) % 7 == 6, 0.0, hot)  # overrun cut-off: no fuel, no work
    power = np.where(hot == 0.0, 0.0, power)
    cold = np.where(hot == 0.0, 0.0, hot * (1.25 - 0.2 * np.clip(load, 0, 1)))  # +25 % idle, +5 % at full load
    if idle_tail_s:
        k = int(idle_tail_s / DT)
        hot, cold, power = (np.concatenate([a, np.full(k, v)]) for a, v in ((hot, 0.0), (cold, 0.0), (power, 0.0)))
    return heat_inputs(hot, cold, power, LHV)


def test_closed_form_is_the_plain_loop():
    inputs = _run_inputs()
    fast = warm_up(inputs, DT, 25.0, 25.0, PARAMS, BLEND)
    slow = warm_up_reference(inputs, DT, 25.0, 25.0, PARAMS, BLEND)
    # The reference is the recursion itself; the closed form reorders the sums (cumulative sums and
    # products), so they agree to rounding: 1e-9 K over 11 800 intervals.
    assert np.max(np.abs(fast.temperature_c - slow.temperature_c)) < 1e-9
    assert fast.fuel_rate_kg_s.sum() == pytest.approx(slow.fuel_rate_kg_s.sum(), rel=1e-12)
    assert fast.heat_to_radiator_j.sum() == pytest.approx(slow.heat_to_radiator_j.sum(), rel=1e-9)
    # The run reaches the thermostat, so both regimes and the radiator are exercised.
    assert fast.temperature_c.max() == 99.0 and fast.heat_to_radiator_j.sum() > 0


def test_an_engine_that_cools_below_the_hot_map_temperature_again_is_solved_like_the_loop():
    # After the run, an hour with the engine running but no fuel (a long overrun): it cools from the
    # thermostat through the hot-map temperature, so the warm regime hands back to the cold one.
    inputs = _run_inputs(idle_tail_s=3600.0)
    fast = warm_up(inputs, DT, 25.0, 25.0, PARAMS, BLEND)
    slow = warm_up_reference(inputs, DT, 25.0, 25.0, PARAMS, BLEND)
    assert fast.temperature_c[-1] < BLEND.hot_map_c < fast.temperature_c.max()
    assert np.max(np.abs(fast.temperature_c - slow.temperature_c)) < 1e-9


@pytest.mark.parametrize("start_c", [20.0, 25.0, 30.0, 95.0])
def test_energy_balance_holds_heat_in_equals_stored_plus_rejected(start_c):
    run = warm_up(_run_inputs(), DT, start_c, 25.0, PARAMS, BLEND)
    balance = run.energy_balance()
    # Every joule the fuel left in the engine is stored or lost to the surroundings or the radiator:
    # to rounding (relative 1e-12 of the heat in, about 1e-5 J of 10 MJ).
    assert abs(balance["residual_J"]) < 1e-12 * balance["heat_in_J"]
    assert balance["heat_stored_J"] == pytest.approx(PARAMS.heat_capacity_j_k * (run.temperature_c[-1] - start_c))


def test_a_fully_warm_start_is_the_hot_run_exactly():
    inputs = _run_inputs()
    run = warm_up(inputs, DT, PARAMS.thermostat_c, 25.0, PARAMS, BLEND)
    # Never below the hot map's temperature: no blend at all, the same numbers bit for bit.
    assert run.temperature_c.min() >= BLEND.hot_map_c
    assert np.array_equal(run.fuel_rate_kg_s, inputs.hot_fuel_kg_s)
    assert not run.weight.any()


def test_a_colder_soak_costs_more_fuel():
    inputs = _run_inputs()
    fuel = [warm_up(inputs, DT, soak, soak, PARAMS, BLEND).fuel_rate_kg_s.sum() for soak in (30.0, 25.0, 20.0)]
    assert fuel[0] < fuel[1] < fuel[2]
    assert fuel[0] > inputs.hot_fuel_kg_s.sum()


def test_the_blend_weight_is_one_at_the_cold_map_and_zero_from_the_hot_map_on():
    assert BLEND.weight(21.1) == pytest.approx(1.0, abs=1e-15)
    assert BLEND.weight([90.0, 95.0, 99.0]).tolist() == [0.0, 0.0, 0.0]
    assert BLEND.weight(55.55) == pytest.approx(0.5)
    # Below the cold map's temperature the line is extrapolated (an R83 soak at 20 °C: 1.1 K below 21.1 °C).
    assert BLEND.weight(20.0) == pytest.approx(1 + 1.1 / 68.9)
    assert replace(BLEND, cold_excess_scale=2.0).weight(55.55) == pytest.approx(1.0)


def test_a_heat_capacity_fit_recovers_the_heat_capacity_that_made_the_ratio():
    inputs = _run_inputs()
    phase = (np.arange(inputs.hot_fuel_kg_s.size) >= 7800).astype(int)
    truth = replace(PARAMS, heat_capacity_j_k=150e3)
    target = phase_ratios(warm_up(inputs, DT, 25.0, 25.0, truth, BLEND), inputs.hot_fuel_kg_s, phase, ["p1", "p2"])
    params, blend, fit = fit_warm_up(inputs, DT, 25.0, 25.0, PARAMS, BLEND, phase, ["p1", "p2"], target)
    assert params.heat_capacity_j_k == pytest.approx(150e3, rel=1e-6)
    assert blend == BLEND and fit.method == "heat_capacity"
    assert fit.fitted["ratio"]["total"] == pytest.approx(target["total"], rel=1e-10)
    assert fit.prior["heat_capacity_J_K"] == 90e3 and fit.prior["ratio"]["total"] < target["total"]
    assert fit.heat_capacity_only_range[0] < target["total"] < fit.heat_capacity_only_range[1]


def test_a_two_parameter_fit_recovers_heat_capacity_and_cold_excess():
    inputs = _run_inputs()
    # The first 300 s (a cold engine: the ratio says mostly how large the excess is) and the rest (how soon
    # it fades: mostly the heat capacity).
    phase = (np.arange(inputs.hot_fuel_kg_s.size) >= 3000).astype(int)
    truth_params, truth_blend = replace(PARAMS, heat_capacity_j_k=120e3), replace(BLEND, cold_excess_scale=1.6)
    target = phase_ratios(warm_up(inputs, DT, 25.0, 25.0, truth_params, truth_blend), inputs.hot_fuel_kg_s, phase,
                          ["p1", "p2"])
    params, blend, fit = fit_warm_up(inputs, DT, 25.0, 25.0, PARAMS, BLEND, phase, ["p1", "p2"], target,
                                     method="heat_capacity_and_cold_excess")
    # Two phases, two parameters: the ratios pin both (to the least-squares tolerance).
    assert params.heat_capacity_j_k == pytest.approx(120e3, rel=1e-4)
    assert blend.cold_excess_scale == pytest.approx(1.6, rel=1e-4)


def test_a_cold_excess_fit_reaches_a_ratio_the_heat_capacity_cannot():
    inputs = _run_inputs()
    phase = np.zeros(inputs.hot_fuel_kg_s.size, dtype=int)
    never_warm = (inputs.hot_fuel_kg_s + BLEND.weight(25.0) * (inputs.cold_fuel_kg_s - inputs.hot_fuel_kg_s)).sum()
    beyond = {"p1": 1.0, "total": float(never_warm / inputs.hot_fuel_kg_s.sum()) + 0.02}
    with pytest.raises(FitOutOfReach) as info:
        fit_warm_up(inputs, DT, 25.0, 25.0, PARAMS, BLEND, phase, ["p1"], beyond)
    assert "out of reach of the heat capacity alone" in str(info.value)
    # A large excess that fades at the prior heat capacity: the cold excess scale alone recovers it.
    target = phase_ratios(warm_up(inputs, DT, 25.0, 25.0, PARAMS, replace(BLEND, cold_excess_scale=2.5)),
                          inputs.hot_fuel_kg_s, phase, ["p1"])
    params, blend, fit = fit_warm_up(inputs, DT, 25.0, 25.0, PARAMS, BLEND, phase, ["p1"], target,
                                     method="cold_excess")
    assert params == PARAMS and blend.cold_excess_scale == pytest.approx(2.5, rel=1e-8)
    assert fit.fitted["ratio"]["total"] == pytest.approx(target["total"], rel=1e-10)


def test_an_implausibly_small_heat_capacity_is_refused():
    with pytest.raises(ValueError, match="thermal time constant"):
        warm_up(_run_inputs(), DT, 25.0, 25.0, replace(PARAMS, heat_capacity_j_k=5.0), BLEND)


def test_a_start_above_the_thermostat_is_refused():
    with pytest.raises(ValueError, match="above the thermostat"):
        warm_up(_run_inputs(), DT, 105.0, 25.0, PARAMS, BLEND)


def test_time_to_reach_a_temperature():
    run = warm_up(_run_inputs(), DT, 25.0, 25.0, PARAMS, BLEND)
    t90 = run.first_time_at_or_above_s(90.0)
    assert t90 is not None and run.temperature_c[int(round(t90 / DT))] >= 90.0 > run.temperature_c[int(round(t90 / DT)) - 1]
    assert run.first_time_at_or_above_s(120.0) is None
