"""A lumped engine thermal model for the cold-start Type 1 test, and the fuel rate it implies.

The engine block, head, oil and coolant are one heat capacity C [J/K] at one temperature T [°C]
(the coolant temperature a thermostat acts on). Per interval k of a run (length dt, temperature
T_k at its start):

* the fuel energy not turned into brake work heats the engine, less what leaves with the exhaust:
  heat in  q_k = (1 − f_exh) · max(ṁ_k·LHV − P_brake,k, 0)  [W];
* the engine loses heat to its surroundings: q_amb,k = hA · (T_k − T_amb)  [W];
* a thermostat opens at T_thermostat and the radiator rejects whatever would heat the engine above
  it: the temperature never exceeds T_thermostat, and the heat removed is counted as q_rad,k;
* C · (T_{k+1} − T_k) = dt · (q_k − q_amb,k) − Q_rad,k  (explicit Euler; dt is a tenth of a second
  against a warm-up of many minutes).

So over a run  heat in = heat stored + heat rejected (to the surroundings and the radiator)
exactly, to rounding (:meth:`WarmUp.energy_balance`).

**Fuel rate between the maps.** The engine's fuel rate is measured twice: a *cold* map at a low,
held temperature T_cold (e.g. the ORNL VW 1.9 TDI map at 21.1 °C) and a *hot* map, fully warmed.
Between them the rate is blended linearly in engine temperature,

    ṁ(T) = ṁ_hot + w(T) · (ṁ_cold − ṁ_hot),   w(T) = (T_hot − T) / (T_hot − T_cold), 0 above T_hot,

(and extrapolated linearly a little below T_cold, where an R83 soak at 20 °C lies). Why linear:
two measured temperatures carry no information on the shape between them; the friction that makes
the cold excess falls with oil viscosity, which falls faster at first, so a linear blend is, if
anything, a slow warm-up — the heat-capacity fit below absorbs that. It is also what NREL ADVISOR
does with these very maps (it turns them into a cold-to-hot ratio map, ``fc_fuel_map_c2h``, and
scales the hot map by it), and it keeps the warm-up solvable in closed form. The hot-map
temperature T_hot is a model parameter, chosen below the thermostat's: a warm engine whose
coolant dips by a few kelvin on an overrun is still "fully warmed", and a run that starts warm is
then exactly the hot run (no blend at all while T ≥ T_hot).

**Closed form, vectorised over time.** Above T_hot the heat in does not depend on T and the
recursion is T_{k+1} = min(T_thermostat, a·T_k + b_k) with a constant a: a discounted Lindley
recursion, solved for every interval at once with a cumulative sum and a running minimum.
Below T_hot the heat in depends on T linearly (through w) and the thermostat is shut: a linear
recursion T_{k+1} = α_k·T_k + β_k, solved with cumulative products and sums. A run switches
between the two regimes where T crosses T_hot — usually once, on warming up — so a whole
Type 1 test costs a few vectorised passes. :func:`warm_up_reference` is the plain loop the tests
hold the closed form to.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

MAX_LOG_SPAN = 30.0
"""Largest |log| of a cumulative product the closed forms divide by in one window (e^30 ≈ 1e13):
beyond it a window is cut short and restarted from its last state, so nothing over- or underflows."""

START_WINDOW = 512
"""Intervals the first closed-form pass of a regime covers; doubled while the regime lasts."""


@dataclass(frozen=True)
class ThermalParameters:
    """The lumped engine of the module docstring (SI; temperatures in °C)."""

    heat_capacity_j_k: float
    """C: heat capacity of engine structure, oil and coolant together [J/K]."""
    ambient_conductance_w_k: float
    """hA: heat lost to the surroundings per kelvin above ambient [W/K]."""
    exhaust_heat_fraction: float
    """f_exh: share of the waste heat (fuel energy − brake work) that leaves with the exhaust [-]."""
    thermostat_c: float
    """Temperature the thermostat holds the engine at once it opens [°C]."""
    lower_heating_value_j_kg: float
    """Lower heating value of the fuel the maps were measured with [J/kg]."""

    def __post_init__(self):
        if not self.heat_capacity_j_k > 0:
            raise ValueError(f"heat capacity must be positive, got {self.heat_capacity_j_k!r} J/K")
        if not self.ambient_conductance_w_k >= 0:
            raise ValueError(f"ambient conductance must not be negative, got {self.ambient_conductance_w_k!r} W/K")
        if not 0 <= self.exhaust_heat_fraction < 1:
            raise ValueError(f"exhaust heat fraction must be in [0, 1), got {self.exhaust_heat_fraction!r}")
        if not self.lower_heating_value_j_kg > 0:
            raise ValueError(f"lower heating value must be positive, got {self.lower_heating_value_j_kg!r} J/kg")


@dataclass(frozen=True)
class MapBlend:
    """Where the cold and the hot fuel maps apply: the blend weight w(T) of the module docstring."""

    cold_map_c: float
    """Engine temperature of the cold map [°C] (w = 1 there, with ``cold_excess_scale`` 1)."""
    hot_map_c: float
    """Engine temperature from which the hot map applies [°C] (w = 0 at and above it)."""
    cold_excess_scale: float = 1.0
    """k: the cold map's excess over the hot map counts k times, w(T) = k·(T_hot − T)/(T_hot − T_cold) [-].
    1 takes the cold map as it was measured; a soaked engine whose oil and walls are colder than in the
    cold map's steady running (there the coolant and intake air were held cold, not the oil) has k > 1,
    which only a fit to measured cold and hot Type 1 tests can tell."""

    def __post_init__(self):
        if not self.hot_map_c > self.cold_map_c:
            raise ValueError(f"the hot map's temperature ({self.hot_map_c!r} °C) must be above the cold map's "
                             f"({self.cold_map_c!r} °C)")
        if not self.cold_excess_scale >= 0:
            raise ValueError(f"the cold excess scale must not be negative, got {self.cold_excess_scale!r}")

    @property
    def span_k(self) -> float:
        """T_hot − T_cold [K]."""
        return self.hot_map_c - self.cold_map_c

    @property
    def slope_per_k(self) -> float:
        """dw/dT below the hot map's temperature, as a positive number: k / (T_hot − T_cold) [1/K]."""
        return self.cold_excess_scale / self.span_k

    def weight(self, temperature_c) -> np.ndarray:
        """w(T) [-]: k at the cold map's temperature, 0 at and above the hot map's (linear; extrapolated below)."""
        t = np.asarray(temperature_c, dtype=float)
        return np.where(t >= self.hot_map_c, 0.0, (self.hot_map_c - t) * self.slope_per_k)


