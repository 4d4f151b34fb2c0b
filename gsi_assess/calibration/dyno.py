"""A virtual chassis dynamometer: pedal-ramp recordings generated from a known engine.

It reproduces the study's mapping test (section 2.1) closely enough to exercise the
whole calibration and to test it against a known truth:

* the dynamometer holds a road-speed set-point (closed-loop speed control) while the
  pedal ramps from 0 to 100 % over 2 minutes, holds, and returns to 0 over 2 minutes;
* a pedal map gives no positive tractive force below about 25 % pedal and saturates at
  about 70 % (the study's observation), i.e. full-load torque from there on;
* the engine is a "truth" object with ``fuel_rate_kg_s(omega, net_torque)``,
  ``full_load_net_torque_nm(omega)`` and ``idle_fuel_rate_kg_s()`` (a vehicle plugin
  offers it as :attr:`gsi_assess.contract.VehicleSpec.truth_engine`);
* the fuel is measured like the study's CO2 tracer: tailpipe CO2 concentration with a
  dead time and a first-order lag (analyser transport and response), and the exhaust
  volume flow; or, optionally, as a fuel-flow signal with the same delay and lag;
* at low load the fuel rate is higher on the rising ramp than on the falling one
  (hysteresis, e.g. turbocharger and EGR transients); the generator puts the engine's
  steady-state value midway, so averaging the two directions recovers it;
* seeded measurement noise on every signal and a small speed-controller excursion at
  every change of the pedal's rate.

Everything here is SI inside; the written CSV uses the recording format's trade units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from scipy.signal import lfilter

from ..units import G_PER_KG, KMH_PER_M_S, M3_PER_L, RPM_PER_RAD_S
from .recording import RampTest, co2_pct_from_fuel, fuel_from_co2


@dataclass(frozen=True)
class PedalMap:
    """Pedal position → net engine torque, shaped on the study's observations."""

    threshold_pct: float = 25.0
    """No positive tractive force at or below this pedal position [%] (study: '> 25 %')."""
    saturation_pct: float = 70.0
    """Full-load torque at and above this pedal position [%] (study: 'approximately 70 %')."""
    exponent: float = 1.2
    """Progression between the two: load fraction = ((p − threshold)/(saturation − threshold))^exponent."""
    drag_fraction: float = 0.08
    """Net torque with the pedal released, as a fraction of full load (negative: the dynamometer
    drives the engine) [-]."""

    def load_fraction(self, pedal_pct: np.ndarray) -> np.ndarray:
        """Fraction of full-load net torque [-], 0 at and below the threshold."""
        x = (np.asarray(pedal_pct, dtype=float) - self.threshold_pct) / (self.saturation_pct - self.threshold_pct)
        return np.clip(x, 0.0, 1.0) ** self.exponent

    def net_torque_nm(self, pedal_pct: np.ndarray, full_load_nm: np.ndarray) -> np.ndarray:
        """Net engine torque [N·m]: negative (drag) below the threshold, up to full load above it."""
        p = np.asarray(pedal_pct, dtype=float)
        below = -self.drag_fraction * full_load_nm * (1.0 - np.clip(p / self.threshold_pct, 0.0, 1.0))
        return np.where(p <= self.threshold_pct, below, self.load_fraction(p) * full_load_nm)


