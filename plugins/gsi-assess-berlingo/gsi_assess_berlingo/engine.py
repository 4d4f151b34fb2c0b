"""A synthetic but physically grounded engine for the Berlingo: the "truth".

Willans line: the fuel power is proportional to the indicated power, which is
the brake power plus friction and accessory power,

    m_dot = ω · (T_e + T_fr(ω)) · (1 + κ (T_e / T_ref)²) / (η_i · LHV) + P_acc / (η_i · LHV),

with the brake torque T_e = T_net / η_dl (the map is in net engine torque, as
the study's is), friction torque from a friction mean effective pressure
rising linearly with speed, and a mild efficiency loss near full load (κ).
Low speed and high load are therefore the efficient corner, as the study
found for its diesel (Figure 3).

Every parameter is named with its unit and source below. Only ``ETA_I`` was
tuned, so that the hot-start STD NEDC fuel of the example falls inside the
study's 441–446 g (Table 6 simulated 441.0 g, Table 4 measured 445.5 g); see
README.md for how.

This module is the plugin's *truth engine* (``gsi_assess_berlingo.plugin.truth_engine()``,
offered as ``VehicleSpec.truth_engine``): the virtual chassis dynamometer
(``gsi-assess dyno simulate --vehicle berlingo``) generates pedal-ramp recordings from
:func:`fuel_rate_kg_s`, :func:`full_load_net_torque_nm` and :func:`idle_fuel_rate_kg_s`, and
the calibration tests check that calibrating from them recovers this engine.
"""

from __future__ import annotations

import math

import numpy as np

DISPLACEMENT_M3 = 1.560e-3
"""Swept volume [m³]: PSA DV6 1.6 HDi, 1560 cm³ (manufacturer data)."""

LHV_J_KG = 42.7e6
"""Lower heating value of EN 590 diesel [J/kg] (typical 42.6–43.0 MJ/kg)."""

ETA_I = 0.46
"""Indicated efficiency [-] (Willans slope). Typical 0.40–0.46 for a common-rail
diesel; the one tuned parameter (see module docstring)."""

FMEP_0_PA = 0.85e5
"""Friction mean effective pressure at zero speed [Pa] (Chen–Flynn-type fit,
typical 0.8–1.0 bar for small diesels)."""

FMEP_SLOPE_PA_PER_RPM = 0.020e5 / 100.0
"""FMEP rise with engine speed [Pa/rpm]: 0.2 bar per 1000 rpm."""

ACCESSORY_POWER_W = 550.0
"""Alternator, pumps and other accessories driven at idle [W]."""

DRIVELINE_EFFICIENCY = 0.92
"""Net (wheel-referred) torque / brake torque [-]: gearbox, final drive and tyres."""

HIGH_LOAD_PENALTY = 0.04
"""κ: relative fuel increase at T_e = T_REF_NM from richer, later combustion [-]."""

T_REF_NM = 215.0
"""Reference torque for the high-load penalty [N·m]: the published peak torque."""

IDLE_RPM = 800.0
"""Idle speed [rpm] (typical for the DV6)."""

FULL_LOAD_RPM = (800.0, 1000.0, 1250.0, 1500.0, 1750.0, 2000.0, 2500.0, 3000.0, 3500.0, 4000.0, 4500.0, 4750.0)
FULL_LOAD_BRAKE_NM = (95.0, 130.0, 170.0, 200.0, 215.0, 215.0, 205.0, 192.0, 175.0, 157.6, 125.0, 105.0)
"""Full-load brake torque [N·m]: shaped on the published 215 N·m at 1750 rpm and
66 kW at 4000 rpm (66 kW / 418.9 rad/s = 157.6 N·m); the rest is a typical
turbodiesel curve (assumed)."""


def _rad_s(rpm):
    return np.asarray(rpm, dtype=float) * 2.0 * math.pi / 60.0


def friction_torque_nm(speed_rad_s: np.ndarray) -> np.ndarray:
    """Friction torque [N·m] at engine speed [rad/s]: FMEP·V_d/(4π) for a four-stroke."""
    rpm = np.asarray(speed_rad_s) * 60.0 / (2.0 * math.pi)
    fmep = FMEP_0_PA + FMEP_SLOPE_PA_PER_RPM * rpm
    return fmep * DISPLACEMENT_M3 / (4.0 * math.pi)


def full_load_net_torque_nm(speed_rad_s: np.ndarray) -> np.ndarray:
    """Maximum net engine torque [N·m] at engine speed [rad/s] (0 outside the curve)."""
    brake = np.interp(speed_rad_s, _rad_s(FULL_LOAD_RPM), FULL_LOAD_BRAKE_NM, left=0.0, right=0.0)
    return brake * DRIVELINE_EFFICIENCY


def fuel_rate_kg_s(speed_rad_s: np.ndarray, net_torque_nm: np.ndarray) -> np.ndarray:
    """Fuel mass rate [kg/s] at engine speed [rad/s] and net engine torque [N·m] (≥ 0)."""
    omega = np.asarray(speed_rad_s, dtype=float)
    brake = np.maximum(np.asarray(net_torque_nm, dtype=float), 0.0) / DRIVELINE_EFFICIENCY
    indicated = omega * (brake + friction_torque_nm(omega)) * (1.0 + HIGH_LOAD_PENALTY * (brake / T_REF_NM) ** 2)
    return (indicated + ACCESSORY_POWER_W) / (ETA_I * LHV_J_KG)


def idle_fuel_rate_kg_s() -> float:
    """Fuel rate at idle, no load [kg/s]."""
    return float(fuel_rate_kg_s(_rad_s(IDLE_RPM), 0.0))
