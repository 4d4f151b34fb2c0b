"""The vehicle as the simulation sees it, in SI units.

The dossier describes a vehicle in the units of the trade (see
:mod:`gsi_assess.dossier`); :meth:`gsi_assess.dossier.VehicleSection.to_vehicle`
turns that into a :class:`Vehicle`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .units import MOLAR_MASS_C_G_MOL, MOLAR_MASS_CO2_G_MOL, M3_PER_L


@dataclass(frozen=True)
class Fuel:
    """Fuel properties used for volumes and CO2."""

    kind: str
    """``diesel`` or ``petrol``."""
    density_kg_m3: float
    """Density at 15 °C [kg/m³]."""
    carbon_mass_fraction: float
    """Mass of carbon per mass of fuel [-]."""

    @property
    def density_kg_per_l(self) -> float:
        """Density [kg/l] (the unit of the R83/R101 formulas)."""
        return self.density_kg_m3 * M3_PER_L

    @property
    def co2_per_fuel(self) -> float:
        """Mass of CO2 per mass of fuel burnt completely [-]."""
        return self.carbon_mass_fraction * MOLAR_MASS_CO2_G_MOL / MOLAR_MASS_C_G_MOL


@dataclass(frozen=True)
class FullLoadCurve:
    """Maximum net engine torque against engine speed (the study's torque limit)."""

    speed_rad_s: np.ndarray
    """Engine speeds [rad/s], increasing."""
    torque_nm: np.ndarray
    """Maximum net engine torque at each speed [N·m]."""

    def __call__(self, speed_rad_s: np.ndarray) -> np.ndarray:
        """Maximum net torque [N·m] at ``speed_rad_s``; 0 outside the curve's speed range."""
        return np.interp(speed_rad_s, self.speed_rad_s, self.torque_nm, left=0.0, right=0.0)


@dataclass(frozen=True)
class Vehicle:
    """Everything the backward-facing model needs about the vehicle."""

    name: str
    """Identifier, e.g. ``Citroen Berlingo LX 625 L1 1.6 HDi 90``."""
    test_mass_kg: float
    """Test mass [kg] (road-load and grade forces)."""
    inertia_mass_kg: float
    """Equivalent inertia mass [kg] (acceleration force, as set on the dynamometer)."""
    f0_n: float
    """Road-load constant term [N]."""
    f1_n_per_m_s: float
    """Road-load linear term [N/(m/s)]."""
    f2_n_per_m2_s2: float
    """Road-load quadratic term [N/(m/s)²]."""
    wheel_radius_m: float
    """Dynamic rolling radius of the driven wheels [m]."""
    gear_ratios: tuple[float, ...]
    """Gearbox ratio of each gear, 1st first: input (engine) speed / output speed [-]."""
    final_drive_ratio: float
    """Final-drive ratio: gearbox output speed / wheel speed [-]."""
    idle_speed_rad_s: float
    """Engine idle speed [rad/s]."""
    min_drive_speed_rad_s: float
    """Lowest engine speed at which the engine can pull in gear [rad/s]; below it in
    1st gear the clutch slips, in higher gears the sample is infeasible."""
    max_speed_rad_s: float
    """Highest permitted engine speed [rad/s]."""
    cutoff_speed_rad_s: float
    """Overrun fuel cut-off is active above this engine speed [rad/s]."""
    full_load: FullLoadCurve
    """Maximum net engine torque curve."""
    fuel: Fuel
    """Fuel properties."""

    @property
    def gear_count(self) -> int:
        """Number of forward gears."""
        return len(self.gear_ratios)

    def overall_ratio(self, gear: int) -> float:
        """Engine speed / wheel speed in ``gear`` (1-based) [-]."""
        return self.gear_ratios[gear - 1] * self.final_drive_ratio

    def engine_speed_per_road_speed(self, gear: int) -> float:
        """Engine speed per road speed in ``gear`` [(rad/s)/(m/s)]."""
        return self.overall_ratio(gear) / self.wheel_radius_m

    def road_load_n(self, speed_m_s: np.ndarray) -> np.ndarray:
        """Road-load force F0 + F1·v + F2·v² [N]."""
        return self.f0_n + self.f1_n_per_m_s * speed_m_s + self.f2_n_per_m2_s2 * speed_m_s**2

    def tractive_force_n(self, speed_m_s, acceleration_m_s2, grade_pct=None) -> np.ndarray:
        """Force the wheels must deliver to follow the trace [N] (negative: braking/overrun)."""
        force = self.road_load_n(speed_m_s) + self.inertia_mass_kg * acceleration_m_s2
        if grade_pct is not None:
            from .units import STANDARD_GRAVITY_M_S2

            force = force + self.test_mass_kg * STANDARD_GRAVITY_M_S2 * np.sin(np.arctan(grade_pct / 100.0))
        return force