@dataclass(frozen=True)
class DynoSettings:
    """How the virtual dynamometer runs a test and measures it."""

    hz: float = 10.0
    """Recording rate [Hz] (the study: 10 Hz)."""
    settle_s: float = 10.0
    """Steady running at 0 % pedal before the ramp [s]."""
    ramp_up_s: float = 120.0
    """Pedal 0 → 100 % [s] (the study: 2 minutes)."""
    hold_s: float = 10.0
    """Pedal held at 100 % [s] (the study: 'held briefly')."""
    ramp_down_s: float = 120.0
    """Pedal 100 → 0 % [s] (the study: 2 minutes)."""
    tail_s: float = 10.0
    """Steady running at 0 % pedal after the ramp [s]."""
    idle_s: float = 60.0
    """Length of the idle recording (gear 0, standstill) [s]."""
    pedal_map: PedalMap = field(default_factory=PedalMap)
    fuel_signal: Literal["co2", "fuel"] = "co2"
    """``co2``: tailpipe CO2 [%] and exhaust flow [l/s] (the study's tracer method); ``fuel``: fuel flow [g/s]."""
    tracer_dead_time_s: float = 1.5
    """Transport delay of the fuel signal (CO2 analyser or fuel meter) [s]."""
    tracer_time_constant_s: float = 1.0
    """First-order response time constant of the fuel signal [s]."""
    hysteresis_fraction: float = 0.05
    """Fuel rate on the rising ramp is higher, on the falling ramp lower, by this fraction at zero load [-]."""
    hysteresis_load: float = 0.35
    """Load fraction at which the hysteresis has faded out [-]."""
    speed_noise_kmh: float = 0.05
    force_noise_n: float = 8.0
    force_noise_rel: float = 0.005
    fuel_noise_g_s: float = 0.005
    fuel_noise_rel: float = 0.01
    co2_noise_pct: float = 0.01
    """Noise of the CO2 signal [volume %, absolute]."""
    flow_noise_rel: float = 0.01
    speed_transient_kmh: float = 0.6
    """Peak speed excursion of the speed control when the pedal's rate changes [km/h]."""
    speed_transient_s: float = 1.5
    """Time to that peak; it then decays with the same time constant [s]."""
    displacement_m3: float | None = None
    """Swept volume for the exhaust-flow model [m³]; default: the engine's ``DISPLACEMENT_M3`` or 1.6 l."""
    volumetric_efficiency: float = 0.9
    full_load_boost_ratio: float = 1.8
    """Intake density at full load / at zero load (turbocharging) [-]."""

    @property
    def ramp_duration_s(self) -> float:
        return self.settle_s + self.ramp_up_s + self.hold_s + self.ramp_down_s + self.tail_s


@dataclass(frozen=True, eq=False)
class SimulatedTest:
    """One generated test: the signals as they would be written to the CSV (trade units)."""

    gear: int
    setpoint_kmh: float
    time_s: np.ndarray
    speed_kmh: np.ndarray
    force_n: np.ndarray
    pedal_pct: np.ndarray
    fuel_g_s: np.ndarray | None
    co2_pct: np.ndarray | None
    exhaust_flow_l_s: np.ndarray | None
    truth_fuel_g_s: np.ndarray
    """Steady-state fuel rate of the truth engine at each sample (not written; for checks)."""
    seed: int
    carbon_mass_fraction: float

    @property
    def file_name(self) -> str:
        return "idle.csv" if self.gear == 0 else f"gear{self.gear}_{self.setpoint_kmh:03.0f}kmh.csv"

    def to_ramp_test(self, source: str | None = None) -> RampTest:
        """The test as :func:`~gsi_assess.calibration.recording.read_recording` would return it (no rounding)."""
        if self.fuel_g_s is not None:
            fuel = self.fuel_g_s / G_PER_KG
            how = "fuel_g_s column"
        else:
            fuel = fuel_from_co2(self.co2_pct, self.exhaust_flow_l_s * M3_PER_L, self.carbon_mass_fraction)
            how = "carbon balance from co2_pct and exhaust_flow_l_s"
        n = len(self.time_s)
        return RampTest(source=source or self.file_name, gear=self.gear, setpoint_m_s=self.setpoint_kmh / KMH_PER_M_S,
                        time_s=self.time_s, speed_m_s=self.speed_kmh / KMH_PER_M_S, force_n=self.force_n,
                        pedal_frac=self.pedal_pct / 100.0, fuel_kg_s=fuel, line=np.arange(1, n + 1), fuel_source=how)

    def write_csv(self, path: str | Path, header: list[str] = ()) -> Path:
        """Write the recording in the gsi-assess format (FORMAT.md), with ``#`` provenance lines."""
        path = Path(path)
        lines = [f"# {h}" for h in header]
        lines += [f"# gear: {self.gear}", f"# speed_setpoint_kmh: {self.setpoint_kmh:g}"]
        cols = ["time_s", "speed_kmh", "force_N", "pedal_pct"]
        data = [np.char.mod("%.1f", self.time_s), np.char.mod("%.2f", self.speed_kmh),
                np.char.mod("%.1f", self.force_n), np.char.mod("%.1f", self.pedal_pct)]
        if self.fuel_g_s is not None:
            cols.append("fuel_g_s")
            data.append(np.char.mod("%.4f", self.fuel_g_s))
        else:
            cols += ["co2_pct", "exhaust_flow_l_s"]
            data += [np.char.mod("%.3f", self.co2_pct), np.char.mod("%.2f", self.exhaust_flow_l_s)]
        lines.append(",".join(cols))
        body = np.char.add(data[0], "")
        for column in data[1:]:
            body = np.char.add(np.char.add(body, ","), column)
        lines.extend(body.tolist())
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        return path