@dataclass(frozen=True, eq=False)
class WarmUp:
    """One run from a given start temperature: temperatures, fuel and where the heat went."""

    dt_s: float
    """Interval length [s]."""
    temperature_c: np.ndarray
    """Engine temperature at the start of every interval and at the end of the run [°C] (intervals + 1,)."""
    weight: np.ndarray
    """Blend weight of every interval [-] (0: hot map; 1: cold map)."""
    fuel_rate_kg_s: np.ndarray
    """Fuel rate of every interval [kg/s]."""
    heat_in_j: np.ndarray
    """Heat into the engine over every interval [J]."""
    heat_to_ambient_j: np.ndarray
    """Heat lost to the surroundings over every interval [J]."""
    heat_to_radiator_j: np.ndarray
    """Heat the radiator rejected over every interval (thermostat open) [J]."""
    heat_capacity_j_k: float
    """C of the run [J/K]."""

    @property
    def heat_stored_j(self) -> float:
        """C · (T_end − T_start) [J]."""
        return self.heat_capacity_j_k * float(self.temperature_c[-1] - self.temperature_c[0])

    def energy_balance(self) -> dict[str, float]:
        """Heat in, stored and rejected over the run [J], and the residual in − stored − rejected [J]."""
        heat_in = float(self.heat_in_j.sum())
        ambient = float(self.heat_to_ambient_j.sum())
        radiator = float(self.heat_to_radiator_j.sum())
        return {"heat_in_J": heat_in, "heat_stored_J": self.heat_stored_j, "heat_to_ambient_J": ambient,
                "heat_to_radiator_J": radiator, "residual_J": heat_in - self.heat_stored_j - ambient - radiator}

    def first_time_at_or_above_s(self, temperature_c: float) -> float | None:
        """Time from the start at which the engine first reaches ``temperature_c`` [s]; None if it never does."""
        hit = np.flatnonzero(self.temperature_c >= temperature_c)
        return None if hit.size == 0 else float(hit[0] * self.dt_s)


