"""Known-truth engines unlike the Berlingo plugin's, for testing the calibration's intervals.

Each engine offers what the virtual chassis dynamometer needs (``fuel_rate_kg_s(omega, torque)``,
``full_load_net_torque_nm(omega)``, ``idle_fuel_rate_kg_s()``, ``DISPLACEMENT_M3``) and
``for_gear(g)``: the engine as seen through gear g's driveline (the same object unless the
driveline losses depend on the gear). SI throughout: ω in rad/s, torques in N·m, fuel in kg/s.
They are SYNTHETIC: made to differ from the Berlingo's Willans-line diesel in the ways a
quadratic surface per gear, extrapolated through engine speed × net torque, can get wrong.

* :class:`ThrottledPetrol` — a spark-ignition engine: pumping losses that fall with load,
  indicated efficiency peaking at mid speed, enrichment near full load;
* :class:`TurboLagDiesel` — a diesel whose map has local features a quadratic cannot follow:
  poor combustion at low speed and high load before the turbocharger builds boost, and a
  sweet-spot island;
* :class:`GearLossDiesel` — a diesel whose driveline efficiency and drag differ from gear to
  gear, which breaks the extrapolation's assumption that fuel depends on engine speed and net
  torque alone.

``draw(rng)`` returns a member of the family with parameters drawn around the nominal ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

LHV_J_KG = 42.7e6
"""Lower heating value [J/kg] (diesel; used for the petrol too: only ratios matter here)."""


def _rpm(omega):
    return np.asarray(omega, dtype=float) * 60.0 / (2.0 * math.pi)


def _rad_s(rpm):
    return np.asarray(rpm, dtype=float) * 2.0 * math.pi / 60.0


DIESEL_FULL_LOAD_RPM = (800, 1000, 1250, 1500, 1750, 2000, 2500, 3000, 3500, 4000, 4500, 4750)
DIESEL_FULL_LOAD_NM = (95, 130, 170, 200, 215, 215, 205, 192, 175, 157.6, 125, 105)
"""Full-load brake torque of the diesels [N·m]: the Berlingo plugin's curve (a 1.6 l turbodiesel)."""


def _diesel_full_brake(omega):
    return np.interp(_rpm(omega), DIESEL_FULL_LOAD_RPM, DIESEL_FULL_LOAD_NM, left=0.0, right=0.0)


def _friction_nm(omega, fmep_0_pa: float, slope_pa_per_krpm: float, displacement_m3: float):
    """Friction torque [N·m] of a four-stroke from a friction mean effective pressure rising with speed."""
    return (fmep_0_pa + slope_pa_per_krpm * _rpm(omega) / 1000.0) * displacement_m3 / (4.0 * math.pi)