def pedal_trace(settings: DynoSettings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time [s], pedal [%] and ramp direction (+1 rising, −1 falling, 0 otherwise) of one test."""
    s = settings
    n = int(round(s.ramp_duration_s * s.hz))
    t = np.arange(n) / s.hz
    t1 = s.settle_s
    t2 = t1 + s.ramp_up_s
    t3 = t2 + s.hold_s
    t4 = t3 + s.ramp_down_s
    pedal = np.interp(t, [0.0, t1, t2, t3, t4, s.ramp_duration_s], [0.0, 0.0, 100.0, 100.0, 0.0, 0.0])
    direction = np.where((t > t1) & (t < t2), 1, np.where((t > t3) & (t < t4), -1, 0)).astype(np.int8)
    return t, pedal, direction


def _rate_changes(settings: DynoSettings) -> list[tuple[float, float]]:
    """(time, sign) of every change of the pedal's rate: where the speed control is disturbed."""
    s = settings
    t1 = s.settle_s
    t2 = t1 + s.ramp_up_s
    t3 = t2 + s.hold_s
    t4 = t3 + s.ramp_down_s
    return [(t1, 1.0), (t2, -1.0), (t3, -1.0), (t4, 1.0)]


def _lag(signal: np.ndarray, settings: DynoSettings) -> np.ndarray:
    """Dead time then first-order lag, starting from steady state."""
    delay = int(round(settings.tracer_dead_time_s * settings.hz))
    delayed = np.concatenate([np.full(delay, signal[0]), signal[:len(signal) - delay]]) if delay else signal
    if settings.tracer_time_constant_s <= 0:
        return delayed
    alpha = 1.0 - math.exp(-1.0 / (settings.hz * settings.tracer_time_constant_s))
    out, _ = lfilter([alpha], [1.0, alpha - 1.0], delayed, zi=[(1.0 - alpha) * delayed[0]])
    return out


def _exhaust_flow_m3_s(engine, omega: np.ndarray, load: np.ndarray, settings: DynoSettings) -> np.ndarray:
    """Exhaust volume flow at standard conditions [m³/s]: swept volume × speed × filling (fuel volume neglected)."""
    vd = settings.displacement_m3 or getattr(engine, "DISPLACEMENT_M3", None) or 1.6e-3
    filling = settings.volumetric_efficiency * (1.0 + (settings.full_load_boost_ratio - 1.0) * load)
    return vd * omega / (4.0 * math.pi) * filling


def _rng(seed: int, gear: int, speed_kmh: float) -> np.random.Generator:
    # One stream per test, so a test's noise does not depend on which other tests are generated.
    return np.random.default_rng([int(seed), int(gear), int(round(speed_kmh * 10))])


def simulate_test(engine, vehicle, gear: int, speed_kmh: float, settings: DynoSettings = DynoSettings(),
                  seed: int = 0) -> SimulatedTest:
    """One pedal-ramp test of ``engine`` in ``vehicle``'s ``gear`` at a steady ``speed_kmh``."""
    s = settings
    rng = _rng(seed, gear, speed_kmh)
    t, pedal, direction = pedal_trace(s)
    n = len(t)
    # Speed control: the set-point, disturbed where the pedal's rate changes.
    speed_kmh_true = np.full(n, float(speed_kmh))
    for tb, sign in _rate_changes(s):
        dt = np.clip(t - tb, 0.0, None) / s.speed_transient_s
        speed_kmh_true += sign * s.speed_transient_kmh * dt * np.exp(1.0 - dt)
    v = speed_kmh_true / KMH_PER_M_S
    omega = v * vehicle.engine_speed_per_road_speed(gear)
    full = np.asarray(engine.full_load_net_torque_nm(omega), dtype=float)
    torque = s.pedal_map.net_torque_nm(pedal, full)
    load = s.pedal_map.load_fraction(pedal)
    force = torque * vehicle.overall_ratio(gear) / vehicle.wheel_radius_m

    steady = np.asarray(engine.fuel_rate_kg_s(omega, np.maximum(torque, 0.0)), dtype=float)
    # Below the threshold the fuelling falls to zero (overrun cut-off) with the pedal.
    zero_load = np.asarray(engine.fuel_rate_kg_s(omega, np.zeros(n)), dtype=float)
    closed = np.clip(pedal / s.pedal_map.threshold_pct, 0.0, 1.0)
    steady = np.where(pedal <= s.pedal_map.threshold_pct, zero_load * closed, steady)
    hysteresis = s.hysteresis_fraction * np.clip(1.0 - load / s.hysteresis_load, 0.0, 1.0)
    actual = steady * (1.0 + direction * hysteresis)

    wc = vehicle.fuel.carbon_mass_fraction
    speed_meas = speed_kmh_true + rng.normal(0.0, s.speed_noise_kmh, n)
    force_meas = force + rng.normal(0.0, 1.0, n) * (s.force_noise_n + s.force_noise_rel * np.abs(force))
    pedal_meas = np.round(pedal, 1)
    fuel_g_s = co2 = flow_l_s = None
    if s.fuel_signal == "fuel":
        measured = _lag(actual * G_PER_KG, s)
        fuel_g_s = measured + rng.normal(0.0, 1.0, n) * (s.fuel_noise_g_s + s.fuel_noise_rel * np.abs(measured))
    else:
        flow = _exhaust_flow_m3_s(engine, omega, load, s)
        co2_true = co2_pct_from_fuel(actual, flow, wc)
        co2 = np.maximum(_lag(co2_true, s) + rng.normal(0.0, s.co2_noise_pct, n), 0.0)
        flow_l_s = flow / M3_PER_L * (1.0 + rng.normal(0.0, s.flow_noise_rel, n))
    return SimulatedTest(gear=gear, setpoint_kmh=float(speed_kmh), time_s=t, speed_kmh=speed_meas,
                         force_n=force_meas, pedal_pct=pedal_meas, fuel_g_s=fuel_g_s, co2_pct=co2,
                         exhaust_flow_l_s=flow_l_s, truth_fuel_g_s=steady * G_PER_KG, seed=seed,
                         carbon_mass_fraction=wc)


def simulate_idle(engine, vehicle, settings: DynoSettings = DynoSettings(), seed: int = 0) -> SimulatedTest:
    """An idle recording: gear 0, standstill, pedal released, for the idle fuelling."""
    s = settings
    rng = _rng(seed, 0, 0.0)
    n = int(round(s.idle_s * s.hz))
    t = np.arange(n) / s.hz
    idle = float(engine.idle_fuel_rate_kg_s())
    wc = vehicle.fuel.carbon_mass_fraction
    fuel_g_s = co2 = flow_l_s = None
    if s.fuel_signal == "fuel":
        fuel_g_s = idle * G_PER_KG + rng.normal(0.0, 1.0, n) * (s.fuel_noise_g_s + s.fuel_noise_rel * idle * G_PER_KG)
    else:
        flow = _exhaust_flow_m3_s(engine, np.full(n, vehicle.idle_speed_rad_s), np.zeros(n), s)
        co2 = np.maximum(co2_pct_from_fuel(np.full(n, idle), flow, wc) + rng.normal(0.0, s.co2_noise_pct, n), 0.0)
        flow_l_s = flow / M3_PER_L * (1.0 + rng.normal(0.0, s.flow_noise_rel, n))
    return SimulatedTest(gear=0, setpoint_kmh=0.0, time_s=t, speed_kmh=np.zeros(n),
                         force_n=rng.normal(0.0, s.force_noise_n, n), pedal_pct=np.zeros(n), fuel_g_s=fuel_g_s,
                         co2_pct=co2, exhaust_flow_l_s=flow_l_s, truth_fuel_g_s=np.full(n, idle * G_PER_KG),
                         seed=seed, carbon_mass_fraction=wc)


def default_setpoints_kmh(vehicle, gear: int, count: int = 6, rpm_range: tuple[float, float] = (1000.0, 3500.0),
                          step_kmh: float = 5.0) -> list[float]:
    """Road-speed set-points for ``gear``: ``count`` engine speeds spread evenly over ``rpm_range``,
    rounded to multiples of ``step_kmh`` (duplicates removed), each within the engine's speed range."""
    k = vehicle.engine_speed_per_road_speed(gear)
    lo = max(rpm_range[0], vehicle.min_drive_speed_rad_s * RPM_PER_RAD_S)
    hi = min(rpm_range[1], vehicle.max_speed_rad_s * RPM_PER_RAD_S)
    speeds = []
    for rpm in np.linspace(lo, hi, count):
        v = round(rpm / RPM_PER_RAD_S / k * KMH_PER_M_S / step_kmh) * step_kmh
        omega = v / KMH_PER_M_S * k
        if v > 0 and vehicle.min_drive_speed_rad_s <= omega <= vehicle.max_speed_rad_s and v not in speeds:
            speeds.append(float(v))
    return speeds


def simulate_campaign(engine, vehicle, gears: list[int], *, speeds_kmh: dict[int, list[float]] | None = None,
                      settings: DynoSettings = DynoSettings(), seed: int = 0,
                      idle: bool = True) -> list[SimulatedTest]:
    """Ramp tests of every gear at its set-points (default :func:`default_setpoints_kmh`), plus an idle test."""
    tests = []
    for gear in gears:
        speeds = (speeds_kmh or {}).get(gear) or default_setpoints_kmh(vehicle, gear)
        tests.extend(simulate_test(engine, vehicle, gear, v, settings, seed) for v in speeds)
    if idle:
        tests.append(simulate_idle(engine, vehicle, settings, seed))
    return tests


def provenance_lines(vehicle_name: str, engine_name: str, settings: DynoSettings, seed: int) -> list[str]:
    """The ``#`` header of a generated recording: what made it and with which settings."""
    s = settings
    pm = s.pedal_map
    return [
        "SYNTHETIC recording from the gsi-assess virtual chassis dynamometer (gsi_assess/calibration/dyno.py)",
        f"vehicle: {vehicle_name}; truth engine: {engine_name}; noise seed {seed}",
        f"test: {s.settle_s:g} s steady, pedal 0->100 % over {s.ramp_up_s:g} s, hold {s.hold_s:g} s, "
        f"100->0 % over {s.ramp_down_s:g} s, {s.tail_s:g} s steady; {s.hz:g} Hz",
        f"pedal map: no positive force at or below {pm.threshold_pct:g} %, full load from {pm.saturation_pct:g} %",
        f"fuel signal: {s.fuel_signal}; dead time {s.tracer_dead_time_s:g} s, lag time constant "
        f"{s.tracer_time_constant_s:g} s; hysteresis +/-{s.hysteresis_fraction * 100:g} % at zero load, "
        f"none above {s.hysteresis_load * 100:g} % load",
    ]