@dataclass(frozen=True, eq=False)
class HeatInputs:
    """What a run puts into the engine, per interval, on both maps (SI)."""

    hot_fuel_kg_s: np.ndarray
    """Fuel rate of the warm engine [kg/s]."""
    cold_fuel_kg_s: np.ndarray
    """Fuel rate of the engine at the cold map's temperature [kg/s]."""
    brake_power_w: np.ndarray
    """Brake (crankshaft) power delivered [W]; 0 where the engine does not drive."""
    hot_heat_w: np.ndarray
    """Waste heat on the hot map, max(ṁ_hot·LHV − P, 0) [W] (before the exhaust's share)."""
    cold_heat_w: np.ndarray
    """Waste heat on the cold map, max(ṁ_cold·LHV − P, 0) [W]."""


def heat_inputs(hot_fuel_kg_s, cold_fuel_kg_s, brake_power_w, lower_heating_value_j_kg: float) -> HeatInputs:
    """The per-interval inputs of a run, with the waste heat of each map [W]."""
    hot = np.asarray(hot_fuel_kg_s, dtype=float)
    cold = np.asarray(cold_fuel_kg_s, dtype=float)
    power = np.asarray(brake_power_w, dtype=float)
    if not (hot.shape == cold.shape == power.shape) or hot.ndim != 1:
        raise ValueError(f"hot fuel, cold fuel and brake power need one value per interval, got shapes "
                         f"{hot.shape}, {cold.shape}, {power.shape}")
    return HeatInputs(hot_fuel_kg_s=hot, cold_fuel_kg_s=cold, brake_power_w=power,
                      hot_heat_w=np.maximum(hot * lower_heating_value_j_kg - power, 0.0),
                      cold_heat_w=np.maximum(cold * lower_heating_value_j_kg - power, 0.0))


def warm_up(inputs: HeatInputs, dt_s: float, start_c: float, ambient_c: float, params: ThermalParameters,
            blend: MapBlend) -> WarmUp:
    """The run from an engine at ``start_c`` in surroundings at ``ambient_c`` (closed form; see the module docstring).

    :param inputs: from :func:`heat_inputs` with ``params.lower_heating_value_j_kg``.
    :param dt_s: interval length [s].
    """
    _check(inputs, dt_s, start_c, params, blend)
    n = inputs.hot_fuel_kg_s.size
    c = params.heat_capacity_j_k
    keep = 1.0 - params.exhaust_heat_fraction
    q_hot = keep * inputs.hot_heat_w
    dq = keep * (inputs.cold_heat_w - inputs.hot_heat_w)
    ha = params.ambient_conductance_w_k
    temperature = np.empty(n + 1)
    temperature[0] = start_c
    radiator = np.zeros(n)
    k = 0
    window = START_WINDOW
    warm = start_c >= blend.hot_map_c
    while k < n:
        stop = min(n, k + window)
        if warm:
            end = _warm_segment(temperature, radiator, q_hot, k, stop, dt_s, c, ha, ambient_c, params.thermostat_c,
                                blend.hot_map_c)
        else:
            end = _cold_segment(temperature, radiator, q_hot, dq, k, stop, dt_s, c, ha, ambient_c,
                                params.thermostat_c, blend)
        # A regime that lasts is solved in ever longer passes; a change of regime starts short again.
        window = START_WINDOW if end < stop else min(2 * window, n)
        warm = temperature[end] >= blend.hot_map_c
        k = end
    weight = blend.weight(temperature[:-1])
    fuel = inputs.hot_fuel_kg_s + weight * (inputs.cold_fuel_kg_s - inputs.hot_fuel_kg_s)
    heat_in = (q_hot + weight * dq) * dt_s
    ambient = ha * (temperature[:-1] - ambient_c) * dt_s
    return WarmUp(dt_s=dt_s, temperature_c=temperature, weight=weight, fuel_rate_kg_s=fuel, heat_in_j=heat_in,
                  heat_to_ambient_j=ambient, heat_to_radiator_j=radiator, heat_capacity_j_k=c)