@dataclass(frozen=True)
class ThrottledPetrol:
    """Spark-ignition engine: fuel ∝ (brake + friction + pumping) power / indicated efficiency."""

    DISPLACEMENT_M3: float = 1.6e-3
    eta_peak: float = 0.37
    """Indicated efficiency at its best speed [-]."""
    eta_best_rpm: float = 2800.0
    eta_curvature: float = 0.10
    """Relative efficiency loss 2500 rpm away from the best speed [-]."""
    fmep_0_pa: float = 0.9e5
    fmep_slope_pa_per_krpm: float = 0.25e5
    pmep_idle_pa: float = 0.85e5
    """Pumping mean effective pressure at closed throttle [Pa]; it falls linearly to 0 at full load."""
    enrichment: float = 0.15
    """Extra fuel at full load from enrichment [-], starting at 85 % load."""
    accessory_w: float = 600.0
    driveline_efficiency: float = 0.93
    peak_torque_nm: float = 190.0

    def for_gear(self, gear: int) -> "ThrottledPetrol":
        return self

    def _full_brake(self, omega):
        rpm = _rpm(omega)
        shape = np.interp(rpm, [700, 1000, 1500, 2500, 3500, 4500, 5500, 6000],
                          [0.55, 0.62, 0.75, 0.9, 1.0, 0.97, 0.85, 0.75], left=0.0, right=0.0)
        return shape * self.peak_torque_nm

    def full_load_net_torque_nm(self, omega):
        return self._full_brake(omega) * self.driveline_efficiency

    def fuel_rate_kg_s(self, omega, net_torque):
        omega = np.asarray(omega, dtype=float)
        brake = np.maximum(np.asarray(net_torque, dtype=float), 0.0) / self.driveline_efficiency
        rpm = _rpm(omega)
        full = np.maximum(self._full_brake(omega), 1.0)
        load = np.clip(brake / full, 0.0, 1.2)
        friction = _friction_nm(omega, self.fmep_0_pa, self.fmep_slope_pa_per_krpm, self.DISPLACEMENT_M3)
        pumping = self.pmep_idle_pa * np.clip(1.0 - load, 0.0, 1.0) * self.DISPLACEMENT_M3 / (4.0 * math.pi)
        eta = self.eta_peak * (1.0 - self.eta_curvature * ((rpm - self.eta_best_rpm) / 2500.0) ** 2)
        rich = 1.0 + self.enrichment * np.clip((load - 0.85) / 0.15, 0.0, 1.0) ** 2
        power = omega * (brake + friction + pumping) * rich + self.accessory_w
        return power / (eta * LHV_J_KG)

    def idle_fuel_rate_kg_s(self):
        return float(self.fuel_rate_kg_s(_rad_s(750.0), 0.0))

    def draw(self, rng: np.random.Generator) -> "ThrottledPetrol":
        return replace(self, eta_peak=self.eta_peak * rng.uniform(0.93, 1.07),
                       eta_best_rpm=rng.uniform(2300.0, 3300.0), eta_curvature=rng.uniform(0.05, 0.2),
                       pmep_idle_pa=self.pmep_idle_pa * rng.uniform(0.8, 1.2),
                       fmep_slope_pa_per_krpm=self.fmep_slope_pa_per_krpm * rng.uniform(0.8, 1.2),
                       enrichment=rng.uniform(0.05, 0.25))


@dataclass(frozen=True)
class TurboLagDiesel:
    """A Willans-line diesel with two local features: a low-speed, high-load penalty and a sweet spot."""

    DISPLACEMENT_M3: float = 1.56e-3
    eta_i: float = 0.45
    fmep_0_pa: float = 0.85e5
    fmep_slope_pa_per_krpm: float = 0.2e5
    accessory_w: float = 550.0
    driveline_efficiency: float = 0.92
    lag_penalty: float = 0.08
    """Extra fuel at full load around :attr:`lag_rpm` [-] (no boost yet)."""
    lag_rpm: float = 1300.0
    lag_width_rpm: float = 300.0
    island_gain: float = 0.04
    """Fuel saved in the sweet-spot island [-]."""
    island_rpm: float = 2000.0
    island_load: float = 0.6

    def for_gear(self, gear: int) -> "TurboLagDiesel":
        return self

    def full_load_net_torque_nm(self, omega):
        return _diesel_full_brake(omega) * self.driveline_efficiency

    def fuel_rate_kg_s(self, omega, net_torque):
        omega = np.asarray(omega, dtype=float)
        brake = np.maximum(np.asarray(net_torque, dtype=float), 0.0) / self.driveline_efficiency
        rpm = _rpm(omega)
        load = np.clip(brake / np.maximum(_diesel_full_brake(omega), 1.0), 0.0, 1.2)
        friction = _friction_nm(omega, self.fmep_0_pa, self.fmep_slope_pa_per_krpm, self.DISPLACEMENT_M3)
        lag = self.lag_penalty * load ** 2 * np.exp(-((rpm - self.lag_rpm) / self.lag_width_rpm) ** 2)
        island = self.island_gain * np.exp(-((rpm - self.island_rpm) / 500.0) ** 2
                                           - ((load - self.island_load) / 0.2) ** 2)
        power = omega * (brake + friction) * (1.0 + lag - island) + self.accessory_w
        return power / (self.eta_i * LHV_J_KG)

    def idle_fuel_rate_kg_s(self):
        return float(self.fuel_rate_kg_s(_rad_s(800.0), 0.0))

    def draw(self, rng: np.random.Generator) -> "TurboLagDiesel":
        return replace(self, eta_i=self.eta_i * rng.uniform(0.95, 1.05), lag_penalty=rng.uniform(0.04, 0.12),
                       lag_rpm=rng.uniform(1100.0, 1600.0), island_gain=rng.uniform(0.0, 0.06),
                       island_rpm=rng.uniform(1700.0, 2400.0), island_load=rng.uniform(0.4, 0.8))