def _check(inputs: HeatInputs, dt_s: float, start_c: float, params: ThermalParameters, blend: MapBlend) -> None:
    if not dt_s > 0:
        raise ValueError(f"interval length must be positive, got {dt_s!r} s")
    if blend.hot_map_c >= params.thermostat_c:
        raise ValueError(f"the hot map's temperature ({blend.hot_map_c:g} °C) must be below the thermostat's "
                         f"({params.thermostat_c:g} °C)")
    if start_c > params.thermostat_c:
        raise ValueError(f"a start at {start_c:g} °C is above the thermostat's {params.thermostat_c:g} °C")
    slope = _thermal_slope_w_k(inputs, params, blend)
    if dt_s * slope / params.heat_capacity_j_k >= 0.5:
        raise ValueError(f"the engine's thermal time constant (C/({slope:.3g} W/K) = "
                         f"{params.heat_capacity_j_k / slope:.3g} s) is not long against the {dt_s:g} s interval: "
                         f"the heat capacity {params.heat_capacity_j_k:g} J/K is implausibly small")


def _thermal_slope_w_k(inputs: HeatInputs, params: ThermalParameters, blend: MapBlend) -> float:
    """The largest rate [W/K] at which the net heat flow changes with engine temperature (losses and blend)."""
    keep = 1.0 - params.exhaust_heat_fraction
    spread = float(np.max(np.abs(inputs.cold_heat_w - inputs.hot_heat_w), initial=0.0))
    return params.ambient_conductance_w_k + keep * spread * blend.slope_per_k


def _warm_segment(temperature, radiator, q_hot, k, stop, dt_s, c, ha, ambient_c, thermostat_c, hot_map_c) -> int:
    """Fill temperatures k+1… while T ≥ T_hot (hot map, thermostat may clip); return the index it ends at.

    y = T_thermostat − T ≥ 0 obeys y_{j+1} = max(0, a·y_j + e_j): with z_j = y_j / a^j the recursion is
    Lindley's, z_j = S_j − min(−z_0, min_{1≤i≤j} S_i) with S_j = Σ_{i<j} e_i / a^{i+1}.
    """
    a = 1.0 - dt_s * ha / c
    e = dt_s / c * (ha * (thermostat_c - ambient_c) - q_hot[k:stop])
    m = e.size
    if a < 1.0:
        m = min(m, max(1, int(MAX_LOG_SPAN / -math.log(a))))
        e = e[:m]
    scale = a ** np.arange(1, m + 1)  # a^(j+1), j = 0…m−1
    s = np.cumsum(e / scale)
    z0 = thermostat_c - temperature[k]
    z = s - np.minimum(-z0, np.minimum.accumulate(s))
    y = scale * z  # y_{k+1} … y_{k+m}
    new = thermostat_c - y
    # The radiator takes what the recursion clipped: a·y_j + e_j below zero.
    y_prev = np.concatenate(([z0], y[:-1]))
    radiator[k:k + m] = c * np.maximum(-(a * y_prev + e), 0.0)
    below = np.flatnonzero(new < hot_map_c)
    end = k + m if below.size == 0 else k + int(below[0]) + 1
    temperature[k + 1:end + 1] = new[:end - k]
    radiator[end:k + m] = 0.0
    return end


def _cold_segment(temperature, radiator, q_hot, dq, k, stop, dt_s, c, ha, ambient_c, thermostat_c,
                  blend: MapBlend) -> int:
    """Fill temperatures k+1… while T < T_hot (blended map, thermostat shut); return the index it ends at.

    T_{j+1} = α_j T_j + β_j with α_j = 1 − dt/C·(hA + Δq_j·s), β_j = dt/C·(q_hot,j + Δq_j·s·T_hot + hA·T_amb)
    (s = dw/dT): T_j = A_j · (T_k + Σ_{i<j} β_i / A_{i+1}), A_j = Π_{i<j} α_i.
    """
    slope = blend.slope_per_k
    d = dq[k:stop]
    alpha = 1.0 - dt_s / c * (ha + d * slope)
    beta = dt_s / c * (q_hot[k:stop] + d * slope * blend.hot_map_c + ha * ambient_c)
    log_a = np.cumsum(np.log(alpha))
    over = np.flatnonzero(np.abs(log_a) > MAX_LOG_SPAN)
    m = alpha.size if over.size == 0 else max(1, int(over[0]))
    log_a = log_a[:m]
    big_a = np.exp(log_a)  # A_{j+1}, j = 0…m−1
    new = big_a * (temperature[k] + np.cumsum(beta[:m] / big_a))
    reached = np.flatnonzero(new >= blend.hot_map_c)
    end = k + m if reached.size == 0 else k + int(reached[0]) + 1
    temperature[k + 1:end + 1] = new[:end - k]
    if temperature[end] > thermostat_c:  # one step from below T_hot past the thermostat: the radiator clips it
        radiator[end - 1] = c * (temperature[end] - thermostat_c)
        temperature[end] = thermostat_c
    return end


def warm_up_reference(inputs: HeatInputs, dt_s: float, start_c: float, ambient_c: float, params: ThermalParameters,
                      blend: MapBlend) -> WarmUp:
    """The same run by the plain loop over intervals: the definition :func:`warm_up` is tested against."""
    _check(inputs, dt_s, start_c, params, blend)
    n = inputs.hot_fuel_kg_s.size
    keep = 1.0 - params.exhaust_heat_fraction
    c, ha = params.heat_capacity_j_k, params.ambient_conductance_w_k
    temperature = np.empty(n + 1)
    temperature[0] = start_c
    weight, fuel, heat_in, ambient, radiator = (np.zeros(n) for _ in range(5))
    for j in range(n):
        t = temperature[j]
        w = 0.0 if t >= blend.hot_map_c else (blend.hot_map_c - t) * blend.slope_per_k
        weight[j] = w
        fuel[j] = inputs.hot_fuel_kg_s[j] + w * (inputs.cold_fuel_kg_s[j] - inputs.hot_fuel_kg_s[j])
        heat_in[j] = keep * (inputs.hot_heat_w[j] + w * (inputs.cold_heat_w[j] - inputs.hot_heat_w[j])) * dt_s
        ambient[j] = ha * (t - ambient_c) * dt_s
        free = t + (heat_in[j] - ambient[j]) / c
        radiator[j] = c * max(free - params.thermostat_c, 0.0)
        temperature[j + 1] = min(free, params.thermostat_c)
    return WarmUp(dt_s=dt_s, temperature_c=temperature, weight=weight, fuel_rate_kg_s=fuel, heat_in_j=heat_in,
                  heat_to_ambient_j=ambient, heat_to_radiator_j=radiator, heat_capacity_j_k=c)