@dataclass(frozen=True)
class GearLossDiesel:
    """A Willans-line diesel whose driveline efficiency and drag torque depend on the gear engaged."""

    DISPLACEMENT_M3: float = 1.56e-3
    eta_i: float = 0.46
    fmep_0_pa: float = 0.85e5
    fmep_slope_pa_per_krpm: float = 0.2e5
    accessory_w: float = 550.0
    efficiency_by_gear: tuple[float, ...] = (0.89, 0.91, 0.93, 0.94, 0.95)
    """Net / brake torque per gear [-] (lower gears: more tooth contacts loaded, more churning per km)."""
    drag_by_gear_nm: tuple[float, ...] = (3.0, 2.5, 2.0, 1.5, 1.0)
    """Load-independent drag referred to the engine per gear [N·m]."""
    gear: int | None = None
    """The gear this view is for (None: the engine alone, 4th gear's losses)."""

    def for_gear(self, gear: int) -> "GearLossDiesel":
        return replace(self, gear=gear)

    def _losses(self):
        g = (self.gear or 4) - 1
        return self.efficiency_by_gear[g], self.drag_by_gear_nm[g]

    def full_load_net_torque_nm(self, omega):
        eta, drag = self._losses()
        return np.maximum(_diesel_full_brake(omega) * eta - drag, 0.0)

    def fuel_rate_kg_s(self, omega, net_torque):
        eta, drag = self._losses()
        omega = np.asarray(omega, dtype=float)
        brake = (np.maximum(np.asarray(net_torque, dtype=float), 0.0) + drag) / eta
        friction = _friction_nm(omega, self.fmep_0_pa, self.fmep_slope_pa_per_krpm, self.DISPLACEMENT_M3)
        power = omega * (brake + friction) * (1.0 + 0.04 * (brake / 215.0) ** 2) + self.accessory_w
        return power / (self.eta_i * LHV_J_KG)

    def idle_fuel_rate_kg_s(self):
        g = replace(self, drag_by_gear_nm=(0.0,) * 5, efficiency_by_gear=(1.0,) * 5)
        return float(g.fuel_rate_kg_s(_rad_s(800.0), 0.0))

    def draw(self, rng: np.random.Generator) -> "GearLossDiesel":
        spread = rng.uniform(0.02, 0.08)
        top = rng.uniform(0.94, 0.97)
        eff = tuple(float(top - spread * (4 - k) / 4) for k in range(5))
        drag = tuple(float(rng.uniform(0.5, 4.0) * (5 - k) / 5) for k in range(5))
        return replace(self, eta_i=self.eta_i * rng.uniform(0.95, 1.05), efficiency_by_gear=eff, drag_by_gear_nm=drag)


@dataclass(frozen=True)
class GearView:
    """A gear-independent engine (e.g. a vehicle plugin's truth engine module) with ``for_gear``."""

    engine: object

    def for_gear(self, gear: int):
        return self.engine

    def draw(self, rng: np.random.Generator) -> "GearView":
        return self


class TruthModel:
    """A vehicle model straight from an engine family member: ω = v·i/r, T = F·r/i in each gear's view."""

    backend = "truth_engine"

    def __init__(self, engine, vehicle) -> None:
        self.engine = engine
        self.ratios = {g: vehicle.overall_ratio(g) for g in range(1, vehicle.gear_count + 1)}
        self.radius = vehicle.wheel_radius_m
        self.idle_fuel_rate_kg_s = float(engine.for_gear(1).idle_fuel_rate_kg_s())

    def fuel_rate_kg_s(self, gear, speed_m_s, force_n):
        omega = np.asarray(speed_m_s) * self.ratios[gear] / self.radius
        torque = np.asarray(force_n) * self.radius / self.ratios[gear]
        return np.asarray(self.engine.for_gear(gear).fuel_rate_kg_s(omega, torque), dtype=float)

    def describe(self) -> dict:
        return {"backend": self.backend}