FIT_METHODS = ("heat_capacity", "cold_excess", "heat_capacity_and_cold_excess")
"""What a warm-up fit adjusts: the heat capacity C alone or the cold excess scale k alone (either to the
total cold/hot ratio), or both (to the ratio of every phase)."""

CAPACITY_BOUNDS_J_K = (1e3, 1e9)
"""Heat capacities a fit searches [J/K]: from a few kilograms of metal to an engine that never warms up."""

EXCESS_BOUNDS = (0.0, 10.0)
"""Cold excess scales a fit searches [-]."""


class FitOutOfReach(ValueError):
    """The measured ratios lie outside what the fitted parameters can give."""


@dataclass(frozen=True)
class WarmUpFit:
    """How a warm-up was fitted to measured cold and hot fuel, and how close it came."""

    method: str
    """One of :data:`FIT_METHODS`."""
    target_ratio: dict[str, float]
    """Measured cold-start fuel / hot-start fuel per phase and 'total' [-]."""
    prior: dict
    """Heat capacity [J/K], cold excess scale [-] and the modelled ratios before the fit."""
    fitted: dict
    """The same after the fit."""
    heat_capacity_only_range: tuple[float, float]
    """Total cold/hot ratios a heat capacity alone can give over :data:`CAPACITY_BOUNDS_J_K` [-]."""
    evaluations: int
    """Warm-up runs the fit needed."""


def phase_ratios(run: WarmUp, hot_fuel_kg_s: np.ndarray, phase_index: np.ndarray, phase_names) -> dict[str, float]:
    """Cold-start fuel / hot fuel of the same run, per phase and 'total' [-]."""
    out = {}
    for j, name in enumerate(phase_names):
        mask = phase_index == j
        out[name] = float(run.fuel_rate_kg_s[mask].sum() / hot_fuel_kg_s[mask].sum())
    out["total"] = float(run.fuel_rate_kg_s.sum() / hot_fuel_kg_s.sum())
    return out


def fit_warm_up(inputs: HeatInputs, dt_s: float, start_c: float, ambient_c: float, params: ThermalParameters,
                blend: MapBlend, phase_index: np.ndarray, phase_names, targets: dict[str, float],
                method: str = "heat_capacity") -> tuple[ThermalParameters, MapBlend, WarmUpFit]:
    """Fit the warm-up so that the run's modelled cold/hot fuel ratios equal measured ones.

    ``heat_capacity``: C alone, to ``targets["total"]`` (a root search, :func:`scipy.optimize.brentq`: a larger
    heat capacity warms up more slowly, so the ratio rises with C where the cold map costs more). One
    measured ratio fixes one parameter; the phases are then predictions.
    ``cold_excess``: k alone, to ``targets["total"]``, C kept: how large the cold penalty starts, when the
    cold map's own excess cannot reach the measured ratio at any warm-up speed.
    ``heat_capacity_and_cold_excess``: C and k together, to the ratio of every phase (least squares,
    :func:`scipy.optimize.least_squares`): how early the penalty falls (C) and how large it starts (k).
    Raises :class:`FitOutOfReach` naming what the parameters can reach when the targets lie outside it.
    """
    from scipy.optimize import brentq, least_squares

    if method not in FIT_METHODS:
        raise ValueError(f"unknown fit method {method!r}; choose one of {', '.join(FIT_METHODS)}")
    hot = inputs.hot_fuel_kg_s
    count = [0]
    lo = max(CAPACITY_BOUNDS_J_K[0], 2.5 * dt_s * _thermal_slope_w_k(
        inputs, params, replace(blend, cold_excess_scale=max(blend.cold_excess_scale, EXCESS_BOUNDS[1]))))
    hi = CAPACITY_BOUNDS_J_K[1]

    def ratios(capacity: float, excess: float) -> dict[str, float]:
        count[0] += 1
        run = warm_up(inputs, dt_s, start_c, ambient_c, replace(params, heat_capacity_j_k=capacity),
                      replace(blend, cold_excess_scale=excess))
        return phase_ratios(run, hot, phase_index, phase_names)

    def state(capacity: float, excess: float) -> dict:
        return {"heat_capacity_J_K": capacity, "cold_excess_scale": excess, "ratio": ratios(capacity, excess)}

    prior = state(params.heat_capacity_j_k, blend.cold_excess_scale)
    k0 = blend.cold_excess_scale
    ends = (ratios(lo, k0)["total"], ratios(hi, k0)["total"])
    reach = (min(ends), max(ends))
    if method == "heat_capacity":
        target = targets["total"]
        if not reach[0] <= target <= reach[1]:
            raise FitOutOfReach(f"the measured total cold/hot fuel ratio {target:.4f} is out of reach of the heat "
                                f"capacity alone: {lo:.3g}–{hi:.3g} J/K give {reach[0]:.4f}–{reach[1]:.4f} (the cold "
                                f"map's excess over the hot one bounds it); fit the cold excess too "
                                f"(heat_capacity_and_cold_excess) with the measured phases")
        capacity = float(brentq(lambda x: ratios(x, k0)["total"] - target, lo, hi, rtol=1e-12, xtol=1e-9))
        excess = k0
    elif method == "cold_excess":
        target = targets["total"]
        capacity = params.heat_capacity_j_k
        k_lo, k_hi = EXCESS_BOUNDS
        r_lo, r_hi = ratios(capacity, k_lo)["total"], ratios(capacity, k_hi)["total"]
        if not min(r_lo, r_hi) <= target <= max(r_lo, r_hi):
            raise FitOutOfReach(f"the measured total cold/hot fuel ratio {target:.4f} is out of reach of the cold "
                                f"excess scale: {k_lo:g}–{k_hi:g} give {min(r_lo, r_hi):.4f}–{max(r_lo, r_hi):.4f} "
                                f"with the heat capacity {capacity:.4g} J/K")
        excess = float(brentq(lambda x: ratios(capacity, x)["total"] - target, k_lo, k_hi, rtol=1e-12, xtol=1e-12))
    else:
        names = list(phase_names)
        missing = [n for n in names if n not in targets]
        if missing:
            raise FitOutOfReach(f"fitting the cold excess needs the measured ratio of every phase; missing "
                                f"{', '.join(missing)}")

        def residuals(x):
            r = ratios(10.0 ** x[0], x[1])
            return [r[n] - targets[n] for n in names]

        x0 = [math.log10(min(max(params.heat_capacity_j_k, lo), hi)), min(max(k0, 0.5), EXCESS_BOUNDS[1])]
        solution = least_squares(residuals, x0, bounds=([math.log10(lo), EXCESS_BOUNDS[0]],
                                                        [math.log10(hi), EXCESS_BOUNDS[1]]),
                                 x_scale=[1.0, 1.0], diff_step=1e-6, xtol=1e-12, ftol=1e-12, gtol=1e-12)
        capacity, excess = float(10.0 ** solution.x[0]), float(solution.x[1])
        worst = max(abs(v) for v in residuals(solution.x))
        if worst > 5e-4:
            raise FitOutOfReach(f"the measured cold/hot ratios per phase ({', '.join(f'{n} {targets[n]:.4f}' for n in names)}) "
                                f"are out of reach: the closest fit (C {capacity:.4g} J/K, cold excess scale "
                                f"{excess:.3f}) misses one by {worst:.4f}")
    fitted_params = replace(params, heat_capacity_j_k=capacity)
    fitted_blend = replace(blend, cold_excess_scale=excess)
    fit = WarmUpFit(method=method, target_ratio=dict(targets), prior=prior, fitted=state(capacity, excess),
                    heat_capacity_only_range=reach, evaluations=count[0])
    return fitted_params, fitted_blend, fit
